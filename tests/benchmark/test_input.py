"""Strict input: every class of malformed suite file and bad command-line value is refused before
any episode, with a one-line error naming the file, entry and field, exit status 2, and nothing
written; the Python API raises the same exceptions."""

from __future__ import annotations

from pathlib import Path

import pytest

from uav_info_env import ScenarioError, UavInfoError, benchmark
from uav_info_env.benchmark import PolicyError, SuiteError, load_suite
from uav_info_env.benchmark import play as play_module
from uav_info_env.benchmark.cli import main

GOOD_ENTRY = 'name = "a"\nscenario = "paper_single"\nseeds = [0, 1]\nmax_steps = 50\n'
# (what is wrong, the suite's text, what the error must name)
SUITES = [
    ("no version", "[[entries]]\n" + GOOD_ENTRY, "'version'"),
    ("no entries", 'version = "t"\n', "'entries'"),
    ("empty entries", 'version = "t"\nentries = []\n', "'entries'"),
    ("missing seeds", 'version = "t"\n[[entries]]\nname = "a"\nscenario = "paper_single"\nmax_steps = 5\n', "'seeds'"),
    (
        "missing name",
        'version = "t"\n[[entries]]\nscenario = "paper_single"\nseeds = [0]\nmax_steps = 5\n',
        "entries[0]: missing required key 'name'",
    ),
    (
        "missing max_steps",
        'version = "t"\n[[entries]]\nname = "a"\nscenario = "paper_single"\nseeds = [0]\n',
        "'max_steps'",
    ),
    (
        "zero budget",
        'version = "t"\n[[entries]]\n' + GOOD_ENTRY + "distance_budget = 0.0\n",
        "distance_budget: must be > 0",
    ),
    (
        "NaN budget",
        'version = "t"\n[[entries]]\n' + GOOD_ENTRY + "distance_budget = nan\n",
        "distance_budget: must be a finite number",
    ),
    (
        "negative time budget",
        'version = "t"\n[[entries]]\n' + GOOD_ENTRY + "time_budget_s = -1\n",
        "time_budget_s: must be > 0",
    ),
    (
        "two entries of one name",
        'version = "t"\n[[entries]]\n' + GOOD_ENTRY + "[[entries]]\n" + GOOD_ENTRY,
        "a second entry of this name",
    ),
    (
        "no seeds",
        'version = "t"\n[[entries]]\nname = "a"\nscenario = "paper_single"\nseeds = []\nmax_steps = 5\n',
        "seeds: must be a non-empty list",
    ),
    (
        "duplicate seeds",
        'version = "t"\n[[entries]]\nname = "a"\nscenario = "paper_single"\nseeds = [0, 0]\nmax_steps = 5\n',
        "seeds: each seed once",
    ),
    (
        "negative seed",
        'version = "t"\n[[entries]]\nname = "a"\nscenario = "paper_single"\nseeds = [-1]\nmax_steps = 5\n',
        "seeds[0]",
    ),
    (
        "a misspelt key",
        'version = "t"\n[[entries]]\n' + GOOD_ENTRY + "distance_budjet = 50.0\n",
        "did you mean 'distance_budget'",
    ),
    ("an unknown top key", 'version = "t"\nentrys = 1\n[[entries]]\n' + GOOD_ENTRY, "did you mean 'entries'"),
    (
        "zero max_steps",
        'version = "t"\n[[entries]]\nname = "a"\nscenario = "paper_single"\nseeds = [0]\nmax_steps = 0\n',
        "max_steps: must be an integer ≥ 1",
    ),
    (
        "a float max_steps",
        'version = "t"\n[[entries]]\nname = "a"\nscenario = "paper_single"\nseeds = [0]\nmax_steps = 5.5\n',
        "max_steps",
    ),
    ("a misspelt layout", 'version = "t"\n[[entries]]\n' + GOOD_ENTRY + 'layout = "per-seed"\n', "layout: must be"),
    (
        "per_seed without generate",
        'version = "t"\n[[entries]]\n' + GOOD_ENTRY + 'layout = "per_seed"\n',
        "needs a 'generate' table",
    ),
    (
        "both scenario and generate",
        'version = "t"\n[[entries]]\n' + GOOD_ENTRY + "generate = { num_uavs = 1 }\n",
        "exactly one of",
    ),
    (
        "an unknown scenario",
        'version = "t"\n[[entries]]\nname = "a"\nscenario = "nope"\nseeds = [0]\nmax_steps = 5\n',
        "entry 'a': scenario",
    ),
    (
        "a bad generator argument",
        'version = "t"\n[[entries]]\nname = "a"\ngenerate = { num_uavz = 2 }\nseeds = [0]\nmax_steps = 5\n',
        "entry 'a': generate",
    ),
    (
        "a bad communication table",
        'version = "t"\n[[entries]]\n' + GOOD_ENTRY + 'communication = { mode = "range", radius = -1.0 }\n',
        "entry 'a'",
    ),
    ("not TOML", "version = \n", "not a TOML file"),
    (
        "a sweep of an unknown layout",
        'version = "t"\n[[entries]]\n'
        + GOOD_ENTRY
        + '[communication_sweep]\nlayouts = ["b"]\n[[communication_sweep.levels]]\nname = "c"\ncommunication = { mode = "central" }\n',
        "no entry named 'b'",
    ),
]


@pytest.mark.parametrize("case", SUITES, ids=[c[0] for c in SUITES])
def test_a_malformed_suite_is_refused_before_any_episode(case, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                         monkeypatch: pytest.MonkeyPatch) -> None:  # fmt: skip
    _, text, expected = case
    path = tmp_path / "suite.toml"
    path.write_text(text)
    with pytest.raises(SuiteError) as exc:
        load_suite(path)
    assert expected in str(exc.value) and str(path) in str(exc.value)
    assert isinstance(exc.value, ScenarioError) and isinstance(exc.value, UavInfoError)

    def no_play(*args: object, **kwargs: object) -> None:
        raise AssertionError("an episode was played")

    monkeypatch.setattr(play_module, "play_entry", no_play)
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as code:
        main(["--policy", "greedy", "--suite", str(path), "--out", str(out), "--no-progress"])
    assert code.value.code == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert expected in last and str(path) in last
    assert not out.exists()


# (arguments, what the one-line error must say)
ARGUMENTS = [
    (["--max-steps", "0"], "--max-steps"),
    (["--max-steps", "-3"], "--max-steps"),
    (["--seeds-per-entry", "-1"], "--seeds-per-entry"),
    (["--seeds", "99"], "--seeds: 99 not in the chosen entries' seeds (0-19)"),
    (["--seeds", "5-"], "--seeds: '5-'"),
    (["--seeds", "3-1"], "--seeds: '3-1'"),
    (["--entries", ","], "--entries: no entry named"),
    (["--entries", "nope"], "--entries: nope not in suite v2"),
    (["--policy", "rnadom"], "built-in (random, greedy"),
    (["--policy", "no_such_module_xyz:Policy"], "cannot import 'no_such_module_xyz'"),
    (["--policy", "math:no_such_attr"], "has no attribute 'no_such_attr'"),
    (["--policy", "math:pi"], "not a class or factory"),
    (["--policy", "missing.zip"], "no such checkpoint file"),
    (["--name", "x"], "--name: give it after the --policy"),
    (["--policy", "greedy", "--name", "a", "--name", "b"], "already named 'a'"),
    (["--distance-budget", "nan"], "--distance-budget"),
    (["--distance-budget", "0"], "--distance-budget"),
    (["--workers", "0"], "--workers"),
    (["--suite", "v9"], "neither a shipped suite (v0, v1, v2) nor a file"),
    (["--merge", "missing.json"], "missing.json: cannot be read"),
    (["--policy", "lookahead[rollouts=x]"], "'rollouts=x' is not field=integer"),
    (["--policy", "lookahead[foo=1]"], "params.foo: unknown field `foo`"),
    (["--policy", "lookahead[candidates=0]"], "candidates: must be in 1..=32, got 0"),
]


@pytest.mark.slow
@pytest.mark.parametrize("case", ARGUMENTS, ids=[" ".join(c[0]) for c in ARGUMENTS])
def test_a_bad_argument_is_a_usage_error(
    case, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    argv, expected = case
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(play_module, "play_entry", lambda *a, **k: pytest.fail("an episode was played"))
    with pytest.raises(SystemExit) as code:
        main([*argv, "--out", str(tmp_path / "out"), "--no-progress"])
    assert code.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert expected in err[-1], err[-1]
    assert not (tmp_path / "out").exists()


def test_the_python_api_raises_the_documented_errors() -> None:
    with pytest.raises(SuiteError, match="--seeds"):
        benchmark.evaluate("greedy", seeds=[99])
    with pytest.raises(SuiteError, match="max_steps"):
        benchmark.evaluate("greedy", max_steps=0)
    with pytest.raises(SuiteError, match="distance_budget"):
        benchmark.evaluate("greedy", distance_budget=float("inf"))
    with pytest.raises(PolicyError, match="rnadom"):
        benchmark.evaluate("rnadom")
    with pytest.raises(PolicyError, match="workers"):
        benchmark.evaluate("greedy", workers=0)


BLOCK_EXTRAS = (
    "import sys\n"
    "for name in ('scipy', 'rliable', 'tqdm', 'matplotlib', 'torch', 'stable_baselines3'):\n"
    "    sys.modules[name] = None  # as if not installed\n"
    "from uav_info_env.benchmark.cli import main\n"
    "raise SystemExit(main(sys.argv[1:]))\n"
)


@pytest.mark.slow
def test_help_works_without_the_extras_and_a_run_names_the_missing_one(tmp_path: Path) -> None:
    import subprocess
    import sys

    def run(*argv: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, "-c", BLOCK_EXTRAS, *argv], capture_output=True, text=True, cwd=tmp_path, timeout=120
        )

    shown = run("--help")
    assert shown.returncode == 0, shown.stderr
    for option in ("--policy", "--name", "--merge", "--replace", "--suite", "--workers", "--ray"):
        assert option in shown.stdout
    assert "runs code" in shown.stdout  # checkpoints are code, and the help says so
    refused = run("--policy", "greedy", "--out", str(tmp_path / "out"))
    assert refused.returncode == 2
    assert "pip install 'uav_info_env[stats]'" in refused.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "out").exists()

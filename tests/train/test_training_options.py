"""The training scripts check every option, from the command line and from a config file alike,
before any work: a bad value ends the run with one line naming the option and exit status 2
(argparse's ``parser.error``), and nothing is written."""

from __future__ import annotations

from pathlib import Path

import pytest
import tomllib

pytest.importorskip("stable_baselines3")

from baseline_scripts import load_baseline  # noqa: E402

import uav_info_env as uie  # noqa: E402

SUITE_V2 = Path(__file__).resolve().parents[2] / "uav_info_env" / "benchmark" / "suites" / "v2.toml"


def refused(capsys, run, *names: str) -> str:
    """``run()`` exits with status 2 and one error line naming each of ``names``, no traceback."""
    with pytest.raises(SystemExit) as exit_info:
        run()
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    line = err.strip().splitlines()[-1]
    assert ": error: " in line, err
    for name in names:
        assert name in line, line
    return line


@pytest.mark.parametrize(
    "setting, names",
    [
        ('policy = "transformer"', ["policy", "transformer"]),
        ("threads = -1", ["threads", "-1"]),
        ("torch_threads = 0", ["torch_threads"]),
        ("max_steps = -5", ["max_steps"]),
        ('parts = "x"', ["parts"]),
        ("parts = [{scenario = 3}]", ["parts[0].scenario"]),
        ('parts = [{scenario = "paper_single", num_worlds = 0}]', ["parts[0].num_worlds"]),
        ('parts = [{scenario = "missing.toml", num_worlds = 2}]', ["parts[0].scenario", "missing.toml"]),
        ("parts = [{generate = {num_uavs = 0}, num_worlds = 2}]", ["parts[0].generate", "num_uavs"]),
        ('parts = [{generate = {num_uavs = 2}, num_worlds = 2, layout = "random"}]', ["parts[0].layout", "random"]),
        (
            'parts = [{generate = {num_uavs = 2}, num_worlds = 257, layout = "per_world"}]',
            ["parts[0].num_worlds", "map per world", "256"],
        ),
        (
            'parts = [{scenario = "paper_single", num_worlds = 2, layout = "per_world"}]',
            ["parts[0].layout", "generate"],
        ),
        ("seed = 1.5", ["seed"]),
        ('total_timesteps = "100"', ["total_timesteps"]),
        ("gamma = 0.0", ["gamma"]),
        ("learning_rate = nan", ["learning_rate"]),
        ("log_std_init = inf", ["log_std_init"]),
        ("normalize_observations = 1", ["normalize_observations"]),
        ('dead_uav_samples = "some"', ["dead_uav_samples"]),
        ("out = 3", ["out"]),
        ("team_share = 2.0", ["team_share"]),
        ("uav_slots = -1", ["uav_slots"]),
        ("budget_distance = nan", ["budget_distance"]),
    ],
)
def test_ppo_refuses_a_bad_config_value(tmp_path: Path, capsys, setting: str, names: list[str]) -> None:
    config = tmp_path / "bad.toml"
    config.write_text(setting + "\n")
    ppo = load_baseline("ppo")
    refused(capsys, lambda: ppo.parse_args(["--config", str(config), "--out", str(tmp_path / "out")]), *names)


@pytest.mark.parametrize(
    "argv, names",
    [
        (["--scenario", "missing.toml"], ["--scenario", "missing.toml"]),
        (["--threads", "-3"], ["--threads", "-3"]),
        (["--budget-distance", "nan"], ["--budget-distance", "nan"]),
        (["--torch-threads", "0"], ["--torch-threads"]),
        (["--torch-update-threads", "0"], ["--torch-update-threads"]),
        (["--num-envs", "0"], ["--num-envs"]),
        (["--team-share", "nan"], ["--team-share"]),
        (["--distance-penalty", "-1"], ["--distance-penalty"]),
        (["--init-from", "missing.zip"], ["--init-from", "missing.zip"]),
        (["--init-from", str(SUITE_V2)], ["--init-from", "not a whole checkpoint"]),
        (["--config", "missing.toml"], ["--config", "missing.toml"]),
    ],
)
def test_ppo_refuses_a_bad_command_line_value(tmp_path: Path, capsys, argv: list[str], names: list[str]) -> None:
    ppo = load_baseline("ppo")
    refused(capsys, lambda: ppo.parse_args([*argv, "--out", str(tmp_path / "out")]), *names)


@pytest.mark.parametrize(
    "argv, names",
    [
        (["--log-std", "nan"], ["--log-std"]),
        (["--torch-threads", "0"], ["--torch-threads"]),
        (["--beta", "1.5"], ["--beta"]),
        (["--validation-fraction", "nan"], ["--validation-fraction"]),
        (["--scenario", "missing.toml"], ["--scenario"]),
        (["--expert", "human"], ["--expert", "human"]),
        (["--expert", "lookahead_oracle"], ["--expert", "lookahead_oracle"]),
        (["--expert", "lookahead[horizon=-1]"], ["--expert", "horizon=-1"]),
        (["--expert", "lookahead[depth=3]"], ["--expert", "depth"]),
        (["--expert", "lookahead[rollouts=100000000]"], ["--expert", "rollouts"]),
    ],
)
def test_imitate_refuses_a_bad_command_line_value(tmp_path: Path, capsys, argv: list[str], names: list[str]) -> None:
    imitate = load_baseline("imitate")
    refused(capsys, lambda: imitate.parse_args([*argv, "--out", str(tmp_path / "out")]), *names)


@pytest.mark.parametrize(
    "setting, names",
    [
        ("log_std = nan", ["log_std"]),
        ('expert = "human"', ["expert"]),
        ('expert = "lookahead[candidates=true]"', ["expert", "candidates"]),
        ("expert = 3", ["expert"]),
        ("rounds = 0", ["rounds"]),
        ("beta = true", ["beta"]),
    ],
)
def test_imitate_refuses_a_bad_config_value(tmp_path: Path, capsys, setting: str, names: list[str]) -> None:
    config = tmp_path / "bad.toml"
    config.write_text(setting + "\n")
    imitate = load_baseline("imitate")
    refused(capsys, lambda: imitate.parse_args(["--config", str(config), "--out", str(tmp_path / "out")]), *names)


def test_a_refused_run_writes_nothing(tmp_path: Path, capsys) -> None:
    """main() itself stops at the bad value, before the env, the model or the output folder."""
    imitate = load_baseline("imitate")
    out = tmp_path / "out"
    refused(capsys, lambda: imitate.main(["--log-std", "nan", "--out", str(out)]), "--log-std")
    assert not out.exists()


def test_every_option_has_a_schema() -> None:
    """Each option taking a value has a checker or choices, except the scenario name, which the
    engine checks (``check_training``): so no config value passes unchecked."""
    options = load_baseline("script_options")
    for name in ("ppo", "imitate"):
        assert options.unchecked_options(load_baseline(name).build_parser()) == ["scenario"], name


def sweep_suite(tmp_path: Path, old: str, new: str) -> Path:
    text = SUITE_V2.read_text()
    assert old in text
    path = tmp_path / "suite.toml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    "old, new, names",
    [
        ("radius = 30.0 }", "radius = -1.0 }", ["communication_sweep.levels[2]", "radius"]),
        ('layouts = ["paper_heterogeneous", "procedural_4uav"]', 'layouts = ["paper_heterogeneous", "nowhere"]',
         ["communication_sweep", "layouts", "nowhere"]),
        ('name = "local"', 'name = "central"', ["communication_sweep", "levels[5]", "name"]),
    ],
)  # fmt: skip
def test_comm_sweep_refuses_a_bad_sweep_table(tmp_path: Path, capsys, old: str, new: str, names: list[str]) -> None:
    sweep = load_baseline("comm_sweep")
    suite = sweep_suite(tmp_path, old, new)
    argv = ["--suite", str(suite), "--policies", "random", "--seeds-per-entry", "1", "--max-steps", "2",
            "--out", str(tmp_path / "out")]  # fmt: skip
    refused(capsys, lambda: sweep.main(argv), *names)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "argv, names",
    [
        (["--seeds-per-entry", "0"], ["--seeds-per-entry"]),
        (["--vb", "-1"], ["--vb"]),
        (["--policies", "random,telepathy"], ["--policies", "telepathy"]),
        (["--ppo", "missing.zip"], ["--ppo", "missing.zip"]),
        (["--suite", "missing.toml"], ["--suite", "missing.toml"]),
    ],
)
def test_comm_sweep_refuses_a_bad_command_line_value(tmp_path: Path, capsys, argv: list[str], names: list[str]) -> None:
    sweep = load_baseline("comm_sweep")
    refused(
        capsys,
        lambda: sweep.main([*argv, "--max-steps", "2", "--seeds-per-entry", "1", "--out", str(tmp_path / "o")]),
        *names,
    )


def test_a_per_world_part_gives_each_world_its_own_map() -> None:
    """``layout = "per_world"``: one one-world sub-env per world, world j on the map generated at
    ``episode_seed(seed, j)`` (world 0 on the part's own map), no two alike; a fixed part keeps
    the one map for its worlds."""
    ppo = load_baseline("ppo")
    args = ppo.parse_args(["--scenario", "paper_single"])
    spec = {"num_uavs": 2, "num_targets": 6, "num_static_obstacles": 8, "seed": 9101}
    args.parts = [
        {"generate": spec, "num_worlds": 3, "layout": "per_world"},
        {"generate": spec, "num_worlds": 2},
    ]
    env = ppo.training_env(args)
    assert env.num_envs == 5 * 2
    assert [part.num_worlds for part in env.parts] == [1, 1, 1, 2]

    def layout(scenario) -> tuple:
        table = tomllib.loads(scenario.to_toml())
        return repr((table["uavs"], table["targets"], table["obstacles"]))

    maps = [layout(part.env.scenario) for part in env.parts]
    assert len(set(maps[:3])) == 3
    for j in range(3):
        assert maps[j] == layout(uie.generate_scenario(**dict(spec, seed=uie.episode_seed(9101, j))))
    assert maps[3] == maps[0] == layout(uie.generate_scenario(**spec))

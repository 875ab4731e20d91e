"""results/analyses/crash_pairs.py: the deficit split by whether the run crashed, checked against
numpy on a hand-built leaderboard; bad input refused with one line naming it."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "results" / "analyses" / "crash_pairs.py"
sys.path.insert(0, str(SCRIPT.parent))

import crash_pairs  # noqa: E402

PAIRS = [("e1", s) for s in range(5)] + [("e2", s) for s in range(4)]
NO_CRASH = dict.fromkeys(crash_pairs.KINDS, 0)


def board(path: Path, rows: dict[str, tuple[list[float], list[dict[str, int]]]]) -> Path:
    episodes = {
        name: [
            {"entry": e, "seed": s, "budget_removed_pct": v, "collisions_by_kind": dict(NO_CRASH, **c)}
            for (e, s), v, c in zip(PAIRS, values, crashes, strict=True)
        ]
        for name, (values, crashes) in rows.items()
    }
    path.write_text(json.dumps({"episodes": episodes}))
    return path


def test_the_crash_pairs_share_matches_numpy(tmp_path: Path, capsys) -> None:
    rng = np.random.default_rng(5)
    run, ref = rng.uniform(30, 50, len(PAIRS)), rng.uniform(30, 50, len(PAIRS))
    crashes = [{} for _ in PAIRS]
    crashed = [1, 4, 6]  # two of e1, one of e2
    crashes[1] = {"fixed_obstacle": 1}
    crashes[4] = {"out_of_bounds": 2}
    crashes[6] = {"ground": 1}
    crashes[2] = {"uav": 1}  # not a default kind: not a crash pair
    path = board(tmp_path / "b.json", {"run": (list(run), crashes), "ref": (list(ref), [{} for _ in PAIRS])})
    crash_pairs.main(["--run", f"{path}:run", "--reference", f"{path}:ref"])
    out = capsys.readouterr().out
    gap = run - ref
    hit = np.isin(np.arange(len(PAIRS)), crashed)
    excess = hit.mean() * (gap[hit].mean() - gap[~hit].mean())
    assert f"the crash pairs add {excess:+.2f} points to the suite's {gap.mean():+.2f} (3 of 9 pairs" in out
    e1 = [i for i, (e, _) in enumerate(PAIRS) if e == "e1"]
    e1_hit = [i for i in e1 if i in crashed]
    e1_clean = [i for i in e1 if i not in crashed]
    row = next(line for line in out.splitlines() if line.startswith("| e1 |"))
    assert row.startswith("| e1 | 5 | 2 |")
    assert row.endswith(f"| {gap[e1_hit].mean():+.2f} | {gap[e1_clean].mean():+.2f} |")
    # with the UAV collisions counted, pair 2 joins the crash pairs
    crash_pairs.main(["--run", f"{path}:run", "--reference", f"{path}:ref", "--kinds", "uav,fixed_obstacle"])
    assert "(2 of 9 pairs" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["--kinds", "wall"], "--kinds: ['wall'] not among"),
        (["--kinds", ","], "--kinds:"),
        (["--reference", "{path}:missing"], "no row 'missing'"),
        (["--run", "{other}:run"], "its pairs differ"),
    ],
)
def test_bad_input_is_exit_2_naming_it(tmp_path: Path, argv, named) -> None:
    values = [40.0] * len(PAIRS)
    path = board(tmp_path / "b.json", {"run": (values, [{} for _ in PAIRS]), "ref": (values, [{} for _ in PAIRS])})
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"episodes": {"run": [{"entry": "x", "seed": 0, "budget_removed_pct": 1.0}]}}))
    base = {"--run": f"{path}:run", "--reference": f"{path}:ref"}
    for flag, value in zip(argv[::2], argv[1::2], strict=True):
        base[flag] = value.format(path=path, other=other)
    result = subprocess.run(
        [sys.executable, str(SCRIPT), *[x for kv in base.items() for x in kv]], capture_output=True, text=True
    )
    assert result.returncode == 2 and named in result.stderr, result.stderr

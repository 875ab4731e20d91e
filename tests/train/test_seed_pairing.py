"""results/analyses/seed_pairing.py: seeds averaged per pair before the paired difference, the
share of the teacher's gain, checked against numpy and scipy on hand-built leaderboards; bad runs
refused with one line naming the run."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "results" / "analyses"))

import seed_pairing  # noqa: E402

PAIRS = [("e1", s) for s in range(4)] + [("e2", s) for s in range(3)]


def board(path: Path, rows: dict[str, list[float]]) -> Path:
    episodes = {
        name: [{"entry": e, "seed": s, "budget_removed_pct": v} for (e, s), v in zip(PAIRS, values, strict=True)]
        for name, values in rows.items()
    }
    path.write_text(json.dumps({"episodes": episodes}))
    return path


def ci(d: np.ndarray) -> tuple[float, float]:
    return d.mean(), stats.t.ppf(0.975, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d))


def test_the_sides_are_averaged_over_seeds_per_pair_before_pairing(tmp_path: Path, capsys) -> None:
    rng = np.random.default_rng(3)
    a = rng.uniform(30, 50, (2, len(PAIRS)))
    b = rng.uniform(30, 50, (3, len(PAIRS)))
    ref, teacher = rng.uniform(30, 50, len(PAIRS)), rng.uniform(45, 55, len(PAIRS))
    first = board(tmp_path / "a.json", {"ppo:a0": list(a[0]), "a1": list(a[1])})
    second = board(tmp_path / "b.json", {f"b{i}": list(b[i]) for i in range(3)} | {"ig": list(ref), "t": list(teacher)})
    seed_pairing.main(
        ["--a", f"{first}:ppo:a0", f"{first}:a1", "--b", *(f"{second}:b{i}" for i in range(3)),
         "--reference", f"{second}:ig", "--teacher", f"{second}:t"]
    )  # fmt: skip
    out = capsys.readouterr().out
    d = a.mean(0) - b.mean(0)
    m, h = ci(d)
    assert f"A - B          {m:+.2f} ± {h:.2f} ({(d > 0).sum()} / 0 / {(d < 0).sum()})" in out
    m, h = ci(a.mean(0) - ref)
    assert f"A - reference  {m:+.2f} ± {h:.2f}" in out
    share = (a.mean(0) - ref).mean() / (teacher - ref).mean()
    assert f"recovered by A: {share:.1f}" in out
    e2 = d[4:]
    m, h = ci(e2)
    assert f"| e2 | {m:+.2f} ± {h:.2f}" in out


@pytest.mark.parametrize(
    "runs, named",
    [
        (lambda good, tmp: [f"{tmp}/missing.json:x"], "missing.json"),
        (lambda good, tmp: [f"{good}"], "LEADERBOARD_JSON:ROW"),
        (lambda good, tmp: [f"{good}:nobody"], "nobody"),
        (lambda good, tmp: [f"{tmp}/short.json:x"], "short.json"),
        (lambda good, tmp: [f"{tmp}/notjson.json:x"], "notjson.json"),
    ],
)
def test_a_bad_run_is_refused_naming_it(tmp_path: Path, capsys, runs, named: str) -> None:
    good = board(tmp_path / "good.json", {"x": [40.0] * len(PAIRS), "y": [41.0] * len(PAIRS)})
    (tmp_path / "short.json").write_text(
        json.dumps({"episodes": {"x": [{"entry": "e1", "seed": 0, "budget_removed_pct": 1.0}]}})
    )
    (tmp_path / "notjson.json").write_text("{")
    with pytest.raises(SystemExit) as exit_info:
        seed_pairing.main(["--a", *runs(good, tmp_path), "--b", f"{good}:y", "--reference", f"{good}:y"])
    assert exit_info.value.code == 2
    assert named in capsys.readouterr().err

"""Every ```python block of the README and of the docs pages runs as written (the quickstarts
must not rot), and the numbers the code blocks claim are what re-running gives (or what the
committed leaderboard run recorded): editing a number makes a test fail."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCKS = [
    (page.relative_to(ROOT).as_posix(), index, block)
    for page in PAGES
    for index, block in enumerate(re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.S))
]


def test_readme_has_python_examples():
    assert any(name == "README.md" for name, _, _ in BLOCKS)


@pytest.mark.slow
@pytest.mark.parametrize(("name", "index", "block"), BLOCKS, ids=[f"{n}[{i}]" for n, i, _ in BLOCKS])
def test_block_runs(name, index, block, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(block, f"{name} python block {index}", "exec"), {})


# ----- The numbers the pages' code blocks claim, re-computed (or read from the committed run) -----

LEADERBOARD_JSON = ROOT / "results" / "leaderboard" / "leaderboard.json"


def page(name: str) -> str:
    return (ROOT / name).read_text()


def claimed(name: str, pattern: str) -> list[str]:
    """The groups of ``pattern``'s one match in page ``name``'s code blocks (the claim must be
    there: a reworded claim fails here instead of going unchecked)."""
    blocks = "\n".join(re.findall(r"```\w*\n(.*?)```", page(name), flags=re.S))
    found = re.findall(pattern, blocks)
    assert len(found) == 1, f"{name}: expected one claim matching {pattern!r}, found {found}"
    return list(found[0]) if isinstance(found[0], tuple) else [found[0]]


def assert_printed(text: str, value: float) -> None:
    """``value`` rounds to ``text`` at the number of decimals ``text`` shows."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    assert round(value, decimals) == pytest.approx(float(text), abs=1e-12), f"claimed {text}, computed {value}"


def test_task_page_information_numbers_are_what_the_models_compute():
    import uav_info_env as uie

    wide = uie.SensorModel.gaussian(sigma=5.0)
    precise = uie.SensorModel.range_limited(5, 25, sigma=0.1)
    belief = uie.Belief()
    (entropy,) = claimed("docs/task.md", r"belief\.entropy\(\)\s+# ([\d.]+) bits")
    assert_printed(entropy, belief.entropy())
    (v_wide,) = claimed("docs/task.md", r"information_value\(wide\)\s+# V = I\(X; Z\) = ([\d.]+) bits")
    assert_printed(v_wide, belief.information_value(wide))
    v_before = belief.information_value(precise)
    (removed,) = claimed("docs/task.md", r"belief\.update\(15, wide\).*?bits removed \(([\d.]+)\)")
    assert_printed(removed, belief.update(15, wide))
    before, after = claimed("docs/task.md", r"information_value\(precise\)\s+# ([\d.]+) -> ([\d.]+) bits")
    assert_printed(before, v_before)
    assert_printed(after, belief.information_value(precise))


def test_vector_and_training_pages_shapes_are_what_the_envs_give():
    from uav_info_env.envs.vector import UavBatchEnv
    from uav_info_env.train.sb3 import UavSb3VecEnv

    num_envs, agents = claimed("docs/vector.md", r"# \((\d+), (\d+), size\) float32")
    env = UavBatchEnv("paper_heterogeneous", num_envs=int(num_envs), seed=0)
    obs, _ = env.reset(seed=0)
    assert obs.shape[:2] == (int(num_envs), int(agents)) and obs.dtype == np.float32
    (sub_envs,) = claimed("docs/training.md", r"# (\d+) sub-envs")
    assert UavSb3VecEnv("paper_heterogeneous", num_envs=4, seed=0).num_envs == int(sub_envs)


def baselines_page_rows(prefix: str) -> list[str]:
    blocks = re.findall(r"```text\n(.*?)```", page("docs/baselines.md"), flags=re.S)
    rows = [line.strip() for block in blocks for line in block.splitlines() if line.startswith(prefix)]
    assert rows, f"the baselines page shows lines starting {prefix!r}"
    return rows


def check_summary_block(report: dict, prefix: str, columns: list[tuple[str, str]], unit: str) -> None:
    """The baselines page's lines ``<prefix>leaderboard <policy>: <v> <label>, ...`` (one value per
    ``columns`` entry: (summary key, label)) and ``<prefix>paired <a> - <b>: <mean> ± <half> <unit>,
    ahead <n> of <m>`` against ``report`` (a leaderboard.json)."""
    values = ", ".join(rf"([\d.]+) {re.escape(label)}" for _, label in columns)
    for row in baselines_page_rows(f"{prefix}leaderboard "):
        m = re.fullmatch(rf"{prefix}leaderboard (\S+): {values}", row)
        assert m, row
        stats = report["summary"][m.group(1)]
        for (key, _), printed in zip(columns, m.groups()[1:]):
            assert_printed(printed, stats[key][0])
    for row in baselines_page_rows(f"{prefix}paired "):
        m = re.fullmatch(
            rf"{prefix}paired (\S+ - \S+): (-?[\d.]+) ± ([\d.]+) {re.escape(unit)}, ahead (\d+) of (\d+)", row
        )
        assert m, row
        p = report["paired"][m.group(1)]
        assert_printed(m.group(2), p["difference"][0])
        assert_printed(m.group(3), p["difference"][1])
        assert int(m.group(4)) == p["ahead"] and int(m.group(5)) == p["ahead"] + p["tied"] + p["behind"]


def test_baselines_page_leaderboard_numbers_are_the_committed_run():
    """The suite v2 summary block on the baselines page against results/leaderboard/leaderboard.json."""
    columns = [
        ("budget_removed_pct", "% within budget"),
        ("entropy_removed_bits", "bits removed"),
        ("collisions", "collisions"),
    ]
    report = json.loads(LEADERBOARD_JSON.read_text())
    check_summary_block(report, "", columns, "points")
    bound = report["upper_bound"]
    headline = {(e["entry"], e["seed"]): e["budget_removed_pct"] for e in bound["episodes"]}
    for row in baselines_page_rows("bound:"):
        # bound: <pct> % within budget over <n> pairs, <k> episodes above it; gap to <policy> <x> points
        m = re.fullmatch(
            r"bound: ([\d.]+) % within budget over (\d+) pairs, (\d+) episodes above it; gap to (\S+) ([\d.]+) points",
            row,
        )
        assert m, row
        assert_printed(m.group(1), bound["mean"][0])
        assert int(m.group(2)) == len(bound["episodes"])
        assert int(m.group(3)) == sum(len(pairs) for pairs in bound["pairs_above_the_bound"].values()) == 0
        episodes = report["episodes"][m.group(4)]
        assert_printed(
            m.group(5),
            sum(headline[(e["entry"], e["seed"])] - e["budget_removed_pct"] for e in episodes) / len(episodes),
        )
    on_mean = {(e["entry"], e["seed"]): e["mean_bound_pct"] for e in bound["episodes"]}
    rows = baselines_page_rows("bound on the mean:")
    assert rows
    for row in rows:
        # bound on the mean: <pct> % within budget over <n> pairs; gap to <policy> <x> points
        m = re.fullmatch(
            r"bound on the mean: ([\d.]+) % within budget over (\d+) pairs; gap to (\S+) ([\d.]+) points", row
        )
        assert m, row
        assert_printed(m.group(1), bound["mean_bound"]["mean"][0])
        assert int(m.group(2)) == len(bound["episodes"])
        episodes = report["episodes"][m.group(3)]
        assert_printed(
            m.group(4),
            sum(on_mean[(e["entry"], e["seed"])] - e["budget_removed_pct"] for e in episodes) / len(episodes),
        )


def test_baselines_page_suite_v1_numbers_are_the_committed_v1_run():
    """The suite v1 summary block against results/leaderboard/v1/leaderboard.json."""
    report = json.loads((LEADERBOARD_JSON.parent / "v1" / "leaderboard.json").read_text())
    columns = [
        ("entropy_removed_bits", "bits removed"),
        ("bits_per_100m_budget", "bits / 100 m (budget)"),
        ("collisions", "collisions"),
    ]
    check_summary_block(report, "v1 ", columns, "bits / 100 m")

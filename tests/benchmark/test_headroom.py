"""The share of the gap from the informative greedy to an empirical ceiling row that each row
closes (uav_info_env/benchmark/headroom.py), on synthetic boards computed by hand."""

from __future__ import annotations

import math

import pytest

from uav_info_env.benchmark import Board, Row, headroom, report
from uav_info_env.benchmark.metrics import HEADLINE


def _episodes(scores: dict[tuple[str, int], float]) -> list[dict]:
    return [{"entry": entry, "seed": seed, HEADLINE: value} for (entry, seed), value in scores.items()]


RESULTS = {
    # Entry a: base 40, 44 (mean 42), ceiling 50, 54 (52): the gap is 10 points.
    # Entry b: base 20, ceiling 30 (one seed): the gap is 10 points.
    "informative_greedy": _episodes({("a", 0): 40.0, ("a", 1): 44.0, ("b", 0): 20.0}),
    "lookahead_privileged": _episodes({("a", 0): 50.0, ("a", 1): 54.0, ("b", 0): 30.0}),
    # 47 on a (half the gap), 15 on b (half a gap behind); it also played ("b", 1), which the
    # others did not: left out.
    "mine": _episodes({("a", 0): 45.0, ("a", 1): 49.0, ("b", 0): 15.0, ("b", 1): 99.0}),
}


def test_shares_by_hand() -> None:
    closed = headroom.gap_closed(RESULTS, ["a", "b"])
    assert closed["base"] == "informative_greedy" and closed["ceiling"] == "lookahead_privileged"
    mine = closed["rows"]["mine"]
    assert mine["pairs"] == 3
    assert mine["entries"] == {"a": pytest.approx(0.5), "b": pytest.approx(-0.5)}
    # Overall over the three shared pairs: means 36.33 (mine), 34.67 (base), 44.67 (ceiling).
    assert mine["overall"] == pytest.approx((109.0 / 3 - 104.0 / 3) / 10.0)
    assert closed["rows"]["informative_greedy"]["overall"] == 0.0
    assert closed["rows"]["lookahead_privileged"]["overall"] == 1.0


def test_absent_ceiling_is_skipped_quietly_and_another_name_is_taken() -> None:
    without = {k: v for k, v in RESULTS.items() if k != "lookahead_privileged"}
    assert headroom.gap_closed(without, ["a", "b"]) is None
    renamed = dict(without, my_ceiling=RESULTS["lookahead_privileged"])
    assert headroom.gap_closed(renamed, ["a", "b"], ceiling="my_ceiling")["rows"]["mine"]["entries"]["a"] == 0.5
    # A ceiling no better than the base has no gap to close: NaN, not a division by zero.
    flat = dict(without, my_ceiling=RESULTS["informative_greedy"])
    assert math.isnan(headroom.gap_closed(flat, ["a", "b"], ceiling="my_ceiling")["rows"]["mine"]["overall"])


def test_the_board_reports_it_only_with_the_ceiling() -> None:
    suite = {"version": "t", "entries": [{"name": "a", "seeds": [0, 1]}, {"name": "b", "seeds": [0, 1]}]}
    board = Board(suite)
    for name, episodes in RESULTS.items():
        board.rows[name] = Row(name, f"built-in {name}", episodes)
    assert board.gap_closed()["rows"]["mine"]["entries"]["b"] == pytest.approx(-0.5)
    lines = report._gap_closed_lines(board)
    assert "| mine | 3 | 0.17 | 0.50 | -0.50 |" in lines
    board.ceiling_row = "absent_row"
    assert board.gap_closed() is None
    assert report._gap_closed_lines(board) == []

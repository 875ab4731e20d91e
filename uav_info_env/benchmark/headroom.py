"""How much of the headroom above a base row each row takes: the share of the gap between the base
(the informative greedy) and an empirical ceiling row (a planner given the hidden classes) that a row
closes, on the headline, over the (entry, seed) pairs all three played.

A share of 0 is the base's score, 1 the ceiling's; below 0 is behind the base, above 1 ahead of the
ceiling. The ceiling is privileged (it is told what no fair policy knows), so it is neither a fair
competitor nor a bound. Without both the base and the ceiling on the board there is nothing to report.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .metrics import HEADLINE

__all__ = ["BASE_ROW", "CEILING_ROW", "gap_closed"]

BASE_ROW = "informative_greedy"
CEILING_ROW = "lookahead_privileged"


def _share(row: list[float], base: list[float], ceiling: list[float]) -> float:
    """(row − base) / (ceiling − base) of the means; NaN where the ceiling is not above the base."""
    gap = float(np.mean(ceiling) - np.mean(base))
    return float(np.mean(row) - np.mean(base)) / gap if gap > 0 else math.nan


def gap_closed(results: dict[str, list[dict[str, Any]]], entries: list[str], base: str = BASE_ROW,
               ceiling: str = CEILING_ROW) -> dict[str, Any] | None:  # fmt: skip
    """Per row of ``results`` (row name → episodes), the share of the base-to-ceiling gap it closes
    on the headline, over all the pairs the row, ``base`` and ``ceiling`` share (``overall``) and
    per entry of ``entries`` (suite order), with the pairs counted. None when ``base`` or
    ``ceiling`` is not a row."""
    if base not in results or ceiling not in results or base == ceiling:
        return None
    score = {name: {(e["entry"], e["seed"]): e[HEADLINE] for e in episodes} for name, episodes in results.items()}
    shared = set(score[base]) & set(score[ceiling])
    rows: dict[str, Any] = {}
    for name in results:
        pairs = sorted(shared & set(score[name]))
        if not pairs:
            continue
        per_entry = {}
        for entry in entries:
            mine = [p for p in pairs if p[0] == entry]
            if mine:
                per_entry[entry] = _share(*([score[r][p] for p in mine] for r in (name, base, ceiling)))
        rows[name] = {
            "overall": _share(*([score[r][p] for p in pairs] for r in (name, base, ceiling))),
            "entries": per_entry,
            "pairs": len(pairs),
        }
    return {"base": base, "ceiling": ceiling, "rows": rows}

"""The benchmark from Python: `evaluate` plays policies on a suite and returns a `Board`;
`merge` puts a board's rows onto a published board."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..suite import DEFAULT_DISTANCE_BUDGET, DEFAULT_SUITE, Suite, load_suite, select
from .board import Row
from .errors import PolicyError, SuiteError
from .output import Board
from .play import play, progress_bar
from .policy import BoardPolicy
from .specs import open_policy

__all__ = ["evaluate", "merge", "open_policies"]


def open_policies(policies: Any, names: Sequence[str | None] | str | None = None) -> list[BoardPolicy]:
    """Every policy of ``policies`` (one spec or a list; see `open_policy`) opened once, with
    ``names`` (one per policy, ``None`` for the default). Two policies of one row name from
    different sources are refused (`PolicyError` naming both)."""
    specs = list(policies) if isinstance(policies, (list, tuple)) else [policies]
    if names is None or isinstance(names, str):
        names = [names] + [None] * (len(specs) - 1)
    if len(names) > len(specs):
        raise PolicyError(f"name: {len(names)} names for {len(specs)} policies")
    names = list(names) + [None] * (len(specs) - len(names))
    opened: dict[str, BoardPolicy] = {}
    for spec, name in zip(specs, names):
        policy = open_policy(spec, name)
        other = opened.get(policy.name)
        if other is not None:
            if other.source == policy.source:
                continue  # the same policy given twice: one row
            raise PolicyError(
                f"row {policy.name!r}: two policies, {other.source} and {policy.source}; give each its own name"
            )
        opened[policy.name] = policy
    return list(opened.values())


def evaluate(
    policy: Any,
    suite: str | Path | Suite = DEFAULT_SUITE,
    entries: str | Sequence[str] | None = None,
    seeds: str | Sequence[int] | None = None,
    *,
    name: str | Sequence[str | None] | None = None,
    seeds_per_entry: int | None = None,
    max_steps: int | None = None,
    distance_budget: float = DEFAULT_DISTANCE_BUDGET,
    workers: int = 1,
    use_ray: bool = False,
    progress: bool = False,
) -> Board:
    """``policy`` (a spec or a list of specs: built-in names, ``"module:attr"``, checkpoint
    paths, live objects) played on ``suite`` (a shipped suite's name, a TOML path or a loaded
    suite), restricted to ``entries`` and ``seeds`` (lists or the command line's text forms:
    ``"a,b"``, ``"0-3,7"``) and to the first ``seeds_per_entry`` seeds of each; ``max_steps``
    caps the entries' step limits (a smoke test); ``distance_budget`` (m per UAV) applies to
    entries that set none. ``workers`` local processes, or ``use_ray``, play the (policy, entry)
    jobs in parallel with the same results. Returns the `Board` (``board.markdown()``,
    ``board.write(out)``, ``board.to_json()``, ``board.csv()``, ``board.marl_eval()``,
    ``board.merge_into(path)``).

    Raises `SuiteError`, `PolicyError` or ``ValueError`` for bad arguments before anything is
    played."""
    base = suite if isinstance(suite, dict) else load_suite(suite)
    chosen = selection(base, entries, seeds, seeds_per_entry, max_steps, distance_budget, workers)
    opened = open_policies(policy, name)
    total = len(opened) * sum(len(e["seeds"]) for e in chosen["entries"])
    update, close = progress_bar(total, progress)
    try:
        played = play(opened, chosen, max_steps, distance_budget, workers=workers, use_ray=use_ray, progress=update)
    finally:
        close()
    board = Board(base, max_steps, distance_budget)
    for p in opened:
        board.add(Row(p.name, p.source, played[p.name].episodes, played[p.name].incompatible))
    return board


def selection(
    suite: Suite,
    entries: str | Sequence[str] | None,
    seeds: str | Sequence[int] | None,
    seeds_per_entry: int | None,
    max_steps: int | None,
    distance_budget: float,
    workers: int,
) -> Suite:
    """What a run plays: ``suite`` restricted to ``entries``, ``seeds`` and the first
    ``seeds_per_entry`` seeds of each, after every one of the run's numbers is checked."""
    chosen = select(suite, entries if entries is None or isinstance(entries, str) else list(entries),
                    seeds if seeds is None or isinstance(seeds, str) else list(seeds))  # fmt: skip
    check_run_arguments(seeds_per_entry, max_steps, distance_budget, workers)
    if seeds_per_entry is not None:
        chosen = dict(chosen, entries=[dict(e, seeds=e["seeds"][:seeds_per_entry]) for e in chosen["entries"]])
    return chosen


def check_run_arguments(
    seeds_per_entry: int | None, max_steps: int | None, distance_budget: float, workers: int
) -> None:
    """The run's numbers, each checked (`SuiteError` / `PolicyError` naming the argument)."""
    if seeds_per_entry is not None and (
        isinstance(seeds_per_entry, bool) or not isinstance(seeds_per_entry, int) or seeds_per_entry < 1
    ):
        raise SuiteError(f"seeds_per_entry: must be an integer ≥ 1, got {seeds_per_entry!r}")
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1):
        raise SuiteError(f"max_steps: must be an integer ≥ 1, got {max_steps!r}")
    if (
        isinstance(distance_budget, bool)
        or not isinstance(distance_budget, (int, float))
        or not (math.isfinite(distance_budget) and distance_budget > 0)
    ):
        raise SuiteError(f"distance_budget: must be a finite number > 0 (m per UAV), got {distance_budget!r}")
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 1024:
        raise PolicyError(f"workers: must be an integer in [1, 1024], got {workers!r}")


def merge(board: Board, into: str | Path, replace: bool = False) -> Board:
    """The board saved at ``into`` with ``board``'s rows added (`Board.merge_into`). Only what
    the new rows change is computed. Raises `BoardError`."""
    return board.merge_into(into, replace=replace)

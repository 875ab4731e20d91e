"""The board: every row's episodes with the statistics derived from them, merged, saved and read.

A `Board` holds, per row (one policy), its episodes in suite order, the entries it cannot play
and where it came from; beside them its statistics (means with t-intervals, the headline's IQM
with its stratified bootstrap interval), every pair of rows paired by (entry, seed), and the upper
bound of every (entry, seed) played. The statistics are stored in the JSON with a digest of the
episodes they were computed from, so that adding a row computes only what it changes: its own
statistics, its pairs with the other rows and the bounds of seeds no row had played.

`Board.load` validates a board JSON as a whole (format version, suite, every episode's fields,
finite numbers) and raises `BoardError` naming the file and the field.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from ..envs.parallel import parallel_env
from ..suite import DEFAULT_DISTANCE_BUDGET, Suite, entry_budgets, layout_seed, scenario_of
from . import stats
from .bound import BOUND_VERSION, episode_bound
from .errors import BoardError
from .headroom import CEILING_ROW, gap_closed
from .metrics import COLLISION_KINDS, CURVE_DISTANCES, HEADLINE, METRICS
from .policy import BUILTIN_POLICIES

__all__ = ["BoardData", "FORMAT", "Row"]

B = TypeVar("B", bound="BoardData")

FORMAT = 2
"""The board JSON's format version (1: boards written before the statistics were stored; they are
read and every statistic recomputed)."""
MAX_BOARD_BYTES = 1 << 30
# Episode fields that hold numbers (null: an undefined statistic, NaN in memory); the optional
# ones (the communication counters) are absent from boards older than per-UAV knowledge.
NUMBER_FIELDS = tuple(k for k, _ in METRICS) + ("initial_entropy_bits", "bits_per_100m", "local_minima_per_uav")
OPTIONAL_NUMBER_FIELDS = ("redundant_measurements", "repeat_readings", "disagreement_bits", "messages", "records_lost")
OPTIONAL_INT_FIELDS = ("layout_seed", "target_slots")


@dataclass
class Row:
    """One policy's row: its episodes (suite order), the entries it cannot play (entry → reason),
    its source and its statistics (computed on demand, cached with their digest). A row is a
    value: `Board.add` makes a new one rather than changing the episodes of one in place."""

    name: str
    source: str
    episodes: list[dict[str, Any]] = field(default_factory=list)
    incompatible: dict[str, str] = field(default_factory=dict)
    cached: dict[str, Any] | None = None
    _digest: str | None = field(default=None, repr=False, compare=False)

    def digest(self) -> str:
        """A digest of the episodes (what the cached statistics were computed from)."""
        if self._digest is None:
            text = json.dumps(json_safe(self.episodes), sort_keys=True, allow_nan=False)
            self._digest = hashlib.sha256(text.encode()).hexdigest()[:16]
        return self._digest

    def statistics(self) -> dict[str, Any]:
        """``summary`` (every metric's mean ± 95 % t half-width, collisions by kind, local minima)
        and ``iqm_headline`` (IQM, lower, upper); computed once per set of episodes."""
        digest = self.digest()
        if self.cached is None or self.cached.get("digest") != digest:
            self.cached = {"digest": digest, "summary": summarise(self.episodes), "iqm_headline": iqm(self.episodes)}
        return self.cached


def summarise(episodes: list[dict[str, Any]]) -> dict[str, tuple[float, float]]:
    """Every metric pooled over ``episodes`` (mean and 95 % t half-width), and collisions by kind."""
    row = {key: stats.mean_ci([e[key] for e in episodes]) for key, _ in METRICS}
    for kind in COLLISION_KINDS:
        row[f"collisions_{kind}"] = stats.mean_ci([float(e["collisions_by_kind"][kind]) for e in episodes])
    row["local_minima_per_uav"] = stats.mean_ci([e["local_minima_per_uav"] for e in episodes])
    return row


def by_entry(
    episodes: list[dict[str, Any]], key: str = HEADLINE, entries: list[str] | None = None
) -> dict[str, list[float]]:
    """``{entry: [key of each seed]}`` (in seed order) over ``entries`` (default: those played)."""
    scores: dict[str, list[float]] = {}
    for e in sorted(episodes, key=lambda e: e["seed"]):
        if entries is None or e["entry"] in entries:
            scores.setdefault(e["entry"], []).append(e[key])
    return scores if entries is None else {entry: scores[entry] for entry in entries if entry in scores}


def iqm(episodes: list[dict[str, Any]], key: str = HEADLINE) -> tuple[float, float, float]:
    """``key``'s IQM over every (entry, seed) and its stratified bootstrap CI."""
    if not episodes:
        return math.nan, math.nan, math.nan
    return stats.iqm_ci(by_entry(episodes, key))


def paired_values(
    a: list[dict[str, Any]], b: list[dict[str, Any]], key: str = HEADLINE
) -> list[tuple[str, float, float]]:
    """(entry, ``a``'s ``key``, ``b``'s) over the (entry, seed) pairs both played, in ``a``'s order."""
    theirs = {(e["entry"], e["seed"]): e[key] for e in b}
    return [(e["entry"], e[key], theirs[(e["entry"], e["seed"])]) for e in a if (e["entry"], e["seed"]) in theirs]


def paired_difference(a: list[dict[str, Any]], b: list[dict[str, Any]], key: str = HEADLINE) -> dict[str, Any] | None:
    """``a``'s ``key`` minus ``b``'s over the (entry, seed) pairs both played: (mean, 95 % CI
    half-width), the pairs in which ``a`` is ahead, tied and behind, and P(a > b) with its
    stratified bootstrap CI (None: no pair)."""
    diffs = [x - y for _, x, y in paired_values(a, b, key)]
    diffs = [d for d in diffs if math.isfinite(d)]
    if not diffs:
        return None
    scores_a, scores_b = by_entry(a, key), by_entry(b, key)
    common = [entry for entry in scores_a if entry in scores_b]
    return {
        "difference": stats.mean_ci(diffs),
        "probability_of_improvement": stats.probability_of_improvement(
            by_entry(a, key, common), by_entry(b, key, common)
        ),
        "ahead": sum(d > 0 for d in diffs),
        "tied": sum(d == 0 for d in diffs),
        "behind": sum(d < 0 for d in diffs),
    }


def entry_info(suite: Suite) -> list[dict[str, Any]]:
    """Each entry's name, whether it is held out, its sweep and obstacle density (if any)."""
    return [
        {
            "name": e["name"],
            "held_out": e.get("held_out", False),
            "sweep": e.get("sweep"),
            "density_per_ha": e.get("density_per_ha"),
            "layout": e.get("layout", "fixed"),
            "distance_budget_m_per_uav": e.get("distance_budget"),
            "seeds": len(e["seeds"]),
        }
        for e in suite["entries"]
    ]


class BoardData:
    """The rows of one suite run with one step cap and default budget (see the module doc); the
    outputs (page, CSV, files) are `uav_info_env.benchmark.output.Board`'s."""

    def __init__(self, suite: Suite, max_steps_cap: int | None = None,
                 distance_budget: float = DEFAULT_DISTANCE_BUDGET) -> None:  # fmt: skip
        self.suite = suite
        self.max_steps_cap = max_steps_cap
        self.distance_budget = distance_budget
        self.rows: dict[str, Row] = {}
        self._pairs: dict[tuple[str, str], dict[str, Any]] = {}
        self._bounds: dict[tuple[str, int], dict[str, Any]] = {}
        # The empirical ceiling row of `gap_closed` (reported only when it is on the board).
        self.ceiling_row = CEILING_ROW

    # ------------------------------------------------------------------ rows
    def add(self, row: Row, replace: bool = False) -> None:
        """Adds ``row``. If a row of that name exists: from another source, it is refused
        (`BoardError` naming both) unless ``replace``, which then replaces the whole row; from
        the same source, its new episodes are added, and those of (entry, seed) pairs the row
        already has replace the old ones only with ``replace`` (else `BoardError`)."""
        fresh = {(e["entry"], e["seed"]) for e in row.episodes}
        self.check_add(row.name, row.source, fresh, replace)
        old = self.rows.get(row.name)
        if old is None or old.source != row.source:
            self.rows[row.name] = row
            return
        kept = [e for e in old.episodes if (e["entry"], e["seed"]) not in fresh]
        order = {e["name"]: i for i, e in enumerate(self.suite["entries"])}
        episodes = sorted(kept + row.episodes, key=lambda e: (order[e["entry"]], e["seed"]))
        incompatible = dict(old.incompatible, **row.incompatible)
        for entry in {e["entry"] for e in episodes}:
            incompatible.pop(entry, None)
        self.rows[row.name] = Row(row.name, row.source, episodes, incompatible, old.cached)

    def check_add(self, name: str, source: str, pairs: set[tuple[str, int]], replace: bool = False) -> None:
        """Raises the `BoardError` that `add` would raise for a row ``name`` from ``source`` with
        episodes on the (entry, seed) ``pairs``, before any of them is played."""
        old = self.rows.get(name)
        if old is None or replace:
            return
        if old.source != source:
            raise BoardError(
                f"row {name!r}: already on the board from {old.source}, now from {source}; "
                "give the new policy another --name, or --replace the row"
            )
        overlap = [pair for pair in ((e["entry"], e["seed"]) for e in old.episodes) if pair in pairs]
        if overlap:
            entry, seed = overlap[0]
            raise BoardError(
                f"row {name!r}: already has {len(overlap)} of these episodes (e.g. {entry} seed {seed}); "
                "pass --replace to replace them"
            )

    @property
    def results(self) -> dict[str, list[dict[str, Any]]]:
        """Per row name, its episodes."""
        return {name: row.episodes for name, row in self.rows.items()}

    def played_entries(self) -> list[str]:
        """The suite's entries some row played, in suite order."""
        played = {e["entry"] for row in self.rows.values() for e in row.episodes}
        return [e["name"] for e in self.suite["entries"] if e["name"] in played]

    # ------------------------------------------------------------------ derived
    def pairs(self) -> dict[str, dict[str, Any]]:
        """Every pair of rows, each later row against each earlier one (``"a - b"``), paired by
        (entry, seed); cached per pair with both rows' digests."""
        names = list(self.rows)
        digests = {name: self.rows[name].digest() for name in names}
        out: dict[str, dict[str, Any]] = {}
        for i, a in enumerate(names):
            for b in names[:i]:
                cached = self._pairs.get((a, b))
                if cached is None or cached.get("digests") != [digests[a], digests[b]]:
                    p = paired_difference(self.rows[a].episodes, self.rows[b].episodes)
                    cached = {"digests": [digests[a], digests[b]], "pair": p}
                    self._pairs[(a, b)] = cached
                if cached["pair"] is not None:
                    out[f"{a} - {b}"] = cached["pair"]
        return out

    def bound_iqm(self) -> tuple[float, float, float]:
        """The IQM of the upper bound over the (entry, seed) pairs played, with its interval."""
        bounds = self.bounds()
        key = tuple((b["entry"], b["seed"]) for b in bounds)
        if getattr(self, "_bound_iqm", (None,))[0] != key:
            self._bound_iqm = (key, stats.iqm_ci(by_entry(bounds)) if bounds else (math.nan,) * 3)
        return self._bound_iqm[1]

    def bounds(self) -> list[dict[str, Any]]:
        """The headline's upper bound (by proof, `uav_info_env.benchmark.bound`) of every
        (entry, seed) some row played, in suite order; computed once per (entry, seed)."""
        played = {(e["entry"], e["seed"]) for row in self.rows.values() for e in row.episodes}
        out = []
        for entry in self.suite["entries"]:
            for seed in sorted(s for name, s in played if name == entry["name"]):
                key = (entry["name"], seed)
                if key not in self._bounds:
                    layout = layout_seed(entry, seed)
                    env = parallel_env(scenario=scenario_of(entry, layout), max_steps=entry["max_steps"])
                    bound = episode_bound(env, seed, entry_budgets(entry, self.distance_budget)[0])
                    env.close()
                    del bound["uavs_in_reach"]
                    self._bounds[key] = dict(bound, entry=entry["name"], seed=seed, layout_seed=layout)
                out.append(self._bounds[key])
        return out

    def above_the_bound(self) -> dict[str, list[tuple[str, int]]]:
        """Per row, the (entry, seed) pairs whose headline exceeds the upper bound (must be
        none; 1e-9 points of rounding allowed)."""
        bound = {(b["entry"], b["seed"]): b[HEADLINE] for b in self.bounds()}
        return {
            name: [(e["entry"], e["seed"]) for e in row.episodes if e[HEADLINE] > bound[(e["entry"], e["seed"])] + 1e-9]
            for name, row in self.rows.items()
        }

    def mean_bound(self) -> dict[str, Any]:
        """The bound on the expected headline (`uav_info_env.benchmark.bound_mean`) over the pairs
        played: ``mean`` (with its interval over the pairs) and per entry, and the most percentage
        points of any pair's bound that are a Monte Carlo estimate rather than proved."""
        bounds = self.bounds()
        entries = [e["name"] for e in self.suite["entries"]]
        return {
            "mean": stats.mean_ci([b["mean_bound_pct"] for b in bounds]),
            "entries": {
                entry: stats.mean_ci([b["mean_bound_pct"] for b in bounds if b["entry"] == entry])
                for entry in entries
                if any(b["entry"] == entry for b in bounds)
            },
            "estimated_points_max": max(
                (100.0 * b["mean_bound_estimated_bits"] / b["initial_entropy_bits"] for b in bounds), default=0.0
            ),
        }

    def gap_closed(self) -> dict[str, Any] | None:
        """Per row, the share of the gap from the informative greedy to the ceiling row
        (``ceiling_row``) it closes (`uav_info_env.benchmark.headroom`); None without both rows."""
        return gap_closed(self.results, [e["name"] for e in self.suite["entries"]], ceiling=self.ceiling_row)

    # ------------------------------------------------------------------ JSON
    def to_json(self) -> dict[str, Any]:
        """The board as a JSON object (NaN as null), statistics included."""
        bounds = self.bounds()
        statistics = {name: row.statistics() for name, row in self.rows.items()}
        pairs = self.pairs()
        report = {
            "format": FORMAT,
            "suite": self.suite["version"],
            "max_steps_cap": self.max_steps_cap,
            "distance_budget_m_per_uav": self.distance_budget,
            "bootstrap": {"replications": stats.REPS, "seed": stats.SEED, "min_runs_per_entry": stats.MIN_RUNS},
            "rows": {
                name: {"source": row.source, "digest": statistics[name]["digest"], "incompatible": row.incompatible}
                for name, row in self.rows.items()
            },
            "summary": {name: s["summary"] for name, s in statistics.items()},
            "iqm_headline": {name: s["iqm_headline"] for name, s in statistics.items()},
            "entries": entry_info(self.suite),
            "paired": pairs,
            "pair_digests": {f"{a} - {b}": c["digests"] for (a, b), c in self._pairs.items() if f"{a} - {b}" in pairs},
            "upper_bound": {
                "version": BOUND_VERSION,
                "mean": stats.mean_ci([b[HEADLINE] for b in bounds]),
                "iqm": self.bound_iqm(),
                "pairs_above_the_bound": self.above_the_bound(),
                "mean_bound": self.mean_bound(),
                "episodes": bounds,
            },
            "episodes": self.results,
        }
        closed = self.gap_closed()
        if closed is not None:
            report["gap_closed"] = closed
        return json_safe(report)

    @classmethod
    def load(cls: type[B], path: Path, suite: Suite, max_steps_cap: int | None = None,
             distance_budget: float = DEFAULT_DISTANCE_BUDGET) -> B:  # fmt: skip
        """The board saved at ``path`` (format 1 or 2), checked against ``suite`` and the run's
        step cap and budget; raises `BoardError` naming the file and the field. Returns an
        instance of the class it is called on."""
        report = _read_json(path)
        board = cls(suite, max_steps_cap, distance_budget)
        fmt = report.get("format", 1)
        if fmt not in (1, FORMAT):
            raise BoardError(f"{path}: format: {fmt!r} is not a board format this version reads (1 or {FORMAT})")
        run = (report.get("suite"), report.get("max_steps_cap"), report.get("distance_budget_m_per_uav"))
        wanted = (suite["version"], max_steps_cap, distance_budget)
        if run != wanted:
            raise BoardError(f"{path}: (suite, max_steps_cap, distance_budget) = {run}, this run's are {wanted}")
        episodes = report.get("episodes")
        if not isinstance(episodes, dict):
            raise BoardError(f"{path}: episodes: expected an object {{row: [episode, ...]}}")
        rows_meta = report.get("rows", {}) if fmt == FORMAT else {}
        incompatible_all = report.get("incompatible", report.get("skipped", {})) if fmt == 1 else {}
        seeds = {e["name"]: set(e["seeds"]) for e in suite["entries"]}
        for name, items in episodes.items():
            meta = rows_meta.get(name, {}) if isinstance(rows_meta, dict) else {}
            if fmt == FORMAT and not isinstance(meta, dict):
                raise BoardError(f"{path}: rows.{name}: expected an object")
            where = f"{path}: episodes.{name}"
            if not isinstance(items, list):
                raise BoardError(f"{where}: expected a list of episodes")
            checked = [_check_episode(e, f"{where}[{k}]", seeds) for k, e in enumerate(items)]
            pairs = [(e["entry"], e["seed"]) for e in checked]
            if len(set(pairs)) != len(pairs):
                raise BoardError(f"{where}: an (entry, seed) pair appears twice")
            # A format-1 board names no sources: its built-in rows are the built-ins.
            legacy = f"built-in {name}" if name in BUILTIN_POLICIES else f"a format-1 board ({path.name})"
            source = meta.get("source", legacy) if fmt == FORMAT else legacy
            incompatible = meta.get("incompatible", {}) if fmt == FORMAT else incompatible_all.get(name, {})
            if not isinstance(source, str) or not isinstance(incompatible, dict):
                raise BoardError(f"{path}: rows.{name}: source must be a string, incompatible an object")
            row = Row(str(name), source, checked, {str(k): str(v) for k, v in incompatible.items()})
            if fmt == FORMAT and isinstance(meta.get("digest"), str):
                summary = report.get("summary", {}).get(name)
                iqm_value = report.get("iqm_headline", {}).get(name)
                if isinstance(summary, dict) and isinstance(iqm_value, list):
                    row.cached = {
                        "digest": meta["digest"],
                        "summary": _nan_tree(summary),
                        "iqm_headline": tuple(_nan_tree(iqm_value)),
                    }
            board.rows[row.name] = row
        board._restore_caches(report, fmt)
        return board

    def _restore_caches(self, report: dict[str, Any], fmt: int) -> None:
        """The stored pairs (format 2: with their rows' digests) and bounds, where well-formed
        (a malformed cache is recomputed)."""
        digests = report.get("pair_digests", {}) if fmt == FORMAT else {}
        paired = report.get("paired", {})
        for label, pair in paired.items() if isinstance(paired, dict) else ():
            a, sep, b = label.partition(" - ")
            d = digests.get(label) if isinstance(digests, dict) else None
            if sep and a in self.rows and b in self.rows and isinstance(d, list) and isinstance(pair, dict):
                self._pairs[(a, b)] = {"digests": d, "pair": _nan_tree(pair)}
        upper = report.get("upper_bound", {})
        # Bounds of another version of the argument are recomputed.
        current = isinstance(upper, dict) and upper.get("version") == BOUND_VERSION
        for b in upper.get("episodes", []) if current else ():
            if isinstance(b, dict) and isinstance(b.get("entry"), str) and isinstance(b.get("seed"), int):
                self._bounds[(b["entry"], b["seed"])] = _nan_tree(b)


def _nan_tree(value: Any) -> Any:
    """JSON null back to NaN, in a stored statistic."""
    if value is None:
        return math.nan
    if isinstance(value, dict):
        return {k: (v if k in OPTIONAL_INT_FIELDS or k in ("entry",) else _nan_tree(v)) for k, v in value.items()}
    if isinstance(value, list):
        return tuple(_nan_tree(v) for v in value)
    return value


def json_safe(value: Any) -> Any:
    """NaN (an undefined statistic) as JSON null, tuples as lists, so the file is strict JSON."""
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def _refuse_constant(name: str) -> None:
    raise ValueError(f"{name} is not a JSON number (write null for an undefined statistic)")


def _read_json(path: Path) -> dict[str, Any]:
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise BoardError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    if size > MAX_BOARD_BYTES:
        raise BoardError(f"{path}: {size} bytes, over the {MAX_BOARD_BYTES}-byte limit of a board")
    try:
        report = json.loads(path.read_bytes().decode("utf-8"), parse_constant=_refuse_constant)
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise BoardError(f"{path}: not a board JSON file: {type(exc).__name__}: {exc}") from None
    if not isinstance(report, dict):
        raise BoardError(f"{path}: expected a JSON object (a board), got a {type(report).__name__}")
    return report


def _check_episode(e: Any, where: str, seeds: dict[str, set[int]]) -> dict[str, Any]:
    """An episode read from a board, checked field by field; null numbers become NaN."""
    if not isinstance(e, dict):
        raise BoardError(f"{where}: expected an episode object")
    entry, seed = e.get("entry"), e.get("seed")
    if not isinstance(entry, str) or entry not in seeds:
        raise BoardError(f"{where}: entry: {entry!r} is not an entry of this suite")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed not in seeds[entry]:
        raise BoardError(f"{where}: seed: {seed!r} is not a seed of entry {entry!r}")
    out = dict(e)
    for key in NUMBER_FIELDS + OPTIONAL_NUMBER_FIELDS:
        if key not in e:
            if key in OPTIONAL_NUMBER_FIELDS:
                continue
            raise BoardError(f"{where}: missing field {key!r}")
        value = e[key]
        if value is None:
            out[key] = math.nan
        elif isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise BoardError(f"{where}: {key}: expected a finite number or null, got {value!r}")
    curve = e.get("removed_at_distance_bits")
    if (
        not isinstance(curve, list)
        or len(curve) != len(CURVE_DISTANCES)
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in curve)
    ):
        raise BoardError(f"{where}: removed_at_distance_bits: expected {len(CURVE_DISTANCES)} finite numbers")
    kinds = e.get("collisions_by_kind")
    if (
        not isinstance(kinds, dict)
        or set(kinds) != set(COLLISION_KINDS)
        or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in kinds.values())
    ):
        raise BoardError(f"{where}: collisions_by_kind: expected a count ≥ 0 for each of {', '.join(COLLISION_KINDS)}")
    for key in OPTIONAL_INT_FIELDS:
        value = e.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 0):
            raise BoardError(f"{where}: {key}: expected an integer ≥ 0 or null, got {value!r}")
    if "env_options" in e and not isinstance(e["env_options"], dict):
        raise BoardError(f"{where}: env_options: expected an object")
    return out

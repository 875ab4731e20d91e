"""Benchmark suites: which scenarios, seeds, step limits and budgets every policy is ranked on.

The suites ship as package data of the benchmark (``benchmark/suites/v0.toml``, ``v1.toml``,
``v2.toml``); they are loaded here, beside scenario loading, so that every layer (the training
stacks' tasks as well as ``uav_info_env.benchmark``) can read them; `load_suite`
takes one by name (``"v2"``; `DEFAULT_SUITE` is the newest) or a path to a TOML file of the same
form, and validates it as a whole before anything is played. A suite is a dict:

- ``version`` (str, required): the suite's name on the board (``"v2"``);
- ``entries`` (a non-empty list, required), each entry a table with
  - ``name`` (str, required, unique in the suite);
  - exactly one of ``scenario`` (a built-in name or a path, relative to the suite file) and
    ``generate`` (the keyword arguments of `uav_info_env.generate_scenario`);
  - ``seeds`` (required): a non-empty list of distinct episode seeds (integers ≥ 0);
  - ``max_steps`` (required): the step limit, an integer ≥ 1;
  - ``distance_budget`` (m per UAV, finite, > 0; default: the run's, 100 m) and
    ``time_budget_s`` (s, finite, > 0; default 60 s);
  - ``layout``: ``"fixed"`` (default: one map for every seed) or ``"per_seed"`` (a new map at
    every seed: the generator seed is ``episode_seed(generate.seed, seed)``; needs ``generate``);
  - ``communication``: a scenario ``[communication]`` table for the entry;
  - ``held_out`` (bool), ``sweep`` (str), ``density_per_ha`` and ``clutter_per_target``
    (numbers ≥ 0): labels for the report;
- ``communication_sweep`` (optional): ``layouts`` (entry names) and ``levels`` (each a ``name``
  and a ``communication`` table), played by ``baselines/comm_sweep.py``.

Unknown keys are refused with the nearest valid name. Every entry's scenario is built once at
load, so an invalid scenario, generator argument or communication table is reported here, with
the file, the entry and the field, as a `SuiteError`.
"""

from __future__ import annotations

import difflib
import math
import sys
from importlib import resources
from pathlib import Path
from typing import Any

from . import _core
from ._core import ScenarioError
from .scenario import generate_scenario, load_scenario

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - the python_version < '3.11' dependency brings tomli
    import tomli as tomllib

__all__ = [
    "SuiteError",
    "DEFAULT_DISTANCE_BUDGET",
    "DEFAULT_SUITE",
    "DEFAULT_TIME_BUDGET_S",
    "Suite",
    "entry_budgets",
    "layout_seed",
    "load_suite",
    "scenario_of",
    "select",
    "suite_names",
]

Suite = dict[str, Any]


class SuiteError(ScenarioError):
    """A suite file (or a selection of its entries and seeds) that is not valid: names the file,
    the entry and the field."""


DEFAULT_DISTANCE_BUDGET = 100.0  # m per UAV
DEFAULT_TIME_BUDGET_S = 60.0  # s, the T of "removed by T"

TOP_KEYS = {"version", "entries", "communication_sweep"}
REQUIRED_ENTRY_KEYS = ("name", "seeds", "max_steps")
ENTRY_KEYS = {
    "name", "scenario", "generate", "seeds", "max_steps", "distance_budget", "time_budget_s",
    "layout", "communication", "held_out", "sweep", "density_per_ha", "clutter_per_target",
}  # fmt: skip
LAYOUTS = ("fixed", "per_seed")
# Seeds are episode seeds of the engine (u64); the bound keeps them printable and exact in JSON.
MAX_SEED = 2**53


def suite_names() -> list[str]:
    """The names of the shipped suites, oldest first (``["v0", "v1", "v2"]``)."""
    folder = resources.files(__package__).joinpath("benchmark").joinpath("suites")
    names = [p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml")]
    return sorted(names, key=lambda n: (len(n), n))


DEFAULT_SUITE = suite_names()[-1]


def _nearest(key: str, valid: set[str]) -> str:
    close = difflib.get_close_matches(key, sorted(valid), n=1)
    return f" (did you mean {close[0]!r}?)" if close else f" (valid: {', '.join(sorted(valid))})"


def _source(name_or_path: str | Path) -> tuple[str, bytes, Path | None]:
    """The suite's label in messages, its bytes and its folder (for relative scenario paths)."""
    text = str(name_or_path)
    if isinstance(name_or_path, str) and text in suite_names():
        data = (
            resources.files(__package__).joinpath("benchmark").joinpath("suites").joinpath(f"{text}.toml").read_bytes()
        )
        return f"suite {text}", data, None
    path = Path(name_or_path)
    if not path.is_file():
        raise SuiteError(f"suite: {text!r} is neither a shipped suite ({', '.join(suite_names())}) nor a file")
    try:
        return str(path), path.read_bytes(), path.resolve().parent
    except OSError as exc:
        raise SuiteError(f"{path}: cannot be read: {exc.strerror or exc}") from None


def load_suite(name_or_path: str | Path = DEFAULT_SUITE) -> Suite:
    """The suite ``name_or_path`` (a shipped suite's name or a TOML file), validated as a whole
    (see the module's doc); raises `SuiteError` naming the file, the entry and the field."""
    label, data, folder = _source(name_or_path)
    try:
        raw = tomllib.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise SuiteError(f"{label}: not a TOML file: {exc}") from None
    return validate_suite(raw, label, folder)


def validate_suite(raw: dict[str, Any], label: str = "suite", folder: Path | None = None) -> Suite:
    """``raw`` (a parsed suite file) checked as a whole; ``label`` names it in errors, ``folder``
    resolves relative scenario paths."""
    for key in raw:
        if key not in TOP_KEYS:
            raise SuiteError(f"{label}: unknown key {key!r}{_nearest(key, TOP_KEYS)}")
    version = raw.get("version")
    if not isinstance(version, str) or not version.strip():
        raise SuiteError(f"{label}: 'version' must be a non-empty string, got {version!r}")
    entries = raw.get("entries")
    if not isinstance(entries, list) or not entries:
        raise SuiteError(f"{label}: 'entries' must be a non-empty list of tables ([[entries]])")
    checked: list[dict[str, Any]] = []
    seen: set[str] = set()
    for i, entry in enumerate(entries):
        where = f"{label}: entries[{i}]"
        if not isinstance(entry, dict):
            raise SuiteError(f"{where}: must be a table, got {type(entry).__name__}")
        name = entry.get("name")
        if isinstance(name, str) and name.strip():
            where = f"{label}: entry {name!r}"
            if name in seen:
                raise SuiteError(f"{where}: a second entry of this name (names must be unique)")
            seen.add(name)
        checked.append(_validate_entry(entry, where, folder))
    suite: Suite = {"version": version, "entries": checked, "source": label}
    if "communication_sweep" in raw:
        suite["communication_sweep"] = _validate_sweep(
            raw["communication_sweep"], f"{label}: communication_sweep", seen
        )
    return suite


def _number(entry: dict[str, Any], key: str, where: str, *, positive: bool) -> None:
    if key not in entry:
        return
    value = entry[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SuiteError(f"{where}: {key}: must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise SuiteError(f"{where}: {key}: must be > 0, got {value!r}")
    if not positive and value < 0:
        raise SuiteError(f"{where}: {key}: must be ≥ 0, got {value!r}")


def _validate_entry(entry: dict[str, Any], where: str, folder: Path | None) -> dict[str, Any]:
    for key in entry:
        if key not in ENTRY_KEYS:
            raise SuiteError(f"{where}: unknown key {key!r}{_nearest(key, ENTRY_KEYS)}")
    for key in REQUIRED_ENTRY_KEYS:
        if key not in entry:
            raise SuiteError(f"{where}: missing required key {key!r}")
    if not isinstance(entry["name"], str) or not entry["name"].strip():
        raise SuiteError(f"{where}: name: must be a non-empty string, got {entry['name']!r}")
    if ("scenario" in entry) == ("generate" in entry):
        raise SuiteError(f"{where}: give exactly one of 'scenario' or 'generate'")
    seeds = entry["seeds"]
    if not isinstance(seeds, list) or not seeds:
        raise SuiteError(f"{where}: seeds: must be a non-empty list of integers, got {seeds!r}")
    for k, seed in enumerate(seeds):
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < MAX_SEED:
            raise SuiteError(f"{where}: seeds[{k}]: must be an integer in [0, 2^53), got {seed!r}")
    if len(set(seeds)) != len(seeds):
        twice = sorted({s for s in seeds if seeds.count(s) > 1})
        raise SuiteError(f"{where}: seeds: each seed once, got {', '.join(map(str, twice))} more than once")
    steps = entry["max_steps"]
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise SuiteError(f"{where}: max_steps: must be an integer ≥ 1, got {steps!r}")
    _number(entry, "distance_budget", where, positive=True)
    _number(entry, "time_budget_s", where, positive=True)
    _number(entry, "density_per_ha", where, positive=False)
    _number(entry, "clutter_per_target", where, positive=False)
    if "held_out" in entry and not isinstance(entry["held_out"], bool):
        raise SuiteError(f"{where}: held_out: must be true or false, got {entry['held_out']!r}")
    if "sweep" in entry and not isinstance(entry["sweep"], str):
        raise SuiteError(f"{where}: sweep: must be a string, got {entry['sweep']!r}")
    layout = entry.get("layout", "fixed")
    if layout not in LAYOUTS:
        raise SuiteError(f'{where}: layout: must be "fixed" or "per_seed", got {layout!r}')
    if layout == "per_seed" and "generate" not in entry:
        raise SuiteError(f"{where}: layout: \"per_seed\" needs a 'generate' table")
    checked = dict(entry)
    if "generate" in entry and not isinstance(entry["generate"], dict):
        raise SuiteError(f"{where}: generate: must be a table of generate_scenario arguments")
    if "communication" in entry and not isinstance(entry["communication"], dict):
        raise SuiteError(f"{where}: communication: must be a table")
    if "scenario" in entry:
        if not isinstance(entry["scenario"], str) or not entry["scenario"]:
            raise SuiteError(f"{where}: scenario: must be a built-in name or a path, got {entry['scenario']!r}")
        relative = folder / entry["scenario"] if folder is not None else None
        if relative is not None and relative.is_file():
            checked["scenario"] = str(relative)
    try:
        scenario_of(checked)
    except _core.UavInfoError as exc:
        field = "generate" if "generate" in entry else "scenario"
        raise SuiteError(f"{where}: {field}: {exc}") from None
    except TypeError as exc:  # an unknown generate_scenario argument
        raise SuiteError(f"{where}: generate: {exc}") from None
    return checked


def _validate_sweep(sweep: Any, where: str, entries: set[str]) -> dict[str, Any]:
    if not isinstance(sweep, dict):
        raise SuiteError(f"{where}: must be a table")
    for key in sweep:
        if key not in ("layouts", "levels"):
            raise SuiteError(f"{where}: unknown key {key!r}{_nearest(key, {'layouts', 'levels'})}")
    layouts, levels = sweep.get("layouts"), sweep.get("levels")
    if not isinstance(layouts, list) or not layouts or not all(isinstance(x, str) for x in layouts):
        raise SuiteError(f"{where}: layouts: must be a non-empty list of entry names")
    for name in layouts:
        if name not in entries:
            raise SuiteError(f"{where}: layouts: no entry named {name!r}{_nearest(name, entries)}")
    if not isinstance(levels, list) or not levels:
        raise SuiteError(f"{where}: levels: must be a non-empty list of tables")
    names: set[str] = set()
    for i, level in enumerate(levels):
        if not isinstance(level, dict) or set(level) != {"name", "communication"}:
            raise SuiteError(f"{where}: levels[{i}]: must have exactly 'name' and 'communication'")
        if not isinstance(level["name"], str) or level["name"] in names:
            raise SuiteError(f"{where}: levels[{i}]: name: a unique string, got {level['name']!r}")
        if not isinstance(level["communication"], dict):
            raise SuiteError(f"{where}: levels[{i}]: communication: must be a table")
        names.add(level["name"])
    return sweep


def layout_seed(entry: dict[str, Any], seed: int) -> int | None:
    """The generator seed of ``entry``'s map at episode seed ``seed``: ``episode_seed(generate.seed,
    seed)`` for ``layout = "per_seed"``; ``None`` for one fixed layout."""
    if entry.get("layout", "fixed") == "fixed":
        return None
    return _core.episode_seed(entry["generate"].get("seed", 0), seed)


def scenario_of(entry: dict[str, Any], layout: int | None = None) -> _core.Scenario:
    """``entry``'s scenario (its map at generator seed ``layout``), with the entry's
    ``communication`` table, if any, as the scenario's ``[communication]`` section."""
    if "generate" in entry:
        spec = dict(entry["generate"])
        if layout is not None:
            spec["seed"] = layout
        scenario = generate_scenario(**spec)
    else:
        scenario = load_scenario(entry["scenario"])
    if "communication" in entry:
        scenario = scenario.replace({"communication": dict(entry["communication"])})
    return scenario


def entry_budgets(entry: dict[str, Any], distance_budget: float = DEFAULT_DISTANCE_BUDGET) -> tuple[float, float]:
    """``entry``'s distance budget (m per UAV; ``distance_budget`` where it sets none) and time
    budget (s)."""
    return float(entry.get("distance_budget", distance_budget)), float(
        entry.get("time_budget_s", DEFAULT_TIME_BUDGET_S)
    )


def parse_seeds(text: str) -> set[int]:
    """``"10-19"``, ``"0,3,5"`` or a mix (``"0-4,9"``) as a set of seeds; raises `SuiteError`."""
    seeds: set[int] = set()
    for part in text.split(","):
        lo, dash, hi = part.strip().partition("-")
        try:
            first, last = int(lo), int(hi if dash else lo)
        except ValueError:
            raise SuiteError(f"--seeds: {part.strip()!r} is not a seed or a range a-b of seeds") from None
        if first < 0 or last < first:
            raise SuiteError(f"--seeds: {part.strip()!r} is not a range a-b with 0 ≤ a ≤ b")
        if last - first > 1_000_000:
            raise SuiteError(f"--seeds: {part.strip()!r} spans more than a million seeds")
        seeds.update(range(first, last + 1))
    return seeds


def select(suite: Suite, entries: str | list[str] | None = None, seeds: str | list[int] | None = None) -> Suite:
    """``suite`` restricted to ``entries`` (names, or a comma-separated string) and, in each, to
    ``seeds`` (a list, or `parse_seeds`'s text). Raises `SuiteError` for an entry or a seed the
    suite does not have (with the valid ones), or an empty selection."""
    names = [e["name"] for e in suite["entries"]]
    if entries is None:
        wanted = list(names)
    else:
        parts = entries.split(",") if isinstance(entries, str) else list(entries)
        wanted = [n.strip() for n in parts if n.strip()]
        if not wanted:
            raise SuiteError(f"--entries: no entry named; suite {suite['version']} has {', '.join(names)}")
        if unknown := [n for n in wanted if n not in names]:
            raise SuiteError(f"--entries: {', '.join(unknown)} not in suite {suite['version']} ({', '.join(names)})")
    chosen = [e for e in suite["entries"] if e["name"] in wanted]
    if seeds is not None:
        keep = parse_seeds(seeds) if isinstance(seeds, str) else set(seeds)
        available = sorted({s for e in chosen for s in e["seeds"]})
        if missing := sorted(keep - set(available)):
            shown = ", ".join(map(str, missing[:5])) + (" …" if len(missing) > 5 else "")
            raise SuiteError(f"--seeds: {shown} not in the chosen entries' seeds ({_ranges(available)})")
        chosen = [dict(e, seeds=[s for s in e["seeds"] if s in keep]) for e in chosen]
        chosen = [e for e in chosen if e["seeds"]]
    return dict(suite, entries=chosen)


def _ranges(seeds: list[int]) -> str:
    """``[0, 1, 2, 5]`` as ``"0-2, 5"``."""
    runs: list[list[int]] = []
    for s in seeds:
        if runs and runs[-1][1] == s - 1:
            runs[-1][1] = s
        else:
            runs.append([s, s])
    return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in runs)

"""Scenario loading: Rust owns the schema; this module only finds the TOML text.

``load_scenario("paper_single")`` reads the built-in file shipped in ``uav_info_env/scenarios``;
``load_scenario("path/to/file.toml")`` reads that file. Keyword overrides are merged into the
TOML before it is deserialised and validated in Rust: nested dicts merge into tables
(``planner={"eta1": 2.0}``), and since Python keywords cannot contain dots, a double underscore
addresses a nested field (``planner__eta1=2.0``). Errors are `ScenarioError` naming the
field path, e.g. ``uavs[1].sensor.sigma: must be > 0``.
"""

from __future__ import annotations

import os
from importlib import resources
from typing import Any

from ._core import Scenario, builtin_names, generate_scenario

__all__ = ["Scenario", "builtin_names", "generate_scenario", "load_scenario"]


def _builtin_text(name: str) -> str | None:
    resource = resources.files("uav_info_env").joinpath("scenarios").joinpath(f"{name}.toml")
    if resource.is_file():
        return resource.read_text(encoding="utf-8")
    return None


def load_scenario(name_or_path: str | os.PathLike[str] | Scenario, **overrides: Any) -> Scenario:
    """A validated `Scenario` from a built-in name, a TOML file path, or a Scenario.

    ``overrides`` are merged in first (see the module doc). The result prints as TOML
    (``str(scenario)``) and is accepted by every env constructor.
    """
    merged = {key.replace("__", "."): value for key, value in overrides.items()}
    if isinstance(name_or_path, Scenario):
        return name_or_path.replace(merged) if merged else name_or_path
    name = os.fspath(name_or_path)
    text = None
    if not name.endswith(".toml") and os.sep not in name and "/" not in name:
        text = _builtin_text(name)
        if text is None:
            from ._core import ParameterError

            raise ParameterError(
                f"name: no built-in scenario {name!r} and not a .toml path; built-ins: {builtin_names()}"
            )
    else:
        with open(name, encoding="utf-8") as handle:
            text = handle.read()
    return Scenario.from_toml(text, merged)

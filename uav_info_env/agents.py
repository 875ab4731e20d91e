"""Agent names: UAV ``i`` of a world is the agent ``uav_i`` in every env, policy and report."""

from __future__ import annotations

import re

from ._core import ParameterError

__all__ = ["agent_index", "agent_name"]

_NAME = re.compile(r"uav_(0|[1-9][0-9]*)")


def agent_name(index: int) -> str:
    """The name of UAV ``index`` (0-based)."""
    return f"uav_{index}"


def agent_index(name: str) -> int:
    """The index of the agent ``name`` (``uav_<i>``); `ParameterError` naming ``agent`` for
    anything else."""
    match = _NAME.fullmatch(name) if isinstance(name, str) else None
    if match is None:
        raise ParameterError(f"agent: expected a name uav_<index>, got {name!r}")
    return int(match.group(1))

"""The constructor arguments every env shares, resolved in one place.

``parallel_env``/``env``, ``InfoSearchEnv``, [`BatchEnv`][uav_info_env.envs.vector.BatchEnv],
[`UavVectorEnv`][uav_info_env.envs.vector.UavVectorEnv], [`UavSb3VecEnv`][uav_info_env.train.sb3.UavSb3VecEnv] and the RLlib
env (``uav_info_env.train.rllib``) all take ``scenario``, ``max_steps`` (alias ``max_cycles``,
PettingZoo's name), ``action_kind``, ``dynamics``, ``observation`` and scenario overrides, and
all hand them to [`resolve_env_args`][uav_info_env.envs.env_args.resolve_env_args], so the same arguments give the same worlds everywhere.
"""

from __future__ import annotations

import os
from typing import Any, NamedTuple

import numpy as np

from .._core import ACTION_HEADS, COMMAND_KINDS, DYNAMICS_MODES, ParameterError, Scenario
from ..scenario import load_scenario

__all__ = [
    "ACTION_KINDS",
    "DYNAMICS_MODES",
    "OBSERVATION_MODES",
    "EnvArgs",
    "check_seed",
    "resolve_env_args",
]

_TRACKED_VELOCITY = ACTION_HEADS[1]
ACTION_KINDS = (*COMMAND_KINDS, _TRACKED_VELOCITY)
"""``action_kind`` values (the engine's names): a command kind (the action is a normalised
command of that kind), or ``tracked_velocity`` (the action is a normalised desired velocity and
yaw rate that the engine tracks with the reference policies' first-order loop into each UAV's
own command kind)."""
OBSERVATION_MODES = ("flat", "dict")

ScenarioLike = str | os.PathLike[str] | Scenario


class EnvArgs(NamedTuple):
    """What an env is built from: the resolved scenario and the observation mode."""

    scenario: Scenario
    observation: str


def check_seed(seed: Any) -> int | None:
    """``seed`` as an int in ``[0, 2**64)`` (the engine's u64), or None; anything else raises
    `ParameterError` before an env changes anything."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ParameterError(f"seed: expected None or an integer in [0, 2**64), got {seed!r}")
    return int(seed)


def _step_limit(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ParameterError(f"{name}: expected an integer >= 0, got {value!r}")
    return int(value)


def resolve_env_args(
    scenario: ScenarioLike,
    *,
    max_steps: int | None = None,
    max_cycles: int | None = None,
    action_kind: str | None = None,
    dynamics: str | None = None,
    observation: str = "flat",
    **overrides: Any,
) -> EnvArgs:
    """The scenario an env runs and its observation mode.

    ``scenario`` (built-in name, TOML path or `Scenario`) gets ``overrides`` merged in
    (``load_scenario``); then every UAV's command kind (or, for ``tracked_velocity``, its action
    head, the command kind kept) and dynamics mode are set when given, and
    the step limit is replaced when ``max_steps`` or its alias ``max_cycles`` is given (both
    given: they must agree). Bad values raise `ParameterError` naming the argument.
    """
    if observation not in OBSERVATION_MODES:
        raise ParameterError(f"observation: expected one of {OBSERVATION_MODES}, got {observation!r}")
    if action_kind is not None and action_kind not in ACTION_KINDS:
        raise ParameterError(f"action_kind: expected one of {ACTION_KINDS}, got {action_kind!r}")
    if dynamics is not None and dynamics not in DYNAMICS_MODES:
        raise ParameterError(f"dynamics: expected one of {DYNAMICS_MODES}, got {dynamics!r}")
    limit = None if max_steps is None else _step_limit("max_steps", max_steps)
    if max_cycles is not None:
        cycles = _step_limit("max_cycles", max_cycles)
        if limit is not None and limit != cycles:
            raise ParameterError(f"max_cycles: is an alias of max_steps; got max_steps={limit} and max_cycles={cycles}")
        limit = cycles
    resolved = load_scenario(scenario, **overrides)
    replacement: dict[str, Any] = {}
    if action_kind is not None or dynamics is not None:
        uavs = resolved.to_dict()["uavs"]
        for uav in uavs:
            if action_kind == _TRACKED_VELOCITY:
                uav["action"] = _TRACKED_VELOCITY
            elif action_kind is not None:
                uav["command"], uav["action"] = action_kind, ACTION_HEADS[0]
            if dynamics is not None:
                uav["dynamics"] = dynamics
        replacement["uavs"] = uavs
    if limit is not None:
        replacement["max_steps"] = limit
    return EnvArgs(resolved.replace(replacement) if replacement else resolved, observation)

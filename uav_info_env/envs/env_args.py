"""The options every env takes, declared once: [`EnvOptions`][uav_info_env.envs.env_args.EnvOptions].

``parallel_env``/``env``, ``UavEnv``, [`UavBatchEnv`][uav_info_env.envs.vector.UavBatchEnv],
[`UavVectorEnv`][uav_info_env.envs.vector.UavVectorEnv], [`UavSb3VecEnv`][uav_info_env.train.sb3.UavSb3VecEnv],
the RLlib envs (``uav_info_env.train.rllib``) and ``make_env`` take the `EnvOptions` fields
(``max_steps`` or its alias ``max_cycles``, PettingZoo's name, ``action_kind``, ``dynamics``,
``observation``, ``render_mode``) and scenario overrides as keyword arguments beside their own,
and read them through `EnvOptions.from_kwargs`; so the same arguments give the same worlds
everywhere, and a keyword that is neither an option of the env nor a scenario field raises
`ParameterError` naming it.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import os
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any, ClassVar, NamedTuple, TypeVar, cast

import numpy as np

from .._core import ACTION_HEADS, COMMAND_KINDS, DYNAMICS_MODES, ParameterError, Scenario
from ..scenario import load_scenario

__all__ = [
    "ACTION_KINDS",
    "DYNAMICS_MODES",
    "OBSERVATION_MODES",
    "RENDER_MODES",
    "EnvArgs",
    "EnvOptions",
    "check_seed",
    "form_options",
    "resolve_env_args",
    "signature_of",
    "with_env_options",
]

_TRACKED_VELOCITY = ACTION_HEADS[1]
ACTION_KINDS = (*COMMAND_KINDS, _TRACKED_VELOCITY)
"""``action_kind`` values (the engine's names): a command kind (the action is a normalised
command of that kind), or ``tracked_velocity`` (the action is a normalised desired velocity and
yaw rate that the engine tracks with the reference policies' first-order loop into each UAV's
own command kind)."""
OBSERVATION_MODES = ("flat", "dict")
"""``observation`` values: one float32 Box per agent, or a ``spaces.Dict`` of its fields."""
RENDER_MODES = (None, "human", "rgb_array")
"""``render_mode`` values of any env (each form accepts those it can draw: the vector envs
``None`` and ``"rgb_array"``)."""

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


@functools.cache
def scenario_fields() -> tuple[str, ...]:
    """The scenario's top-level fields (every scenario serialises all of them): the first part
    of a scenario override's name (``reward`` in ``reward__team_share``)."""
    return tuple(load_scenario("paper_single").to_dict())


def form_options(form: Callable[..., Any]) -> tuple[str, ...]:
    """The keyword arguments ``form`` (an env class or factory) declares itself, beside the
    `EnvOptions` fields and scenario overrides it takes through ``**env_options``."""
    # The class's own __init__ (mypy flags instance-level __init__ access; a class is meant here).
    target = cast(Any, form).__init__ if isinstance(form, type) else form
    signature = inspect.signature(inspect.unwrap(target))
    return tuple(
        name
        for name, p in signature.parameters.items()
        if name not in ("self", "scenario") and p.kind is not p.VAR_KEYWORD and name not in EnvOptions.FIELDS
    )


@dataclasses.dataclass(frozen=True, kw_only=True)
class EnvOptions:
    """The options every env takes, beside the scenario (the one declaration: the envs take
    them as keyword arguments and forward them as this object).

    ``EnvOptions(dynamics="kinematic", overrides={"reward__team_share": 0.5})`` is the same as
    the keywords ``dynamics="kinematic", reward__team_share=0.5``; `as_kwargs` turns it back
    into keywords (``parallel_env(scenario, **options.as_kwargs())``). Bad values raise
    `ParameterError` naming the field.
    """

    max_steps: int | None = None
    """Step limit (truncation), in decision steps; an integer >= 0. ``None`` (the default): the
    scenario's ``max_steps``."""
    max_cycles: int | None = None
    """PettingZoo's name for ``max_steps`` (an alias: give one, or both equal). Default ``None``."""
    action_kind: str | None = None
    """Every UAV's action type, one of `ACTION_KINDS`: a command kind (``accel``, ``velocity``,
    ``waypoint``, ``thrust_torque``; the action is a normalised command of that kind) or
    ``tracked_velocity`` (a normalised desired velocity the engine tracks into the UAV's command
    kind). ``None`` (the default): the scenario's (``accel`` unless it says otherwise)."""
    dynamics: str | None = None
    """Every UAV's flight model, one of ``DYNAMICS_MODES``: ``full`` (eq. (1) and its
    controller) or ``kinematic`` (eq. (2)). ``None`` (the default): the scenario's (``full``
    unless it says otherwise). ``thrust_torque`` needs ``full``."""
    observation: str = "flat"
    """Observation mode, one of `OBSERVATION_MODES`: ``"flat"`` (the default; a float32 Box per
    agent, named by the env's ``layout``) or ``"dict"`` (a ``spaces.Dict`` of the same fields)."""
    render_mode: str | None = None
    """One of `RENDER_MODES`: ``None`` (the default; no frames), ``"rgb_array"`` (``render()``
    returns H×W×3 uint8 frames) or ``"human"`` (a window; the single-world envs only)."""
    overrides: Mapping[str, Any] = dataclasses.field(default_factory=lambda: MappingProxyType({}))
    """Scenario overrides merged into the scenario (``load_scenario``): a top-level field
    (``decision_period=0.2``, ``planner={"eta1": 2.0}``) or a nested one by ``__``
    (``reward__collision_penalty=5.0``). Default: none."""

    FIELDS: ClassVar[tuple[str, ...]]
    """The option names (every field but ``overrides``), in declaration order."""

    def __post_init__(self) -> None:
        if self.observation not in OBSERVATION_MODES:
            raise ParameterError(f"observation: expected one of {OBSERVATION_MODES}, got {self.observation!r}")
        if self.action_kind is not None and self.action_kind not in ACTION_KINDS:
            raise ParameterError(f"action_kind: expected one of {ACTION_KINDS}, got {self.action_kind!r}")
        if self.dynamics is not None and self.dynamics not in DYNAMICS_MODES:
            raise ParameterError(f"dynamics: expected one of {DYNAMICS_MODES}, got {self.dynamics!r}")
        if self.render_mode not in RENDER_MODES:
            raise ParameterError(f"render_mode: expected one of {RENDER_MODES}, got {self.render_mode!r}")
        self.step_limit  # noqa: B018 (checks both limits)
        if not isinstance(self.overrides, Mapping):
            raise ParameterError(
                f"overrides: expected a mapping of scenario fields, got {type(self.overrides).__name__}"
            )
        object.__setattr__(self, "overrides", MappingProxyType(dict(self.overrides)))

    def __reduce__(self) -> tuple[Any, ...]:
        # The overrides' read-only view does not pickle: an env's options travel as keywords.
        return (EnvOptions.from_kwargs, (self.as_kwargs(),))

    @classmethod
    def from_kwargs(cls, kwargs: Mapping[str, Any], form: Callable[..., Any] | None = None) -> EnvOptions:
        """The options among an env's keyword arguments ``kwargs``: the fields by name, every
        other keyword a scenario override. A keyword that is no scenario field either raises
        `ParameterError` naming it (and ``form``'s own options, if given)."""
        values = {name: kwargs[name] for name in cls.FIELDS if name in kwargs}
        overrides = {key: value for key, value in kwargs.items() if key not in values}
        fields = scenario_fields()
        for key in overrides:
            if not isinstance(key, str) or key.split("__", 1)[0] not in fields:
                own = form_options(form) if form is not None else ()
                name = getattr(form, "__name__", "the env")
                raise ParameterError(
                    f"{key}: not an option of {name} ({', '.join((*own, *cls.FIELDS))}) nor a scenario "
                    f"field ({', '.join(fields)}, or one nested by '__')"
                )
        return cls(**values, overrides=overrides)

    @property
    def step_limit(self) -> int | None:
        """``max_steps`` or its alias ``max_cycles`` (checked: integers >= 0, equal if both are
        given), or ``None``."""
        limit = None if self.max_steps is None else _step_limit("max_steps", self.max_steps)
        if self.max_cycles is not None:
            cycles = _step_limit("max_cycles", self.max_cycles)
            if limit is not None and limit != cycles:
                raise ParameterError(
                    f"max_cycles: is an alias of max_steps; got max_steps={limit} and max_cycles={cycles}"
                )
            limit = cycles
        return limit

    def as_kwargs(self) -> dict[str, Any]:
        """The options as keyword arguments (the fields that differ from their defaults, and the
        overrides): ``EnvOptions.from_kwargs(o.as_kwargs()) == o``."""
        kwargs = {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if f.name != "overrides" and getattr(self, f.name) != f.default
        }
        return {**kwargs, **self.overrides}

    def resolve(self, scenario: ScenarioLike) -> Scenario:
        """``scenario`` (built-in name, TOML path or `Scenario`) with the overrides merged in
        (``load_scenario``); then every UAV's command kind (or, for ``tracked_velocity``, its
        action head, the command kind kept) and dynamics mode set when given, and the step limit
        replaced when ``max_steps`` or ``max_cycles`` is given."""
        resolved = load_scenario(scenario, **self.overrides)
        replacement: dict[str, Any] = {}
        if self.action_kind is not None or self.dynamics is not None:
            uavs = resolved.to_dict()["uavs"]
            for uav in uavs:
                if self.action_kind == _TRACKED_VELOCITY:
                    uav["action"] = _TRACKED_VELOCITY
                elif self.action_kind is not None:
                    uav["command"], uav["action"] = self.action_kind, ACTION_HEADS[0]
                if self.dynamics is not None:
                    uav["dynamics"] = self.dynamics
            replacement["uavs"] = uavs
        if (limit := self.step_limit) is not None:
            replacement["max_steps"] = limit
        return resolved.replace(replacement) if replacement else resolved


EnvOptions.FIELDS = tuple(f.name for f in dataclasses.fields(EnvOptions) if f.name != "overrides")


def resolve_env_args(scenario: ScenarioLike, **env_options: Any) -> EnvArgs:
    """The scenario an env runs and its observation mode, from the `EnvOptions` fields and
    scenario overrides in ``env_options`` (`EnvOptions.resolve`). Bad values raise
    `ParameterError` naming the argument."""
    options = EnvOptions.from_kwargs(env_options)
    return EnvArgs(options.resolve(scenario), options.observation)


_Form = TypeVar("_Form", bound=Callable[..., Any])


def signature_of(env_class: type, returns: str | None = None) -> Callable[[_Form], _Form]:
    """Gives a factory that forwards its arguments to ``env_class`` (``parallel_env``) that
    class's resolved signature, returning ``returns`` (default: an ``env_class``)."""

    def give(factory: _Form) -> _Form:
        signature = inspect.signature(env_class).replace(return_annotation=returns or env_class.__name__)
        factory.__signature__ = signature  # type: ignore[attr-defined]
        return factory

    return give


def with_env_options(form: _Form) -> _Form:
    """Gives ``form`` (an env constructor or factory taking ``**env_options``) the resolved
    signature that ``inspect.signature``, ``help()`` and IPython show: its own parameters, then
    every `EnvOptions` field it does not declare itself as a keyword, then ``**overrides``."""
    signature = inspect.signature(form)
    own = [p for p in signature.parameters.values() if p.kind is not p.VAR_KEYWORD]
    declared = {p.name for p in own}
    options = [
        inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY, default=f.default, annotation=f.type)
        for f in dataclasses.fields(EnvOptions)
        if f.name != "overrides" and f.name not in declared
    ]
    overrides = inspect.Parameter("overrides", inspect.Parameter.VAR_KEYWORD, annotation="Any")
    form.__signature__ = signature.replace(parameters=[*own, *options, overrides])  # type: ignore[attr-defined]
    return form

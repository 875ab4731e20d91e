"""The env a checkpoint was trained in, recorded inside the checkpoint so that it is played in
the same env.

The training scripts (``baselines/ppo.py``, ``baselines/imitate.py``) set a few env options on
every scenario of their training distribution (`EnvOptions`: the action head, a per-UAV distance
budget, the length relative positions are divided by, the UAV and target slot counts, whether
targets carry their line of sight) and save them with the model as its attribute
``uav_info_env_env`` (SB3 saves a model's plain attributes in the ``data`` entry of its ``.zip``,
and ``PPO.load`` restores them). The record, version 1, is a JSON object::

    {"version": 1, "action_kind": "tracked_velocity", "budget_distance": 100.0,
     "relative_scale": 150.0, "uav_slots": 7}

holding only the options the run set (an absent field: the scenario's own value).
`read_env_options` reads it from a ``.zip`` without loading the network, and
`EnvOptions.apply` sets the options on a scenario: the leaderboard builds every suite entry's env
with ``read_env_options(checkpoint).apply(scenario)``. A checkpoint without the record (saved
before it existed, or by another script) gives ``None`` and is played in the entries' envs as
they are.
"""

from __future__ import annotations

import json
import math
import os
import zipfile
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from .._core import ParameterError, Scenario
from ..envs.env_args import ACTION_KINDS, resolve_env_args
from ..errors import UavInfoError
from ..scenario import load_scenario

__all__ = [
    "ENV_RECORD_ATTRIBUTE", "ENV_RECORD_VERSION", "EnvOptions", "IncompatibleCheckpointError", "model_env_options",
    "read_env_options", "record_env_options", "target_slots_fitting",
]  # fmt: skip

ENV_RECORD_ATTRIBUTE = "uav_info_env_env"
"""The model attribute (and key of the checkpoint's ``data`` entry) that holds the record."""
ENV_RECORD_VERSION = 1
"""The record's format version; a checkpoint with another version is refused."""
# A record larger than this is no record of ours (bounds the read before parsing).
_MAX_DATA_BYTES = 64 * 1024 * 1024

# Each option's scenario override (for `EnvOptions.apply`; the action head is set per UAV).
_OVERRIDES = {
    "budget_distance": "budget__distance",
    "relative_scale": "observation__relative_scale",
    "uav_slots": "observation__uav_slots",
    "target_slots": "observation__target_slots",
    "target_line_of_sight": "observation__target_line_of_sight",
}


class IncompatibleCheckpointError(UavInfoError, ValueError):
    """The checkpoint cannot act in this env: it was trained on observations of another shape
    (another scenario layout: other UAV or target counts), or its record says its actions or
    observations mean something else here (another action head or relative scale)."""


@dataclass(frozen=True)
class EnvOptions:
    """Env options a training run sets on every scenario it trains on; ``None``: the scenario's own."""

    action_kind: str | None = None
    """What an action means: a command kind (``accel``, ``velocity``, ``waypoint``,
    ``thrust_torque``: the action is that normalised command, for every UAV) or
    ``tracked_velocity`` (a normalised desired velocity and yaw rate, tracked into each UAV's own
    command kind by the reference policies' loop). Default ``None`` (the scenario's heads)."""
    budget_distance: float | None = None
    """Distance budget per UAV (m; scenario ``budget.distance``): a UAV that has flown it leaves
    play. 0 = no budget; [0, 1e7]. Default ``None`` (the scenario's)."""
    relative_scale: float | None = None
    """Length relative positions are divided by in observations (m; ``observation.relative_scale``).
    0 = the workspace diagonal; else [1e-3, 1e7]. Default ``None`` (the scenario's)."""
    uav_slots: int | None = None
    """Teammate slots of an observation (``observation.uav_slots``), the nearest flying teammates;
    [0, the engine's slot limit]. Default ``None`` (the scenario's)."""
    target_slots: int | None = None
    """Target slots of an observation (``observation.target_slots``); [1, the engine's slot limit].
    Default ``None`` (the scenario's)."""
    target_line_of_sight: bool | None = None
    """Whether each target slot of an observation carries ``line_of_sight`` (1 when no obstacle
    stands between the UAV and the target; ``observation.target_line_of_sight``). Default
    ``None`` (the scenario's)."""

    def record(self) -> dict[str, Any]:
        """The versioned record saved with a model: the version and the options set."""
        return {"version": ENV_RECORD_VERSION, **{k: v for k, v in asdict(self).items() if v is not None}}

    @classmethod
    def from_record(cls, record: Any) -> EnvOptions:
        """The options of a record (`record`'s output); a malformed record raises `ParameterError`."""
        version_ok = (
            isinstance(record, dict) and type(record.get("version")) is int and record["version"] == ENV_RECORD_VERSION
        )
        if not version_ok:
            version = record.get("version") if isinstance(record, dict) else record
            raise ParameterError(
                f"{ENV_RECORD_ATTRIBUTE}: expected a record of version {ENV_RECORD_VERSION}, got {version!r}"
            )
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(record) - known - {"version"})
        if unknown:
            raise ParameterError(f"{ENV_RECORD_ATTRIBUTE}: unknown field(s) {unknown}")
        options = cls(**{k: v for k, v in record.items() if k != "version"})
        options.check(lambda name: f"{ENV_RECORD_ATTRIBUTE}.{name}")
        return options

    def check(self, label: Any = None) -> None:
        """Raise `ParameterError` naming ``label(field)`` (default: the field's name) for the
        first bad option: each is set alone on a built-in scenario, so the engine's own
        validation applies."""
        label = label or (lambda name: name)
        for name, value in asdict(self).items():
            if value is None:
                continue
            if name == "action_kind":
                if value not in ACTION_KINDS:
                    raise ParameterError(f"{label(name)}: expected one of {ACTION_KINDS}, got {value!r}")
                continue
            if name == "target_line_of_sight":
                if not isinstance(value, bool):
                    raise ParameterError(f"{label(name)}: expected true or false, got {value!r}")
                continue
            integral = name.endswith("slots")
            if isinstance(value, bool) or not isinstance(value, int if integral else (int, float)):
                raise ParameterError(
                    f"{label(name)}: expected {'an integer' if integral else 'a number'}, got {value!r}"
                )
            if name == "target_slots" and value < 1:  # 0 is the scenario default (one per target)
                raise ParameterError(f"{label(name)}: must be >= 1, got {value!r}")
            if not integral and not math.isfinite(value):
                raise ParameterError(f"{label(name)}: must be finite, got {value!r}")
            try:
                load_scenario("paper_single", **{_OVERRIDES[name]: value})
            except (ParameterError, ValueError) as exc:
                raise ParameterError(f"{label(name)}: {exc}") from None

    def mismatch(self, scenario: Scenario) -> str | None:
        """Why a policy trained with these options cannot act in ``scenario`` (its actions or
        observations would mean something else: another action head, command kind or relative
        scale), or ``None``. A budget or slot count that differs is no mismatch (an evaluation
        may choose them)."""
        spec = scenario.to_dict()
        if self.action_kind is not None:
            for i, uav in enumerate(spec["uavs"]):
                head = uav.get("action", "command")
                if self.action_kind == "tracked_velocity":
                    same = head == "tracked_velocity"
                else:
                    same = head == "command" and uav["command"] == self.action_kind
                if not same:
                    return (
                        f"uavs[{i}]: trained with action_kind {self.action_kind!r}, this UAV has the "
                        f"{head!r} head with {uav['command']!r} commands"
                    )
        observation = spec.get("observation", {})
        scale = observation.get("relative_scale", 0.0)
        if self.relative_scale is not None and scale != self.relative_scale:
            return f"observation.relative_scale: trained with {self.relative_scale}, this env has {scale}"
        sight = observation.get("target_line_of_sight", False)
        if self.target_line_of_sight is not None and sight != self.target_line_of_sight:
            return f"observation.target_line_of_sight: trained with {self.target_line_of_sight}, this env has {sight}"
        return None

    def apply(self, scenario: str | os.PathLike[str] | Scenario) -> Scenario:
        """``scenario`` (built-in name, TOML path or `Scenario`) with these options set."""
        overrides = {_OVERRIDES[k]: v for k, v in asdict(self).items() if k in _OVERRIDES and v is not None}
        return resolve_env_args(scenario, action_kind=self.action_kind, **overrides).scenario


def target_slots_fitting(shape: Sequence[int], scenario: Any, **overrides: Any) -> int | None:
    """The ``observation.target_slots`` (≥ 1) with which the agents of ``scenario`` (with
    ``overrides``, as for `uav_info_env.parallel_env`) observe flat vectors of ``shape``, or
    ``None`` when no slot count does (other obstacle or UAV slot counts, another own-state layout).

    With fewer slots than targets the slots hold the nearest known targets; with more, the extra
    slots are masked padding (``ObservationConfig``), so a checkpoint trained with K slots plays any
    scenario of the same other slot counts.
    """
    from ..envs.parallel import parallel_env

    if len(shape) != 1:
        return None

    def size(slots: int) -> int:
        env = parallel_env(scenario, **overrides, observation__target_slots=slots)
        return int(np.prod(env.observation_space(env.possible_agents[0]).shape or (0,)))

    one, two = size(1), size(2)
    per_slot = two - one
    slots, rest = divmod(int(shape[0]) - (one - per_slot), per_slot)
    return slots if rest == 0 and slots >= 1 else None


def read_env_options(checkpoint: str | os.PathLike[str]) -> EnvOptions | None:
    """The env options recorded in an SB3 checkpoint (``.zip``), without loading its network and
    without unpickling anything (the record is plain JSON in the ``data`` entry); ``None`` for a
    checkpoint without the record. A file that is not such a checkpoint raises `ParameterError`
    naming it and what is wrong."""
    path = os.fspath(checkpoint)
    try:
        with zipfile.ZipFile(path) as archive:
            try:
                info = archive.getinfo("data")
            except KeyError:
                raise ParameterError(f"{path}: not an SB3 checkpoint (no 'data' entry)") from None
            if info.file_size > _MAX_DATA_BYTES:
                raise ParameterError(f"{path}: its data entry is over {_MAX_DATA_BYTES} bytes")
            raw = archive.read(info)
    except (OSError, zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, RuntimeError, ValueError) as exc:
        if isinstance(exc, ParameterError):
            raise
        raise ParameterError(f"{path}: not a readable checkpoint ({type(exc).__name__}: {exc})") from None
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise ParameterError(f"{path}: its data entry is not JSON ({type(exc).__name__})") from None
    if not isinstance(data, dict):
        raise ParameterError(f"{path}: its data entry is a JSON {type(data).__name__}, not an object")
    if ENV_RECORD_ATTRIBUTE not in data:
        return None
    try:
        return EnvOptions.from_record(data[ENV_RECORD_ATTRIBUTE])
    except ParameterError as exc:
        raise ParameterError(f"{path}: {exc}") from None


def record_env_options(model: Any, options: EnvOptions) -> None:
    """Attach ``options``' record to an SB3 model: its next ``save`` writes it into the ``.zip``."""
    setattr(model, ENV_RECORD_ATTRIBUTE, options.record())


def model_env_options(model: Any) -> EnvOptions | None:
    """The env options recorded on a loaded (or live) SB3 model; ``None`` without a record."""
    record = getattr(model, ENV_RECORD_ATTRIBUTE, None)
    return None if record is None else EnvOptions.from_record(record)

"""The package's exceptions, all under `UavInfoError`: the engine's (one Rust error enum mapped to
these classes) and the one raised only from Python for an argument of the wrong kind. Recordings,
checkpoints and the benchmark add their own subclasses beside the code that raises them
(`RecordingError`, `IncompatibleCheckpointError`, `BoardError`, `PolicyError`)."""

from ._core import ActionError, ParameterError, ScenarioError, SnapshotError, StateError, UavInfoError

__all__ = [
    "ActionError",
    "ParameterError",
    "ParameterTypeError",
    "ScenarioError",
    "SnapshotError",
    "StateError",
    "UavInfoError",
]


class ParameterTypeError(ParameterError, TypeError):
    """An argument of the wrong kind (another env where a uav_info_env env is expected): a
    `ParameterError` that is also Python's `TypeError`."""

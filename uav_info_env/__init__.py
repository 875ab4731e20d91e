"""uav_info_env: information-driven multi-UAV sensing, with a Rust engine.

Classes are labelled ``1..K`` as in the paper; readings are labelled by each sensor's
``readings`` array (``0`` is the explicit out-of-range symbol of ``range_limited(...,
outside="symbol")`` sensors).
"""

from ._core import (
    DEFAULT_PHYSICS_DT,
    MAX_CLASSES,
    OUT_OF_RANGE_READING,
    ActionError,
    Belief,
    ParameterError,
    Quadrotor,
    Scenario,
    ScenarioError,
    SensorModel,
    StateError,
    UavInfoError,
    BatchWorld,
    World,
    __version__,
    episode_seed,
)
from .scenario import builtin_names, generate_scenario, load_scenario

__all__ = [
    "DEFAULT_PHYSICS_DT",
    "MAX_CLASSES",
    "OUT_OF_RANGE_READING",
    "ActionError",
    "Belief",
    "ParameterError",
    "Quadrotor",
    "Scenario",
    "ScenarioError",
    "SensorModel",
    "StateError",
    "UavInfoError",
    "BatchWorld",
    "World",
    "__version__",
    "builtin_names",
    "episode_seed",
    "generate_scenario",
    "load_scenario",
]

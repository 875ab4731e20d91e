"""uav_info_env: information-driven multi-UAV sensing, with a Rust engine.

The public API is re-exported here; ``make_env(scenario, num_envs, wrapper=...)`` builds every
framework's form of the env (``factory``). The package is split by concern: ``envs`` (the PettingZoo,
Gymnasium and vector envs), ``policies`` (every reference policy), ``render`` (frames, videos,
the 3-D replay, recordings), ``train`` (SB3, RLlib and the networks) and ``benchmark`` (the
suites, play, statistics, the board and its command line, ``python -m uav_info_env.benchmark``);
``_core`` is the Rust extension, ``layout``, ``scenario`` and ``suite`` its layouts, scenario
loading and the benchmark's suites. Each layer imports only those before it in this list read
backwards: ``benchmark`` → ``train`` → ``envs`` → ``policies``/``render`` →
``layout``/``scenario``/``suite``/``optional`` → ``_core``.

Classes are labelled ``1..K`` as in the paper; readings are labelled by each sensor's
``readings`` array (``0`` is the explicit out-of-range symbol of ``range_limited(...,
outside="symbol")`` sensors).
"""

from ._core import (
    DEFAULT_PHYSICS_DT,
    MAX_CLASSES,
    OUT_OF_RANGE_READING,
    BatchWorld,
    Belief,
    Quadrotor,
    Scenario,
    SensorModel,
    World,
    __version__,
    episode_seed,
)
from .deprecation import renamed
from .envs import info_search_v0
from .envs.aec import env
from .envs.gym_env import ENV_ID, UavEnv
from .envs.gym_env import register as _register_gymnasium
from .envs.parallel import Layout, LayoutField, UavParallelEnv, parallel_env, raw_env
from .errors import (
    ActionError,
    ParameterError,
    ParameterTypeError,
    ScenarioError,
    SnapshotError,
    StateError,
    UavInfoError,
)
from .factory import make_env
from .policies import (
    APFPolicy,
    GreedyPolicy,
    InformativeGreedyPolicy,
    LearnedSwitchPolicy,
    LookaheadPolicy,
    PrivilegedRoutingPolicy,
    RandomPolicy,
)
from .render.episode_recording import EpisodeRecording, RecordingError, load_recording
from .render.recording import record_episode
from .render.replay3d import replay
from .scenario import builtin_names, generate_scenario, load_scenario

_register_gymnasium()

__getattr__ = renamed(__name__, globals(), {"InfoSearchEnv": "UavEnv", "InfoSearchParallelEnv": "UavParallelEnv"})

__all__ = [
    "APFPolicy",
    "ActionError",
    "Belief",
    "DEFAULT_PHYSICS_DT",
    "ENV_ID",
    "EpisodeRecording",
    "GreedyPolicy",
    "UavEnv",
    "UavParallelEnv",
    "InformativeGreedyPolicy",
    "LearnedSwitchPolicy",
    "LookaheadPolicy",
    "Layout",
    "LayoutField",
    "MAX_CLASSES",
    "OUT_OF_RANGE_READING",
    "PrivilegedRoutingPolicy",
    "ParameterError",
    "ParameterTypeError",
    "Quadrotor",
    "RandomPolicy",
    "RecordingError",
    "Scenario",
    "ScenarioError",
    "SensorModel",
    "SnapshotError",
    "StateError",
    "UavInfoError",
    "BatchWorld",
    "World",
    "__version__",
    "builtin_names",
    "env",
    "episode_seed",
    "generate_scenario",
    "info_search_v0",
    "load_recording",
    "load_scenario",
    "make_env",
    "parallel_env",
    "raw_env",
    "record_episode",
    "replay",
]

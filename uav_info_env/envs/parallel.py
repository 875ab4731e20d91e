"""The PettingZoo front ends: [`UavParallelEnv`][uav_info_env.envs.parallel.UavParallelEnv] (``parallel_env``) and its AEC form
(``env``), versioned as ``info_search_v0``.

The env is a thin shell around `uav_info_env.World`: per step it hands the action dict to one
Rust call (``World.step_agents``, GIL released while the world steps), which checks and stacks
the actions, steps the world and returns per UAV its reward, info numbers and events as Python
objects; a second call (``World.observe``) writes every observation. Rewards, episode totals,
terminations and observation values are all defined in Rust (``world::step_rewards``,
``world::EpisodeTotals``, ``observation::agent_layout``); this module only routes them into
PettingZoo's per-agent dicts.

Semantics (the environments page of the docs, docs/environments.md, has them in full):

* Agents ``uav_0 … uav_{r-1}``. A UAV collides when it hits an obstacle, another UAV or the
  ground, or leaves the workspace. With ``dead_uavs="stay"`` (the default) its agent stays in
  ``agents`` until the episode ends, with zero observations, zero rewards and its actions
  ignored, and is reported ``terminated`` at the episode's end; with ``dead_uavs="remove"`` it is
  terminated in the step it collides and leaves ``agents``. When the World reports the episode
  terminated (every target at or below the entropy threshold, or no live UAV has information
  left to gain, or every UAV down) all remaining agents are terminated; at the step limit
  (scenario ``max_steps``, or the ``max_steps`` argument or its PettingZoo alias ``max_cycles``)
  all remaining flying agents are truncated (the dead ones terminated).
* ``step(actions)`` needs one action per flying agent: missing or unknown agents, finished agents
  (with ``dead_uavs="remove"`` unless ``done_agent_actions="ignore"``), non-numeric dtypes,
  shapes other than ``(4,)``, NaN/inf raise `ActionError` naming the agent; stepping
  before ``reset()`` or after the episode ended raises `StateError`. Finite values outside
  ``[-1, 1]`` are clipped to the Box (by the engine).
* Infos are fixed sets of numbers (tensor-friendly); the step's event dicts are in
  `UavParallelEnv.last_events`, and in the infos with ``info_events=True``. Treat infos as
  read-only: an agent whose numbers did not change since the last step (a dead UAV's, say) gets
  the same dict object again; a changed info is a new dict, so infos kept from earlier steps
  never change under you.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from .._core import ActionError, ParameterError, StateError, World
from .._core import observation_layout as _observation_layout
from .._core import state_layout as _state_layout
from ..agents import agent_name
from ..deprecation import renamed
from ..layout import Layout, LayoutField  # noqa: F401 (re-exported)
from ..render.scene import Scene, SceneStatics, fov_footprint_radius, scene_from_world  # noqa: F401 (re-exported)
from ..render.top_down import render_top_down
from ..render.window import HumanWindow
from .env_args import EnvOptions, ScenarioLike, check_seed, signature_of, with_env_options

ENV_NAME = "info_search_v0"
INFO_KEYS = (
    "information_gain",
    "measurements",
    "collided",
    "total_information_gain",
    "total_distance",
    "total_thrust_impulse",
    "total_measurements",
    "episode_return",
)
"""The numbers of every agent's info, in order: this step's information gain (bits),
measurements and collision (0/1), then the episode's totals so far (the engine's
``EpisodeTotals``) and return."""


class UavParallelEnv(ParallelEnv):
    """Multi-UAV information-driven search and classification (PettingZoo ``ParallelEnv``).

    Args:
        scenario: built-in name (``paper_single``, ``paper_heterogeneous``, ``paper_wall``), a TOML
            path, or a `Scenario`.
        render_mode: ``None``, ``"rgb_array"`` (``render()`` returns an H×W×3 uint8 frame) or
            ``"human"`` (a matplotlib window updated at every step).
        info_events: also put the step's event list (``infos[agent]["events"]``: dicts of
            measurements and collisions) into the infos. Off by default so that every info is a
            fixed set of numbers, as tensor libraries (TorchRL) need; the events are always
            available from `last_events`.
        dead_uavs: what happens to the agent of a UAV that collides. ``"stay"`` (the default):
            it stays in ``agents`` until the episode ends, observing zeros, earning 0 (after the
            collision step's penalty), its actions ignored (it may be given none), and is
            reported ``terminated`` when the episode ends; a fixed agent set, as SuperSuit's
            ``pettingzoo_env_to_vec_env_v1``, TorchRL's ``PettingZooWrapper`` on its defaults
            and MPE-style loops expect. ``"remove"``: PettingZoo's agent removal, the agent is
            terminated in its collision step and leaves ``agents``. A UAV that spends the
            scenario's ``budget.distance`` is treated the same way (without the penalty).
        done_agent_actions: with ``dead_uavs="remove"``, what ``step`` does with an action for an
            agent that is already done: ``"raise"`` (`ActionError`, the default) or
            ``"ignore"`` (for libraries that send an action for every possible agent and mask
            the dead ones themselves, such as TorchRL's ``PettingZooWrapper(use_mask=True,
            done_on_any=False)``).
        **env_options: the options every env takes, `EnvOptions`: ``max_steps`` (step limit;
            default the scenario's) or its PettingZoo alias ``max_cycles``, ``action_kind``
            (``accel``, ``velocity``, ``waypoint``, ``thrust_torque`` or ``tracked_velocity``),
            ``dynamics`` (``full``, eq. (1), or ``kinematic``, eq. (2)), ``observation``
            (``"flat"`` or ``"dict"``), and scenario overrides (``reward__collision_penalty=5.0``;
            see ``load_scenario``). Kept in `options`.

    Infos: ``infos[agent]`` holds numbers only, the same keys at every step: this step's
    ``information_gain`` (bits), ``measurements`` and ``collided`` (0/1), and the episode totals
    so far ``total_information_gain``, ``total_distance``, ``total_thrust_impulse``,
    ``total_measurements`` and ``episode_return``.
    """

    metadata: dict[str, Any] = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": 10,
        "is_parallelizable": True,
        "name": ENV_NAME,
    }

    @with_env_options
    def __init__(
        self,
        scenario: ScenarioLike = "paper_heterogeneous",
        render_mode: str | None = None,
        *,
        info_events: bool = False,
        done_agent_actions: str = "raise",
        dead_uavs: str = "stay",
        **env_options: Any,
    ) -> None:
        #: The env's `EnvOptions` (what it was made with, beside the scenario).
        self.options = EnvOptions.from_kwargs({"render_mode": render_mode, **env_options}, type(self))
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ParameterError(
                f"render_mode: expected None or one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.scenario = self.options.resolve(scenario)
        self.observation_mode = self.options.observation
        self.world = World(self.scenario)
        self.render_mode = render_mode
        if done_agent_actions not in ("raise", "ignore"):
            raise ParameterError(f"done_agent_actions: expected 'raise' or 'ignore', got {done_agent_actions!r}")
        self.done_agent_actions = done_agent_actions
        if dead_uavs not in ("stay", "remove"):
            raise ParameterError(f"dead_uavs: expected 'stay' or 'remove', got {dead_uavs!r}")
        self.dead_uavs = dead_uavs
        # An action for a done agent is refused only when done agents leave `agents`.
        self._refuse_done = dead_uavs == "remove" and done_agent_actions == "raise"
        self.info_events = bool(info_events)
        #: The last step's events per agent (``reset()`` clears them), whatever ``info_events``.
        self.last_events: dict[str, list[dict]] = {}
        self.metadata = dict(self.metadata)
        self.metadata["render_fps"] = max(1, round(1.0 / self.scenario.decision_period))

        self.layout = Layout(_observation_layout(self.scenario))
        self.state_layout = Layout(_state_layout(self.scenario))
        num_uavs = self.world.num_uavs
        self.possible_agents = [agent_name(i) for i in range(num_uavs)]
        self._index = {agent: i for i, agent in enumerate(self.possible_agents)}
        self.agents: list[str] = []
        # The agents whose UAV flies (``agents`` less the dead ones kept by dead_uavs="stay").
        self._flying: list[str] = []

        flat = self.layout.box()
        self._observation_space = flat if self.observation_mode == "flat" else self.layout.dict_space()
        self._action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.observation_spaces = {a: self._observation_space for a in self.possible_agents}
        self.action_spaces = {a: self._action_space for a in self.possible_agents}
        self.state_space = self.state_layout.box()

        # Written in place by Rust at every state(); allocated once.
        self._state_buffer = np.zeros(self.state_layout.size, dtype=np.float32)
        # Each agent's last info numbers and the dict made of them (reused while they hold).
        self._info_cache: list[tuple[tuple, dict[str, Any]] | None] = [None] * num_uavs

        self._np_random: np.random.Generator | None = None
        self._np_random_seed: int | None = None
        self._started = False
        self._initial_entropy = 0.0

        self._statics = SceneStatics.from_scenario(self.scenario)
        self._track_paths = render_mode is not None
        self._paths: list[list[np.ndarray]] = [[] for _ in range(num_uavs)]
        self._window: HumanWindow | None = None

    # ----------------------------------------------------------------- PettingZoo API
    def observation_space(self, agent: str) -> spaces.Space:
        # The same object every call, as PettingZoo asks (seeding a space must stick).
        return self.observation_spaces[self.possible_agents[self.agent_index(agent)]]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[self.possible_agents[self.agent_index(agent)]]

    @property
    def np_random(self) -> np.random.Generator:
        """The env's generator; draws the World's seed when ``reset()`` gets none."""
        if self._np_random is None:
            self._np_random, self._np_random_seed = seeding.np_random()
        return self._np_random

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict[str, Any], dict[str, dict]]:
        seed = check_seed(seed)
        if seed is not None:
            self._np_random, self._np_random_seed = seeding.np_random(seed)
            world_seed = seed
        else:
            world_seed = int(self.np_random.integers(0, 2**63 - 1))
        self.world.reset(world_seed)
        self._started = True
        # A world over from its reset (nothing left to learn, e.g. every sensor uninformative)
        # starts with no agents, as PettingZoo's `while env.agents` loops expect; its
        # observations and infos are still given for every agent.
        over = self.world.terminated or self.world.truncated
        self.agents = [] if over else list(self.possible_agents)
        self._flying = list(self.agents)
        self._initial_entropy = self.world.total_entropy
        if self._track_paths:
            self._paths = [[p] for p in self.world.configurations()[:, :3]]
        observations = self._observations(self.possible_agents)
        self.last_events = {agent: [] for agent in self.possible_agents}
        rows = self.world.agent_info_rows()
        infos = {agent: self._info(i, rows[i], []) for i, agent in enumerate(self.possible_agents)}
        if self.render_mode == "human":
            self.render()
        return observations, infos

    def step(self, actions: dict[str, Any]):
        self._check_running()
        reward_values, rows, left_play, events_of, episode_terminated, episode_truncated = self.world.step_agents(
            actions, self._refuse_done
        )
        index, live, flying = self._index, self.agents, set(self._flying)
        self.last_events = {agent: events_of[index[agent]] for agent in live}
        episode_over = episode_terminated or episode_truncated
        # A UAV out of budget ends as if it landed.
        self._flying = [a for a in self._flying if not left_play[index[a]]]
        observations = self._observations()
        rewards, terminations, truncations, infos = {}, {}, {}, {}
        stay = self.dead_uavs == "stay"
        for agent in live:
            i = index[agent]
            if agent not in flying:  # dead before this step (dead_uavs="stay")
                rewards[agent] = 0.0
                terminations[agent], truncations[agent] = episode_over, False
                infos[agent] = self._info(i, rows[i], [])
                continue
            rewards[agent] = reward_values[i]
            if stay:
                terminated = episode_over and (left_play[i] or episode_terminated)
            else:
                terminated = left_play[i] or episode_terminated
            terminations[agent] = terminated
            truncations[agent] = episode_truncated and not terminated
            infos[agent] = self._info(i, rows[i], events_of[i])
        if episode_over:
            self.agents, self._flying = [], []
        elif self.dead_uavs == "remove":
            self.agents = list(self._flying)
        if self._track_paths:
            for path, p in zip(self._paths, self.world.configurations()[:, :3]):
                path.append(p)
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """The global state (float32, layout `state_layout`) for centralised critics."""
        if not self._started:
            raise StateError("state(): call reset() first")
        return self.world.state(out=self._state_buffer).copy()

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            warnings.warn(
                "render(): the env was made with render_mode=None; pass render_mode='rgb_array' or 'human'",
                stacklevel=2,
            )
            return None
        if not self._started:
            raise StateError("render(): call reset() first")
        if self.render_mode == "rgb_array":
            return self.render_frame()
        if self._window is None:
            self._window = HumanWindow()
        if not self._window.headless:  # headless, it has warned once: nothing to draw
            self._window.show(self.render_frame())
        return None

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None

    # ----------------------------------------------------------------- copying and pickling
    def __getstate__(self) -> dict[str, Any]:
        # Everything (the World pickles as its snapshot bytes) but the matplotlib window of
        # render_mode="human", which belongs to this process: a copy opens its own when it renders.
        state = self.__dict__.copy()
        state["_window"] = None
        return state

    # ----------------------------------------------------------------- project API
    def agent_index(self, agent: str) -> int:
        """The UAV index of ``agent`` (``"uav_2"`` → 2)."""
        try:
            return self._index[agent]
        except (KeyError, TypeError):
            raise ActionError(f"{agent!r}: unknown agent; possible agents are {self.possible_agents}") from None

    def check_action(self, agent: str, action: Any) -> np.ndarray:
        """``action`` as the (4,) float64 array ``agent`` would fly, or the `ActionError`
        the step would raise for it (an unknown agent, a malformed action, an entry not
        finite), before anything moves."""
        # The engine's action policy and finiteness check, as its step applies them.
        return self.world.read_action(agent, action)

    def observation_slice(self, name: str) -> slice:
        """Where field ``name`` (e.g. ``"targets[3].entropy"``) sits in a flat observation."""
        return self.layout[name].slice

    def metrics(self) -> dict[str, Any]:
        """The episode's task metrics so far. ``global_entropy`` is the team's (the union of
        what every UAV learned); ``mean_own_entropy``, ``disagreement`` (bits),
        ``redundant_measurements`` and ``communication`` (the radio's counters) describe how far
        the UAVs' own knowledge is from it (see the communication docs)."""
        totals = self.world.episode_totals()
        return {
            "initial_global_entropy": float(self._initial_entropy),
            "global_entropy": float(self.world.total_entropy),
            "mean_own_entropy": float(self.world.mean_own_entropy()),
            "disagreement": float(self.world.disagreement()),
            "redundant_measurements": int(self.world.redundant_measurements),
            "communication": self.world.communication_stats(),
            "accuracy": float(self.world.accuracy),
            "measurements": int(self.world.measurements),
            "distance_per_uav": totals["distance_flown"],
            "collisions": int(totals["collisions"].sum()),
            "steps": int(self.world.steps),
            "time": float(self.world.time),
        }

    def render_frame(self, width: int = 640, height: int = 640) -> np.ndarray:
        """The current top-down frame (H×W×3 uint8), whatever the render mode."""
        return render_top_down(self.scene(), width=width, height=height)

    def scene(self) -> Scene:
        """What a frame shows, built from the World's accessors."""
        m = self.metrics()
        caption = (
            f"t = {m['time']:.1f} s   H = {m['global_entropy']:.1f} / "
            f"{m['initial_global_entropy']:.1f} bits   measurements {m['measurements']}"
        )
        paths = [np.array(p) for p in self._paths] if self._track_paths else []
        return scene_from_world(self._statics, self.world, paths, caption)

    # ----------------------------------------------------------------- internals
    def _check_running(self) -> None:
        if not self._started:
            raise StateError("step(): call reset() before the first step")
        if not self.agents:
            raise StateError("step(): the episode has ended (every agent is done); call reset()")

    def _observations(self, agents: list[str] | None = None) -> dict[str, Any]:
        # One fresh array from Rust per step: the agents get rows of it, so an observation a
        # user keeps never changes under them at the next step.
        agents = self.agents if agents is None else agents
        values = self.world.observe()
        if self.dead_uavs == "stay" and len(self._flying) < len(self.agents):
            flying = set(self._flying)
            for agent in self.agents:
                if agent not in flying:  # a dead UAV observes zeros
                    values[self._index[agent]] = 0.0
        index = self._index
        if self.observation_mode == "flat":
            return {agent: values[index[agent]] for agent in agents}
        return {agent: self.layout.split(values[index[agent]]) for agent in agents}

    def _info(self, i: int, row: tuple, events: list[dict]) -> dict[str, Any]:
        """Agent ``i``'s info from its numbers ``row`` (``World.step_agents``' order, that of
        `INFO_KEYS`) and its events; the last dict again when the numbers have not changed."""
        if not self.info_events:
            cached = self._info_cache[i]
            if cached is not None and cached[0] == row:
                return cached[1]
        info: dict[str, Any] = dict(zip(INFO_KEYS, row))
        if self.info_events:
            info["events"] = events
        self._info_cache[i] = (row, info)
        return info


raw_env = UavParallelEnv

__getattr__ = renamed(__name__, globals(), {"InfoSearchParallelEnv": "UavParallelEnv"})


@signature_of(UavParallelEnv)
def parallel_env(
    scenario: ScenarioLike = "paper_heterogeneous", render_mode: str | None = None, **kwargs: Any
) -> UavParallelEnv:
    """The ParallelEnv (see [`UavParallelEnv`][uav_info_env.envs.parallel.UavParallelEnv] for the arguments: its own,
    the `EnvOptions` and scenario overrides go through ``kwargs``)."""
    return UavParallelEnv(scenario, render_mode, **kwargs)

"""Vector APIs over the Rust batch engine (``_core.BatchWorld``): N worlds of one scenario per
call, stepped in parallel with the GIL released, no Python loop over worlds or agents.

- [`UavBatchEnv`][uav_info_env.envs.vector.UavBatchEnv] — multi-agent: arrays shaped ``(N, agents, ...)``.
- [`UavVectorEnv`][uav_info_env.envs.vector.UavVectorEnv] — a Gymnasium ``VectorEnv`` with one learning UAV per world.
- ``uav_info_env.train.sb3.UavSb3VecEnv`` — stable-baselines3, one sub-env per (world, UAV).
- ``uav_info_env.policies.apf.BatchAPFPolicy`` — the APF planner for all worlds in one call (the
  default driver of [`UavVectorEnv`][uav_info_env.envs.vector.UavVectorEnv]'s other UAVs).

Seeding: world ``i``'s episode ``k`` (counted from the last seeded reset) is exactly
``World.reset(episode_seed(seed, k), env_index=i)``; ``episode_seed(seed, 0) == seed``. Results
therefore do not depend on N or on the thread count.

Rewards are ``step_rewards`` (the single env's). An agent that does not act in a step (it has
collided, or its world is being reset) gets reward 0 and ``active = False``.

Every vector env takes the options of ``parallel_env``
([`EnvOptions`][uav_info_env.envs.env_args.EnvOptions]: ``max_steps`` or its alias ``max_cycles``,
``action_kind``, ``dynamics``, ``observation``, ``render_mode``; scenario overrides), resolved as
for the single env. ``observation="dict"``
returns a dict of named views of the flat arrays (``(N, agents, k)`` per field).

The number of worlds is ``num_envs`` everywhere. With
``render_mode="rgb_array"``, ``render()`` draws every world's top-down frame (Gymnasium's
vector ``RecordVideo``, SB3's ``VecVideoRecorder``).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Literal, TypeAlias

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium.vector import AutoresetMode, VectorEnv

from .._core import BatchWorld, ParameterError, Scenario, as_actions, episode_seed, observation_layout
from ..agents import agent_name
from ..deprecation import renamed
from ..layout import Layout
from .env_args import EnvOptions, with_env_options

if TYPE_CHECKING:
    from .._core import _Numbers as Numbers  # the stubs' numeric array-like

__all__ = ["UavBatchEnv", "UavVectorEnv", "VectorStepResult", "episode_seed", "hold_still"]

#: What ``UavBatchEnv.step`` and ``UavVectorEnv.step`` return: observations (one float32 array, or
#: with ``observation="dict"`` a dict of named views of it), rewards (float64), terminated and
#: truncated (bool), and the info dict. The shapes are ``(N, agents, ...)`` for ``UavBatchEnv`` and
#: ``(N, ...)`` for ``UavVectorEnv`` (the learner's row of each world).
VectorStepResult: TypeAlias = tuple[
    npt.NDArray[np.float32] | dict[str, npt.NDArray[np.float32]],
    npt.NDArray[np.float64],
    npt.NDArray[np.bool_],
    npt.NDArray[np.bool_],
    dict[str, Any],
]

_AUTORESET_MODES = {"next_step": AutoresetMode.NEXT_STEP, "same_step": AutoresetMode.SAME_STEP}


def _action_space() -> gym.spaces.Box:
    return gym.spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)


def check_render_mode(render_mode: str | None) -> str | None:
    """``render_mode`` if a vector env can draw it (``None`` or ``"rgb_array"``), else `ParameterError`."""
    if render_mode not in (None, "rgb_array"):
        raise ParameterError(f"render_mode: the vector envs render None or 'rgb_array', got {render_mode!r}")
    return render_mode


class UavBatchEnv:
    """N worlds of one scenario stepped together; every array is ``(N, agents, ...)``.

    ``autoreset_mode``: ``"next_step"`` (Gymnasium 1.x's default: the step after an episode's
    end resets that world, ignoring its actions, and returns reward 0 with ``info["reset"]``
    set) or ``"same_step"`` (the ending step resets the world at once; its last observation is
    in ``info["final_observation"]`` for the worlds with ``info["reset"]``). ``threads=0`` uses
    every core. The `EnvOptions` (``max_steps``/``max_cycles``, ``action_kind``, ``dynamics``,
    ``observation``, ``render_mode``) and scenario overrides are as for ``parallel_env``;
    ``render_mode="rgb_array"``: ``render()`` returns every world's top-down frame.

    The returned arrays are buffers that the next call overwrites: copy what you keep.
    """

    @with_env_options
    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario = "paper_heterogeneous",
        num_envs: int = 8,
        *,
        seed: int = 0,
        autoreset_mode: Literal["next_step", "same_step"] = "next_step",
        threads: int = 0,
        episode_ends_with: int | None = None,
        **env_options: Any,
    ) -> None:
        #: The env's `EnvOptions` (what it was made with, beside the scenario).
        self.options = EnvOptions.from_kwargs(env_options, type(self))
        self.render_mode = check_render_mode(self.options.render_mode)
        self.scenario = self.options.resolve(scenario)
        self.observation_mode = self.options.observation
        self._frames: Any = None
        self.batch = BatchWorld(
            self.scenario,
            num_envs,
            seed=seed,
            autoreset_mode=autoreset_mode,
            threads=threads,
            episode_ends_with=episode_ends_with,
        )
        self.num_envs = num_envs
        self.num_agents = self.batch.num_agents
        self.agents = [agent_name(j) for j in range(self.num_agents)]
        self.autoreset_mode = autoreset_mode
        self.layout = Layout(observation_layout(self.scenario))
        self.single_observation_space = (
            self.layout.box() if self.observation_mode == "flat" else self.layout.dict_space()
        )
        self.single_action_space = _action_space()
        self.observation_layout = {f.name: f.slice for f in self.layout}
        self._truncated_agents = np.zeros((num_envs, self.num_agents), dtype=bool)

    def in_observation_mode(self, flat: npt.NDArray[np.float32]) -> Any:
        """``flat`` ``(..., size)`` observations in this env's observation mode."""
        return flat if self.observation_mode == "flat" else self.layout.split(flat)

    def reset(self, seed: int | None = None) -> tuple[Any, dict[str, Any]]:
        """Episode 0 of every world from ``seed`` (``None``: every world's next episode)."""
        observations = self.batch.reset(seed)
        return self.in_observation_mode(observations), self._info()

    def step(self, actions: Numbers) -> VectorStepResult:
        """``actions``: (N, agents, 4) in [-1, 1]. Returns observations (N, agents, size) float32,
        rewards (N, agents) float64, terminated and truncated (N, agents) bool (an agent is
        terminated once it has collided, spent its distance budget or its world terminated;
        truncated while it is flying at the step limit), and an info dict of (N, agents) / (N,) arrays: ``active`` (the agent
        acted: its reward and flags are its own), ``episode_over`` and ``reset`` per world, and
        ``final_observation`` (same_step only)."""
        observations, rewards, terminated, truncated = self.batch.step(actions)
        np.logical_and(truncated[:, None], self.batch.active, out=self._truncated_agents)
        return (
            self.in_observation_mode(observations),
            rewards,
            terminated,
            self._truncated_agents,
            self._info(),
        )

    def _info(self) -> dict[str, Any]:
        info: dict[str, Any] = {
            "active": self.batch.active,
            "episode_over": self.batch.episode_over,
            "reset": self.batch.reset_mask,
        }
        if self.autoreset_mode == "same_step":
            info["final_observation"] = self.in_observation_mode(self.batch.final_observations)
        return info

    def state(self) -> npt.NDArray[np.float32]:
        """(N, state_size) global states (``state_layout``), for centralised critics."""
        return self.batch.state()

    def render(self) -> list[np.ndarray] | None:
        """Every world's top-down frame (H x W x 3 uint8) with ``render_mode="rgb_array"``."""
        if self.render_mode is None:
            warnings.warn(
                "render(): the env was made with render_mode=None; pass render_mode='rgb_array'", stacklevel=2
            )
            return None
        if self._frames is None:
            from ..render.vector_frames import BatchFrames

            self._frames = BatchFrames(self.scenario)
        return self._frames(self.batch)

    def close(self) -> None:
        """Nothing to release (the worlds are freed with the object)."""


def hold_still(observations: npt.NDArray[np.float32]) -> npt.NDArray[np.float64]:
    """The default policy of the non-learning UAVs: zero actions (hover / stop)."""
    return np.zeros((*observations.shape[:-1], 4))


class _PlannedOthers:
    """The APF actions of the UAVs ``others`` (an object, not a closure, so that the env pickles).
    Plans every UAV (the learner's plan is discarded): one call for all worlds."""

    def __init__(self, planners: Any, others: npt.NDArray[np.intp]) -> None:
        self.planners, self.others = planners, others

    def __call__(self, _observations: npt.NDArray[np.float32]) -> npt.NDArray[np.float64]:
        return self.planners.actions()[:, self.others]


class UavVectorEnv(VectorEnv):
    """Gymnasium ``VectorEnv``: N worlds, each with one learning UAV (``learner``, default
    ``uav_0``); the other UAVs are driven by ``other_actions``: ``"apf"`` (the default, as in the
    single-agent ``InfoSearch-v0``: the paper's APF planner for every world in one Rust call,
    [`BatchAPFPolicy`][uav_info_env.policies.apf.BatchAPFPolicy]), ``"hold_still"`` ([`hold_still`][uav_info_env.envs.vector.hold_still],
    zeros), or a callable mapping their observations (N, r-1, size) to actions (N, r-1, 4) in
    one call (flat observations, whatever ``observation``). The learner's episode is its life:
    its collision ends the world's episode (auto-reset per ``autoreset_mode``, ``"next_step"``
    by default or ``"same_step"``). Further keyword arguments (the `EnvOptions`, scenario
    overrides) are ``UavBatchEnv``'s.
    ``render_mode="rgb_array"``: ``render()`` returns a tuple of every world's frame.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array"]}

    @with_env_options
    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario = "paper_single",
        num_envs: int = 8,
        *,
        seed: int = 0,
        learner: int = 0,
        other_actions: str | Callable[[npt.NDArray[np.float32]], npt.ArrayLike] = "apf",
        autoreset_mode: Literal["next_step", "same_step"] = "next_step",
        threads: int = 0,
        **env_options: Any,
    ) -> None:
        EnvOptions.from_kwargs(env_options, type(self))  # a stray keyword is named as this env's
        self.env = UavBatchEnv(
            scenario,
            num_envs,
            seed=seed,
            autoreset_mode=autoreset_mode,
            threads=threads,
            episode_ends_with=learner,
            **env_options,
        )
        self.render_mode = self.env.render_mode
        self.learner = learner
        r = self.env.num_agents
        self._others = np.array([j for j in range(r) if j != learner], dtype=np.intp)
        self.other_actions = self._other_actions(other_actions)
        self.num_envs = num_envs
        self.metadata = {
            **self.metadata,
            "autoreset_mode": _AUTORESET_MODES[autoreset_mode],
            "render_fps": max(1, round(1.0 / self.env.scenario.decision_period)),
        }
        self.single_observation_space = self.env.single_observation_space
        self.single_action_space = self.env.single_action_space
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self._actions = np.zeros((num_envs, r, 4))

    def _other_actions(
        self, spec: str | Callable[[npt.NDArray[np.float32]], npt.ArrayLike]
    ) -> Callable[[npt.NDArray[np.float32]], npt.ArrayLike]:
        if callable(spec):
            return spec
        if spec == "hold_still":
            return hold_still
        if spec == "apf":
            from ..policies.apf import BatchAPFPolicy

            return _PlannedOthers(BatchAPFPolicy(self.env), self._others)
        from .._core import ParameterError

        raise ParameterError(f"other_actions: expected 'apf', 'hold_still' or a callable, got {spec!r}")

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        if isinstance(seed, list):
            seed = seed[0]  # world i runs on stream i of this seed: one seed seeds them all
        _, info = self.env.reset(seed)
        self._last_observations = self.env.batch.observations
        return self._learner_observations(self._last_observations), self._learner_info(info)

    def step(self, actions: Numbers) -> VectorStepResult:
        self._actions[:, self.learner] = as_actions(actions, [self._actions.shape[0], 4], "actions")
        if len(self._others):
            # The learner's actions are checked before the teammates plan (a planner that has
            # planned has moved on): a refused step changes nothing.
            self._actions[:, self._others] = 0.0
            self.env.batch.check_actions(self._actions)
            self._actions[:, self._others] = self.other_actions(self._last_observations[:, self._others])
        _, rewards, terminated, truncated, info = self.env.step(self._actions)
        self._last_observations = self.env.batch.observations
        j = self.learner
        return (
            self._learner_observations(self._last_observations),
            rewards[:, j].copy(),
            terminated[:, j].copy(),
            self.env.batch.truncated.copy(),
            self._learner_info(info),
        )

    def _learner_observations(self, flat: npt.NDArray[np.float32]) -> Any:
        return self.env.in_observation_mode(flat[:, self.learner].copy())

    def _learner_info(self, info: dict[str, Any]) -> dict[str, Any]:
        out = {"reset": info["reset"].copy()}
        if "final_observation" in info:
            out["final_obs"] = self._learner_observations(self.env.batch.final_observations)
            out["_final_obs"] = info["reset"].copy()
        return out

    def render(self) -> tuple[Any, ...] | None:
        frames = self.env.render()
        return None if frames is None else tuple(frames)

    def close_extras(self, **kwargs: Any) -> None:
        # Also called (by VectorEnv.__del__) on an object whose constructor raised before the
        # batch env existed: nothing to close then.
        env = self.__dict__.get("env")
        if env is not None:
            env.close()


__getattr__ = renamed(__name__, globals(), {"BatchEnv": "UavBatchEnv"})

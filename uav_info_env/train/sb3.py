"""stable-baselines3 ``VecEnv`` over the Rust batch engine: every (world, UAV) pair is one
sub-environment, so one policy drives every UAV (parameter sharing). Needs the ``train`` extra
(``pip install uav_info_env[train]``).

Sub-env ``i * r + j`` is UAV ``uav_j`` of world ``i``. Keyword arguments past ``state_counts``
(the ``EnvOptions``: ``max_steps``/``max_cycles``, ``action_kind``, ``dynamics``, ``observation``,
``render_mode``; scenario overrides) are those of ``parallel_env``; ``observation="dict"`` gives dict observations (SB3's
``MultiInputPolicy``). The worlds auto-reset in ``same_step``
mode, as SB3 expects (the ending observation is ``infos[k]["terminal_observation"]``).

Collided UAVs are masked out: a UAV's sub-env reports ``done=True`` once, at the step it
collides (or its world's episode ends), with its real last observation as terminal observation
and ``"TimeLimit.truncated"`` when the step limit (not a termination) ended it. Until its world
auto-resets, it then plays a *dead* episode of zero observations and zero rewards, which ends
with ``done=True`` (a termination, so its value target is 0) when the world resets and the UAV
flies again. Only real episodes produce ``infos[k]["episode"] = {"r", "l", "t"}`` (SB3's
``ep_rew_mean``/``ep_len_mean``); do not wrap this env in ``VecMonitor``, which would also count
the dead ones.

With ``critic_state=True`` (centralised critics, ``uav_info_env.train.nets.CentralisedCriticPolicy``)
every observation is ``Dict(obs=<the agent's observation>, state=<its world's global state>)``,
the state as entity slots with masks (``entity_layout.state_entity_layout``; ``state_counts`` pads them to
a common size across scenarios). A terminal observation's state is the world's state before its
last step when the world auto-reset in that step (the engine keeps no final state): one decision
period stale, used only to bootstrap the value of time-limit truncations.

[`LivePPO`][uav_info_env.train.sb3.LivePPO] is SB3's PPO without the dead episodes: their samples are left out of every
minibatch (so of the loss and of advantage normalisation) and of ``num_timesteps``.

[`PPOPolicy`][uav_info_env.train.sb3.PPOPolicy] plays a trained SB3 PPO checkpoint in a ParallelEnv, with the interface of the
reference policies (``uav_info_env.APFPolicy``), so the leaderboard ranks it alongside them.
[`target_slots_fitting`][uav_info_env.train.sb3.target_slots_fitting] finds the ``observation.target_slots`` with which a scenario's
observations take a checkpoint's shape, so one checkpoint plays scenarios of other target counts.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import DictRolloutBuffer, RolloutBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import tile_images

from .._core import ParameterError, Scenario, as_actions
from ..envs.env_args import EnvOptions, with_env_options
from ..envs.vector import UavBatchEnv
from .checkpoint_env import IncompatibleCheckpointError, model_env_options, target_slots_fitting
from .entity_layout import EntityLayout, state_entity_layout
from .nets import CentralisedCriticPolicy, EntityExtractor, policy_for_layout

__all__ = [
    "IncompatibleCheckpointError", "LivePPO", "PPOPolicy", "UpdateThreads", "UavSb3VecEnv", "live_rows",
    "target_slots_fitting",
]  # fmt: skip


class OneObjectVecEnv(VecEnv):
    """SB3's per-sub-env attribute and method access for a VecEnv whose sub-envs are one object
    (a batch): every sub-env answers with that object's attribute."""

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any) -> list[Any]:
        method = getattr(self, method_name)
        return [method(*args, **kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: Any = None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices: Any) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return list(indices)


class UavSb3VecEnv(OneObjectVecEnv):
    """``num_envs`` worlds of ``scenario`` as ``num_envs * num_agents`` SB3 sub-envs: SB3's
    ``self.num_envs`` counts the sub-envs, ``self.num_worlds`` the worlds. ``render_mode="rgb_array"``:
    ``render()`` tiles every world's top-down frame (SB3's ``VecVideoRecorder``)."""

    render_mode: str | None = None

    @with_env_options
    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario = "paper_heterogeneous",
        num_envs: int = 8,
        *,
        seed: int = 0,
        threads: int = 0,
        critic_state: bool = False,
        state_counts: dict[str, int] | None = None,
        **env_options: Any,
    ) -> None:
        EnvOptions.from_kwargs(env_options, type(self))  # a stray keyword is named as this env's
        num_worlds = num_envs
        self.env = UavBatchEnv(
            scenario, num_worlds, seed=seed, autoreset_mode="same_step", threads=threads, **env_options
        )
        self.render_mode = self.env.render_mode
        self.num_worlds = num_worlds
        self.num_agents = self.env.num_agents
        n = num_worlds * self.num_agents
        self._seed = seed
        self._size = self.env.layout.size
        self._actions = np.zeros((num_worlds, self.num_agents, 4))
        self._observations = np.zeros((n, self._size), dtype=np.float32)
        self._returns = np.zeros(n)
        self._lengths = np.zeros(n, dtype=np.int64)
        self._infos: list[dict[str, Any]] = [{} for _ in range(n)]
        self._dirty: npt.NDArray[np.intp] = np.zeros(0, dtype=np.intp)
        self._start = time.time()
        observation_space: gym.Space = self.env.single_observation_space
        self._state: _CriticState | None = None
        if critic_state:
            if self.env.observation_mode != "flat":
                # SB3 has no nested Dict spaces: the critic's {"obs", "state"} needs flat "obs".
                raise ParameterError("observation: critic_state=True needs the flat observation mode")
            self._state = _CriticState(self.env, state_counts)
            self.state_layout = self._state.layout
            observation_space = gym.spaces.Dict({"obs": observation_space, "state": self._state.space})
        super().__init__(n, observation_space, self.env.single_action_space)
        fps: Any = max(1, round(1.0 / self.env.scenario.decision_period))
        self.metadata["render_fps"] = fps

    # ----- VecEnv -----

    def reset(self) -> npt.NDArray[np.float32]:
        seed = self._seeds[0] if self._seeds[0] is not None else None
        self.env.reset(seed)
        self._seeds = [None] * self.num_envs
        self._returns[:] = 0.0
        self._lengths[:] = 0
        self._observations[:] = self.env.batch.observations.reshape(self.num_envs, self._size)
        if self._state is not None:
            self._state.update(np.ones(self.num_envs, dtype=bool))
        return self._observation()

    def _observation(self) -> Any:
        observations = self.env.in_observation_mode(self._observations.copy())
        if self._state is None:
            return observations
        return {"obs": observations, "state": self._state.per_agent.copy()}

    def step_async(self, actions: npt.NDArray[Any]) -> None:
        # The package's one action policy (bool, complex, object, str refused); SB3 may pass
        # the actions flat, so they are reshaped first when the sizes agree.
        value = np.asarray(actions)
        if value.size == self._actions.size:
            value = value.reshape(self._actions.shape)
        self._actions[:] = as_actions(value, list(self._actions.shape), "actions")

    def step_wait(
        self,
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32], npt.NDArray[np.bool_], list[dict[str, Any]]]:
        _, rewards, terminated, truncated, info = self.env.step(self._actions)
        observations = self.env.batch.observations
        active, reset = info["active"], info["reset"][:, None]
        # `truncated` (per agent) is already restricted to active agents.
        done_now = active & (terminated | truncated)
        dead_episode_over = reset & ~active
        flying = reset | ~terminated
        n, size = self.num_envs, self._size

        flat_rewards = rewards.reshape(n).astype(np.float32)
        self._returns += flat_rewards
        self._lengths += active.reshape(n)
        np.multiply(observations.reshape(n, size), flying.reshape(n, 1), out=self._observations)
        if self._state is not None:
            self._state.update(flying.reshape(n))

        for k in self._dirty:
            self._infos[k].clear()
        done = (done_now | dead_episode_over).reshape(n)
        self._dirty = np.flatnonzero(done)
        if len(self._dirty):
            self._fill_done_infos(observations, self.env.batch.final_observations, done_now, truncated, terminated)
        return self._observation(), flat_rewards, done, self._infos

    def _fill_done_infos(
        self,
        observations: npt.NDArray[np.float32],
        final_observations: npt.NDArray[np.float32],
        done_now: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
        terminated: npt.NDArray[np.bool_],
    ) -> None:
        """Infos of the sub-envs whose episode ended (a short loop over those only)."""
        r = self.num_agents
        reset = self.env.batch.reset_mask
        elapsed = round(time.time() - self._start, 6)
        for k in self._dirty:
            i, j = divmod(int(k), r)
            info = self._infos[k]
            if done_now[i, j]:
                source = final_observations if reset[i] else observations
                info["terminal_observation"] = self.env.in_observation_mode(source[i, j].copy())
                if self._state is not None:
                    state = self._state.previous[i] if reset[i] else self._state.padded[i]
                    info["terminal_observation"] = {"obs": info["terminal_observation"], "state": state.copy()}
                info["TimeLimit.truncated"] = bool(truncated[i, j] and not terminated[i, j])
                info["episode"] = {
                    "r": float(self._returns[k]),
                    "l": int(self._lengths[k]),
                    "t": elapsed,
                }
            else:
                info["terminal_observation"] = self.env.in_observation_mode(np.zeros(self._size, dtype=np.float32))
                if self._state is not None:
                    zeros = np.zeros(self._state.space.shape, dtype=np.float32)
                    info["terminal_observation"] = {"obs": info["terminal_observation"], "state": zeros}
                info["TimeLimit.truncated"] = False
            self._returns[k] = 0.0
            self._lengths[k] = 0

    def get_images(self) -> Sequence[npt.NDArray[np.uint8] | None]:
        """One frame per sub-env: its world's (the agents of a world share it)."""
        frames = self.env.render()
        if frames is None:
            return [None] * self.num_envs
        return [frame for frame in frames for _ in range(self.num_agents)]

    def render(self, mode: str | None = None) -> npt.NDArray[np.uint8] | None:
        """Every world's frame, tiled (SB3's ``tile_images``); ``None`` unless
        ``render_mode="rgb_array"``."""
        frames = self.env.render() if mode in (None, "rgb_array") and self.render_mode == "rgb_array" else None
        return super().render(mode) if frames is None else tile_images(frames)

    def close(self) -> None:
        self.env.close()

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seeds the next reset: one seed for all, world i on its own stream (not seed + i)."""
        if seed is None:
            seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
        self._seeds = [seed] * self.num_envs
        return self._seeds


class _CriticState:
    """Every world's ``state()`` as the critic's entity slots (entity blocks + mask), repeated per
    agent; ``previous`` keeps the worlds' states before the last step."""

    def __init__(self, env: UavBatchEnv, counts: dict[str, int] | None) -> None:
        scenario = env.scenario.to_dict()
        own = {"uavs": len(scenario["uavs"]), "targets": len(scenario["targets"]),
               "obstacles": len(scenario.get("obstacles", []))}  # fmt: skip
        counts = own if counts is None else counts
        for kind, count in own.items():
            if counts.get(kind, 0) < count:
                raise ParameterError(f"state_counts[{kind!r}]: {counts.get(kind)} slots for {count} entities")
        self.env = env
        self.layout = state_entity_layout(counts)
        self.space = gym.spaces.Box(-1.0, 1.0, shape=(self.layout.size,), dtype=np.float32)
        self.padded = np.zeros((env.num_envs, self.layout.size), dtype=np.float32)
        self.previous = self.padded.copy()
        # (engine state slice, padded view of the same entities' values) per kind.
        self._copies = []
        source = 0
        for entity in self.layout.kinds:
            count, width = own[entity.name], entity.width - 1
            view = self.padded[:, entity.offset : entity.offset + count * entity.width].reshape(-1, count, entity.width)
            view[..., -1] = 1.0  # present; padding slots keep mask 0
            self._copies.append((slice(source, source + count * width), view[..., :-1], count, width))
            source += count * width
        self.per_agent = np.zeros((env.num_envs * env.num_agents, self.layout.size), dtype=np.float32)

    def update(self, flying: npt.NDArray[np.bool_]) -> None:
        """Read the worlds' states; a sub-env not ``flying`` (a dead UAV) gets zeros."""
        self.previous[:] = self.padded
        state = self.env.state()
        for source, view, count, width in self._copies:
            view[:] = state[:, source].reshape(-1, count, width)
        np.multiply(np.repeat(self.padded, self.env.num_agents, axis=0), flying[:, None], out=self.per_agent)


def live_rows(observations: Any) -> npt.NDArray[np.bool_]:
    """Which rows of a batch of observations (a flat array, or a dict of them) are a flying
    UAV's: `UavSb3VecEnv` gives a dead UAV all-zero observations, and a flying UAV's never
    is (its ``own.alive`` value is 1)."""
    if isinstance(observations, dict):  # every part of a dead UAV's observation is zero
        parts = [np.asarray(v) for v in observations.values()]
        flat = np.concatenate([v.reshape(v.shape[0], -1) for v in parts], axis=1)
    else:
        values = np.asarray(observations)
        flat = values.reshape(values.shape[0], -1)
    return np.asarray(flat.any(axis=1), dtype=np.bool_)


class _LiveSamples:
    """A rollout buffer that records which samples are a flying UAV's and yields only those."""

    live: npt.NDArray[np.bool_]
    # What the mixin uses of SB3's buffers (declared for the type checker).
    buffer_size: int
    n_envs: int
    pos: int
    generator_ready: bool
    observations: Any
    swap_and_flatten: Any
    _get_samples: Any

    def reset(self) -> None:
        super().reset()  # type: ignore[misc]
        self.live = np.zeros((self.buffer_size, self.n_envs), dtype=np.bool_)

    def add(self, obs: Any, *args: Any, **kwargs: Any) -> None:
        self.live[self.pos] = live_rows(obs)
        super().add(obs, *args, **kwargs)  # type: ignore[misc]

    def get(self, batch_size: int | None = None) -> Any:
        """SB3's shuffled minibatches of ``batch_size`` (None: all), over the live samples only."""
        if not self.generator_ready:
            flatten = self.swap_and_flatten
            if isinstance(self.observations, dict):
                self.observations = {k: flatten(v) for k, v in self.observations.items()}
            else:
                self.observations = flatten(self.observations)
            for name in ("actions", "values", "log_probs", "advantages", "returns"):
                setattr(self, name, flatten(getattr(self, name)))
            self.generator_ready = True
        # The same (env-major) order as the flattened tensors.
        live = np.flatnonzero(self.live.swapaxes(0, 1).reshape(-1))
        indices = live[np.random.permutation(len(live))]
        size = len(indices) if batch_size is None else batch_size
        for start in range(0, len(indices), size):
            yield self._get_samples(indices[start : start + size])


class LiveRolloutBuffer(_LiveSamples, RolloutBuffer):
    """SB3's ``RolloutBuffer`` whose minibatches hold only flying UAVs' samples."""


class LiveDictRolloutBuffer(_LiveSamples, DictRolloutBuffer):
    """SB3's ``DictRolloutBuffer`` whose minibatches hold only flying UAVs' samples."""


class LivePPO(PPO):
    """SB3's PPO on `UavSb3VecEnv`-style envs, leaving out the dead episodes' samples (the
    all-zero observations of a collided UAV until its world resets): they are in no minibatch,
    so they shape neither the loss nor the per-minibatch advantage normalisation, and they do
    not count in ``num_timesteps`` (agent-steps are flying UAVs' steps). GAE runs over the whole
    rollout as in PPO: a UAV's real episode ends (``done``) at its collision, so no value crosses
    into its dead episode. Within a step, callbacks see ``num_timesteps`` before that step's dead
    samples are taken off. Loads and saves as PPO does (``PPO.load`` reads its checkpoints)."""

    def _setup_model(self) -> None:
        # Also on load: a checkpoint saved by SB3's PPO gets the live buffer too.
        dict_space = isinstance(self.observation_space, gym.spaces.Dict)
        self.rollout_buffer_class = LiveDictRolloutBuffer if dict_space else LiveRolloutBuffer
        super()._setup_model()

    def _update_info_buffer(self, infos: list[dict[str, Any]], dones: Any = None) -> None:
        # Called once per rollout step, after num_timesteps += num_envs and before the acted-on
        # observations (still self._last_obs) are replaced.
        super()._update_info_buffer(infos, dones)
        if self._last_obs is not None:
            self.num_timesteps -= int((~live_rows(self._last_obs)).sum())


class UpdateThreads(BaseCallback):
    """An SB3 callback that gives torch ``threads`` threads for each update (``PPO.train``) and
    ``rollout_threads`` while the rollout is collected: on a small machine the rollout's small
    forward passes run best on one thread, beside the env, and the update's large ones on all."""

    def __init__(self, threads: int, rollout_threads: int = 1) -> None:
        super().__init__()
        self.threads, self.rollout_threads = threads, rollout_threads

    def _on_training_start(self) -> None:
        torch.set_num_threads(self.rollout_threads)

    def _on_rollout_end(self) -> None:  # the update follows
        torch.set_num_threads(self.threads)

    def _on_rollout_start(self) -> None:  # the update is over
        torch.set_num_threads(self.rollout_threads)

    def _on_training_end(self) -> None:
        torch.set_num_threads(self.rollout_threads)

    def _on_step(self) -> bool:
        return True


def uses_entity_encoder(model: PPO) -> bool:
    """Whether ``model``'s policy encodes entity slots (plays any layout natively)."""
    kwargs = model.policy_kwargs
    return model.policy_class is CentralisedCriticPolicy or kwargs.get("features_extractor_class") is EntityExtractor


class PPOPolicy:
    """A saved SB3 PPO model (``PPO.save`` / ``baselines/ppo.py``) acting, deterministically, for
    every live agent of a ParallelEnv: one batched ``predict`` over the live agents' observations
    per step, as the shared policy was trained (parameter sharing). ``checkpoint`` is the
    ``.zip`` path (loaded on the CPU) or a live ``PPO`` model (evaluation during training).

    A checkpoint with the entity encoder (``uav_info_env.train.nets``) plays the env's own observation
    layout, whatever its slot counts; a centralised-critic one acts from the agent's observation
    alone (its critic, and so the state, is not used to act). Any other checkpoint needs the
    env's observations to have its training shape (else [`IncompatibleCheckpointError`][uav_info_env.train.checkpoint_env.IncompatibleCheckpointError])."""

    def __init__(self, env: Any, checkpoint: str | os.PathLike[str] | PPO) -> None:
        self.env = env
        if isinstance(checkpoint, PPO):
            self.model = checkpoint
        else:
            self.model = PPO.load(os.fspath(checkpoint), device="cpu")
        options = model_env_options(self.model)
        if options is not None and (reason := options.mismatch(env.scenario)) is not None:
            raise IncompatibleCheckpointError(f"checkpoint: {reason} (build the env with its EnvOptions.apply)")
        self._state_shape: tuple[int, ...] | None = None
        if isinstance(self.model.observation_space, gym.spaces.Dict):
            self._state_shape = self.model.observation_space["state"].shape
        if uses_entity_encoder(self.model):
            self.policy = policy_for_layout(self.model, EntityLayout.of_observation(env.scenario))
            return
        self.policy = self.model.policy
        self.policy.set_training_mode(False)
        expected = self.model.observation_space.shape
        actual = env.observation_space(env.possible_agents[0]).shape
        if expected != actual:
            raise IncompatibleCheckpointError(
                f"checkpoint: the model was trained on observations of shape "
                f"{expected}, this env's are {actual} (a scenario with other UAV/target counts?)"
            )

    def reset(self, seed: int | None = None) -> None:
        """Nothing to reset: the policy is memoryless (``seed`` is accepted for the interface)."""

    def __call__(self, observations: dict[str, npt.NDArray[np.float32]]) -> dict[str, npt.NDArray[np.float32]]:
        agents = [a for a in self.env.agents if a in observations]
        if not agents:
            return {}
        return dict(zip(agents, self.act(np.stack([observations[a] for a in agents]))))

    def act(self, observations: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
        """Deterministic actions ``(B, 4)`` in [-1, 1] for a stack of ``B`` agents' flat
        observations of this env's layout (one forward pass; the rows may come from several
        envs of the same scenario)."""
        batch: Any = observations
        if self._state_shape is not None:
            # Decentralised execution: the actor reads only "obs"; the state slot is a placeholder.
            state = np.zeros((len(observations), *self._state_shape), dtype=np.float32)
            batch = {"obs": observations, "state": state}
        # SB3's predict without its per-call train/eval mode switch (the policy stays in eval
        # mode): the same numbers, less time per call (the switch walks every module).
        tensors, _ = self.policy.obs_to_tensor(batch)
        with torch.no_grad():
            actions = self.policy._predict(tensors, deterministic=True)
        return np.clip(actions.numpy().reshape(-1, 4), -1.0, 1.0).astype(np.float32)

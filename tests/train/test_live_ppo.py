"""LivePPO: dead UAVs' samples are in no minibatch (so not in the loss) and not in the agent-step
count, checked against the batch engine's own flying flags."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402
from vector_cases import crash_scenario  # noqa: E402

from uav_info_env.train.sb3 import LivePPO, UavSb3VecEnv  # noqa: E402


class DivingEnv(UavSb3VecEnv):
    """uav_0 of every world dives (whatever the policy asks): it crashes within a few steps and
    plays a dead episode until its world resets. Counts the flying sub-envs that acted, from the
    batch engine's flags (not from the observations)."""

    def __init__(self) -> None:
        super().__init__(crash_scenario(), 4, seed=3)
        self.flying_steps = 0

    def step_async(self, actions):
        super().step_async(actions)
        self._actions[:, 0, 2] = -1.0

    def step_wait(self):
        # `active`: the agent acted in this step (it was flying and its world was not resetting).
        result = super().step_wait()
        self.flying_steps += int(self.env.batch.active.sum())
        return result


def model(env, cls=LivePPO) -> PPO:
    return cls("MlpPolicy", env, n_steps=16, batch_size=32, n_epochs=2, seed=0, device="cpu")


def test_dead_samples_do_not_count_as_agent_steps() -> None:
    env = DivingEnv()
    ppo = model(env)
    ppo.learn(16 * env.num_envs)
    buffer = ppo.rollout_buffer
    assert buffer.live.sum() < buffer.live.size  # the run had dead samples
    assert ppo.num_timesteps == env.flying_steps


def test_minibatches_hold_only_live_samples() -> None:
    env = DivingEnv()
    ppo = model(env)
    _, callback = ppo._setup_learn(16 * env.num_envs, None)
    ppo.collect_rollouts(ppo.env, callback, ppo.rollout_buffer, n_rollout_steps=ppo.n_steps)
    live = ppo.rollout_buffer.live.copy()
    observations = ppo.rollout_buffer.observations.copy()
    batches = list(ppo.rollout_buffer.get(32))
    yielded = torch.cat([b.observations for b in batches]).numpy()
    assert len(yielded) == live.sum() < live.size
    # Exactly the live rows (a multiset comparison, order aside), and no all-zero one.
    expected = observations[live]
    np.testing.assert_array_equal(np.unique(yielded, axis=0), np.unique(expected, axis=0))
    assert yielded.any(axis=1).all()


def test_dead_samples_do_not_change_the_update() -> None:
    """Two updates from the same parameters on rollouts that differ only in the dead samples'
    advantages and returns give the same parameters."""
    env = DivingEnv()
    ppo = model(env)
    _, callback = ppo._setup_learn(16 * env.num_envs, None)
    ppo.collect_rollouts(ppo.env, callback, ppo.rollout_buffer, n_rollout_steps=ppo.n_steps)
    state = copy.deepcopy(ppo.policy.state_dict())
    optimiser = copy.deepcopy(ppo.policy.optimizer.state_dict())
    buffer = copy.deepcopy(ppo.rollout_buffer)

    def update(rollout) -> list[torch.Tensor]:
        ppo.policy.load_state_dict(state)
        ppo.policy.optimizer.load_state_dict(optimiser)
        ppo.rollout_buffer = copy.deepcopy(rollout)
        np.random.seed(0)
        torch.manual_seed(0)
        ppo.train()
        return [p.detach().clone() for p in ppo.policy.parameters()]

    first = update(buffer)
    dead = ~buffer.live
    assert dead.any()
    buffer.advantages[dead] = 1e3
    buffer.returns[dead] = -1e3
    second = update(buffer)
    for a, b in zip(first, second):
        torch.testing.assert_close(a, b, rtol=0, atol=0)


def test_a_live_ppo_checkpoint_loads_as_ppo(tmp_path) -> None:
    env = DivingEnv()
    ppo = model(env)
    ppo.learn(16 * env.num_envs)
    ppo.save(tmp_path / "live.zip")
    loaded = PPO.load(tmp_path / "live.zip", device="cpu")
    obs = env.reset()
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], ppo.predict(obs, deterministic=True)[0])


def test_update_threads_apply_during_updates_only() -> None:
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList

    from uav_info_env.train.sb3 import UpdateThreads

    env = DivingEnv()
    ppo = model(env)
    seen: list[tuple[str, int]] = []
    train = ppo.train

    def recording_train() -> None:
        seen.append(("update", torch.get_num_threads()))
        train()

    ppo.train = recording_train

    class Probe(BaseCallback):
        def _on_step(self) -> bool:
            seen.append(("rollout", torch.get_num_threads()))
            return True

    before = torch.get_num_threads()
    try:
        ppo.learn(2 * 16 * env.num_envs, callback=CallbackList([UpdateThreads(2, 1), Probe()]))
    finally:
        torch.set_num_threads(before)
    assert {t for kind, t in seen if kind == "update"} == {2}
    assert {t for kind, t in seen if kind == "rollout"} == {1}
    assert sum(kind == "update" for kind, _ in seen) >= 2  # more when dead samples do not count

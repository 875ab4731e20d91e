"""The SB3 VecEnv: SB3's VecEnv contract, dead-UAV masking against the batch's own flags, and a
short PPO run that saves, loads and predicts."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402
from vector_cases import crash_scenario, scripted_actions  # noqa: E402

from uav_info_env.train.sb3 import UavSb3VecEnv  # noqa: E402


def test_spaces_shapes_and_dead_uav_masking() -> None:
    env = UavSb3VecEnv(crash_scenario(), 4, seed=3)
    r = env.num_agents
    assert env.num_envs == 4 * r
    obs = env.reset()
    assert obs.shape == (env.num_envs, *env.observation_space.shape)
    assert all(env.observation_space.contains(row) for row in obs)
    dead = np.zeros(env.num_envs, bool)
    real_done = dead_done = 0
    for step in range(24):
        actions = scripted_actions(step, 4, r).reshape(env.num_envs, 4).astype(np.float32)
        obs, rewards, dones, infos = env.step(actions)
        assert rewards.dtype == np.float32 and dones.dtype == bool and len(infos) == env.num_envs
        # A UAV that was dead before this step and whose world did not reset plays a dead
        # episode: zero observation and reward, and it is not done again.
        reset_worlds = np.repeat(env.env.batch.reset_mask, r)
        zombie = dead & ~reset_worlds
        assert np.all(obs[zombie] == 0) and np.all(rewards[zombie] == 0) and not dones[zombie].any()
        for k in np.flatnonzero(dones):
            assert infos[k]["terminal_observation"].shape == env.observation_space.shape
            if dead[k]:
                dead_done += 1
                assert "episode" not in infos[k]
            else:
                real_done += 1
                assert infos[k]["episode"]["l"] >= 1
        alive_now = ~env.env.batch.terminated.reshape(-1) | reset_worlds
        dead = ~alive_now
    assert real_done > 0 and dead_done > 0


def test_seeding_makes_runs_reproducible() -> None:
    def run() -> np.ndarray:
        env = UavSb3VecEnv(crash_scenario(), 3)
        env.seed(42)
        frames = [env.reset()]
        for step in range(5):
            actions = scripted_actions(step, 3, env.num_agents).reshape(env.num_envs, 4)
            frames.append(env.step(actions)[0])
        return np.stack(frames)

    np.testing.assert_array_equal(run(), run())


def test_ppo_learns_saves_loads_and_predicts(tmp_path) -> None:
    env = UavSb3VecEnv(crash_scenario(), 8, seed=0)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=256, n_epochs=2, seed=0, device="cpu")
    model.learn(2048)
    path = tmp_path / "ppo_uav"
    model.save(path)
    loaded = PPO.load(path, env=env, device="cpu")
    obs = env.reset()
    a1, _ = model.predict(obs, deterministic=True)
    a2, _ = loaded.predict(obs, deterministic=True)
    assert a1.shape == (env.num_envs, 4)
    np.testing.assert_array_equal(a1, a2)
    env.step(a2)

"""SuperSuit, PettingZoo's canonical SB3 route, on the env's defaults: ``pettingzoo_env_to_vec_env_v1``
+ ``concat_vec_envs_v1`` in process (``num_cpus=0``) and in 2 worker processes (``num_cpus=2``,
the env pickled into them), without ``black_death_v3``: the default ``dead_uavs="stay"`` keeps a
collided UAV in the agent set. Each copy is checked step by step against a ParallelEnv copy
seeded as SuperSuit seeds it (``seed + i``) and stepped with the same actions, through UAV
deaths and the auto-resets at the step limit; then SB3 PPO trains across deaths and step limits,
seeded by ``PPO(seed=...)`` with the one-line fix of the docs."""

from __future__ import annotations

import numpy as np
import pytest

ss = pytest.importorskip("supersuit")
pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import VecEnvWrapper  # noqa: E402
from vector_cases import crash_scenario  # noqa: E402

import uav_info_env as uie  # noqa: E402

SEED, COPIES = 2, 2
LIMIT = 8  # crash_scenario's step limit; its uav_0 flies 0.4 m above the ground
DIVE = np.array([0.0, 0.0, -1.0, 0.0], dtype=np.float32)


def supersuit_vec_env(num_cpus: int, base_class: str, **kwargs):
    markov = ss.pettingzoo_env_to_vec_env_v1(uie.parallel_env(crash_scenario(), **kwargs))
    return ss.concat_vec_envs_v1(markov, COPIES, num_cpus=num_cpus, base_class=base_class)


def actions_at(step: int, agents: int) -> np.ndarray:
    actions = np.random.default_rng(step).uniform(-1, 1, (COPIES * agents, 4)).astype(np.float32)
    actions[:, 2] = np.abs(actions[:, 2])  # the others climb or hold ...
    actions[0] = DIVE  # ... and copy 0's uav_0 dives into the ground
    return actions


@pytest.mark.slow
@pytest.mark.parametrize("num_cpus", [0, 2])
def test_concat_vec_env_steps_copies_of_the_parallel_env_through_deaths(num_cpus: int) -> None:
    vec = supersuit_vec_env(num_cpus, "gymnasium")
    references = [uie.parallel_env(crash_scenario()) for _ in range(COPIES)]
    agents = references[0].possible_agents
    r = len(agents)
    observations, _ = vec.reset(seed=SEED)
    expected = [ref.reset(seed=SEED + i)[0] for i, ref in enumerate(references)]
    deaths = resets = 0
    for step in range(2 * LIMIT + 3):
        for i, ref_obs in enumerate(expected):
            for j, agent in enumerate(agents):
                np.testing.assert_array_equal(observations[i * r + j], ref_obs[agent], f"step {step}")
        actions = actions_at(step, r)
        observations, rewards, terminations, truncations, infos = vec.step(actions)
        for i, ref in enumerate(references):
            ref_obs, ref_rewards, ref_terms, ref_truncs, ref_infos = ref.step(
                {a: actions[i * r + j] for j, a in enumerate(agents)}
            )
            for j, agent in enumerate(agents):
                assert rewards[i * r + j] == np.float32(ref_rewards[agent])
                assert infos[i * r + j]["collided"] == ref_infos[agent]["collided"]
                deaths += ref_infos[agent]["collided"]
            if all(ref_terms[a] or ref_truncs[a] for a in agents):
                ref_obs, _ = ref.reset()
                resets += 1
            expected[i] = ref_obs
    vec.close()
    assert resets >= COPIES and deaths >= 2  # copy 0's uav_0 died in each of its episodes


class DiveFirst(VecEnvWrapper):
    """Sub-env 0 (copy 0's uav_0) dives whatever the policy says; records what it observed."""

    def __init__(self, venv) -> None:
        super().__init__(venv)
        self.deaths = self.episode_ends = self.dead_steps = 0
        self._dead = False

    def reset(self):
        self._dead = False
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.array(actions, copy=True)
        actions[0] = DIVE
        self.venv.step_async(actions)

    def step_wait(self):
        observations, rewards, dones, infos = self.venv.step_wait()
        if self._dead and not dones[0]:  # a dead UAV observes zeros and earns nothing
            assert not observations[0].any() and rewards[0] == 0.0
            self.dead_steps += 1
        if infos[0]["collided"]:
            self.deaths += 1
            assert not dones[0]  # it stays in the episode
            self._dead = True
        if dones[0]:
            self.episode_ends += 1
            self._dead = False
        return observations, rewards, dones, infos


def seeded_model(num_cpus: int) -> tuple[PPO, DiveFirst]:
    vec = supersuit_vec_env(num_cpus, "stable_baselines3")
    vec.seed = lambda seed=None: vec.venv.reset(seed=seed)  # the docs' one line for PPO(seed=...)
    env = DiveFirst(vec)
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=48, n_epochs=1, seed=0, device="cpu")
    return model, env


@pytest.mark.slow
@pytest.mark.parametrize("num_cpus", [0, 2])
def test_sb3_ppo_trains_across_deaths_and_step_limits(num_cpus: int) -> None:
    model, env = seeded_model(num_cpus)
    model.learn(2 * 16 * env.num_envs)  # two rollouts: 32 steps per copy, 4 episodes of 8
    assert model.num_timesteps == 2 * 16 * env.num_envs
    assert env.deaths >= 3 and env.episode_ends >= 3 and env.dead_steps > 0
    actions, _ = model.predict(env.reset(), deterministic=True)
    assert actions.shape == (env.num_envs, 4)
    env.close()


def test_ppo_seed_fixes_the_training_run() -> None:
    runs = []
    for _ in range(2):
        model, env = seeded_model(0)
        model.learn(16 * env.num_envs)
        runs.append(np.concatenate([p.detach().numpy().ravel() for p in model.policy.parameters()]))
        env.close()
    np.testing.assert_array_equal(runs[0], runs[1])

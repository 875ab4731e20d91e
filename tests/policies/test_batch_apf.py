"""The batched APF against its independent reference: one ``ApfTeam`` per single ``World``,
world i's episode k reset ``(episode_seed(seed, k), env_index=i)`` and its team seeded
``apf_seed(world seed, i)``, across auto-resets; and as the default driver of the other UAVs of
``UavVectorEnv``."""

from __future__ import annotations

import numpy as np
import pytest

from uav_info_env import World, generate_scenario, load_scenario
from uav_info_env._core import ApfTeam, ParameterError
from uav_info_env.envs.vector import UavBatchEnv, UavVectorEnv, episode_seed
from uav_info_env.policies.apf import BatchAPFPolicy, apf_seed

N, SEED = 3, 7


def scenario():
    """Three UAVs among obstacles, 12-step episodes: the batch auto-resets within a test."""
    generated = generate_scenario(
        num_uavs=3,
        num_targets=5,
        num_static_obstacles=6,
        num_moving_obstacles=1,
        workspace_size=(40.0, 40.0, 20.0),
        seed=11,
    )
    return load_scenario(generated, max_steps=12)


class SingleWorldApf:
    """World ``index`` of a batch replayed alone, with the batch's documented seeding."""

    def __init__(self, scenario, index: int) -> None:
        self.world = World(scenario)
        self.team = ApfTeam(self.world.num_uavs)
        self.index, self.episode = index, -1

    def start_next_episode(self) -> None:
        self.episode += 1
        world_seed = episode_seed(SEED, self.episode)
        self.world.reset(world_seed, env_index=self.index)
        self.team.reset(apf_seed(world_seed, self.index))

    def plan(self) -> np.ndarray:
        return self.team.act(self.world).astype(np.float64)

    def step(self, actions: np.ndarray) -> bool:
        """Steps; returns whether the episode ended."""
        self.world.step(actions)
        return self.world.terminated or self.world.truncated


def test_world_zero_plans_like_a_single_env_reset_with_the_seed() -> None:
    assert apf_seed(123, 0) == 123
    assert len({apf_seed(123, i) for i in range(8)}) == 8


def test_batched_apf_equals_one_team_per_single_world() -> None:
    env = UavBatchEnv(scenario(), N, seed=SEED, autoreset_mode="same_step", threads=2)
    policy = BatchAPFPolicy(env)
    env.reset(seed=SEED)
    singles = [SingleWorldApf(env.scenario, i) for i in range(N)]
    for single in singles:
        single.start_next_episode()
    moved = False
    for step in range(30):
        actions = policy.actions()
        for i, single in enumerate(singles):
            plan = single.plan()
            np.testing.assert_allclose(actions[i], plan, rtol=0, atol=1e-6, err_msg=f"world {i}, step {step}")
            if single.step(plan):
                single.start_next_episode()
        moved |= bool(np.any(actions != 0))
        # The single team's actions are float32: step the batch with the same rounded values.
        env.step(actions.astype(np.float32))
    assert moved
    assert all(s.episode >= 2 for s in singles), "auto-resets were exercised"


def test_vector_env_drives_the_other_uavs_with_the_batched_apf_by_default() -> None:
    env = UavVectorEnv(scenario(), N, seed=SEED, autoreset_mode="same_step")
    env.reset(seed=SEED)
    singles = [SingleWorldApf(env.env.scenario, i) for i in range(N)]
    for single in singles:
        single.start_next_episode()
    learner_actions = np.tile([0.3, -0.2, 0.1, 0.0], (N, 1))
    for _ in range(15):
        env.step(learner_actions)
        for i, single in enumerate(singles):
            actions = single.plan()
            actions[0] = learner_actions[i]
            if single.step(actions):
                single.start_next_episode()
        configurations = env.env.batch.configurations()
        for i, single in enumerate(singles):
            # The batch flies the others with float64 plans, the reference with float32 ones.
            np.testing.assert_allclose(configurations[i], single.world.configurations(), atol=1e-5)


def test_the_planners_refuse_another_batch() -> None:
    env = UavBatchEnv(scenario(), N, seed=SEED)
    policy = BatchAPFPolicy(env)
    other = UavBatchEnv(scenario(), N + 1, seed=SEED)
    with pytest.raises(ParameterError, match="worlds"):
        policy._teams.act(other.batch)


def test_unknown_other_actions_is_an_error() -> None:
    with pytest.raises(ParameterError, match="other_actions"):
        UavVectorEnv(scenario(), N, other_actions="nope")


def test_escape_roadmaps_are_sampled_with_each_worlds_own_seed() -> None:
    """On paper_wall the planners get trapped and sample escape roadmaps (after ≈ 190 steps), so
    the sampler's seed shows in the actions: the batch matches singles seeded ``apf_seed(s, i)``,
    and a team seeded otherwise departs from it."""
    steps = 260
    env = UavBatchEnv("paper_wall", 2, seed=SEED, autoreset_mode="same_step")
    policy = BatchAPFPolicy(env)
    env.reset(seed=SEED)
    singles = [SingleWorldApf(env.scenario, i) for i in range(2)]
    for single in singles:
        single.start_next_episode()
    wrong = SingleWorldApf(env.scenario, 1)
    wrong.start_next_episode()
    wrong.team.reset(apf_seed(SEED, 0))  # world 1 planned with world 0's sampler seed
    escaped, departed = False, False
    for step in range(steps):
        actions = policy.actions()
        for i, single in enumerate(singles):
            plan = single.plan()
            np.testing.assert_allclose(actions[i], plan, rtol=0, atol=1e-6, err_msg=f"world {i}, step {step}")
            single.step(plan)
        wrong_plan = wrong.plan()
        departed |= not np.allclose(wrong_plan, actions[1], rtol=0, atol=1e-6)
        wrong.step(wrong_plan)
        escaped |= any("minimum_escaping" in policy.modes(i) for i in range(2))
        env.step(actions.astype(np.float32))
    assert escaped, "no planner reached minimum escaping: the seeds were not exercised"
    assert departed, "a differently seeded sampler gave the same escapes"

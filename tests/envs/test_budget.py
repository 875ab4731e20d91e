"""The scenario's per-UAV distance budget (``budget.distance``) through the Python envs: a UAV
leaves play in the step its distance flown reaches the budget, the step an unbudgeted twin of
the same episode (the reference) first reaches it, terminated but not collided."""

from __future__ import annotations

import numpy as np
import pytest

import uav_info_env as uie
from uav_info_env.envs.vector import UavBatchEnv

BUDGET, SEED = 3.0, 4
ARGS = dict(action_kind="velocity", dynamics="kinematic", max_steps=200)
# Different speeds, so the UAVs spend their budgets in different steps.
SPEEDS = [0.2, 0.35]


def actions(agents: list[str], possible: list[str]) -> dict[str, np.ndarray]:
    return {a: np.array([SPEEDS[possible.index(a)], 0.0, 0.0, 0.0], np.float32) for a in agents}


def reference_spending_steps() -> dict[str, int]:
    """Per agent, the first step after which the unbudgeted twin has flown BUDGET metres."""
    env = uie.parallel_env("paper_heterogeneous", **ARGS)
    env.reset(seed=SEED)
    flown, first = np.zeros(env.world.num_uavs), {}
    for step in range(1, 200):
        env.step(actions(env.agents, env.possible_agents))
        flown = env.metrics()["distance_per_uav"]
        for i, agent in enumerate(env.possible_agents):
            if agent not in first and flown[i] >= BUDGET:
                first[agent] = step
        if len(first) == len(env.possible_agents) or not env.agents:
            break
    assert env.metrics()["collisions"] == 0
    return first


@pytest.mark.parametrize("dead_uavs", ["remove", "stay"])
def test_a_uav_leaves_play_when_its_distance_reaches_the_budget(dead_uavs: str) -> None:
    expected = reference_spending_steps()
    assert len(set(expected.values())) == len(expected) == 2, expected
    env = uie.parallel_env("paper_heterogeneous", dead_uavs=dead_uavs, budget__distance=BUDGET, **ARGS)
    env.reset(seed=SEED)
    left: dict[str, int] = {}
    for step in range(1, 200):
        flying = [a for a in env.possible_agents if a not in left]
        _, rewards, terminations, _, infos = env.step(actions(flying, env.possible_agents))
        for agent in flying:
            i = env.agent_index(agent)
            if not env.world.alive()[i]:
                left[agent] = step
                assert infos[agent]["collided"] == 0 and rewards[agent] > -1.0
                if dead_uavs == "remove":
                    assert terminations[agent] and agent not in env.agents
        if not env.agents:
            break
    assert left == expected
    flown = env.metrics()["distance_per_uav"]
    assert np.all(flown >= BUDGET) and np.all(flown < BUDGET + 2.0 * 0.005 + 1e-9), flown
    assert env.metrics()["collisions"] == 0


def test_the_batch_terminates_each_agent_in_its_spending_step() -> None:
    expected = reference_spending_steps()
    batch = UavBatchEnv("paper_heterogeneous", 1, seed=SEED, budget__distance=BUDGET, **ARGS)
    batch.reset(SEED)
    possible = [f"uav_{j}" for j in range(batch.num_agents)]
    stacked = np.stack([actions([a], possible)[a] for a in possible])[None]
    seen: dict[str, int] = {}
    for step in range(1, max(expected.values()) + 1):
        _, _, terminated, _, _ = batch.step(stacked)
        for j, agent in enumerate(possible):
            if terminated[0, j] and agent not in seen:
                seen[agent] = step
    assert seen == expected


def test_bad_budgets_name_the_field() -> None:
    for bad in (-1.0, float("nan"), 1e9):
        with pytest.raises(uie.ScenarioError, match=r"budget\.distance"):
            uie.parallel_env("paper_heterogeneous", budget__distance=bad)
    with pytest.raises(uie.ScenarioError, match="energy"):
        uie.parallel_env("paper_heterogeneous", budget__energy=1.0)

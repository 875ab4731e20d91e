"""``observation.target_line_of_sight``: the env's observations carry, per target slot, what
``World.target_views`` says of the line of sight, pass PettingZoo's own checker, and leave every
other value as it is without the option."""

from __future__ import annotations

import numpy as np
from pettingzoo.test import parallel_api_test

import uav_info_env as uie
from uav_info_env._core import generate_scenario

CLUTTER = dict(
    num_uavs=3, num_targets=6, num_static_obstacles=12, target_clutter=2, clutter_distance=[4.0, 12.0],
    obstacle_half_width=[1.0, 2.5], num_moving_obstacles=2, workspace_size=[60.0, 60.0, 25.0],
    obstacle_height=[25.0, 25.0], seed=4, start_spread=10.0,
)  # fmt: skip


def test_pettingzoo_accepts_the_env_with_the_option() -> None:
    parallel_api_test(uie.parallel_env("paper_heterogeneous", observation__target_line_of_sight=True), num_cycles=60)


def test_slots_carry_the_worlds_line_of_sight_and_nothing_else_changes() -> None:
    scenario = generate_scenario(**CLUTTER)
    plain = uie.parallel_env(scenario)
    sighted = uie.parallel_env(scenario, observation__target_line_of_sight=True)
    assert sighted.layout.size == plain.layout.size + scenario.num_targets
    obs_plain, _ = plain.reset(seed=3)
    obs_sighted, _ = sighted.reset(seed=3)
    rng = np.random.default_rng(0)
    seen = {0: 0, 1: 0}  # known targets' values compared, by value
    for _ in range(80):
        if not sighted.agents:
            break
        for j, agent in enumerate(sighted.possible_agents):
            if agent not in obs_sighted or not sighted.world.alive()[j]:
                continue  # a disabled UAV's observation is not its view
            a, b = obs_plain[agent], obs_sighted[agent]
            for field in plain.layout:
                np.testing.assert_array_equal(a[field.slice], b[sighted.layout[field.name].slice], field.name)
            known = sighted.world.own_target_known(j)
            _, line_of_sight = sighted.world.target_views(j)
            for k in range(scenario.num_targets):  # one slot per target: slot k is target k
                value = b[sighted.layout[f"targets[{k}].line_of_sight"].slice][0]
                expected = float(line_of_sight[k]) if known[k] else 0.0
                assert value == expected, (agent, k)
                seen[int(value)] += int(known[k])
        actions = {agent: sighted.action_space(agent).sample() for agent in sighted.agents}
        for agent in actions:
            actions[agent] = rng.uniform(-1, 1, size=actions[agent].shape).astype(np.float32)
        obs_plain, *_ = plain.step(actions)
        obs_sighted, *_ = sighted.step(actions)
    # Known targets were seen both hidden and in the open, so both values were compared.
    assert seen[0] > 0 and seen[1] > 0, seen

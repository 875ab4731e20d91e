"""The grid-planning reference baselines (informative greedy, oracle) on obstacle worlds: they
beat the random and the naive greedy policies paired by seed, never touch a fixed obstacle,
repeat themselves per seed, and act in a batch exactly as one team per single world."""

from __future__ import annotations

import numpy as np
import pytest
import tomllib
from batched_reference import play_against_singles

import uav_info_env as uie
from uav_info_env import World, generate_scenario, load_scenario
from uav_info_env.envs.vector import UavBatchEnv
from uav_info_env.policies import BatchInformativeGreedyPolicy, BatchPrivilegedRoutingPolicy

SEEDS = range(4)
BASELINES = {"informative_greedy": uie.InformativeGreedyPolicy, "privileged_routing": uie.PrivilegedRoutingPolicy}


def obstacle_world(max_steps: int = 700):
    """Two UAVs, six targets among ten fixed obstacles tall enough to matter, one moving ball;
    each seed starts the UAVs elsewhere (within 5 m of their placed starts)."""
    generated = generate_scenario(
        num_uavs=2,
        num_targets=6,
        num_static_obstacles=10,
        num_moving_obstacles=1,
        workspace_size=(50.0, 50.0, 20.0),
        obstacle_height=(8.0, 18.0),
        start_spread=5.0,
        seed=5,
    )
    return load_scenario(generated, max_steps=max_steps)


def run(scenario, make_policy, seed: int) -> dict:
    """One episode on a bare World: entropy removed, collisions (with what), the actions."""
    world = World(scenario)
    world.reset(seed)
    policy = make_policy(world)
    policy.reset(seed)
    start = world.total_entropy
    collisions, actions = [], []
    while not (world.terminated or world.truncated):
        a = policy.actions()
        actions.append(np.array(a, dtype=np.float64))
        out = world.step(a)
        collisions += [e for e in out["events"] if e["type"] == "collision"]
        if not any(world.alive()):
            break
    return {"removed": start - world.total_entropy, "collisions": collisions, "actions": np.array(actions)}


@pytest.fixture(scope="module")
def episodes() -> dict:
    scenario = obstacle_world()
    makers = {
        "random": lambda w: uie.RandomPolicy(w, seed=0),
        "greedy": uie.GreedyPolicy,
        **BASELINES,
    }
    return {name: [run(scenario, make, seed) for seed in SEEDS] for name, make in makers.items()}


@pytest.mark.parametrize("baseline", list(BASELINES))
@pytest.mark.parametrize("opponent", ["random", "greedy"])
def test_baseline_beats_the_naive_policies_paired_by_seed(episodes, baseline, opponent) -> None:
    ours = np.array([e["removed"] for e in episodes[baseline]])
    theirs = np.array([e["removed"] for e in episodes[opponent]])
    assert (ours > theirs).all(), f"{baseline} {ours} vs {opponent} {theirs}"


def test_the_naive_greedy_crashes_in_these_worlds(episodes) -> None:
    # The world is a fair test of obstacle avoidance only if flying straight hits something.
    assert sum(len(e["collisions"]) for e in episodes["greedy"]) > 0


@pytest.mark.parametrize("baseline", list(BASELINES))
def test_baseline_never_collides_with_a_fixed_obstacle(episodes, baseline) -> None:
    obstacles = tomllib.loads(str(obstacle_world()))["obstacles"]
    fixed = {o for o, spec in enumerate(obstacles) if spec["motion"]["kind"] == "static"}
    assert len(fixed) == 10
    for seed, e in zip(SEEDS, episodes[baseline]):
        hits = [
            c
            for c in e["collisions"]
            if c["with"] in ("ground", "out_of_bounds") or (c["with"] == "obstacle" and c["index"] in fixed)
        ]
        assert not hits, f"seed {seed}: {hits}"


@pytest.mark.parametrize("baseline", list(BASELINES))
def test_baseline_is_deterministic_per_seed(episodes, baseline) -> None:
    again = run(obstacle_world(), BASELINES[baseline], SEEDS[1])
    np.testing.assert_array_equal(again["actions"], episodes[baseline][1]["actions"])
    assert again["removed"] == episodes[baseline][1]["removed"]
    assert not np.array_equal(episodes[baseline][0]["actions"], episodes[baseline][1]["actions"])


def test_the_wall_is_flown_round_to_the_hidden_target() -> None:
    """paper_wall: the target behind the wall is reached through the passage, no collision."""
    scenario = load_scenario("paper_wall", max_steps=900)
    for name, make in BASELINES.items():
        e = run(scenario, make, 0)
        assert e["removed"] > 0 and not e["collisions"], name


N, BATCH_SEED = 3, 9


@pytest.mark.slow
@pytest.mark.parametrize(
    "kind, single, batched",
    [
        ("informative_greedy", uie.InformativeGreedyPolicy, BatchInformativeGreedyPolicy),
        ("privileged_routing", uie.PrivilegedRoutingPolicy, BatchPrivilegedRoutingPolicy),
    ],
)
def test_batched_baseline_equals_one_team_per_single_world(kind, single, batched) -> None:
    scenario = load_scenario(obstacle_world(), max_steps=25)
    env = UavBatchEnv(scenario, N, seed=BATCH_SEED, autoreset_mode="same_step", threads=2)
    episode, moved = play_against_singles(env, batched(env), single, BATCH_SEED, 60, label=f"{kind} ")
    assert moved and min(episode) >= 2


def test_bad_parameters_raise_a_parameter_error_naming_the_field() -> None:
    world = World(obstacle_world())
    with pytest.raises(uie.ParameterError, match="cell_size"):
        uie.InformativeGreedyPolicy(world, params={"cell_size": -1.0})
    with pytest.raises(uie.ParameterError, match="restarts"):
        uie.PrivilegedRoutingPolicy(world, params={"restarts": 0})
    with pytest.raises(uie.ParameterError, match="unknown field"):
        uie.PrivilegedRoutingPolicy(world, params={"speed": 3.0})
    with pytest.raises(uie.ParameterError, match="kind"):
        uie._core.GridBaselineTeam("astar", world.num_uavs)
    with pytest.raises(uie.ParameterError, match="UAVs"):
        uie._core.GridBaselineTeam("privileged_routing", world.num_uavs + 1).act(world)


def removed_within_budget(scenario, make_policy, seed: int, budget_per_uav: float = 100.0) -> float:
    """Entropy removed (bits) by the time the team has flown ``budget_per_uav`` m per UAV (the
    leaderboard's headline budget)."""
    world = World(scenario)
    world.reset(seed)
    policy = make_policy(world)
    policy.reset(seed)
    start, flown, removed = world.total_entropy, 0.0, 0.0
    budget = budget_per_uav * world.num_uavs
    while not (world.terminated or world.truncated) and any(world.alive()):
        out = world.step(policy.actions())
        flown += float(np.sum(out["distance_flown"]))
        if flown > budget:
            break
        removed = start - world.total_entropy
    return removed


def test_the_oracle_is_an_upper_bound_on_apf_with_wide_and_precise_uavs() -> None:
    """A team of wide and precise sensors: the oracle, which knows everything, removes at least
    as much entropy as APF within the distance budget on every seed (the old routing, which
    minimised Σ V·d and so gave each target to the UAV that gains *least* there, fell behind)."""
    generated = generate_scenario(
        num_uavs=4,
        num_targets=8,
        num_static_obstacles=6,
        num_moving_obstacles=0,
        workspace_size=(60.0, 60.0, 25.0),
        precise_fraction=0.5,
        start_spread=10.0,
        seed=11,
    )
    scenario = load_scenario(generated, max_steps=600)
    oracle = np.array([removed_within_budget(scenario, uie.PrivilegedRoutingPolicy, s) for s in range(3)])
    apf = np.array([removed_within_budget(scenario, uie.APFPolicy, s) for s in range(3)])
    assert apf.min() > 1.0, apf  # APF does measure here
    assert (oracle >= apf).all(), f"oracle {oracle} vs apf {apf}"

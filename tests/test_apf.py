"""The APF planner (paper Sec. III-V) on the paper's scenarios, against the behaviours the paper
reports: targets visited in turn with the global entropy falling at each measurement, the
nearest C-target region first, trapping behind a wall, and wide/precise cooperation."""

from __future__ import annotations

import numpy as np
import pytest

import uav_info_env as uie
from uav_info_env.plotting import run_episode


def play(scenario, seed: int, **overrides):
    """One episode on the bare World (fast); returns the world, the policy and its events."""
    world = uie.World(uie.load_scenario(scenario, **overrides))
    world.reset(seed)
    policy = uie.APFPolicy(world, seed=seed)
    events = []
    while not (world.terminated or world.truncated):
        events += world.step(policy.actions())["events"]
    return world, policy, events


@pytest.mark.parametrize("seed", range(10))
def test_single_uav_measures_every_target_and_entropy_only_falls(seed):
    env = uie.parallel_env("paper_single")
    trace = run_episode(env, uie.APFPolicy(env), seed=seed)
    assert trace.global_entropy[0] == pytest.approx(80.0)
    assert trace.metrics["measurements"] == 10
    assert trace.metrics["collisions"] == 0
    steps = np.diff(trace.global_entropy)
    assert np.all(steps <= 1e-12), "the global entropy rose"
    # It falls exactly at the measurements (one wide reading of a uniform target: ≈ 3.6 bits).
    assert np.count_nonzero(steps < -1.0) == 10


@pytest.mark.parametrize("seed", range(3))
def test_with_equal_values_the_nearest_c_target_region_is_visited_first(seed):
    env = uie.parallel_env("paper_single")
    env.reset(seed=seed)
    world = env.world
    assert np.ptp(world.information_values()[0]) == 0.0  # every target has the same V
    rho = [world.target_distance(0, t)[0] for t in range(world.num_targets)]
    trace = run_episode(env, uie.APFPolicy(env), seed=seed)
    first = next(e["target"] for e in trace.events if e["type"] == "measurement")
    assert first == int(np.argmin(rho))


@pytest.mark.parametrize("seed", range(5))
def test_pure_gradient_navigation_is_trapped_by_the_wall(seed):
    world, policy, events = play("paper_wall", seed, planner__escape_enabled=False, max_steps=1500)
    assert world.measurements == 0, "the hidden target was reached without escaping"
    assert all(policy.local_minima_detected(f"uav_{j}") >= 1 for j in range(world.num_uavs))
    assert set(policy.modes.values()) <= {"gradient_navigation"}


def test_escape_mode_reaches_the_hidden_target():
    """With minimum escaping the hidden target is measured, with no collision, in at least 90 %
    of 20 seeds (measured: 19/20; the other collides in the passage)."""
    successes = 0
    for seed in range(20):
        world, _, events = play("paper_wall", seed)
        collided = any(e["type"] == "collision" for e in events)
        successes += world.measurements >= 1 and not collided
    assert successes >= 18, successes


def test_precise_uav_is_drawn_only_by_posteriors_peaking_in_its_range():
    """Sec. V-B: a wide reading in [5, 25] raises the precise UAV's V and it then measures that
    target; a reading far outside leaves it (almost) nothing to gain there."""
    checked = 0
    for seed in range(4):
        env = uie.parallel_env("paper_heterogeneous")
        trace = run_episode(env, uie.APFPolicy(env), seed=seed)
        checked += _check_cooperation(trace)
    assert checked >= 3


def _check_cooperation(trace) -> int:
    checked = 0
    for e in trace.events:
        if e["type"] != "measurement" or e["uav"] != 0:
            continue
        k = int(np.searchsorted(trace.times, e["time"]))
        before, after = trace.information_values[k - 1, 1, e["target"]], trace.information_values[k, 1, e["target"]]
        if before == 0.0:
            continue  # the precise UAV had already measured it
        precise_later = [
            f for f in trace.events
            if f["type"] == "measurement" and f["uav"] == 1 and f["target"] == e["target"]
        ]
        if 8 <= e["reading"] <= 22:  # posterior peak well inside [5, 25]
            assert after > 2 * before
            assert precise_later, f"the precise UAV never measured target {e['target']}"
            checked += 1
        elif e["reading"] >= 60:  # posterior peak far outside the range
            assert after < 0.01
    return checked


def test_procedural_teams_do_not_collide_but_with_moving_obstacles():
    """50 procedural worlds with 4 UAVs and 4 moving obstacles (1 m/s): no UAV ever hits a fixed
    obstacle, the ground, the workspace's faces or another UAV. The one exception allowed is a
    moving obstacle running into a UAV: eq. (10) repels by distance only, blind to the
    obstacle's velocity (measured: no collision in 50 seeds)."""
    moving_hits = 0
    for seed in range(50):
        scenario = uie.generate_scenario(num_uavs=4, num_moving_obstacles=4, seed=seed)
        world, _, events = play(scenario, seed, max_steps=1200)
        moving = {i for i, spec in enumerate(_obstacle_specs(world)) if spec.get("motion", {}).get("kind", "static") != "static"}
        for e in events:
            if e["type"] == "collision":
                assert e["with"] == "obstacle" and e["index"] in moving, (seed, e)
                moving_hits += 1
    assert moving_hits <= 2, moving_hits


def _obstacle_specs(world) -> list[dict]:
    import tomllib

    return tomllib.loads(world.scenario.to_toml()).get("obstacles", [])


def test_apf_acts_through_every_planner_command_kind():
    for kind in ("accel", "velocity", "waypoint"):
        env = uie.parallel_env("paper_single", action_kind=kind, max_steps=300)
        trace = run_episode(env, uie.APFPolicy(env), seed=0)
        assert trace.metrics["measurements"] >= 1, kind


def test_apf_refuses_thrust_torque():
    env = uie.parallel_env("paper_single", action_kind="thrust_torque")
    env.reset(seed=0)
    with pytest.raises(uie.ActionError, match="uav_0"):
        uie.APFPolicy(env)(None)

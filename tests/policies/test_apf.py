"""The APF planner (paper Sec. III-V) on the paper's scenarios, against the behaviours the paper
reports: targets visited in turn with the global entropy falling at each measurement, the
nearest C-target region first, trapping behind a wall, and wide/precise cooperation."""

from __future__ import annotations

import numpy as np
import pytest
from baseline_scripts import load_baseline

import uav_info_env as uie
from uav_info_env.render.plotting import run_episode

APF = load_baseline("apf")


def play(scenario, seed: int, **overrides):
    """One episode on the bare World (fast); returns the world, the policy and its events."""
    world = uie.World(uie.load_scenario(scenario, **overrides))
    world.reset(seed)
    policy = uie.APFPolicy(world, seed=seed)
    events = []
    while not (world.terminated or world.truncated):
        events += world.step(policy.actions())["events"]
    return world, policy, events


@pytest.mark.parametrize("seed", range(5))
def test_single_uav_measures_the_targets_and_entropy_only_falls(seed):
    """From a random start: at least 9 of the 10 targets measured in every seed (all 10 in
    >= 90 % of seeds is test_paper_single_aims), no collision, and the global entropy never
    rises and falls exactly at the measurements (one wide reading of a uniform target: ≈ 3.6 bits)."""
    env = uie.parallel_env("paper_single")
    trace = run_episode(env, uie.APFPolicy(env), seed=seed)
    assert trace.global_entropy[0] == pytest.approx(80.0)
    measurements = trace.metrics["measurements"]
    assert measurements >= 9
    assert trace.metrics["collisions"] == 0
    steps = np.diff(trace.global_entropy)
    assert np.all(steps <= 1e-12), "the global entropy rose"
    assert np.count_nonzero(steps < -1.0) == measurements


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


WALL_X = 30.0  # paper_wall's wall plane; its d0 (planner default) is 6 m


@pytest.mark.parametrize("seed", range(3))
def test_pure_gradient_navigation_is_trapped_by_the_wall(seed):
    """Escape off: gradient navigation brings every UAV from its random start to the wall (within
    d0 = 6 m of its plane: fails with η2 = 0, when nothing pulls the UAVs off their starts), the
    local minimum is detected there, and no UAV crosses or measures the hidden target (fails
    without the wall, when the pull takes them straight to it)."""
    trace = APF.play_traced("paper_wall", seed, planner__escape_enabled=False, max_steps=900)
    x = trace["positions"][:, :, 0]
    assert not APF._measurements(trace), "the hidden target was reached without escaping"
    assert np.all(x < WALL_X), "a UAV crossed the wall"
    assert np.all(x.max(axis=0) > WALL_X - 6.0), f"a UAV never came near the wall: {x.max(axis=0)}"
    for uav in range(x.shape[1]):
        detected = np.flatnonzero(trace["minima"][:, uav] >= 1)
        assert len(detected), f"uav_{uav}: no local minimum detected"
        assert x[detected[0] + 1, uav] > WALL_X - 6.0, f"uav_{uav}: first local minimum away from the wall"
    assert trace["fixed_collisions"] == 0


@pytest.mark.slow
def test_paper_wall_aims():
    """Sec. V-C over 8 random-start seeds (CI's reduced count; baselines/apf.py --aims measures
    20): every UAV's first local minimum is detected at the wall (within d0), never at the start;
    the escape brings the hidden target's measurement in >= 7/8 seeds; the UAV that did not
    measure first does not cross for the measured target in >= 7/8; no fixed-obstacle collision."""
    r = APF.paper_aims(range(8), scenarios=("paper_wall",))["paper_wall"]
    assert r["first_minima_at_wall"] == r["first_minima"] >= 8, r
    assert r["hidden_measured"] >= 7, r
    assert r["second_stays"] >= 7, r
    assert r["fixed_collisions"] == 0, r


def heterogeneous_aims():
    return APF.paper_aims(range(6), scenarios=("paper_heterogeneous",))["paper_heterogeneous"]


def test_paper_heterogeneous_precise_uav_waits_for_a_wide_reading():
    """Sec. V-B over 6 random-start seeds: the precise UAV flies < 2 m before the first wide
    reading (it "will tend to move very slowly"; fails when it escapes for 0.36-bit targets, i.e.
    with planner.escape_min_value = 0), no fixed-obstacle collision."""
    r = heterogeneous_aims()
    assert r["precise_measurements"] >= 3, r
    assert max(r["precise_distance_before_first_wide"]) < 2.0, r
    assert r["fixed_collisions"] == 0, r


def test_paper_heterogeneous_precise_measurements_follow_wide_readings():
    """Aim: >= 90 % of the precise UAV's measurements follow a wide reading of the same target
    (over 6 seeds; fails at 9/13 with planner.attraction_min_value = 0, when 0.36-bit targets
    still pull and the precise UAV drifts into their C-target regions)."""
    r = heterogeneous_aims()
    assert r["precise_measurements"] >= 3, r
    assert r["share"] >= 0.9, r


def test_paper_single_aims():
    """Sec. V-A over 6 random-start seeds: all 10 targets measured in >= 5/6 (aim >= 90 % over
    20 in baselines/apf.py --aims), no fixed-obstacle collision."""
    r = APF.paper_aims(range(6), scenarios=("paper_single",))["paper_single"]
    assert r["all_measured"] >= 5, r
    assert r["fixed_collisions"] == 0, r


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
            f for f in trace.events if f["type"] == "measurement" and f["uav"] == 1 and f["target"] == e["target"]
        ]
        if 8 <= e["reading"] <= 22:  # posterior peak well inside [5, 25]
            assert after > 2 * before
            assert precise_later, f"the precise UAV never measured target {e['target']}"
            checked += 1
        elif e["reading"] >= 60:  # posterior peak far outside the range
            assert after < 0.01
    return checked


@pytest.mark.slow
def test_procedural_teams_do_not_collide_but_with_moving_obstacles():
    """50 procedural worlds with 4 UAVs and 4 moving obstacles (1 m/s): no UAV ever hits a fixed
    obstacle, the ground, the workspace's faces or another UAV. The one exception allowed is a
    moving obstacle running into a UAV: eq. (10) repels by distance only, blind to the
    obstacle's velocity (measured: no collision in 50 seeds)."""
    moving_hits = 0
    for seed in range(50):
        scenario = uie.generate_scenario(num_uavs=4, num_moving_obstacles=4, seed=seed)
        world, _, events = play(scenario, seed, max_steps=1200)
        moving = {
            i
            for i, spec in enumerate(_obstacle_specs(world))
            if spec.get("motion", {}).get("kind", "static") != "static"
        }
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


def test_wall_crossings_are_the_first_steps_east_of_the_wall() -> None:
    """Fig. 7's "one at a time" is measured from each UAV's first step east of the wall's plane:
    UAV 0 crosses at step 5, UAV 1 at step 50, UAV 2 never (synthetic trace, dt = 0.1 s)."""
    x = np.full((80, 3), APF.WALL_X - 5.0)
    x[5:, 0] = APF.WALL_X + 1.0
    x[50:, 1] = APF.WALL_X + 1.0
    x[60:, 2] = APF.WALL_X + 0.4  # within the 0.5 m margin: not across
    positions = np.zeros((80, 3, 3))
    positions[:, :, 0] = x
    assert APF.crossing_times({"positions": positions, "dt": 0.1}) == [0.5, 5.0]


@pytest.mark.parametrize("setting", ["apf_paper", "apf_plus"])
def test_the_named_settings_make_the_engines_presets(setting):
    """``APF_SETTINGS[name]`` applied to a scenario with default gains gives the engine's full
    preset (``PlannerParams::paper`` / ``plus``), and only the fields the presets differ in are
    restated, so a scenario's own gains survive."""
    from uav_info_env._core import planner_presets
    from uav_info_env.policies import APF_SETTINGS

    presets = planner_presets()
    scenario = uie.load_scenario("paper_single", planner=APF_SETTINGS[setting])
    assert scenario.to_dict()["planner"] == presets[setting]
    assert presets["apf_paper"] != presets["apf_plus"]
    for key in APF_SETTINGS[setting]:
        assert presets["apf_paper"][key] != presets["apf_plus"][key], key

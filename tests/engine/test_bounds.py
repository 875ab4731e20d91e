"""Each size bound of docs/reliability.md's table, one input just past it through the public API:
the error names the field and the bound. (Each test fails when its check is weakened: the
documented mutation sweep.) Inputs that would allocate or loop without the bound run in a
subprocess with a timeout."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

import uav_info_env as u
from uav_info_env import ParameterError, ScenarioError, _core
from uav_info_env.envs.vector import UavBatchEnv

_SINGLE = u.Scenario.builtin("paper_single").to_dict()


def spec_with(**fields) -> dict:
    spec = u.Scenario.builtin("paper_single").to_dict()
    spec.update(fields)
    return spec


def uavs(n: int) -> list[dict]:
    """n UAVs on a 1 m lattice inside paper_single's workspace, apart from each other."""
    return [{**_SINGLE["uavs"][0], "position": [2.0 + i % 30, 2.0 + (i // 30) % 30, 2.0 + i // 900]} for i in range(n)]


def refused(spec: dict, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        u.Scenario.from_toml("", overrides=spec)


def test_uavs_in_a_scenario():
    refused(spec_with(uavs=uavs(1025)), r"^uavs: must be at most 1024, got 1025")


@pytest.mark.slow
def test_obstacles_in_a_scenario():
    wall = {"shape": {"kind": "ball", "radius": 0.1}, "position": [30.0, 30.0, 1.0]}
    refused(spec_with(obstacles=[wall] * 65_537), r"^obstacles: must be at most 65536, got 65537")


def test_waypoints_of_a_moving_obstacle():
    points = [[30.0, 30.0, 1.0 + (k % 2)] for k in range(4097)]
    mover = {
        "shape": {"kind": "ball", "radius": 0.2},
        "position": [30.0, 30.0, 1.0],
        "motion": {"kind": "waypoints", "points": points, "speed": 1.0},
    }
    refused(spec_with(obstacles=[mover]), r"^obstacles\[0\]\.motion\.points: must be at most 4096, got 4097")


@pytest.mark.parametrize("slot", ["target_slots", "obstacle_slots", "uav_slots"])
def test_observation_slots(slot):
    refused(spec_with(observation={slot: 4097}), rf"^observation\.{slot}: must be at most 4096, got 4097")


def test_values_in_one_world_observations():
    # 256 UAVs, each with 4096 slots of each kind (81,930 values): 2^24.3 values in all.
    slots = {"target_slots": 4096, "obstacle_slots": 4096, "uav_slots": 4096}
    refused(
        spec_with(uavs=uavs(256), observation=slots),
        r"^observation: gives 81930 values for each of 256 UAVs, at most 16777216 in all",
    )


def test_classes_of_a_scenario_belief_and_sensor():
    refused(spec_with(num_classes=4097), r"^num_classes: must be in 2..=4096, got 4097")
    with pytest.raises(ParameterError, match=r"num_classes.*2..=4096, got 4097"):
        u.Belief(num_classes=4097)


def test_physics_substeps_per_decision():
    refused(spec_with(decision_period=1.0, physics_dt=1e-7), r"^physics_dt: more than 1e6 sub-steps per decision")


def test_latency_steps():
    refused(
        spec_with(communication={"mode": "range", "latency_steps": 1001}),
        r"^communication\.latency_steps: must be at most 1000, got 1001",
    )


def test_batch_worlds_values_and_threads():
    scenario = u.Scenario.builtin("paper_single")
    with pytest.raises(ParameterError, match=r"^num_envs: must be at most 65536, got 65537"):
        u.BatchWorld(scenario, 65_537)
    wide = u.Scenario.from_toml("", overrides=spec_with(observation={"target_slots": 4096}))
    with pytest.raises(ParameterError, match=r"^num_envs: 16384 worlds of this scenario need \d+ observation values"):
        u.BatchWorld(wide, 16_384)
    with pytest.raises(ParameterError, match=r"^threads: must be at most 1024, got 1025"):
        u.BatchWorld(scenario, 1, threads=1025)
    # The vector env names its own argument.
    with pytest.raises(ParameterError, match=r"^num_envs: must be at most 65536, got 65537"):
        UavBatchEnv(scenario, 65_537)


def test_grid_baseline_restarts():
    world = u.World(u.Scenario.builtin("paper_single"))
    world.reset(0)
    with pytest.raises(ParameterError, match=r"^restarts: must be in 1..=1000, got 1001"):
        u.PrivilegedRoutingPolicy(world, params={"restarts": 1001})


def test_generator_counts_and_workspace():
    for field, value, bound in [
        ("num_uavs", 1025, 1024),
        ("num_targets", 65_537, 65536),
        ("num_static_obstacles", 65_537, 65536),
    ]:
        with pytest.raises(ParameterError, match=rf"^{field}: must be at most {bound}, got {value}"):
            u.generate_scenario(**{field: value})
    with pytest.raises(ParameterError, match=r"^target_clutter: must be at most 65526, got 65600"):
        u.generate_scenario(num_targets=16_400, target_clutter=4, num_static_obstacles=10)
    with pytest.raises(ParameterError, match=r"^num_moving_obstacles: must be at most 65526, got 65527"):
        u.generate_scenario(num_static_obstacles=10, num_moving_obstacles=65_527)
    with pytest.raises(ParameterError, match=r"^workspace_size\[2\]: must be finite, > 0 and <= 100000"):
        u.generate_scenario(workspace_size=[100.0, 100.0, 100_001.0])


def run_isolated(code: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=timeout
    )


@pytest.mark.parametrize(
    "call, match",
    [
        # Without the bound, a grid of 7e9 cells would be allocated.
        (
            """
         world = u.World(u.Scenario.builtin("paper_single")); world.reset(0)
         u.InformativeGreedyPolicy(world, params={"cell_size": 0.015})(world.observe())
         """,
            "cell_size: 0.015 m gives",
        ),
        # Without the bound, 2e302 sub-steps would be flown.
        (
            "u.Quadrotor().step('velocity', [0.0, 0.0, 0.0, 0.0], 1e300)",
            "duration: is more than 1000000000 physics sub-steps",
        ),
    ],
    ids=["grid cells", "Quadrotor sub-steps"],
)
def test_bounds_on_work_run_in_a_subprocess(call, match):
    result = run_isolated(f"""
        import uav_info_env as u
        try:
{textwrap.indent(textwrap.dedent(call), " " * 12)}
        except u.ParameterError as e:
            print(e)
        """)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.startswith(match), result.stdout


def test_a_long_key_in_a_parameter_dict():
    with pytest.raises(ParameterError, match="a key is longer than 256 characters"):
        _core.GridBaselineTeam("privileged_routing", 2, 0, {"x" * 257: 1.0})


def test_nesting_of_scenario_toml_text():
    deep = "x = " + "[" * 17 + "1" + "]" * 17
    with pytest.raises(ScenarioError, match="nested more than 16 levels deep"):
        u.Scenario.from_toml(deep)

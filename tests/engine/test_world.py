"""The low-level World through Python: determinism, seeds, errors, sensing and collisions against
hand-computed references."""

from __future__ import annotations

import math

import numpy as np
import pytest

import uav_info_env as u
from uav_info_env._core import World

HOVER = """
physics_dt = 0.002
decision_period = 0.1
dwell_time = {dwell}
allow_remeasurement = {again}
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 40.0, 20.0]
"""


def uav(x: float, y: float, z: float, extra: str = "") -> str:
    return (
        f'\n[[uavs]]\nposition = [{x}, {y}, {z}]\ndynamics = "kinematic"\n'
        f'fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}\n{extra}\n'
    )


def target(x: float, y: float, z: float = 0.5) -> str:
    return f"\n[[targets]]\nposition = [{x}, {y}, {z}]\n"


def make(text: str) -> World:
    return World(u.Scenario.from_toml(text))


def run(world: World, seed: int, steps: int) -> list:
    world.reset(seed)
    rng = np.random.default_rng(7)
    trace = [world.true_classes().tolist()]
    for _ in range(steps):
        if world.terminated or world.truncated:
            break
        actions = rng.uniform(-0.3, 0.3, size=(world.num_uavs, 4))
        out = world.step(actions)
        trace.append(
            (
                out["information_gain"].tolist(),
                out["distance_flown"].tolist(),
                out["events"],
                world.configurations().tolist(),
                world.entropies().tolist(),
            )
        )
    return trace


def readings(trace: list) -> list[int]:
    return [e["reading"] for step in trace[1:] for e in step[2] if e["type"] == "measurement"]


def test_same_seed_identical_episode_different_seed_different_classes_and_readings() -> None:
    text = (
        HOVER.format(dwell=0.05, again="true")
        + uav(20, 20, 10)
        + uav(10, 30, 10)
        + target(20, 20)
        + target(10, 30)
        + target(21, 19)
    )
    world = make(text)
    a = run(world, 11, 15)
    b = run(make(text), 11, 15)
    assert a == b
    c = run(world, 12, 15)
    assert a[0] != c[0]
    assert len(readings(a)) > 5
    assert readings(a) != readings(c)


def test_builtin_full_dynamics_is_deterministic() -> None:
    scenario = u.load_scenario("paper_heterogeneous")
    assert run(World(scenario), 5, 10) == run(World(scenario), 5, 10)


def test_dwell_measurement_on_the_expected_substep_and_entropy_accounting() -> None:
    # 0.23 s / 0.002 s = 115 sub-steps: the reading lands in step 2 (50 sub-steps each), sub-step 14.
    world = make(HOVER.format(dwell=0.23, again="false") + uav(20, 20, 10) + target(21, 20))
    hold = np.zeros((1, 4))
    events = [world.step(hold)["events"] for _ in range(3)]
    assert events[0] == [] and events[1] == []
    (m,) = events[2]
    assert (m["type"], m["uav"], m["target"], m["substep"]) == ("measurement", 0, 0, 14)
    assert m["bits"] == pytest.approx(math.log2(256) - world.entropies()[0], abs=1e-9)
    assert world.measured_by()[0, 0]
    assert world.information_values()[0, 0] == 0.0
    assert world.measurements == 1
    # The shared belief is a PMF whose MAP is near the true class for this wide sensor.
    belief = world.belief(0)
    assert belief.shape == (256,) and belief.sum() == pytest.approx(1.0)


def test_cone_footprint_reach_is_h_tan_alpha_plus_r() -> None:
    # From 10 m with half-angle 0.5 and range 10 m the cone's base disc lies in the ground plane
    # with radius 10 tan 0.5 = 5.46 m; a ball r = 0.5 centred in that plane touches the cone iff
    # its centre is within 5.46 + 0.5 m (the rim is the nearest point in that plane).
    reach = 10 * math.tan(0.5) + 0.5
    text = HOVER.format(dwell=0.0, again="false") + uav(20, 20, 10)
    text += target(20 + reach - 0.01, 20, 0.0) + target(20 + reach + 0.01, 20, 0.0)
    text = text.replace("min = [0.0, 0.0, 0.0]", "min = [0.0, 0.0, -1.0]")
    world = make(text.replace("range = 20.0", "range = 10.0"))
    world.step(np.zeros((1, 4)))
    assert world.measured_by()[0].tolist() == [True, False]


def test_wall_blocks_the_hidden_target_in_paper_wall() -> None:
    """uav_0 flown straight east at the hidden target (velocity command, full speed) hits the wall
    at its face x = 29.5 (body radius 0.25) and never measures the target; without the wall it
    would fly over the target and measure it."""
    world = World(u.load_scenario("paper_wall"))
    world.reset(0)
    world.set_command_kind(0, "velocity")
    world.set_command_kind(1, "velocity")
    east = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    collisions = []
    while not (world.terminated or world.truncated) and world.configurations()[0, 0] < 45.0 and not collisions:
        collisions = [e for e in world.step(east)["events"] if e["type"] == "collision"]
    assert [(e["uav"], e["with"], e["index"]) for e in collisions] == [(0, "obstacle", 0)]
    assert world.configurations()[0, 0] == pytest.approx(29.5 - 0.25, abs=0.15)
    assert world.measurements == 0 and not world.measured_by()[0, 0]


def test_collision_with_a_wall_disables_the_uav_and_ends_the_episode() -> None:
    text = HOVER.format(dwell=0.5, again="false") + uav(20, 20, 10, 'command = "velocity"') + target(5, 5)
    text += (
        '\n[[obstacles]]\nposition = [25.0, 20.0, 10.0]\nshape = { kind = "cuboid", half_extents = [0.5, 10.0, 9.0] }\n'
    )
    world = make(text)
    limits_speed = 2.0  # flight's default max_speed, m/s
    # Kinematic velocity command: contact once x + 0.25 >= 24.5, i.e. after 4.25 m.
    collisions = []
    for _ in range(100):
        out = world.step(np.array([[1.0, 0.0, 0.0, 0.0]]))
        collisions += [e for e in out["events"] if e["type"] == "collision"]
        if out["terminated"]:
            break
    assert len(collisions) == 1
    assert collisions[0]["with"] == "obstacle" and collisions[0]["index"] == 0
    assert not world.alive()[0]
    elapsed = (world.steps - 1) * 0.1 + (collisions[0]["substep"] + 1) * 0.002
    # The velocity tracking lag makes the contact a little later than 4.25 m / 2 m/s.
    assert elapsed >= 4.25 / limits_speed
    with pytest.raises(u.StateError):
        world.step(np.zeros((1, 4)))


def test_bad_actions_raise_action_errors_naming_the_agent() -> None:
    world = make(HOVER.format(dwell=0.5, again="false") + uav(10, 10, 10) + uav(20, 10, 10) + target(5, 5))
    bad = np.zeros((2, 4))
    bad[1, 2] = np.nan
    with pytest.raises(u.ActionError, match=r"^uav_1: action\[2\] is not finite"):
        world.step(bad)
    with pytest.raises(u.ActionError, match=r"shape \(2, 4\)"):
        world.step(np.zeros((3, 4)))
    # float32 is accepted.
    world.step(np.zeros((2, 4), dtype=np.float32))
    assert world.steps == 1


def test_truncation_at_the_step_limit() -> None:
    world = World(u.load_scenario("paper_single", max_steps=2))
    hold = np.zeros((1, 4))
    assert not world.step(hold)["truncated"]
    assert world.step(hold)["truncated"]
    with pytest.raises(u.StateError):
        world.step(hold)
    world.reset(0)
    assert world.steps == 0


def test_accessor_shapes() -> None:
    world = World(u.load_scenario("paper_heterogeneous"))
    r, m, n = world.num_uavs, world.num_targets, world.num_obstacles
    assert world.configurations().shape == (r, 4)
    assert world.attitudes().shape == (r, 4)
    assert world.information_values().shape == (r, m)
    assert world.measured_by().shape == (r, m)
    assert world.target_positions().shape == (m, 3)
    assert world.obstacle_positions().shape == (n, 3)
    assert world.true_classes()[0] == 19
    # Information values: the wide sensor on a uniform prior is the paper's ~3.67 bits.
    assert world.information_values()[0, 0] == pytest.approx(3.668, abs=0.02)

"""uav_info_env.Quadrotor against physical and analytic references."""

import math

import numpy as np
import pytest

import uav_info_env as uie

G = 9.80665  # standard gravity, the documented default


def test_default_airframe_is_a_crazyflie():
    quad = uie.Quadrotor()
    params = quad.params
    # Bitcraze Crazyflie 2.x: 27 g, 46 mm arm; Förster (2015) Jxx ≈ 1.66e-5 kg m².
    assert params["mass"] == pytest.approx(0.027)
    assert params["arm_length"] == pytest.approx(0.046)
    assert params["inertia"][0] == pytest.approx(1.657e-5, rel=1e-3)
    assert quad.physics_dt == uie.DEFAULT_PHYSICS_DT


def test_free_fall_is_z0_minus_half_g_t_squared():
    quad = uie.Quadrotor()
    quad.reset([0.0, 0.0, 30.0])
    traj = quad.step("thrust_torque", [0.0, 0.0, 0.0, 0.0], 2.0, record=True)
    t = traj["time"]
    np.testing.assert_allclose(traj["position"][:, 2], 30.0 - 0.5 * G * t**2, rtol=1e-9)
    np.testing.assert_allclose(traj["velocity"][:, 2], -G * t, rtol=1e-9)


def test_hover_thrust_and_held_point_do_not_drift():
    quad = uie.Quadrotor()
    quad.reset([1.0, 2.0, 3.0], yaw=0.5)
    quad.step("thrust_torque", [0.027 * G, 0.0, 0.0, 0.0], 10.0)
    assert np.linalg.norm(quad.state["position"] - [1.0, 2.0, 3.0]) < 1e-3
    quad.reset([1.0, 2.0, 3.0], yaw=0.5)
    quad.step("waypoint", [0.0, 0.0, 0.0, 0.0], 60.0)
    assert np.linalg.norm(quad.state["position"] - [1.0, 2.0, 3.0]) < 1e-3
    assert quad.state["time"] == pytest.approx(60.0)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_one_metre_step_settles_without_overshoot(axis):
    quad = uie.Quadrotor()
    quad.reset([0.0, 0.0, 1.0])
    offset = [0.0, 0.0, 0.0, 0.0]
    offset[axis] = 1.0
    traj = quad.step("waypoint", offset, 6.0, record=True)
    goal = np.array([0.0, 0.0, 1.0])
    goal[axis] += 1.0
    error = np.linalg.norm(traj["position"] - goal, axis=1)
    outside = traj["time"][error > 0.02]
    settling = outside[-1] if outside.size else 0.0
    # README "Flight": settles within 2 cm in < 3 s, overshoot < 5 mm.
    assert 0.5 < settling < 3.0
    assert (traj["position"][:, axis] - goal[axis]).max() < 5e-3


def test_yaw_step_of_ninety_degrees():
    quad = uie.Quadrotor()
    quad.reset([0.0, 0.0, 1.0])
    quad.step("waypoint", [0.0, 0.0, 0.0, math.pi / 2], 3.0)
    assert quad.state["yaw"] == pytest.approx(math.pi / 2, abs=math.radians(1.0))
    # The body x axis (first column of R) now points along world y.
    np.testing.assert_allclose(quad.state["rotation_matrix"][:, 0], [0.0, 1.0, 0.0], atol=0.02)


def test_recovers_from_150_degrees_of_tilt():
    quad = uie.Quadrotor()
    half = math.radians(150.0) / 2
    quad.set_state([0.0, 0.0, 20.0], quaternion=[math.cos(half), math.sin(half), 0.0, 0.0])
    quad.step("waypoint", [0.0, 0.0, 0.0, 0.0], 5.0)
    body_z = quad.state["rotation_matrix"][:, 2]
    assert body_z[2] > math.cos(math.radians(2.0))
    assert np.linalg.norm(quad.state["velocity"]) < 0.01


def test_rotation_matrix_matches_quaternion():
    quad = uie.Quadrotor()
    quad.reset([0.0, 0.0, 1.0])
    quad.step("velocity", [1.0, -0.5, 0.2, 0.4], 1.3)
    w, x, y, z = quad.state["quaternion"]
    expected = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    np.testing.assert_allclose(quad.state["rotation_matrix"], expected, atol=1e-12)


def test_kinematic_accel_is_the_closed_form_of_eq_2():
    quad = uie.Quadrotor(mode="kinematic")
    quad.reset([1.0, 0.0, 2.0], yaw=0.1)
    u = np.array([0.5, -0.2, 0.3, 0.25])
    traj = quad.step("accel", u, 1.5, record=True)
    t = traj["time"][:, None]
    np.testing.assert_allclose(traj["position"], [1.0, 0.0, 2.0] + 0.5 * u[:3] * t**2, atol=1e-12)
    np.testing.assert_allclose(traj["yaw"], 0.1 + 0.5 * u[3] * t[:, 0] ** 2, atol=1e-12)


def test_thrust_and_torque_stay_within_the_limits():
    quad = uie.Quadrotor()
    quad.reset([0.0, 0.0, 5.0])
    traj = quad.step("waypoint", [1.0, -1.0, 1.0, 1.5], 3.0, record=True)
    params = quad.params
    assert traj["thrust"].min() >= 0.0 and traj["thrust"].max() <= params["max_thrust"]
    assert np.linalg.norm(traj["torque"], axis=1).max() <= params["max_torque"] * (1 + 1e-12)
    # Commands beyond the limits are clamped: 10 m/s becomes max_speed.
    quad.step("velocity", [10.0, 0.0, 0.0, 0.0], 5.0)
    assert quad.state["velocity"][0] == pytest.approx(quad.limits["max_speed"], rel=0.02)


def test_noise_is_reproducible_from_the_seed():
    params = {"process_noise": {"force_std": 0.005}}
    runs = []
    for seed in (3, 3, 4):
        quad = uie.Quadrotor(params=params, seed=seed)
        quad.reset([0.0, 0.0, 1.0])
        quad.step("waypoint", [0.0, 0.0, 0.0, 0.0], 1.0)
        runs.append(quad.state["position"])
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"params": {"masss": 1.0}}, "masss"),
        ({"params": {"mass": -1.0}}, "mass"),
        ({"params": {"inertia": [0.0, 1e-5, 1e-5]}}, "inertia[0]"),
        ({"params": {"controller": {"gain": 1.0}}}, "gain"),
        ({"physics_dt": 0.0}, "physics_dt"),
        ({"physics_dt": -1e-3}, "physics_dt"),
        ({"limits": {"max_speed": -1.0}}, "limits.max_speed"),
        ({"mode": "warp"}, "dynamics_mode"),
    ],
)
def test_bad_parameters_raise_parameter_error_naming_the_field(kwargs, field):
    with pytest.raises(uie.ParameterError, match=field.replace("[", r"\[").replace("]", r"\]")):
        uie.Quadrotor(**kwargs)


def test_bad_commands_are_named():
    quad = uie.Quadrotor()
    # Commands follow the package's one action policy: ActionError.
    with pytest.raises(uie.ActionError, match=r"command\.velocity\[2\]"):
        quad.step("velocity", [0.0, 0.0, math.nan, 0.0], 0.1)
    with pytest.raises(uie.ParameterError, match="command_kind"):
        quad.step("teleport", [0.0, 0.0, 0.0, 0.0], 0.1)
    with pytest.raises(uie.ActionError, match="command"):
        quad.step("accel", [0.0, 0.0, 0.0], 0.1)
    with pytest.raises(uie.ParameterError, match="duration"):
        quad.step("accel", [0.0, 0.0, 0.0, 0.0], -1.0)
    with pytest.raises(uie.ParameterError, match=r"position\[1\]"):
        quad.reset([0.0, math.inf, 0.0])
    with pytest.raises(uie.ActionError, match="command"):
        uie.Quadrotor(mode="kinematic").step("thrust_torque", [0.1, 0.0, 0.0, 0.0], 0.1)

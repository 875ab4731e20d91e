//! The `tracked_velocity` action head against the closed form of its first-order loop.
use super::*;
use rust_core::flight::VELOCITY_TIME_CONSTANT;

fn tracked_world(dynamics: &str, command: &str) -> World {
    let uav = format!(
        "\n[[uavs]]\nposition = [20.0, 100.0, 10.0]\ndynamics = \"{dynamics}\"\ncommand = \"{command}\"\naction = \"tracked_velocity\"\n"
    );
    let wide = "max_steps = 0\n[workspace]\nmin = [0.0, 0.0, 0.0]\nmax = [200.0, 200.0, 20.0]\n";
    world_from(&(wide.to_string() + &uav))
}

/// Kinematic model, accel commands, from hover: each decision step of dt = 0.1 s applies
/// `(v_d − v) / τ` (τ = 0.5 s, below max_accel = 3 m/s² for v_d = 1 m/s) for the whole step, so
/// `v_k = v_d (1 − (1 − dt/τ)^k)` exactly; after 5 s it is v_d within 1e-4.
#[test]
fn tracked_velocity_follows_the_first_order_closed_form_from_hover() {
    let mut world = tracked_world("kinematic", "accel");
    // a = 0.5 · max_speed (2 m/s) = 1 m/s along x, −0.25 · 2 = −0.5 m/s along z.
    let action = [[0.5, 0.0, -0.25, 0.0]];
    let desired = [1.0, 0.0, -0.5];
    let decay = 1.0 - 0.1 / VELOCITY_TIME_CONSTANT;
    for k in 1..=50 {
        world.step(&action).unwrap();
        let rate = world.configuration_rate(0).unwrap();
        for axis in 0..3 {
            let expected = desired[axis] * (1.0 - decay.powi(k));
            assert!(
                (rate[axis] - expected).abs() < 1e-9,
                "step {k} axis {axis}: {} vs {expected}",
                rate[axis]
            );
        }
    }
    let rate = world.configuration_rate(0).unwrap();
    assert!(
        (rate[0] - 1.0).abs() < 1e-4 && (rate[2] + 0.5).abs() < 1e-4,
        "{rate:?}"
    );
}

/// Full dynamics (smoother, controller, rigid body), accel and velocity commands: from hover the
/// UAV settles at the commanded velocity within 1 % after 30 s. (Accel settles within 1e-3 after
/// about 10 s, velocity commands more slowly, the smoother's lag in series with the loop; under
/// waypoint commands the loop settles at about 80 % of the command: see docs/environments.md.)
#[test]
fn tracked_velocity_reaches_the_command_under_full_dynamics() {
    for command in ["accel", "velocity"] {
        let mut world = tracked_world("full", command);
        for _ in 0..300 {
            world.step(&[[0.5, -0.25, 0.0, 0.0]]).unwrap();
        }
        let v = world.uav_state(0).unwrap().velocity;
        assert!(
            (v.x - 1.0).abs() < 0.01 && (v.y + 0.5).abs() < 0.01 && v.z.abs() < 0.01,
            "{command}: {v:?}"
        );
    }
}

#[test]
fn tracked_velocity_with_thrust_torque_is_refused() {
    let text = hover_scenario("")
        + "\n[[uavs]]\nposition = [20.0, 20.0, 10.0]\ncommand = \"thrust_torque\"\naction = \"tracked_velocity\"\n";
    let err = Scenario::from_toml(&text)
        .and_then(World::new)
        .unwrap_err()
        .to_string();
    assert!(err.contains("uavs[0].action"), "{err}");
    let mut world = tracked_world("full", "accel");
    let err = world
        .set_command_kind(0, rust_core::flight::CommandKind::ThrustTorque)
        .unwrap_err()
        .to_string();
    assert!(err.contains("tracked_velocity"), "{err}");
}

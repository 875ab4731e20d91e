//! Behaviour of the flight engine against physical and analytic references: free fall, hover,
//! torque-free rotation, controller step/yaw/recovery/circle, actuator
//! saturation, eq. (2)'s closed form, and input validation.
use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rust_core::flight::*;
use rust_core::Error;

fn full_vehicle() -> Vehicle {
    Vehicle::new(
        AirframeParams::default(),
        CommandLimits::default(),
        DynamicsMode::Full,
        DEFAULT_PHYSICS_DT,
    )
    .expect("the test airframe and limits are valid")
}

fn kinematic_vehicle() -> Vehicle {
    Vehicle::new(
        AirframeParams::default(),
        CommandLimits::default(),
        DynamicsMode::Kinematic,
        DEFAULT_PHYSICS_DT,
    )
    .expect("the test airframe and limits are valid")
}

fn rng() -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(7)
}

fn steps(seconds: f64) -> usize {
    (seconds / DEFAULT_PHYSICS_DT).round() as usize
}

fn field_of(err: Error) -> String {
    match err {
        Error::InvalidParameter { field, .. } => field,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

// ---------------------------------------------------------------- eq. (1) rigid body

#[test]
fn free_fall_follows_z0_minus_half_g_t_squared() {
    let mut v = full_vehicle();
    let z0 = 50.0;
    v.reset(Vector3::new(1.0, -2.0, z0), 0.3);
    v.set_command(Command::ThrustTorque {
        thrust: 0.0,
        torque: Vector3::zeros(),
    })
    .unwrap();
    let g = v.params().gravity;
    let mut rng = rng();
    for k in 1..=steps(2.0) {
        v.substep(&mut rng);
        let t = k as f64 * v.physics_dt();
        let exact = z0 - 0.5 * g * t * t;
        let z = v.state().position.z;
        assert!(
            ((z - exact) / exact).abs() < 1e-9,
            "t = {t}: z = {z}, exact {exact}"
        );
        assert!((v.state().velocity.z + g * t).abs() < 1e-9 * g * t);
    }
    let p = v.state().position;
    assert_eq!((p.x, p.y), (1.0, -2.0));
}

#[test]
fn open_loop_hover_thrust_holds_position_for_10_s() {
    let mut v = full_vehicle();
    let start = Vector3::new(0.0, 0.0, 2.0);
    v.reset(start, 0.0);
    let hover = v.params().mass * v.params().gravity;
    v.set_command(Command::ThrustTorque {
        thrust: hover,
        torque: Vector3::zeros(),
    })
    .unwrap();
    let mut rng = rng();
    for _ in 0..steps(10.0) {
        v.substep(&mut rng);
    }
    let drift = (v.state().position - start).norm();
    assert!(drift < 1e-3, "drift {drift} m");
}

#[test]
fn controller_holds_a_point_for_60_s() {
    let mut v = full_vehicle();
    let start = Vector3::new(3.0, -1.0, 1.5);
    v.reset(start, 1.0);
    let mut rng = rng();
    for _ in 0..steps(60.0) {
        v.substep(&mut rng);
    }
    let drift = (v.state().position - start).norm();
    assert!(drift < 1e-3, "drift {drift} m");
    assert!((v.configuration()[3] - 1.0).abs() < 1e-6);
}

fn spin_body() -> (RigidBody, Matrix3<f64>) {
    let params = AirframeParams::default();
    let inertia = params.inertia_matrix();
    (
        RigidBody::new(params.mass, params.gravity, inertia),
        inertia,
    )
}

fn spinning_state() -> VehicleState {
    VehicleState {
        position: Vector3::zeros(),
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::from_euler_angles(0.2, -0.4, 1.1),
        body_rate: Vector3::new(3.0, -2.0, 5.0),
    }
}

#[test]
fn torque_free_spin_conserves_energy_and_angular_momentum() {
    let (body, inertia) = spin_body();
    let mut state = spinning_state();
    let energy = |s: &VehicleState| 0.5 * s.body_rate.dot(&(inertia * s.body_rate));
    let body_momentum = |s: &VehicleState| (inertia * s.body_rate).norm();
    // In the world frame the angular momentum R J w itself (not only its norm) is constant.
    let world_momentum = |s: &VehicleState| s.attitude * (inertia * s.body_rate);
    let (e0, m0, h0) = (
        energy(&state),
        body_momentum(&state),
        world_momentum(&state),
    );
    // Thrust off and gravity cancelled by an equal upward force: pure rotation.
    let weight = Vector3::new(0.0, 0.0, AirframeParams::default().hover_thrust());
    for _ in 0..steps(10.0) {
        state = body.step(&state, 0.0, &Vector3::zeros(), &weight, DEFAULT_PHYSICS_DT);
        assert!(((energy(&state) - e0) / e0).abs() < 1e-6);
        assert!(((body_momentum(&state) - m0) / m0).abs() < 1e-6);
    }
    assert!((world_momentum(&state) - h0).norm() / h0.norm() < 1e-6);
    assert!(state.position.norm() < 1e-12 && state.velocity.norm() < 1e-12);
}

#[test]
fn attitude_stays_orthonormal_over_a_million_steps() {
    let (body, _) = spin_body();
    let mut state = spinning_state();
    for _ in 0..1_000_000 {
        state = body.step(
            &state,
            0.0,
            &Vector3::zeros(),
            &Vector3::zeros(),
            DEFAULT_PHYSICS_DT,
        );
    }
    let r = state.attitude.to_rotation_matrix().into_inner();
    let defect = (r.transpose() * r - Matrix3::identity()).norm();
    assert!(defect < 1e-9, "‖RᵀR − I‖ = {defect}");
    assert!((r.determinant() - 1.0).abs() < 1e-9);
}

// ---------------------------------------------------------------- controller

/// Documented bounds (README "Flight"): a 1 m waypoint step settles within 2 cm in under
/// `STEP_SETTLING_S` with overshoot below `STEP_OVERSHOOT_M`.
const STEP_SETTLING_S: f64 = 3.0;
const STEP_OVERSHOOT_M: f64 = 0.005;
const YAW_SETTLING_S: f64 = 2.0;
const CIRCLE_RMS_M: f64 = 0.001;
const RECOVERY_S: f64 = 1.0;

/// Flies a waypoint step of `offset` (and `yaw_offset`) for `seconds`; returns the settling
/// time (last time the error along the step exceeded 2 cm), the overshoot past the goal along
/// the step direction, and the largest deviation across it.
fn step_response(offset: Vector3<f64>, seconds: f64) -> (f64, f64, f64) {
    let mut v = full_vehicle();
    let start = Vector3::new(0.0, 0.0, 1.0);
    v.reset(start, 0.0);
    v.set_command(Command::Waypoint {
        offset,
        yaw_offset: 0.0,
    })
    .expect("a finite waypoint command");
    let goal = start + offset;
    let direction = offset.normalize();
    let mut rng = rng();
    let (mut settled_at, mut overshoot, mut cross) = (0.0f64, 0.0f64, 0.0f64);
    for k in 1..=steps(seconds) {
        v.substep(&mut rng);
        let error = v.state().position - goal;
        if error.norm() > 0.02 {
            settled_at = k as f64 * v.physics_dt();
        }
        overshoot = overshoot.max(error.dot(&direction));
        cross = cross.max((error - direction * error.dot(&direction)).norm());
    }
    (settled_at, overshoot, cross)
}

#[test]
fn one_metre_steps_settle_within_the_documented_time_and_overshoot() {
    for (axis, offset) in [
        ("x", Vector3::new(1.0, 0.0, 0.0)),
        ("y", Vector3::new(0.0, 1.0, 0.0)),
        ("z", Vector3::new(0.0, 0.0, 1.0)),
        ("-z", Vector3::new(0.0, 0.0, -1.0)),
    ] {
        let (settling, overshoot, cross) = step_response(offset, 8.0);
        println!(
            "step {axis}: settling {settling:.3} s, overshoot {:.2} mm, cross-track {:.2} mm",
            overshoot * 1e3,
            cross * 1e3
        );
        assert!(settling > 0.5, "{axis}: a 1 m step cannot settle instantly");
        assert!(settling < STEP_SETTLING_S, "{axis}: settling {settling} s");
        assert!(
            overshoot < STEP_OVERSHOOT_M,
            "{axis}: overshoot {overshoot} m"
        );
        assert!(cross < 0.02, "{axis}: cross-track {cross} m");
    }
}

#[test]
fn ninety_degree_yaw_step_is_tracked() {
    let mut v = full_vehicle();
    v.reset(Vector3::new(0.0, 0.0, 1.0), 0.0);
    v.set_command(Command::Waypoint {
        offset: Vector3::zeros(),
        yaw_offset: FRAC_PI_2,
    })
    .unwrap();
    let mut rng = rng();
    let (mut settled_at, mut overshoot, mut drift) = (0.0f64, 0.0f64, 0.0f64);
    for k in 1..=steps(6.0) {
        v.substep(&mut rng);
        let yaw = v.configuration()[3];
        if (yaw - FRAC_PI_2).abs() > 1f64.to_radians() {
            settled_at = k as f64 * v.physics_dt();
        }
        overshoot = overshoot.max(yaw - FRAC_PI_2);
        drift = drift.max((v.state().position - Vector3::new(0.0, 0.0, 1.0)).norm());
    }
    println!(
        "yaw step: settling (1°) {settled_at:.3} s, overshoot {:.3}°, position drift {:.3} mm",
        overshoot.to_degrees(),
        drift * 1e3
    );
    assert!(settled_at < YAW_SETTLING_S, "yaw settling {settled_at} s");
    assert!(overshoot < 1f64.to_radians());
    assert!(
        drift < 0.01,
        "position disturbed by {drift} m during the turn"
    );
}

#[test]
fn yaw_step_across_pi_takes_the_short_way() {
    let mut v = full_vehicle();
    v.reset(Vector3::new(0.0, 0.0, 1.0), 3.0);
    // 3.0 + 1.0 rad wraps to 4.0 − 2π ≈ −2.28: the turn is +1 rad through π, not −5.28.
    v.set_command(Command::Waypoint {
        offset: Vector3::zeros(),
        yaw_offset: 1.0,
    })
    .unwrap();
    let mut rng = rng();
    let mut min_abs = f64::INFINITY;
    for _ in 0..steps(5.0) {
        v.substep(&mut rng);
        min_abs = min_abs.min(v.configuration()[3].abs());
    }
    let goal = 4.0 - 2.0 * PI;
    assert!((v.configuration()[3] - goal).abs() < 1e-3);
    // The long way (−5.28 rad) would pass through 0; the short way stays beyond |θ| ≈ 2.28.
    assert!(
        min_abs > 2.2,
        "passed through yaw {min_abs}: took the long way"
    );
}

#[test]
fn recovers_from_150_degrees_of_tilt_to_hover() {
    let mut v = full_vehicle();
    let start = Vector3::new(0.0, 0.0, 20.0);
    v.reset(start, 0.0);
    let tilted = VehicleState {
        attitude: UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 150f64.to_radians()),
        ..v.state()
    };
    v.set_state(tilted).unwrap();
    let mut rng = rng();
    let mut recovered_at = None;
    let mut lowest = start.z;
    for k in 1..=steps(10.0) {
        v.substep(&mut rng);
        let s = v.state();
        lowest = lowest.min(s.position.z);
        let tilt = (s.attitude * Vector3::z()).z.clamp(-1.0, 1.0).acos();
        if recovered_at.is_none() && tilt < 5f64.to_radians() {
            recovered_at = Some(k as f64 * v.physics_dt());
        }
    }
    let recovered_at = recovered_at.expect("never came back within 5° of level");
    let s = v.state();
    println!("tilt recovery: level (5°) after {recovered_at:.3} s, altitude loss {:.3} m, final error {:.2} mm", start.z - lowest, (s.position - start).norm() * 1e3);
    assert!(recovered_at < RECOVERY_S);
    // Hovering again where it started.
    assert!(
        (s.position - start).norm() < 0.02,
        "final position error {}",
        (s.position - start).norm()
    );
    assert!(s.velocity.norm() < 0.01 && s.body_rate.norm() < 0.01);
}

/// The exact reference of a circle of radius `radius` at speed `speed` around the origin at
/// height 1 m, with all the derivatives the controller uses.
fn circle_reference(radius: f64, speed: f64, t: f64) -> Reference {
    let w = speed / radius;
    let (s, c) = (w * t).sin_cos();
    Reference {
        position: Vector3::new(radius * c, radius * s, 1.0),
        velocity: Vector3::new(-radius * w * s, radius * w * c, 0.0),
        acceleration: Vector3::new(-radius * w * w * c, -radius * w * w * s, 0.0),
        jerk: Vector3::new(radius * w.powi(3) * s, -radius * w.powi(3) * c, 0.0),
        snap: Vector3::new(radius * w.powi(4) * c, radius * w.powi(4) * s, 0.0),
        yaw: 0.0,
        yaw_rate: 0.0,
        yaw_accel: 0.0,
    }
}

#[test]
fn circle_of_one_metre_at_one_metre_per_second_is_tracked() {
    let params = AirframeParams::default();
    let controller = GeometricController::new(&params);
    let body = RigidBody::new(params.mass, params.gravity, params.inertia_matrix());
    let dt = DEFAULT_PHYSICS_DT;
    let start = circle_reference(1.0, 1.0, 0.0);
    let mut state = VehicleState {
        velocity: start.velocity,
        ..VehicleState::at_rest(start.position, 0.0)
    };
    let (mut sum_sq, mut count, mut worst) = (0.0, 0usize, 0.0f64);
    for k in 0..steps(12.0) {
        let t = k as f64 * dt;
        let reference = circle_reference(1.0, 1.0, t);
        if t >= 2.0 {
            let e = (state.position - reference.position).norm();
            sum_sq += e * e;
            count += 1;
            worst = worst.max(e);
        }
        let out = controller.control(&state, &reference);
        state = body.step(&state, out.thrust, &out.torque, &Vector3::zeros(), dt);
    }
    let rms = (sum_sq / count as f64).sqrt();
    println!(
        "circle r = 1 m at 1 m/s: RMS {:.3} mm, max {:.3} mm (t in [2, 12] s)",
        rms * 1e3,
        worst * 1e3
    );
    assert!(rms < CIRCLE_RMS_M, "RMS {rms} m");
}

// ---------------------------------------------------------------- saturation

fn unit_quaternion() -> impl Strategy<Value = UnitQuaternion<f64>> {
    proptest::array::uniform4(-1.0f64..1.0)
        .prop_filter("non-zero", |q| q.iter().map(|x| x * x).sum::<f64>() > 1e-3)
        .prop_map(|[w, x, y, z]| {
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z))
        })
}

fn vector(bound: f64) -> impl Strategy<Value = Vector3<f64>> {
    proptest::array::uniform3(-bound..bound).prop_map(Vector3::from)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn controller_output_never_exceeds_the_actuator_limits(
        position in vector(100.0), velocity in vector(30.0), attitude in unit_quaternion(),
        body_rate in vector(60.0), ref_position in vector(100.0), ref_velocity in vector(20.0),
        ref_accel in vector(30.0), jerk in vector(100.0), snap in vector(1000.0),
        yaw in -10.0f64..10.0, yaw_rate in -10.0f64..10.0, yaw_accel in -50.0f64..50.0,
    ) {
        let params = AirframeParams::default();
        let controller = GeometricController::new(&params);
        let state = VehicleState { position, velocity, attitude, body_rate };
        let reference = Reference {
            position: ref_position, velocity: ref_velocity, acceleration: ref_accel,
            jerk, snap, yaw, yaw_rate, yaw_accel,
        };
        let out = controller.control(&state, &reference);
        prop_assert!(out.thrust.is_finite() && out.torque.iter().all(|x| x.is_finite()));
        prop_assert!((0.0..=params.max_thrust).contains(&out.thrust));
        prop_assert!(out.torque.norm() <= params.max_torque * (1.0 + 1e-12), "‖τ‖ = {}", out.torque.norm());
    }

    #[test]
    fn vehicles_stay_finite_and_saturated_under_random_commands(
        attitude in unit_quaternion(), body_rate in vector(30.0), velocity in vector(5.0),
        kind_index in 0usize..4, action in proptest::array::uniform4(-3.0f64..3.0),
        kinematic in any::<bool>(),
    ) {
        let mut v = if kinematic { kinematic_vehicle() } else { full_vehicle() };
        let kind = CommandKind::ALL[kind_index];
        v.reset(Vector3::new(0.0, 0.0, 10.0), 0.0);
        v.set_state(VehicleState { position: Vector3::new(0.0, 0.0, 10.0), velocity, attitude, body_rate }).unwrap();
        let command = v.limits().command_from_normalized(kind, &action);
        let accepted = v.set_command(command);
        prop_assert_eq!(accepted.is_err(), kinematic && kind == CommandKind::ThrustTorque);
        let mut rng = rng();
        let params = v.params().clone();
        for _ in 0..250 {
            v.substep(&mut rng);
            let s = v.state();
            let (thrust, torque) = v.last_thrust_torque();
            prop_assert!(s.position.iter().chain(s.velocity.iter()).chain(s.body_rate.iter()).all(|x| x.is_finite()));
            if !kinematic {
                prop_assert!((0.0..=params.max_thrust).contains(&thrust));
                prop_assert!(torque.norm() <= params.max_torque * (1.0 + 1e-12));
            }
        }
    }
}

// ---------------------------------------------------------------- eq. (2)

#[test]
fn planning_model_with_constant_u_matches_the_closed_form() {
    let (q0, rate0, u) = (
        [1.0, -2.0, 3.0, 0.5],
        [0.3, 0.0, -0.2, 0.1],
        [0.4, -0.7, 0.25, -0.3],
    );
    let dt = 0.1;
    let (mut q, mut rate) = (q0, rate0);
    for n in 1..=200 {
        (q, rate) = planning_model_step(&q, &rate, &u, dt, &[0.0; 4], &[0.0; 4]);
        let t = n as f64 * dt;
        for i in 0..4 {
            let exact = q0[i] + rate0[i] * t + 0.5 * u[i] * t * t;
            prop_assert_close(q[i], exact, 1e-12 * (1.0 + exact.abs()));
            prop_assert_close(rate[i], rate0[i] + u[i] * t, 1e-12);
        }
    }
}

/// eq. (2)'s white noises, stepped by the kinematic model from rest with no command: after N
/// sub-steps `q_N − q_0 = Σ ν_k + dt Σ_{m=1}^{N-1} (N − m) ω_m`, so each coordinate's variance is
/// `N σ_ν² + dt² σ_ω² (N − 1) N (2N − 1) / 6`. The sample variance over 300 seeded runs (per
/// axis, x, y, z and θ) must agree within 20 % (the sampling error is about 8 % at 1σ).
#[test]
fn kinematic_noise_spreads_q_as_eq_2_predicts() {
    let (sigma_nu, sigma_omega, sigma_yaw, sigma_yaw_rate) = (2e-3, 1e-3, 3e-3, 2e-3);
    let params = AirframeParams {
        process_noise: ProcessNoise {
            position_std: sigma_nu,
            velocity_std: sigma_omega,
            yaw_std: sigma_yaw,
            yaw_rate_std: sigma_yaw_rate,
            ..ProcessNoise::default()
        },
        ..AirframeParams::default()
    };
    let (n, runs) = (400usize, 300u64);
    let mut samples = vec![Vec::new(); 4];
    for seed in 0..runs {
        let mut v = Vehicle::new(
            params.clone(),
            CommandLimits::default(),
            DynamicsMode::Kinematic,
            DEFAULT_PHYSICS_DT,
        )
        .unwrap();
        v.reset(Vector3::zeros(), 0.0);
        v.set_command(Command::Accel {
            accel: Vector3::zeros(),
            yaw_accel: 0.0,
        })
        .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..n {
            v.substep(&mut rng);
        }
        for (axis, value) in v.configuration().iter().enumerate() {
            samples[axis].push(*value);
        }
    }
    let (dt, nf) = (DEFAULT_PHYSICS_DT, n as f64);
    let drift = (nf - 1.0) * nf * (2.0 * nf - 1.0) / 6.0;
    for (axis, values) in samples.iter().enumerate() {
        let (nu, omega) = if axis < 3 {
            (sigma_nu, sigma_omega)
        } else {
            (sigma_yaw, sigma_yaw_rate)
        };
        let expected = nf * nu * nu + dt * dt * omega * omega * drift;
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let variance =
            values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (values.len() - 1) as f64;
        assert!(
            (variance / expected - 1.0).abs() < 0.2,
            "axis {axis}: sample variance {variance:.3e}, eq. (2) gives {expected:.3e}"
        );
    }
}

fn prop_assert_close(a: f64, b: f64, tolerance: f64) {
    assert!((a - b).abs() <= tolerance, "{a} vs {b}");
}

#[test]
fn kinematic_accel_command_is_eq_2_in_closed_form() {
    let mut v = kinematic_vehicle();
    v.reset(Vector3::new(1.0, 2.0, 3.0), 0.2);
    let (a, alpha) = (Vector3::new(0.5, -0.25, 0.1), 0.3);
    v.set_command(Command::Accel {
        accel: a,
        yaw_accel: alpha,
    })
    .unwrap();
    let mut rng = rng();
    for k in 1..=steps(2.0) {
        v.substep(&mut rng);
        let t = k as f64 * v.physics_dt();
        let q = v.configuration();
        prop_assert_close(q[0], 1.0 + 0.5 * a.x * t * t, 1e-12);
        prop_assert_close(q[1], 2.0 + 0.5 * a.y * t * t, 1e-12);
        prop_assert_close(q[2], 3.0 + 0.5 * a.z * t * t, 1e-12);
        prop_assert_close(q[3], 0.2 + 0.5 * alpha * t * t, 1e-12);
        prop_assert_close(v.configuration_rate()[3], alpha * t, 1e-12);
    }
}

#[test]
fn kinematic_velocity_and_waypoint_laws_respect_the_limits() {
    let limits = CommandLimits::default();
    let mut v = kinematic_vehicle();
    v.reset(Vector3::zeros(), 0.0);
    v.set_command(Command::Velocity {
        velocity: Vector3::new(5.0, -1.0, 0.0),
        yaw_rate: 0.5,
    })
    .unwrap();
    let mut rng = rng();
    let mut previous = v.configuration_rate();
    for _ in 0..steps(2.0) {
        v.substep(&mut rng);
        let rate = v.configuration_rate();
        for i in 0..3 {
            assert!(rate[i].abs() <= limits.max_speed + 1e-12);
            assert!(
                (rate[i] - previous[i]).abs() <= limits.max_accel * v.physics_dt() * (1.0 + 1e-9)
            );
        }
        previous = rate;
    }
    // Clamped to max_speed = 2 m/s; reached after 2/3 s at 3 m/s².
    let rate = v.configuration_rate();
    assert!(
        (rate[0] - 2.0).abs() < 1e-12
            && (rate[1] + 1.0).abs() < 1e-12
            && (rate[3] - 0.5).abs() < 1e-12
    );

    v.reset(Vector3::zeros(), 0.0);
    v.set_command(Command::Waypoint {
        offset: Vector3::new(1.0, -0.5, 0.25),
        yaw_offset: 1.0,
    })
    .unwrap();
    for _ in 0..steps(5.0) {
        v.substep(&mut rng);
        assert!(v.configuration_rate()[..3]
            .iter()
            .all(|r| r.abs() <= limits.max_speed + 1e-12));
    }
    let q = v.configuration();
    assert!((q[0] - 1.0).abs() < 2e-3 && (q[1] + 0.5).abs() < 2e-3 && (q[2] - 0.25).abs() < 2e-3);
    assert!((q[3] - 1.0).abs() < 2e-3);
}

// ---------------------------------------------------------------- full-mode commands

#[test]
fn velocity_command_reaches_the_commanded_velocity() {
    let mut v = full_vehicle();
    v.reset(Vector3::new(0.0, 0.0, 1.0), 0.0);
    v.set_command(Command::Velocity {
        velocity: Vector3::new(1.0, -0.5, 0.2),
        yaw_rate: 0.3,
    })
    .unwrap();
    let mut rng = rng();
    for _ in 0..steps(5.0) {
        v.substep(&mut rng);
    }
    let rate = v.configuration_rate();
    assert!(
        (Vector3::new(rate[0], rate[1], rate[2]) - Vector3::new(1.0, -0.5, 0.2)).norm() < 0.01,
        "{rate:?}"
    );
    assert!((rate[3] - 0.3).abs() < 0.01);
}

#[test]
fn accel_command_accelerates_then_caps_the_speed() {
    let mut v = full_vehicle();
    v.reset(Vector3::new(0.0, 0.0, 1.0), 0.0);
    v.set_command(Command::Accel {
        accel: Vector3::new(1.0, 0.0, 0.0),
        yaw_accel: 0.0,
    })
    .unwrap();
    let mut rng = rng();
    for _ in 0..steps(1.0) {
        v.substep(&mut rng);
    }
    // After the smoother's 2/ω = 0.5 s lag, vx ≈ 1 m/s² · (1 − 0.5) s.
    let vx = v.state().velocity.x;
    assert!((vx - 0.5).abs() < 0.1, "vx {vx}");
    for _ in 0..steps(6.0) {
        v.substep(&mut rng);
    }
    let vx = v.state().velocity.x;
    let cap = v.limits().max_speed;
    assert!(
        (vx - cap).abs() < 0.02 * cap,
        "vx {vx} should settle at max_speed {cap}"
    );
}

#[test]
fn process_noise_is_deterministic_given_the_seed() {
    let params = AirframeParams {
        process_noise: ProcessNoise {
            force_std: 0.01,
            torque_std: 1e-5,
            ..Default::default()
        },
        ..Default::default()
    };
    let run = |seed: u64| {
        let mut v = Vehicle::new(
            params.clone(),
            CommandLimits::default(),
            DynamicsMode::Full,
            DEFAULT_PHYSICS_DT,
        )
        .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..500 {
            v.substep(&mut rng);
        }
        v.state()
    };
    assert_eq!(run(1), run(1));
    assert_ne!(run(1).position, run(2).position);
    // The controller still holds the point against the noise.
    assert!(run(1).position.norm() < 0.05);
}

// ---------------------------------------------------------------- bad input

#[test]
fn bad_parameters_name_the_field() {
    let make = |params: AirframeParams, dt: f64| {
        Vehicle::new(params, CommandLimits::default(), DynamicsMode::Full, dt)
            .map(|_| ())
            .unwrap_err()
    };
    let d = AirframeParams::default;
    assert_eq!(
        field_of(make(AirframeParams { mass: -0.1, ..d() }, 0.002)),
        "mass"
    );
    assert_eq!(
        field_of(make(
            AirframeParams {
                inertia: [0.0, 1e-5, 1e-5],
                ..d()
            },
            0.002
        )),
        "inertia[0]"
    );
    assert_eq!(field_of(make(d(), 0.0)), "physics_dt");
    assert_eq!(field_of(make(d(), -0.01)), "physics_dt");
    assert_eq!(field_of(make(d(), f64::NAN)), "physics_dt");
    let limits = CommandLimits {
        max_speed: 0.0,
        ..Default::default()
    };
    let err = Vehicle::new(d(), limits, DynamicsMode::Full, 0.002)
        .map(|_| ())
        .unwrap_err();
    assert_eq!(field_of(err), "limits.max_speed");
    let limits = CommandLimits {
        max_thrust: 1.0,
        ..Default::default()
    };
    let err = Vehicle::new(d(), limits, DynamicsMode::Full, 0.002)
        .map(|_| ())
        .unwrap_err();
    assert_eq!(field_of(err), "limits.max_thrust");
}

#[test]
fn non_finite_commands_name_the_component_and_change_nothing() {
    let mut v = full_vehicle();
    let before = v.command();
    let err = v
        .set_command(Command::Waypoint {
            offset: Vector3::new(0.0, f64::INFINITY, 0.0),
            yaw_offset: 0.0,
        })
        .unwrap_err();
    assert_eq!(field_of(err), "command.offset[1]");
    let err = v
        .set_command(Command::ThrustTorque {
            thrust: f64::NAN,
            torque: Vector3::zeros(),
        })
        .unwrap_err();
    assert_eq!(field_of(err), "command.thrust");
    assert_eq!(v.command(), before);
    let mut k = kinematic_vehicle();
    let err = k
        .set_command(Command::ThrustTorque {
            thrust: 0.1,
            torque: Vector3::zeros(),
        })
        .unwrap_err();
    assert_eq!(field_of(err), "command");
    let err = v
        .set_state(VehicleState {
            body_rate: Vector3::new(0.0, f64::NAN, 0.0),
            ..v.state()
        })
        .unwrap_err();
    assert_eq!(field_of(err), "state.body_rate[1]");
}

//! Physical and control parameters of one quadrotor airframe.
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::dynamics_mode::DynamicsMode;
use crate::{Error, Result};

/// Standard gravity (m/s²), the default of [`AirframeParams::gravity`].
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Mass, inertia and actuator limits of a quadrotor, plus its flight-control tuning and
/// process noise.
///
/// The defaults are the Bitcraze **Crazyflie 2.x** nano quadrotor: mass and arm length from
/// Bitcraze's datasheet (27 g take-off weight, 92 mm motor-to-motor diagonal), inertia tensor
/// from J. Förster, "System Identification of the Crazyflie 2.0 Nano Quadrocopter", ETH Zürich
/// bachelor thesis, 2015 (Table 4.4 there, in 10⁻⁶ kg·m²: Ixx 16.571710, Iyy 16.655602,
/// Izz 29.261652, Ixy 0.830806, Ixz 0.718277, Iyz 1.800197). The thrust limit is the total of
/// four motors at full throttle (≈ 0.15 N each, a thrust-to-weight ratio of about 2.2); the
/// torque limit is what the differential thrust of those motors yields on a 46 mm arm
/// (≈ 46 mm/√2 · 2 · 0.12 N ≈ 8 mN·m). The paper's eq. (1) bounds the torque by its norm only
/// (`‖u_τ‖ ≤ τ_max`), and so does this engine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AirframeParams {
    /// Mass M (kg), in [1e-3, 1e3]. Default 0.027.
    pub mass: f64,
    /// Principal moments of inertia [Jxx, Jyy, Jzz] about the body axes (kg·m²), each in
    /// [1e-9, 1e3].
    /// Default [16.571710e-6, 16.655602e-6, 29.261652e-6].
    pub inertia: [f64; 3],
    /// Products of inertia [Jxy, Jxz, Jyz] (kg·m²), each |J| <= 1e3; the full J must be
    /// positive definite.
    /// Default [0.830806e-6, 0.718277e-6, 1.800197e-6].
    pub inertia_products: [f64; 3],
    /// Distance from the centre of mass to a rotor axis (m); the vehicle's collision radius
    /// for the world; in [1e-3, 10]. Default 0.046.
    pub arm_length: f64,
    /// Maximum collective thrust f_max (N): `0 ≤ u_f ≤ f_max`; in (M g, 1e5]. Default 0.6.
    pub max_thrust: f64,
    /// Maximum torque norm τ_max (N·m): `‖u_τ‖ ≤ τ_max`; in (0, 1e4]. Default 0.008.
    pub max_torque: f64,
    /// Gravitational acceleration g (m/s²), in [0.1, 100]. Default 9.80665.
    pub gravity: f64,
    /// Bound on the body-rate norm ‖ω‖ (rad/s), in (0, 1000]: the rigid body's rate is scaled
    /// down to it after every sub-step (a real airframe's gyro and rotor limits). Default 35
    /// (the Crazyflie's 2000 °/s gyro range).
    pub max_body_rate: f64,
    /// Geometric controller and reference-smoother tuning.
    pub controller: ControllerGains,
    /// Additive process noise (all zero, i.e. off, by default).
    pub process_noise: ProcessNoise,
}

impl Default for AirframeParams {
    fn default() -> Self {
        AirframeParams {
            mass: 0.027,
            inertia: [16.571710e-6, 16.655602e-6, 29.261652e-6],
            inertia_products: [0.830806e-6, 0.718277e-6, 1.800197e-6],
            arm_length: 0.046,
            max_thrust: 0.6,
            max_torque: 0.008,
            gravity: STANDARD_GRAVITY,
            max_body_rate: 35.0,
            controller: ControllerGains::default(),
            process_noise: ProcessNoise::default(),
        }
    }
}

/// Gains of the geometric tracking controller (Lee, Leok & McClamroch 2010) and bandwidths
/// of the reference smoother.
///
/// The gains are normalised by the airframe so that they carry over between vehicles: the
/// controller's force gains are `M·position_gain` and `M·velocity_gain`, its moment gains
/// `J·attitude_gain` and `J·rate_gain` (so the closed loops have natural frequencies
/// √position_gain and √attitude_gain whatever the mass and inertia). Defaults: position
/// ω = 4 rad/s with damping 0.7 (16, 5.6 — the per-mass gains of Lee et al.'s own example),
/// attitude ω = 20 rad/s critically damped (400, 40), five times faster than position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerGains {
    /// k_x / M (1/s²), in (0, 1e6]. Default 16.
    pub position_gain: f64,
    /// k_v / M (1/s), in (0, 1e3]. Default 5.6.
    pub velocity_gain: f64,
    /// k_R / J (1/s²), in (0, 1e6]. Default 400.
    pub attitude_gain: f64,
    /// k_Ω / J (1/s), in (0, 1e3]. Default 40.
    pub rate_gain: f64,
    /// Bandwidth ω (rad/s) of the critically damped position smoother (and of the kinematic
    /// model's waypoint law), in (0, 1e3]. Default 4.
    pub smoother_bandwidth: f64,
    /// Bandwidth ω (rad/s) of the critically damped yaw smoother (and of the kinematic
    /// model's yaw laws), in (0, 1e3]. Default 4.
    pub yaw_smoother_bandwidth: f64,
}

impl Default for ControllerGains {
    fn default() -> Self {
        ControllerGains {
            position_gain: 16.0,
            velocity_gain: 5.6,
            attitude_gain: 400.0,
            rate_gain: 40.0,
            smoother_bandwidth: 4.0,
            yaw_smoother_bandwidth: 4.0,
        }
    }
}

/// Additive white process noise, drawn once per physics sub-step (zero = off, the default).
///
/// `Full` mode adds `force_std` (N, per world axis) to `M p''` and `torque_std` (N·m, per body
/// axis) to `J w'`, held over the sub-step. `Kinematic` mode adds eq. (2)'s ν (position/yaw
/// std per sub-step) and ω (velocity/yaw-rate std per sub-step).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProcessNoise {
    /// Std of the additive force, per world axis (N), in [0, 1e3]. Default 0.
    pub force_std: f64,
    /// Std of the additive torque, per body axis (N·m), in [0, 1e3]. Default 0.
    pub torque_std: f64,
    /// eq. (2) ν for x, y, z: std per sub-step (m), in [0, 1e3]. Default 0.
    pub position_std: f64,
    /// eq. (2) ν for θ: std per sub-step (rad), in [0, 1e3]. Default 0.
    pub yaw_std: f64,
    /// eq. (2) ω for ẋ, ẏ, ż: std per sub-step (m/s), in [0, 1e3]. Default 0.
    pub velocity_std: f64,
    /// eq. (2) ω for θ̇: std per sub-step (rad/s), in [0, 1e3]. Default 0.
    pub yaw_rate_std: f64,
}

impl ProcessNoise {
    /// Whether any noise is switched on.
    pub fn is_active(&self) -> bool {
        [
            self.force_std,
            self.torque_std,
            self.position_std,
            self.yaw_std,
            self.velocity_std,
            self.yaw_rate_std,
        ]
        .iter()
        .any(|&s| s > 0.0)
    }
}

/// `value` finite and in `[low, high]` (the error names `field` and the range).
pub(crate) fn check_range(field: &str, value: f64, low: f64, high: f64) -> Result<()> {
    if value.is_finite() && value >= low && value <= high {
        Ok(())
    } else {
        let low = if low == f64::MIN_POSITIVE {
            "> 0".to_string()
        } else {
            format!(">= {low}")
        };
        Err(Error::param(
            field,
            format!("must be finite, {low} and <= {high}, got {value}"),
        ))
    }
}

impl AirframeParams {
    /// Checks every field; the error names the first one out of its domain
    /// (e.g. `mass: must be finite and > 0, got -1`).
    pub fn validate(&self) -> Result<()> {
        check_range("mass", self.mass, 1e-3, 1e3)?;
        for (i, &j) in self.inertia.iter().enumerate() {
            check_range(&format!("inertia[{i}]"), j, 1e-9, 1e3)?;
        }
        for (i, &j) in self.inertia_products.iter().enumerate() {
            if !(j.is_finite() && j.abs() <= 1e3) {
                return Err(Error::param(
                    format!("inertia_products[{i}]"),
                    format!("must be finite with |value| <= 1000, got {j}"),
                ));
            }
        }
        if self.inertia_matrix().cholesky().is_none() {
            return Err(Error::param(
                "inertia_products",
                "make the inertia matrix not positive definite",
            ));
        }
        check_range("arm_length", self.arm_length, 1e-3, 10.0)?;
        check_range("max_thrust", self.max_thrust, f64::MIN_POSITIVE, 1e5)?;
        check_range("max_torque", self.max_torque, f64::MIN_POSITIVE, 1e4)?;
        check_range("gravity", self.gravity, 0.1, 100.0)?;
        check_range("max_body_rate", self.max_body_rate, f64::MIN_POSITIVE, 1e3)?;
        if self.max_thrust <= self.mass * self.gravity {
            return Err(Error::param(
                "max_thrust",
                format!(
                    "{} N cannot lift the weight M g = {} N",
                    self.max_thrust,
                    self.mass * self.gravity
                ),
            ));
        }
        let c = &self.controller;
        for (field, value, high) in [
            ("controller.position_gain", c.position_gain, 1e6),
            ("controller.velocity_gain", c.velocity_gain, 1e3),
            ("controller.attitude_gain", c.attitude_gain, 1e6),
            ("controller.rate_gain", c.rate_gain, 1e3),
            ("controller.smoother_bandwidth", c.smoother_bandwidth, 1e3),
            (
                "controller.yaw_smoother_bandwidth",
                c.yaw_smoother_bandwidth,
                1e3,
            ),
        ] {
            check_range(field, value, f64::MIN_POSITIVE, high)?;
        }
        let n = &self.process_noise;
        for (field, value) in [
            ("process_noise.force_std", n.force_std),
            ("process_noise.torque_std", n.torque_std),
            ("process_noise.position_std", n.position_std),
            ("process_noise.yaw_std", n.yaw_std),
            ("process_noise.velocity_std", n.velocity_std),
            ("process_noise.yaw_rate_std", n.yaw_rate_std),
        ] {
            check_range(field, value, 0.0, 1e3)?;
        }
        Ok(())
    }

    /// The fastest rate (1/s) of the loops integrated each sub-step: in `Full` mode the largest
    /// of √position_gain, velocity_gain, √attitude_gain, rate_gain and the smoother bandwidths;
    /// in `Kinematic` mode the largest smoother bandwidth (the waypoint laws). `physics_dt` times
    /// it is bounded by [`MAX_RATE_TIMES_DT`](crate::flight::MAX_RATE_TIMES_DT).
    pub fn fastest_rate(&self, mode: DynamicsMode) -> f64 {
        let c = &self.controller;
        let smoothers = c.smoother_bandwidth.max(c.yaw_smoother_bandwidth);
        match mode {
            DynamicsMode::Full => smoothers
                .max(c.position_gain.sqrt())
                .max(c.velocity_gain)
                .max(c.attitude_gain.sqrt())
                .max(c.rate_gain),
            DynamicsMode::Kinematic => smoothers,
        }
    }

    /// The symmetric inertia matrix J (kg·m²) in the body frame.
    pub fn inertia_matrix(&self) -> Matrix3<f64> {
        let [jxx, jyy, jzz] = self.inertia;
        let [jxy, jxz, jyz] = self.inertia_products;
        Matrix3::new(jxx, jxy, jxz, jxy, jyy, jyz, jxz, jyz, jzz)
    }

    /// The weight vector's magnitude M g (N): the hover thrust.
    pub fn hover_thrust(&self) -> f64 {
        self.mass * self.gravity
    }

    /// `g e3` in the z-up world frame (m/s²).
    pub fn gravity_vector(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.gravity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_can_hover() {
        let p = AirframeParams::default();
        p.validate().unwrap();
        // A Crazyflie's thrust-to-weight ratio is about 2.
        let ratio = p.max_thrust / p.hover_thrust();
        assert!((1.8..2.6).contains(&ratio), "thrust/weight {ratio}");
    }

    #[test]
    fn bad_fields_are_named() {
        let cases: Vec<(AirframeParams, &str)> = vec![
            (
                AirframeParams {
                    mass: -1.0,
                    ..Default::default()
                },
                "mass",
            ),
            (
                AirframeParams {
                    inertia: [1e-5, 0.0, 1e-5],
                    ..Default::default()
                },
                "inertia[1]",
            ),
            (
                AirframeParams {
                    inertia_products: [1.0, 0.0, 0.0],
                    ..Default::default()
                },
                "inertia_products",
            ),
            (
                AirframeParams {
                    max_thrust: 0.1,
                    ..Default::default()
                },
                "max_thrust",
            ),
            (
                AirframeParams {
                    max_torque: f64::NAN,
                    ..Default::default()
                },
                "max_torque",
            ),
        ];
        for (params, field) in cases {
            match params.validate() {
                Err(Error::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: expected an error, got {other:?}"),
            }
        }
    }

    #[test]
    fn unknown_fields_are_rejected_by_serde() {
        let err = toml::from_str::<AirframeParams>("masss = 1.0").unwrap_err();
        assert!(err.to_string().contains("masss"), "{err}");
        let partial: AirframeParams = toml::from_str("mass = 0.03").unwrap();
        assert_eq!(partial.mass, 0.03);
        assert_eq!(partial.inertia, AirframeParams::default().inertia);
    }
}

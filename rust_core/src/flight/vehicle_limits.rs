//! The bounds a vehicle's settings and state must keep: the physics step for the airframe, the
//! actuator limits, and the divergence bounds.
use super::airframe::AirframeParams;
use super::command::CommandLimits;
use super::dynamics_mode::DynamicsMode;
use crate::{Error, Result};

/// Largest physics sub-step accepted, s.
pub const MAX_PHYSICS_DT: f64 = 1.0;
/// Largest `physics_dt × fastest rate` accepted (see [`AirframeParams::fastest_rate`]): the
/// explicit integration of a loop of rate ω is stable and accurate only for ω·dt well below 1.
pub const MAX_RATE_TIMES_DT: f64 = 0.5;

/// Checks `physics_dt` for a vehicle of `params` in `mode`: finite, in (0, [`MAX_PHYSICS_DT`]],
/// and fine enough for the airframe's fastest loop (`physics_dt × fastest_rate ≤`
/// [`MAX_RATE_TIMES_DT`]). The error names `physics_dt`.
pub fn check_physics_dt(
    params: &AirframeParams,
    mode: DynamicsMode,
    physics_dt: f64,
) -> Result<()> {
    if !(physics_dt.is_finite() && physics_dt > 0.0 && physics_dt <= MAX_PHYSICS_DT) {
        return Err(Error::param(
            "physics_dt",
            format!("must be finite, > 0 and <= {MAX_PHYSICS_DT} s, got {physics_dt}"),
        ));
    }
    let fastest = params.fastest_rate(mode);
    if physics_dt * fastest > MAX_RATE_TIMES_DT {
        return Err(Error::param(
            "physics_dt",
            format!(
                "{physics_dt} s is too coarse for this airframe's controller: physics_dt x its \
                 fastest rate ({fastest:.4} 1/s) must be <= {MAX_RATE_TIMES_DT}"
            ),
        ));
    }
    Ok(())
}

/// Speed beyond which a vehicle counts as diverged, m/s (no airframe of this engine flies
/// near it; a numerically unstable integration passes it within a few sub-steps).
pub const DIVERGENCE_SPEED: f64 = 1.0e3;
/// Distance from the origin beyond which a vehicle counts as diverged, m.
pub const DIVERGENCE_DISTANCE: f64 = 1.0e7;

/// `limits.max_thrust` / `limits.max_torque` at most the airframe's (see
/// [`CommandLimits::for_airframe`]); the error names the field. Scenario validation runs the same
/// check, so a scenario that validates builds its vehicles.
pub fn check_actuator_limits(params: &AirframeParams, limits: &CommandLimits) -> Result<()> {
    let actuator_limits = [
        ("max_thrust", limits.max_thrust, params.max_thrust, "N"),
        ("max_torque", limits.max_torque, params.max_torque, "N·m"),
    ];
    for (name, commanded, airframe, unit) in actuator_limits {
        if commanded > airframe {
            return Err(Error::param(
                format!("limits.{name}"),
                format!(
                    "{commanded} {unit} exceeds the airframe's {name} {airframe} {unit} \
                     (use CommandLimits::for_airframe)"
                ),
            ));
        }
    }
    Ok(())
}

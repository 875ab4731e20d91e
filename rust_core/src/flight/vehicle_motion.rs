//! A vehicle's evolving state (what it changes as it flies, and what a snapshot keeps).
use super::command::{Command, CommandKind};
use super::dynamics_mode::DynamicsMode;
use super::geometric_controller::ThrustTorque;
use super::reference_smoother::{SmootherState, SmootherTarget};
use super::rigid_body::VehicleState;
use super::vehicle_limits::{DIVERGENCE_DISTANCE, DIVERGENCE_SPEED};
use crate::{Error, Result};

/// The evolving part of a [`Vehicle`](super::Vehicle), which owns one: its state, the command in
/// force and the smoother's filters. Parameters, limits, mode and the derived controller and
/// filter matrices are not part of it: they come from the vehicle it is restored into.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VehicleMotion {
    /// Full mode: the rigid body's state.
    pub(in crate::flight) state: VehicleState,
    /// Kinematic mode: q and q' (θ unwrapped).
    pub(in crate::flight) configuration: [f64; 4],
    pub(in crate::flight) configuration_rate: [f64; 4],
    /// The command in force, clamped to the limits.
    pub(in crate::flight) command: Command,
    /// Full mode: the smoother's target for the command in force; `None` for thrust_torque.
    pub(in crate::flight) target: Option<SmootherTarget>,
    /// Kinematic mode, waypoint commands: the goal configuration (θ unwrapped).
    pub(in crate::flight) goal: [f64; 4],
    pub(in crate::flight) last_applied: ThrustTorque,
    /// Full mode: the reference smoother's chains.
    pub(in crate::flight) smoother: SmootherState,
    /// Set when a sub-step diverged (see [`Vehicle::diverged`](super::Vehicle::diverged));
    /// cleared by a reset.
    pub(in crate::flight) diverged: bool,
}

#[cfg(test)]
impl VehicleMotion {
    /// The rigid-body state, for tests that forge snapshots.
    pub(crate) fn state_mut(&mut self) -> &mut VehicleState {
        &mut self.state
    }
}

impl VehicleMotion {
    /// Whether a vehicle of `mode` can continue from this motion: every number finite, a unit
    /// attitude, within the divergence limits, and a command the mode can hold; errors are
    /// [`Error::Snapshot`].
    pub(in crate::flight) fn check_restorable(&self, mode: DynamicsMode) -> Result<()> {
        let m = self;
        let s = &m.state;
        let target = m.target.map(|t| match t {
            SmootherTarget::Position { position, yaw } => (position, yaw),
            SmootherTarget::Velocity { velocity, yaw_rate } => (velocity, yaw_rate),
            SmootherTarget::Acceleration {
                acceleration,
                yaw_accel,
            } => (acceleration, yaw_accel),
        });
        let command = m.command.components();
        let numbers = s
            .position
            .iter()
            .chain(s.velocity.iter())
            .chain(s.attitude.quaternion().coords.iter())
            .chain(s.body_rate.iter())
            .chain(m.configuration.iter())
            .chain(m.configuration_rate.iter())
            .chain(m.goal.iter())
            .chain(command.iter())
            .chain(std::iter::once(&m.last_applied.thrust))
            .chain(m.last_applied.torque.iter())
            .copied()
            .chain(target.into_iter().flat_map(|(v, x)| [v.x, v.y, v.z, x]))
            .chain(m.smoother.values());
        crate::snapshot::check_finite("vehicle state", numbers)?;
        let attitude = s.attitude.quaternion().coords;
        crate::snapshot::check_unit("vehicle attitude", attitude.iter().copied())?;
        if s.velocity.norm() > DIVERGENCE_SPEED || s.position.norm() > DIVERGENCE_DISTANCE {
            return Err(Error::Snapshot(format!(
                "vehicle state beyond the divergence limits ({DIVERGENCE_SPEED} m/s, \
                 {DIVERGENCE_DISTANCE} m)"
            )));
        }
        if mode == DynamicsMode::Kinematic && m.command.kind() == CommandKind::ThrustTorque {
            return Err(Error::Snapshot(
                "a kinematic vehicle cannot hold a thrust_torque command".into(),
            ));
        }
        Ok(())
    }
}

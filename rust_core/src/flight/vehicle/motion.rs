//! A vehicle's evolving state (what a snapshot keeps), taken and put back with its checks.
use super::Vehicle;
use crate::flight::{
    Command, CommandKind, DynamicsMode, SmootherState, SmootherTarget, ThrustTorque, VehicleState,
    DIVERGENCE_DISTANCE, DIVERGENCE_SPEED,
};
use crate::{Error, Result};

/// The evolving part of a [`Vehicle`] (what a snapshot keeps): its state, the command in force
/// and the smoother's filters. Parameters, limits, mode and the derived controller and filter
/// matrices are not part of it: they come from the vehicle it is restored into.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VehicleMotion {
    state: VehicleState,
    configuration: [f64; 4],
    configuration_rate: [f64; 4],
    command: Command,
    target: Option<SmootherTarget>,
    goal: [f64; 4],
    last_applied: ThrustTorque,
    smoother: SmootherState,
    diverged: bool,
}

#[cfg(test)]
impl VehicleMotion {
    /// The rigid-body state, for tests that forge snapshots.
    pub(crate) fn state_mut(&mut self) -> &mut VehicleState {
        &mut self.state
    }
}

impl Vehicle {
    /// The vehicle's evolving state (see [`VehicleMotion`]).
    pub fn motion(&self) -> VehicleMotion {
        VehicleMotion {
            state: self.state,
            configuration: self.configuration,
            configuration_rate: self.configuration_rate,
            command: self.command,
            target: self.target,
            goal: self.goal,
            last_applied: self.last_applied,
            smoother: self.smoother.chain_state(),
            diverged: self.diverged,
        }
    }

    /// Continues from `motion` (from [`motion`](Self::motion) of a vehicle of the same build):
    /// bit-identically the vehicle it was taken from. Errors, with nothing changed:
    /// [`Error::Snapshot`] for a non-finite number or a command this vehicle's mode cannot hold.
    pub fn set_motion(&mut self, motion: &VehicleMotion) -> Result<()> {
        let m = motion;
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
        if self.mode == DynamicsMode::Kinematic && m.command.kind() == CommandKind::ThrustTorque {
            return Err(Error::Snapshot(
                "a kinematic vehicle cannot hold a thrust_torque command".into(),
            ));
        }
        self.state = m.state;
        self.configuration = m.configuration;
        self.configuration_rate = m.configuration_rate;
        self.command = m.command;
        self.target = m.target;
        self.goal = m.goal;
        self.last_applied = m.last_applied;
        self.smoother.set_chain_state(&m.smoother);
        self.diverged = m.diverged;
        Ok(())
    }
}

//! The high-level commands a vehicle accepts, their limits, and the env's normalised actions.
use std::f64::consts::PI;
use std::str::FromStr;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::airframe::{check_range, AirframeParams};
use crate::{Error, Result};

/// Which of the four command families an action means (docs/environments.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CommandKind {
    /// eq. (2)'s control input u: translational and yaw acceleration.
    Accel,
    /// Velocity and yaw rate.
    Velocity,
    /// Position and yaw offset relative to where the vehicle is when the command is set.
    Waypoint,
    /// Raw collective thrust u_f and body torque u_τ of eq. (1) (no controller).
    ThrustTorque,
}

impl CommandKind {
    /// All kinds, in declaration order.
    pub const ALL: [CommandKind; 4] = [
        CommandKind::Accel,
        CommandKind::Velocity,
        CommandKind::Waypoint,
        CommandKind::ThrustTorque,
    ];

    /// The snake_case name used in scenario files and by Python.
    pub fn name(self) -> &'static str {
        match self {
            CommandKind::Accel => "accel",
            CommandKind::Velocity => "velocity",
            CommandKind::Waypoint => "waypoint",
            CommandKind::ThrustTorque => "thrust_torque",
        }
    }
}

impl FromStr for CommandKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        CommandKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                Error::param(
                    "command_kind",
                    format!(
                        "unknown command kind {s:?}; expected one of \"accel\", \"velocity\", \
                         \"waypoint\", \"thrust_torque\""
                    ),
                )
            })
    }
}

/// A command in physical units; held by the vehicle until the next one is set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Command {
    /// Translational acceleration (m/s², world frame) and yaw acceleration (rad/s²).
    Accel {
        /// m/s², world frame.
        accel: Vector3<f64>,
        /// rad/s².
        yaw_accel: f64,
    },
    /// Velocity (m/s, world frame) and yaw rate (rad/s).
    Velocity {
        /// m/s, world frame.
        velocity: Vector3<f64>,
        /// rad/s.
        yaw_rate: f64,
    },
    /// Position offset (m, world frame) and yaw offset (rad) from the vehicle's position and
    /// yaw at the time the command is set.
    Waypoint {
        /// m, world frame.
        offset: Vector3<f64>,
        /// rad.
        yaw_offset: f64,
    },
    /// Collective thrust (N) and body torque (N·m).
    ThrustTorque {
        /// Collective thrust, N.
        thrust: f64,
        /// Body-frame torque, N·m.
        torque: Vector3<f64>,
    },
}

impl Command {
    /// The command's family.
    pub fn kind(&self) -> CommandKind {
        match self {
            Command::Accel { .. } => CommandKind::Accel,
            Command::Velocity { .. } => CommandKind::Velocity,
            Command::Waypoint { .. } => CommandKind::Waypoint,
            Command::ThrustTorque { .. } => CommandKind::ThrustTorque,
        }
    }

    /// Zero acceleration / velocity / offset (for thrust_torque: zero thrust and torque).
    pub fn zero(kind: CommandKind) -> Command {
        CommandLimits::default().command_from_normalized(
            kind,
            &if kind == CommandKind::ThrustTorque {
                [-1.0, 0.0, 0.0, 0.0]
            } else {
                [0.0; 4]
            },
        )
    }

    /// The four numbers of the command, in the order of the normalised action.
    pub fn components(&self) -> [f64; 4] {
        match *self {
            Command::Accel {
                accel: v,
                yaw_accel: w,
            }
            | Command::Velocity {
                velocity: v,
                yaw_rate: w,
            }
            | Command::Waypoint {
                offset: v,
                yaw_offset: w,
            } => [v.x, v.y, v.z, w],
            Command::ThrustTorque { thrust, torque } => [thrust, torque.x, torque.y, torque.z],
        }
    }

    /// Names of the four components, for error messages.
    pub fn component_names(kind: CommandKind) -> [&'static str; 4] {
        match kind {
            CommandKind::Accel => ["accel[0]", "accel[1]", "accel[2]", "yaw_accel"],
            CommandKind::Velocity => ["velocity[0]", "velocity[1]", "velocity[2]", "yaw_rate"],
            CommandKind::Waypoint => ["offset[0]", "offset[1]", "offset[2]", "yaw_offset"],
            CommandKind::ThrustTorque => ["thrust", "torque[0]", "torque[1]", "torque[2]"],
        }
    }

    /// Builds a command of `kind` from its four physical components (see [`components`](Self::components)).
    pub fn from_components(kind: CommandKind, c: [f64; 4]) -> Command {
        let v = Vector3::new(c[0], c[1], c[2]);
        match kind {
            CommandKind::Accel => Command::Accel {
                accel: v,
                yaw_accel: c[3],
            },
            CommandKind::Velocity => Command::Velocity {
                velocity: v,
                yaw_rate: c[3],
            },
            CommandKind::Waypoint => Command::Waypoint {
                offset: v,
                yaw_offset: c[3],
            },
            CommandKind::ThrustTorque => Command::ThrustTorque {
                thrust: c[0],
                torque: Vector3::new(c[1], c[2], c[3]),
            },
        }
    }

    /// Errors naming the first non-finite component (e.g. `velocity[2]: must be finite`).
    pub fn check_finite(&self) -> Result<()> {
        let names = Command::component_names(self.kind());
        for (value, name) in self.components().iter().zip(names) {
            if !value.is_finite() {
                return Err(Error::param(
                    format!("command.{name}"),
                    format!("must be finite, got {value}"),
                ));
            }
        }
        Ok(())
    }
}

/// Limits of the commands, which also scale the env's normalised actions.
///
/// Each translational/yaw limit applies per component: a command component beyond it is
/// clamped to it. Thrust is clamped to `[0, max_thrust]` and the torque vector is scaled down
/// to `‖τ‖ ≤ max_torque` (roll/pitch first, see the controller). The defaults suit the default
/// Crazyflie airframe; [`for_airframe`](Self::for_airframe) copies another airframe's actuator
/// limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CommandLimits {
    /// Maximum acceleration per axis (m/s²), in (0, 1e3]. Default 3.
    pub max_accel: f64,
    /// Maximum yaw acceleration (rad/s²), in (0, 1e4]. Default 3.
    pub max_yaw_accel: f64,
    /// Maximum speed per axis (m/s); also caps the speed reached under accel commands; in
    /// (0, 100]. Default 2.
    pub max_speed: f64,
    /// Maximum yaw rate (rad/s); also caps the yaw rate reached under accel commands;
    /// in (0, 100]. Default π/2.
    pub max_yaw_rate: f64,
    /// Maximum waypoint offset per axis (m), in (0, 1e4]. Default 1.
    pub max_waypoint_offset: f64,
    /// Maximum yaw offset of a waypoint (rad), in (0, 10]. Default π/2.
    pub max_yaw_offset: f64,
    /// Thrust at action +1 of a thrust_torque command (N); at most the airframe's max_thrust.
    /// Default 0.6 (the default airframe's).
    pub max_thrust: f64,
    /// Torque per axis at action ±1 of a thrust_torque command (N·m), also the norm bound; at
    /// most the airframe's max_torque. Default 0.008 (the default airframe's).
    pub max_torque: f64,
}

impl Default for CommandLimits {
    fn default() -> Self {
        let airframe = AirframeParams::default();
        CommandLimits {
            max_accel: 3.0,
            max_yaw_accel: 3.0,
            max_speed: 2.0,
            max_yaw_rate: PI / 2.0,
            max_waypoint_offset: 1.0,
            max_yaw_offset: PI / 2.0,
            max_thrust: airframe.max_thrust,
            max_torque: airframe.max_torque,
        }
    }
}

/// Scales `torque` down (never up) so that `‖torque‖ ≤ max_torque`.
pub(crate) fn saturate_norm(torque: Vector3<f64>, max_torque: f64) -> Vector3<f64> {
    let norm = torque.norm();
    if norm > max_torque {
        torque * (max_torque / norm)
    } else {
        torque
    }
}

impl CommandLimits {
    /// The default limits with the actuator limits of `airframe`.
    pub fn for_airframe(airframe: &AirframeParams) -> Self {
        CommandLimits {
            max_thrust: airframe.max_thrust,
            max_torque: airframe.max_torque,
            ..CommandLimits::default()
        }
    }

    /// Checks every field; the error names the first one out of its domain.
    pub fn validate(&self) -> Result<()> {
        // Upper bounds: plausible for any multirotor, and the speeds stay well under the
        // divergence speed (`DIVERGENCE_SPEED`), so a commanded flight never counts as diverged.
        for (field, value, high) in [
            ("limits.max_accel", self.max_accel, 1e3),
            ("limits.max_yaw_accel", self.max_yaw_accel, 1e4),
            ("limits.max_speed", self.max_speed, 100.0),
            ("limits.max_yaw_rate", self.max_yaw_rate, 100.0),
            ("limits.max_waypoint_offset", self.max_waypoint_offset, 1e4),
            ("limits.max_yaw_offset", self.max_yaw_offset, 10.0),
            ("limits.max_thrust", self.max_thrust, 1e5),
            ("limits.max_torque", self.max_torque, 1e4),
        ] {
            check_range(field, value, f64::MIN_POSITIVE, high)?;
        }
        Ok(())
    }

    /// The command an env action means: `action` ∈ [-1, 1]⁴ (each entry is clipped to [-1, 1]
    /// first; NaN becomes 0) scaled by the limits:
    ///
    /// - accel: `[ax, ay, az] · max_accel`, `yaw_accel · max_yaw_accel`;
    /// - velocity: `· max_speed`, `· max_yaw_rate`;
    /// - waypoint: `· max_waypoint_offset`, `· max_yaw_offset`;
    /// - thrust_torque: thrust `(a0 + 1)/2 · max_thrust` ∈ [0, max_thrust], torque
    ///   `a[1..4] · max_torque`, then scaled down to `‖τ‖ ≤ max_torque`.
    pub fn command_from_normalized(&self, kind: CommandKind, action: &[f64; 4]) -> Command {
        let a = action.map(|x| if x.is_nan() { 0.0 } else { x.clamp(-1.0, 1.0) });
        let Some((linear, angular)) = self.scales(kind) else {
            let torque = Vector3::new(a[1], a[2], a[3]) * self.max_torque;
            return Command::ThrustTorque {
                thrust: 0.5 * (a[0] + 1.0) * self.max_thrust,
                torque: saturate_norm(torque, self.max_torque),
            };
        };
        Command::from_components(
            kind,
            [a[0] * linear, a[1] * linear, a[2] * linear, a[3] * angular],
        )
    }

    /// The inverse of [`command_from_normalized`](Self::command_from_normalized): the env action
    /// in `[-1, 1]⁴` that asks for `command` (clipped where `command` exceeds the limits). This is
    /// how a planner that thinks in physical units (the APF) acts through the env's interface.
    pub fn normalized_from_command(&self, command: &Command) -> [f64; 4] {
        let c = command.components();
        let unit = |x: f64, scale: f64| (x / scale).clamp(-1.0, 1.0);
        match self.scales(command.kind()) {
            Some((linear, angular)) => [
                unit(c[0], linear),
                unit(c[1], linear),
                unit(c[2], linear),
                unit(c[3], angular),
            ],
            None => [
                (2.0 * c[0] / self.max_thrust - 1.0).clamp(-1.0, 1.0),
                unit(c[1], self.max_torque),
                unit(c[2], self.max_torque),
                unit(c[3], self.max_torque),
            ],
        }
    }

    /// `(linear, angular)` scale of a command kind's components; `None` for `ThrustTorque`,
    /// whose thrust maps to `[0, max_thrust]`.
    fn scales(&self, kind: CommandKind) -> Option<(f64, f64)> {
        match kind {
            CommandKind::Accel => Some((self.max_accel, self.max_yaw_accel)),
            CommandKind::Velocity => Some((self.max_speed, self.max_yaw_rate)),
            CommandKind::Waypoint => Some((self.max_waypoint_offset, self.max_yaw_offset)),
            CommandKind::ThrustTorque => None,
        }
    }

    /// `command` with every component clamped to these limits (see the type's doc).
    pub fn clamp(&self, command: Command) -> Command {
        let kind = command.kind();
        let c = command.components();
        let Some((linear, angular)) = self.scales(kind) else {
            return Command::ThrustTorque {
                thrust: c[0].clamp(0.0, self.max_thrust),
                torque: saturate_norm(Vector3::new(c[1], c[2], c[3]), self.max_torque),
            };
        };
        let lin = |x: f64| x.clamp(-linear, linear);
        Command::from_components(
            kind,
            [
                lin(c[0]),
                lin(c[1]),
                lin(c[2]),
                c[3].clamp(-angular, angular),
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn normalized_round_trips_through_the_limits() {
        let limits = CommandLimits::default();
        // Torque part of norm < 1, so thrust_torque's saturation leaves it alone.
        let action = [0.25, -0.5, 0.5, -0.25];
        for kind in CommandKind::ALL {
            let command = limits.command_from_normalized(kind, &action);
            let back = limits.normalized_from_command(&command);
            for (a, b) in action.iter().zip(back) {
                assert!((a - b).abs() < 1e-12, "{kind:?}: {action:?} -> {back:?}");
            }
        }
        let too_fast = Command::Velocity {
            velocity: Vector3::new(1e3, 0.0, 0.0),
            yaw_rate: 0.0,
        };
        assert_eq!(limits.normalized_from_command(&too_fast)[0], 1.0);
    }
    use super::*;
    use crate::flight::DynamicsMode;
    use proptest::prelude::*;

    #[test]
    fn kinds_and_modes_parse_from_their_names() {
        for kind in CommandKind::ALL {
            assert_eq!(kind.name().parse::<CommandKind>().unwrap(), kind);
        }
        assert_eq!(
            "kinematic".parse::<DynamicsMode>().unwrap(),
            DynamicsMode::Kinematic
        );
        assert!(
            matches!("warp".parse::<CommandKind>(), Err(Error::InvalidParameter { field, .. }) if field == "command_kind")
        );
    }

    #[test]
    fn normalized_extremes_map_to_the_limits() {
        let limits = CommandLimits::default();
        let cmd = limits.command_from_normalized(CommandKind::ThrustTorque, &[-1.0, 0.0, 0.0, 0.0]);
        assert_eq!(
            cmd,
            Command::ThrustTorque {
                thrust: 0.0,
                torque: Vector3::zeros()
            }
        );
        let cmd = limits.command_from_normalized(CommandKind::ThrustTorque, &[1.0, 0.0, 0.0, -1.0]);
        assert_eq!(
            cmd,
            Command::ThrustTorque {
                thrust: 0.6,
                torque: Vector3::new(0.0, 0.0, -0.008)
            }
        );
        let cmd = limits.command_from_normalized(CommandKind::Velocity, &[5.0, -5.0, 0.5, 1.0]);
        assert_eq!(
            cmd,
            Command::Velocity {
                velocity: Vector3::new(2.0, -2.0, 1.0),
                yaw_rate: PI / 2.0
            }
        );
    }

    #[test]
    fn non_finite_components_are_named() {
        let cmd = Command::Velocity {
            velocity: Vector3::new(0.0, 0.0, f64::NAN),
            yaw_rate: 0.0,
        };
        let err = cmd.check_finite().unwrap_err();
        assert!(
            matches!(err, Error::InvalidParameter { ref field, .. } if field == "command.velocity[2]"),
            "{err}"
        );
    }

    proptest! {
        #[test]
        fn normalized_commands_respect_the_limits(
            kind_index in 0usize..4,
            action in proptest::array::uniform4(prop_oneof![-1e6f64..1e6, Just(f64::NAN), Just(f64::INFINITY)]),
        ) {
            let limits = CommandLimits::default();
            let kind = CommandKind::ALL[kind_index];
            let cmd = limits.command_from_normalized(kind, &action);
            prop_assert!(cmd.check_finite().is_ok());
            let reclamped = limits.clamp(cmd).components();
            for (again, once) in reclamped.iter().zip(cmd.components()) {
                prop_assert!((again - once).abs() <= 1e-15, "clamping twice changes {once} to {again}");
            }
            if let Command::ThrustTorque { thrust, torque } = cmd {
                prop_assert!((0.0..=limits.max_thrust).contains(&thrust));
                prop_assert!(torque.norm() <= limits.max_torque * (1.0 + 1e-12));
            }
        }
    }
}

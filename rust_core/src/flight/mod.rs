//! Quadrotor flight (paper Sec. II-A and docs/task.md): airframe parameters, the rigid
//! body of eq. (1), the geometric tracking controller, the reference smoother, the planning
//! model of eq. (2), the high-level commands, the velocity-tracking loop and the action heads
//! built on it, and [`Vehicle`], one UAV tying them together.
//!
//! Layering: imports only `snapshot` of the crate (and nalgebra); the world and the policies fly
//! its vehicles.

mod action_head;
mod airframe;
mod command;
mod dynamics_mode;
mod geometric_controller;
mod planning_model;
mod reference_smoother;
mod rigid_body;
mod vehicle;
mod vehicle_limits;
mod vehicle_motion;
mod velocity_tracking;

pub use action_head::{desired_velocity, tracked_velocity_action, ActionHead};
pub use airframe::{AirframeParams, ControllerGains, ProcessNoise, STANDARD_GRAVITY};
pub use command::{Command, CommandKind, CommandLimits};
pub use dynamics_mode::DynamicsMode;
pub use geometric_controller::{
    attitude_from_thrust_and_yaw, saturate_torque, GeometricController, ThrustTorque,
};
pub use planning_model::planning_model_step;
pub use reference_smoother::{Reference, ReferenceSmoother, SmootherState, SmootherTarget};
pub use rigid_body::{hat, vee, wrap_angle, RigidBody, VehicleState};
pub use vehicle::{Vehicle, DEFAULT_PHYSICS_DT};
pub use vehicle_limits::{
    check_actuator_limits, check_physics_dt, DIVERGENCE_DISTANCE, DIVERGENCE_SPEED, MAX_PHYSICS_DT,
    MAX_RATE_TIMES_DT,
};
pub use vehicle_motion::VehicleMotion;
pub use velocity_tracking::{
    bound_acceleration, command_for_acceleration, tracking_acceleration, velocity_for_acceleration,
    velocity_tracking_command, VELOCITY_TIME_CONSTANT, WAYPOINT_LOOKAHEAD,
};

//! The scenario schema, owned by Rust (docs/scenarios.md): serde structs deserialised from TOML with
//! unknown fields rejected, every field's unit and default documented on the field, validation
//! errors naming the field path (`uavs[1].sensor.sigma: must be > 0`), TOML round trip with
//! overrides, and a procedural generator.
//!
//! It also holds the observation schema (the `[observation]` slot counts and the layouts they give),
//! because its limits bound the layout's size; `observation` re-exports it beside the writers.
//!
//! Layering: above `info`, `geometry`, `flight`, `planner` (its parameter tables) and `seeding`;
//! never imports `world` or `observation` outside tests.

mod budget;
mod builtin;
mod communication;
mod field_checks;
mod field_error;
mod generator;
mod io;
mod limits;
mod observation_config;
mod observation_layout;
mod schema;
mod spec_objects;
mod start_region;
mod strict;
mod validate;
mod validate_objects;
mod validate_settings;
mod validate_uav;

pub use crate::planner::PlannerParams;
pub use budget::{BudgetSpec, MAX_DISTANCE_BUDGET};
pub use builtin::BUILTIN_SCENARIOS;
pub use communication::{
    CommunicationMode, CommunicationSpec, GroundStationSpec, InformationReward, RelayMode,
    MAX_IN_FLIGHT_CLOCK_ENTRIES, MAX_LATENCY_STEPS,
};
pub(crate) use field_error::under;
pub use generator::{generate, generate_interruptible, GeneratorSpec, MAX_GENERATED_WORKSPACE};
pub use io::{merge_overrides, MAX_KEY_LENGTH};
pub use limits::*;
pub use observation_config::ObservationConfig;
pub use observation_layout::{
    agent_layout, state_layout, target_slot_count, ObservationField, ObservationLayout,
};
pub use schema::{
    FovSpec, MotionSpec, ObstacleSpec, OutsideRangeSpec, RewardSpec, Scenario, SensorSpec,
    ShapeSpec, TargetSpec, UavSpec, WorkspaceSpec,
};
pub use start_region::{StartRegionSpec, START_ATTEMPTS, START_CLEARANCE};
pub(crate) use strict::serialize_u64;
pub use strict::{from_value, MAX_NESTING};
pub(crate) use validate::{compile, Compiled};

#[cfg(test)]
mod tests;

//! Agents' observations and the global state (docs/environments.md): flat float32 vectors with a named,
//! exported layout, values normalised to documented ranges, fixed slots with masks.
//!
//! Layering: reads a `world` and its `scenario`; imported by `batch` and the bindings.

mod config;
mod entities;
mod layout;
mod observe;

pub use config::ObservationConfig;
pub use entities::{
    observation_entity_slots, state_entity_counts, EntityKind, OBSERVATION_ENTITIES,
    OWN_OBSERVATION_WIDTH, STATE_ENTITIES,
};
pub use layout::{
    agent_layout, state_layout, target_slot_count, ObservationField, ObservationLayout,
};
pub use observe::{
    write_agent_observation, write_agent_observations, write_state, ObservationScratch,
};

#[cfg(test)]
mod tests;

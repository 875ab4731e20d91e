//! Agents' observations and the global state (docs/environments.md): flat float32 vectors with a named,
//! exported layout, values normalised to documented ranges, fixed slots with masks.
//!
//! The writers live here; the schema they fill (slot counts and layouts) is the scenario's.
//!
//! Layering: reads a `world` and its `scenario`; imported by `policies`, `batch` and the bindings.

mod entities;
mod observe;

pub use entities::{
    observation_entity_kinds, observation_entity_slots, state_entity_counts, EntityKind,
    OBSERVATION_ENTITIES, OWN_OBSERVATION_WIDTH, STATE_ENTITIES,
};
// The schema, under `scenario` (its size limits bound the layout), re-exported where users look.
pub use crate::scenario::{
    agent_layout, state_layout, target_slot_count, ObservationConfig, ObservationField,
    ObservationLayout,
};
pub use observe::{
    write_agent_observation, write_agent_observations, write_state, ObservationScratch,
};

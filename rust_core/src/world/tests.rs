//! The world's unit tests that need its private state: the radio and the per-UAV knowledge
//! (records offered by hand, beliefs rebuilt from the held records, forged knowledge snapshots).
//! Its behaviour through the public API is tested in `rust_core/tests/world/`.
use super::*;
use crate::scenario::{generate, CommunicationMode, CommunicationSpec, GeneratorSpec, Scenario};

mod communication;
mod knowledge_snapshot;

/// `scenario` with its `[communication]` table edited by `edit`.
fn with_radio(mut scenario: Scenario, edit: impl FnOnce(&mut CommunicationSpec)) -> Scenario {
    edit(&mut scenario.communication);
    scenario
}

/// A `range` radio of `radius` m.
fn range(radius: f64) -> impl FnOnce(&mut CommunicationSpec) {
    move |c| {
        c.mode = CommunicationMode::Range;
        c.radius = radius;
    }
}

/// A generated scenario of 8 targets and 4 fixed obstacles.
fn small_generated(seed: u64, num_uavs: usize) -> Scenario {
    generate(&GeneratorSpec {
        num_uavs,
        num_targets: 8,
        num_static_obstacles: 4,
        seed,
        ..GeneratorSpec::default()
    })
    .unwrap()
}

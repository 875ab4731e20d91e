//! World behaviour against independent references: hand-computed geometry, the flight module's
//! own vehicles integrated step by step, information values recomputed from the beliefs, seeds.
//!
//! Shared scenario helpers here; the tests, by the concept they check, in the submodules.
use super::*;
use crate::scenario::{generate, CommunicationMode, CommunicationSpec, GeneratorSpec, Scenario};

mod action_head;
mod budget;
mod collisions;
mod communication;
mod episodes;
mod interrupt;
mod knowledge_snapshot;
mod queries;
mod sensing;

/// A small world: one kinematic UAV at `uav` hovering over a target at `target`, cone FOV of
/// half-angle 0.5 rad and range 20 m, dwell `dwell` s, physics 0.002 s, no obstacles.
fn hover_scenario(extra: &str) -> String {
    format!(
        r#"
physics_dt = 0.002
decision_period = 0.1
{extra}
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 40.0, 20.0]
"#
    )
}

fn uav_block(position: [f64; 3], extra: &str) -> String {
    let fov = if extra.contains("fov =") {
        ""
    } else {
        "fov = { shape = \"cone\", half_angle = 0.5, range = 20.0 }"
    };
    format!("\n[[uavs]]\nposition = {position:?}\ndynamics = \"kinematic\"\n{fov}\n{extra}\n")
}

fn world_from(text: &str) -> World {
    World::new(Scenario::from_toml(text).unwrap()).unwrap()
}

fn hold(world: &World) -> Vec<[f64; 4]> {
    vec![[0.0; 4]; world.num_uavs()]
}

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

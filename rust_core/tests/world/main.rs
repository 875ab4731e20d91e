//! World behaviour against independent references: hand-computed geometry, the flight module's
//! own vehicles integrated step by step, information values recomputed from the beliefs, seeds.
//!
//! Shared scenario helpers here; the tests, by the concept they check, in the submodules.
use rust_core::scenario::Scenario;
use rust_core::world::*;

mod action_head;
mod budget;
mod collisions;
mod episodes;
mod interrupt;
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
    World::new(Scenario::from_toml(text).expect("the test's inputs are valid"))
        .expect("the test's inputs are valid")
}

fn hold(world: &World) -> Vec<[f64; 4]> {
    vec![[0.0; 4]; world.num_uavs()]
}

//! `rust_core`: the pure-Rust engine of uav_info_env (no Python here; `cargo test` runs alone).
//!
//! It implements the models of "Information Driven Path Planning and Control for Collaborative
//! Aerial Robotic Sensors Using Artificial Potential Functions"; each paper equation lives in one
//! named function whose doc comment cites it as "eq. (N)".
//!
//! - [`info`]: sensor models (eq. (3)), Bayesian beliefs (eq. (4)), entropy and mutual information
//!   (eq. (5)-(7)).
//! - [`flight`]: quadrotor airframes, the rigid body of eq. (1), the geometric tracking
//!   controller and reference smoother, the planning model of eq. (2), commands and vehicles.
//! - [`geometry`]: parry shapes, distances with gradients over q (the planner's ρ, ζ), line of
//!   sight, broad phase.
//! - [`scenario`]: the scenario schema (TOML) with the observation schema (slots, layouts),
//!   validation, limits, built-ins and the generator.
//! - [`world`]: the multi-UAV world and its step engine (sensing, dwell, collisions, discovery).
//! - [`observation`]: agents' observations and the global state, written into those layouts.
//! - [`batch`]: N worlds stepped in parallel into caller buffers, with auto-reset.
//! - [`planner`]: the APF planner: potentials (eq. (8)-(11)), high-level control (eq. (12)),
//!   the mode planner and the minimum-escaping roadmap.
//! - [`policies`]: every reference policy acting through env actions: the APF team, the greedy,
//!   and the grid-planning informative greedy and privileged joint routing (not a fair
//!   competitor, not an upper bound).
//! - [`snapshot`]: the versioned binary format of world, batch and planner snapshots.
//! - [`interrupt`]: the hook long calls poll to stop early (Ctrl-C from Python).
//! - [`seeding`]: the one seeded generator of an episode (scenario validation and the world share it).
//!
//! Layering, bottom up (each imports only the modules before it, test code aside; the test
//! `tests/layering.rs` enforces this list): `error`, `interrupt`, `snapshot`, `seeding`,
//! `geometry`, `info`, `flight`, `planner`, `scenario` (with the observation schema), `world`,
//! `observation`, `policies`, `batch`.

pub mod batch;
pub mod error;
pub mod flight;
pub mod geometry;
pub mod info;
pub mod interrupt;
pub mod observation;
pub mod planner;
pub mod policies;
pub mod scenario;
pub mod seeding;
pub mod snapshot;
pub mod world;

pub use error::{Error, Result};

//! `rust_core`: the pure-Rust engine of uav_info_env (no Python here; `cargo test` runs alone).
//!
//! It implements the models of "Information Driven Path Planning and Control for Collaborative
//! Aerial Robotic Sensors Using Artificial Potential Functions"; each paper equation lives in one
//! named function whose doc comment cites it as "eq. (N)".
//!
//! - [`info`]: sensor models (eq. (3)), Bayesian beliefs (eq. (4)), entropy and mutual information
//!   (eq. (5)-(7)).
//! - [`planner`]: the APF planner: potentials (eq. (8)-(11)), high-level control (eq. (12)),
//!   the mode planner and the minimum-escaping roadmap.

pub mod error;
pub mod info;
pub mod planner;

pub use error::{Error, Result};

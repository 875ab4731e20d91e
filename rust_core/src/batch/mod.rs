//! The batched vector engine (docs/index.md): N worlds of one scenario stepped in one call, in
//! parallel on a local rayon pool, writing observations, rewards and episode flags into
//! caller-provided buffers, with per-world auto-reset (Gymnasium's `autoreset_mode`).
//!
//! World `i`'s episode `k` (0-based) runs on `episode_rng(episode_seed(seed, k), i)`, so every
//! result depends only on (seed, i, k), never on the batch size or the thread count.
//!
//! Layering: the top of the engine: runs `world`s and `policies` teams; nothing in the crate
//! imports it.

mod autoreset;
mod batch_teams;
mod buffers;
mod episode_seed;
mod process_pool;
mod vector_world;

pub use autoreset::AutoresetMode;
pub use batch_teams::{apf_seed, BatchTeams};
pub use buffers::{BatchBuffers, BatchOutputs};
pub use episode_seed::episode_seed;
pub use process_pool::{MAX_THREADS, POLL_INTERVAL};
pub use vector_world::{BatchWorld, MAX_BATCH_VALUES, MAX_BATCH_WORLDS, STEP_WORK_BEFORE_POLLING};

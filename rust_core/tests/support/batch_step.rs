//! Test helper shared by the batch integration tests: one batch step into fresh buffers.
use rust_core::batch::{BatchBuffers, BatchWorld};

/// Steps `batch` once with `actions`, into buffers allocated for the call.
pub fn step_batch(batch: &mut BatchWorld, actions: &[[f64; 4]]) {
    let (n, r, size) = (
        batch.num_envs(),
        batch.num_agents(),
        batch.observation_size(),
    );
    let (mut obs, mut fin) = (vec![0.0; n * r * size], vec![0.0; n * r * size]);
    let (mut rewards, mut terminated, mut active) =
        (vec![0.0; n * r], vec![false; n * r], vec![false; n * r]);
    let (mut truncated, mut over, mut reset) = (vec![false; n], vec![false; n], vec![false; n]);
    let buffers = BatchBuffers {
        observations: &mut obs,
        final_observations: &mut fin,
        rewards: &mut rewards,
        terminated: &mut terminated,
        active: &mut active,
        truncated: &mut truncated,
        episode_over: &mut over,
        reset: &mut reset,
    };
    batch.step(actions, buffers).expect("batch steps");
}

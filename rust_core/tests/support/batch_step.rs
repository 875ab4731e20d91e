//! Test helper shared by the batch integration tests: one batch step into fresh buffers.
use rust_core::batch::{BatchOutputs, BatchWorld};

/// Steps `batch` once with `actions`, into buffers allocated for the call.
pub fn step_batch(batch: &mut BatchWorld, actions: &[[f64; 4]]) {
    let mut outputs = BatchOutputs::for_batch(batch);
    batch.step(actions, outputs.buffers()).expect("batch steps");
}

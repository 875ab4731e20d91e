//! The batch's check of the actions it is given, before anything moves.
use super::BatchWorld;
use crate::{Error, Result};

impl BatchWorld {
    /// Errors, naming the world and agent, on the first non-finite action of an agent that will
    /// act (flying, in a world that is neither about to be reset nor over since its reset);
    /// others' actions are ignored.
    pub fn check_actions(&self, actions: &[[f64; 4]]) -> Result<()> {
        let expected = self.slots.len() * self.num_agents;
        if actions.len() != expected {
            return Err(Error::InvalidAction {
                agent: "actions".into(),
                message: format!(
                    "expected {expected} actions ({} worlds × {} agents), got {}",
                    self.slots.len(),
                    self.num_agents,
                    actions.len()
                ),
            });
        }
        // Usually every action is finite: one scan of the contiguous actions, without touching
        // the worlds (which would miss the cache once per world on the calling thread).
        if actions.iter().flatten().all(|v| v.is_finite()) {
            return Ok(());
        }
        for (i, (slot, row)) in self
            .slots
            .iter()
            .zip(actions.chunks_exact(self.num_agents))
            .enumerate()
        {
            if slot.pending_reset || slot.world.is_done() {
                continue;
            }
            for (j, action) in row.iter().enumerate() {
                if !slot.alive[j] {
                    continue;
                }
                if let Some(k) = action.iter().position(|v| !v.is_finite()) {
                    return Err(Error::InvalidAction {
                        agent: format!("world {i}, uav_{j}"),
                        message: format!("action[{k}] is {}", non_finite_name(action[k])),
                    });
                }
            }
        }
        Ok(())
    }
}

/// Python's spelling of a non-finite float (`nan`, `inf`, `-inf`), as users write it.
fn non_finite_name(value: f64) -> &'static str {
    if value.is_nan() {
        "nan"
    } else if value > 0.0 {
        "inf"
    } else {
        "-inf"
    }
}

use super::BatchWorld;
use crate::{Error, Result};

/// The caller-owned outputs of one batched step, flat and C-ordered (world-major, then agent).
/// Allocated once by the caller (e.g. as numpy arrays) and overwritten by every step.
///
/// Shapes for `n` worlds of `r` agents with observations of `size` values:
#[derive(Debug)]
pub struct BatchBuffers<'a> {
    /// `(n, r, size)`: each agent's observation after the step (the new episode's first one for
    /// a world that was reset in this call).
    pub observations: &'a mut [f32],
    /// `(n, r, size)`: in [`SameStep`](super::AutoresetMode::SameStep) mode, the last
    /// observation of an episode that ended in this step (rows of worlds with `reset` set);
    /// other rows, and every row in `NextStep` mode, are left untouched.
    pub final_observations: &'a mut [f32],
    /// `(n, r)`: the agent's reward (`step_rewards`); 0 for an agent that did not act.
    pub rewards: &'a mut [f64],
    /// `(n, r)`: the agent is terminated after this step: it has collided or spent its distance
    /// budget (now or earlier in the episode) or the world's episode terminated.
    pub terminated: &'a mut [bool],
    /// `(n, r)`: the agent acted in this step (it was flying and its world was not being reset),
    /// i.e. its reward and flags are its own; the first `active` step with `terminated` or the
    /// world's `truncated` is the agent's last.
    pub active: &'a mut [bool],
    /// `(n,)`: the world's episode hit the step limit in this step.
    pub truncated: &'a mut [bool],
    /// `(n,)`: the world's episode ended in this step (terminated or truncated).
    pub episode_over: &'a mut [bool],
    /// `(n,)`: the world was reset in this call (its observations are a new episode's first).
    pub reset: &'a mut [bool],
}

fn check_len(field: &str, actual: usize, expected: usize) -> Result<()> {
    if actual != expected {
        return Err(Error::param(
            field,
            format!("expected {expected} values, got {actual}"),
        ));
    }
    Ok(())
}

impl BatchBuffers<'_> {
    /// Errors naming the first buffer whose length does not fit `(n, r, size)`.
    pub fn check(&self, n: usize, r: usize, size: usize) -> Result<()> {
        check_len("observations", self.observations.len(), n * r * size)?;
        check_len(
            "final_observations",
            self.final_observations.len(),
            n * r * size,
        )?;
        check_len("rewards", self.rewards.len(), n * r)?;
        check_len("terminated", self.terminated.len(), n * r)?;
        check_len("active", self.active.len(), n * r)?;
        check_len("truncated", self.truncated.len(), n)?;
        check_len("episode_over", self.episode_over.len(), n)?;
        check_len("reset", self.reset.len(), n)
    }
}

/// Owned outputs of one batched step, sized for a batch: what a Rust caller (a test, a bench)
/// allocates once and lends to every [`BatchWorld::step`] through [`buffers`](Self::buffers).
/// The fields are those of [`BatchBuffers`], zeroed.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchOutputs {
    /// See [`BatchBuffers::observations`].
    pub observations: Vec<f32>,
    /// See [`BatchBuffers::final_observations`].
    pub final_observations: Vec<f32>,
    /// See [`BatchBuffers::rewards`].
    pub rewards: Vec<f64>,
    /// See [`BatchBuffers::terminated`].
    pub terminated: Vec<bool>,
    /// See [`BatchBuffers::active`].
    pub active: Vec<bool>,
    /// See [`BatchBuffers::truncated`].
    pub truncated: Vec<bool>,
    /// See [`BatchBuffers::episode_over`].
    pub episode_over: Vec<bool>,
    /// See [`BatchBuffers::reset`].
    pub reset: Vec<bool>,
}

impl BatchOutputs {
    /// Outputs for `batch`'s worlds, agents and observation size.
    pub fn for_batch(batch: &BatchWorld) -> Self {
        let (n, r) = (batch.num_envs(), batch.num_agents());
        let size = n * r * batch.observation_size();
        BatchOutputs {
            observations: vec![0.0; size],
            final_observations: vec![0.0; size],
            rewards: vec![0.0; n * r],
            terminated: vec![false; n * r],
            active: vec![false; n * r],
            truncated: vec![false; n],
            episode_over: vec![false; n],
            reset: vec![false; n],
        }
    }

    /// The outputs lent to one step.
    pub fn buffers(&mut self) -> BatchBuffers<'_> {
        BatchBuffers {
            observations: &mut self.observations,
            final_observations: &mut self.final_observations,
            rewards: &mut self.rewards,
            terminated: &mut self.terminated,
            active: &mut self.active,
            truncated: &mut self.truncated,
            episode_over: &mut self.episode_over,
            reset: &mut self.reset,
        }
    }
}

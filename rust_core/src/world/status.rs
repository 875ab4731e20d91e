//! Episode status and totals, and when an episode ends.
use super::state::World;
use crate::scenario::Scenario;

/// Information values at or below this (bits) count as "nothing left to gain".
const NO_INFORMATION: f64 = 1e-9;

impl World {
    /// Sets `terminated` and `truncated` from the state after a reset or a step.
    pub(super) fn update_episode_end(&mut self) {
        (self.terminated, self.truncated) = self.episode_end();
    }

    /// `(terminated, truncated)` as the current state implies them.
    pub(super) fn episode_end(&self) -> (bool, bool) {
        let all_down = self.uavs.iter().all(|u| !u.alive);
        let threshold_reached = !self.true_classes.is_empty()
            && self.beliefs.total_entropy() <= self.scenario.entropy_threshold;
        // A world without targets has nothing to gain from the start; it runs until truncation
        // (useful for flight and collision experiments).
        let nothing_left = !self.true_classes.is_empty()
            && !(0..self.uavs.len())
                .filter(|&j| self.uavs[j].alive)
                .any(|j| {
                    (0..self.true_classes.len())
                        .any(|t| !self.target_known[t] || self.union_value(j, t) > NO_INFORMATION)
                });
        let terminated = all_down || threshold_reached || nothing_left;
        let limit = self.scenario.max_steps;
        (terminated, !terminated && limit > 0 && self.steps >= limit)
    }

    /// The scenario this world runs.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Number of UAVs r.
    pub fn num_uavs(&self) -> usize {
        self.uavs.len()
    }

    /// Number of targets.
    pub fn num_targets(&self) -> usize {
        self.true_classes.len()
    }

    /// Number of obstacles (fixed and moving, scenario order).
    pub fn num_obstacles(&self) -> usize {
        self.obstacle_known.len()
    }

    /// Physics sub-steps in one decision step (`decision_period / physics_dt`).
    pub fn substeps_per_step(&self) -> u32 {
        self.fixed.compiled.substeps
    }

    /// Decision steps taken in this episode.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time since the reset, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.scenario.decision_period
    }

    /// Whether the episode has terminated (see [`StepOutcome::terminated`]).
    ///
    /// [`StepOutcome::terminated`]: super::StepOutcome::terminated
    pub fn terminated(&self) -> bool {
        self.terminated
    }

    /// Whether the episode hit the step limit.
    pub fn truncated(&self) -> bool {
        self.truncated
    }

    /// Whether the episode is over (stepping now is an error).
    pub fn is_done(&self) -> bool {
        self.terminated || self.truncated
    }

    /// Sum of the targets' entropies, bits (paper Fig. 4).
    pub fn total_entropy(&self) -> f64 {
        self.beliefs.total_entropy()
    }

    /// Fraction of targets whose MAP class equals the true class (1.0 with no targets).
    pub fn accuracy(&self) -> f64 {
        if self.true_classes.is_empty() {
            return 1.0;
        }
        let correct = (0..self.num_targets())
            .filter(|&t| self.beliefs.belief(t).map_class() == self.true_classes[t])
            .count();
        correct as f64 / self.num_targets() as f64
    }

    /// Measurements taken in this episode, by all UAVs.
    pub fn measurements(&self) -> u64 {
        self.measurements
    }
}

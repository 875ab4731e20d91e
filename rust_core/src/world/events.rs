use super::contact::CollisionWith;

/// A target or an obstacle, by its index in the scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectRef {
    /// Target `targets[i]`.
    Target(usize),
    /// Obstacle `obstacles[i]`.
    Obstacle(usize),
}

/// Something that happened during a decision step. `substep` is the physics sub-step
/// (0-based, within the step) in which it happened.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// UAV `uav` measured target `target`: the sensor's `reading` label, and the entropy the
    /// shared belief lost, bits (negative when a surprising reading spreads it).
    Measurement {
        /// The measuring UAV.
        uav: usize,
        /// The target measured.
        target: usize,
        /// The reading's label.
        reading: i64,
        /// Entropy the shared belief lost, bits.
        bits: f64,
        /// The sub-step.
        substep: u32,
    },
    /// UAV `uav` collided and is disabled from now on.
    Collision {
        /// The disabled UAV.
        uav: usize,
        /// What it hit.
        with: CollisionWith,
        /// The sub-step.
        substep: u32,
    },
    /// UAV `uav` discovered an object it did not know of (it came within the detection range).
    Discovery {
        /// The discovering UAV.
        uav: usize,
        /// The object discovered.
        object: ObjectRef,
        /// The sub-step.
        substep: u32,
    },
    /// UAV `uav` received `records` records it did not hold, in the exchange at the end of the
    /// step (`communication.mode = "range"`; `substep` is the step's last).
    Sync {
        /// The receiving UAV.
        uav: usize,
        /// Records new to it.
        records: u64,
        /// The step's last sub-step.
        substep: u32,
    },
}

/// What one decision step produced, per UAV (index = agent number) and overall.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepOutcome {
    /// Entropy removed from the shared beliefs by this UAV's own measurements, bits.
    pub information_gain: Vec<f64>,
    /// Path length flown, m.
    pub distance_flown: Vec<f64>,
    /// Thrust impulse ∫ u_f dt, N·s (the energy proxy the reward's `energy_penalty` weighs).
    pub thrust_impulse: Vec<f64>,
    /// Whether the UAV collided during this step.
    pub collided: Vec<bool>,
    /// Whether the UAV spent its distance budget (`[budget]`) during this step and left play.
    pub budget_spent: Vec<bool>,
    /// Events in the order they happened.
    pub events: Vec<Event>,
    /// The episode ended: every UAV is disabled (collided or out of budget), the targets' total entropy reached the
    /// threshold, or (with at least one target) no live UAV can gain information any more
    /// (undiscovered targets count as still informative).
    pub terminated: bool,
    /// The step limit was reached.
    pub truncated: bool,
}

impl StepOutcome {
    /// Empties the outcome for a step of `num_uavs` UAVs (zeros, no events), keeping the
    /// vectors' storage.
    pub fn clear(&mut self, num_uavs: usize) {
        for values in [
            &mut self.information_gain,
            &mut self.distance_flown,
            &mut self.thrust_impulse,
        ] {
            values.clear();
            values.resize(num_uavs, 0.0);
        }
        for flags in [&mut self.collided, &mut self.budget_spent] {
            flags.clear();
            flags.resize(num_uavs, false);
        }
        self.events.clear();
        self.terminated = false;
        self.truncated = false;
    }
}

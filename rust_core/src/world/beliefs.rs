use crate::info::{Belief, SensorModel};
use crate::{Error, Result};

/// Rounding allowed above a belief's entropy in a cached information value, bits.
const VALUE_TOLERANCE: f64 = 1e-9;

/// The team's shared beliefs (the paper's central station): one PMF per target, with the
/// information value V (eq. (7)) cached per (sensor model, target) and each target's entropy
/// (eq. (5)) cached, both recomputed only when that target's belief changes.
#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SharedBeliefs {
    beliefs: Vec<Belief>,
    entropies: Vec<f64>,
    /// Sensor-major: `values[sensor * num_targets + target]`, bits.
    values: Vec<f64>,
    num_targets: usize,
    /// Targets updated since the last [`refresh`](Self::refresh).
    stale: Vec<usize>,
}

impl Clone for SharedBeliefs {
    fn clone(&self) -> Self {
        SharedBeliefs {
            beliefs: self.beliefs.clone(),
            entropies: self.entropies.clone(),
            values: self.values.clone(),
            num_targets: self.num_targets,
            stale: self.stale.clone(),
        }
    }

    /// Reuses `self`'s storage, beliefs included (a world's reset, every episode of a batch).
    fn clone_from(&mut self, source: &Self) {
        self.beliefs.clone_from(&source.beliefs);
        self.entropies.clone_from(&source.entropies);
        self.values.clone_from(&source.values);
        self.num_targets = source.num_targets;
        self.stale.clone_from(&source.stale);
    }
}

impl SharedBeliefs {
    /// Beliefs at the priors, with their information values under every sensor.
    pub fn new(priors: Vec<Belief>, sensors: &[SensorModel]) -> Result<Self> {
        let num_targets = priors.len();
        let entropies = priors.iter().map(Belief::entropy).collect();
        let mut values = Vec::with_capacity(sensors.len() * num_targets);
        for sensor in sensors {
            for belief in &priors {
                values.push(belief.information_value(sensor)?);
            }
        }
        Ok(SharedBeliefs {
            beliefs: priors,
            entropies,
            values,
            num_targets,
            stale: Vec::new(),
        })
    }

    /// Bayes update of target `target` with the reading column `reading_index` of `sensor`
    /// (eq. (4)); returns the entropy removed, bits. V is recomputed at the next `refresh`.
    ///
    /// A reading drawn from the true class always has a posterior unless rounding has taken
    /// that class's probability to exactly 0; such a reading then carries no usable evidence and
    /// leaves the belief as it was (0 bits), so a step never fails halfway.
    pub fn update(
        &mut self,
        target: usize,
        reading_index: usize,
        sensor: &SensorModel,
    ) -> Result<f64> {
        match self.beliefs[target].bayes_update(reading_index, sensor) {
            Ok(()) => {}
            Err(Error::ImpossibleReading { .. }) => return Ok(0.0),
            Err(other) => return Err(other),
        }
        let before = self.entropies[target];
        self.entropies[target] = self.beliefs[target].entropy();
        let bits = before - self.entropies[target];
        if !self.stale.contains(&target) {
            self.stale.push(target);
        }
        Ok(bits)
    }

    /// Recomputes V for the targets updated since the last call, under every sensor.
    pub fn refresh(&mut self, sensors: &[SensorModel]) -> Result<()> {
        for target in self.stale.drain(..) {
            for (s, sensor) in sensors.iter().enumerate() {
                self.values[s * self.num_targets + target] =
                    self.beliefs[target].information_value(sensor)?;
            }
        }
        Ok(())
    }

    /// The belief of target `target`.
    pub fn belief(&self, target: usize) -> &Belief {
        &self.beliefs[target]
    }

    /// Entropy of target `target`'s belief, bits.
    pub fn entropy(&self, target: usize) -> f64 {
        self.entropies[target]
    }

    /// Sum of the targets' entropies, bits (paper Fig. 4).
    pub fn total_entropy(&self) -> f64 {
        self.entropies.iter().sum()
    }

    /// Cached V of target `target` under the sensor model `sensor` (index into the world's
    /// distinct models), bits. Up to date after [`refresh`](Self::refresh).
    pub fn value(&self, sensor: usize, target: usize) -> f64 {
        self.values[sensor * self.num_targets + target]
    }

    /// Snapshot validation: `num_targets` PMFs over `num_classes` classes, caches sized for
    /// `num_sensors` models, no update pending; the entropies are recomputed from the beliefs
    /// (a snapshot's cached numbers are not trusted; for a snapshot this engine wrote they are
    /// the same numbers), and every cached information value must lie in `[0, H]`, H the
    /// target's entropy: a mutual information never exceeds the entropy of the class (eq. (6),
    /// (7)). Recomputing the values instead would cost a restore about 15 times more.
    pub(crate) fn restore_checked(
        &mut self,
        num_targets: usize,
        num_sensors: usize,
        num_classes: usize,
    ) -> Result<()> {
        use crate::snapshot::check_len;
        check_len("targets", self.num_targets, num_targets)?;
        check_len("beliefs", self.beliefs.len(), num_targets)?;
        check_len("entropies", self.entropies.len(), num_targets)?;
        check_len(
            "information values",
            self.values.len(),
            num_sensors * num_targets,
        )?;
        for (i, belief) in self.beliefs.iter().enumerate() {
            belief.check_restorable(&format!("beliefs[{i}]"), num_classes)?;
        }
        // Between steps every update has been refreshed (a step refreshes before it returns).
        if !self.stale.is_empty() {
            return Err(crate::Error::Snapshot(
                "beliefs: updates pending a refresh (a state between steps has none)".into(),
            ));
        }
        for (entropy, belief) in self.entropies.iter_mut().zip(&self.beliefs) {
            *entropy = belief.entropy();
        }
        for (k, &value) in self.values.iter().enumerate() {
            let target = k % num_targets.max(1);
            let bound = self.entropies[target] + VALUE_TOLERANCE;
            if !(0.0..=bound).contains(&value) {
                return Err(crate::Error::Snapshot(format!(
                    "information value of target {target} under sensor {} is {value}, outside \
                     [0, H = {}] bits",
                    k / num_targets.max(1),
                    self.entropies[target]
                )));
            }
        }
        Ok(())
    }

    /// The cached entropies and information values, for tests that forge snapshots.
    #[cfg(test)]
    pub(crate) fn caches_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        (&mut self.entropies, &mut self.values)
    }

    /// The belief of target `target`, for tests that forge snapshots.
    #[cfg(test)]
    pub(crate) fn belief_mut(&mut self, target: usize) -> &mut Belief {
        &mut self.beliefs[target]
    }

    /// Number of targets.
    pub fn len(&self) -> usize {
        self.num_targets
    }

    /// Whether there are no targets.
    pub fn is_empty(&self) -> bool {
        self.num_targets == 0
    }
}

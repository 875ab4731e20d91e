//! What one UAV knows: its beliefs, the targets and obstacles it knows of, and which readings of
//! its teammates it holds. In `central` mode every UAV knows what the team knows; with
//! `communication.mode` `range` or `local` each reads its own [`Knowledge`](super::knowledge).
use super::beliefs::SharedBeliefs;
use super::state::World;
use crate::info::Belief;
use crate::Result;

impl World {
    /// Whether each UAV has knowledge of its own (`communication.mode` other than `central`).
    pub fn has_own_knowledge(&self) -> bool {
        self.knowledge.is_some()
    }

    /// The beliefs UAV `uav` holds (the team's while it holds every record).
    pub(super) fn beliefs_of(&self, uav: usize) -> &SharedBeliefs {
        match self.knowledge.as_ref().and_then(|k| k.own[uav].as_deref()) {
            Some(own) => &own.beliefs,
            None => &self.beliefs,
        }
    }

    /// Whether UAV `uav` knows of target `target` (unchecked indices).
    pub(super) fn knows_target(&self, uav: usize, target: usize) -> bool {
        match self.knowledge.as_ref().and_then(|k| k.own[uav].as_deref()) {
            Some(own) => own.target_known[target],
            None => self.target_known[target],
        }
    }

    /// Whether UAV `uav` knows of obstacle `obstacle` (unchecked indices).
    pub(super) fn knows_obstacle(&self, uav: usize, obstacle: usize) -> bool {
        match self.knowledge.as_ref().and_then(|k| k.own[uav].as_deref()) {
            Some(own) => own.obstacle_known[obstacle],
            None => self.obstacle_known[obstacle],
        }
    }

    /// Whether `viewer` knows that UAV `uav` has measured `target`: its own readings it always
    /// knows of; a teammate's once it holds that teammate's record of the reading.
    pub(super) fn knows_measured(&self, viewer: usize, uav: usize, target: usize) -> bool {
        let n = self.num_targets();
        match &self.knowledge {
            Some(k) if viewer != uav => k.holds_reading(viewer, uav, target, n),
            _ => self.measured_by[uav * n + target],
        }
    }

    /// UAV `uav`'s information value V for `target` as `viewer` sees it (bits, eq. (7)): 0 for a
    /// target `viewer` does not know of, 0 once `viewer` knows `uav` measured it (unless
    /// re-measurement is allowed), else V under `uav`'s sensor on `viewer`'s belief.
    pub(super) fn value_seen_by(&self, viewer: usize, uav: usize, target: usize) -> f64 {
        if !self.knows_target(viewer, target) {
            return 0.0;
        }
        if !self.scenario.allow_remeasurement && self.knows_measured(viewer, uav, target) {
            return 0.0;
        }
        self.beliefs_of(viewer)
            .value(self.fixed.compiled.uav_sensor[uav], target)
    }

    /// UAV `uav`'s [`information_value`](Self::information_value) and
    /// [`measured_by`](Self::measured_by) as a function of the target (an index below
    /// `num_targets`), with what depends on the UAV alone (whose knowledge it reads, its sensor,
    /// its row of readings) looked up once: an observation asks for every target. The same
    /// values as those two.
    pub(crate) fn own_target_view(&self, uav: usize) -> Result<impl Fn(usize) -> (f64, bool) + '_> {
        self.check_uav(uav)?;
        let n = self.num_targets();
        let (known, beliefs) = match self.knowledge.as_ref().and_then(|k| k.own[uav].as_deref()) {
            Some(own) => (own.target_known.as_slice(), &own.beliefs),
            None => (self.target_known.as_slice(), &self.beliefs),
        };
        // A UAV always knows of its own readings (`knows_measured` with viewer = uav).
        let measured = &self.measured_by[uav * n..(uav + 1) * n];
        let sensor = self.fixed.compiled.uav_sensor[uav];
        let allow_again = self.scenario.allow_remeasurement;
        Ok(move |target: usize| {
            let value = if !known[target] || (!allow_again && measured[target]) {
                0.0
            } else {
                beliefs.value(sensor, target)
            };
            (value, measured[target])
        })
    }

    /// UAV `uav`'s V for `target` on the team's knowledge (what a central station would say).
    pub(super) fn union_value(&self, uav: usize, target: usize) -> f64 {
        if !self.target_known[target] {
            return 0.0;
        }
        let num_targets = self.true_classes.len();
        if !self.scenario.allow_remeasurement && self.measured_by[uav * num_targets + target] {
            return 0.0;
        }
        self.beliefs
            .value(self.fixed.compiled.uav_sensor[uav], target)
    }

    /// UAV `uav`'s V for `target` on the team's knowledge, bits: the same as
    /// [`information_value`](Self::information_value) in `central` mode; for a privileged
    /// policy that reads what a central station would know.
    pub fn union_information_value(&self, uav: usize, target: usize) -> Result<f64> {
        self.check_uav(uav)?;
        self.check_target(target)?;
        Ok(self.union_value(uav, target))
    }

    /// Whether UAV `uav` knows of target `target` (itself or from a teammate).
    pub fn uav_knows_target(&self, uav: usize, target: usize) -> Result<bool> {
        self.check_uav(uav)?;
        self.check_target(target)?;
        Ok(self.knows_target(uav, target))
    }

    /// Whether UAV `uav` knows of obstacle `obstacle`.
    pub fn uav_knows_obstacle(&self, uav: usize, obstacle: usize) -> Result<bool> {
        self.check_uav(uav)?;
        self.check_obstacle(obstacle)?;
        Ok(self.knows_obstacle(uav, obstacle))
    }

    /// UAV `uav`'s belief of target `target`.
    pub fn uav_belief(&self, uav: usize, target: usize) -> Result<&Belief> {
        self.check_uav(uav)?;
        self.check_target(target)?;
        Ok(self.beliefs_of(uav).belief(target))
    }

    /// Entropy of UAV `uav`'s belief of target `target`, bits.
    pub fn uav_entropy(&self, uav: usize, target: usize) -> Result<f64> {
        self.check_uav(uav)?;
        self.check_target(target)?;
        Ok(self.beliefs_of(uav).entropy(target))
    }

    /// Sum of UAV `uav`'s entropies over the targets, bits.
    pub fn uav_total_entropy(&self, uav: usize) -> Result<f64> {
        self.check_uav(uav)?;
        Ok(self.beliefs_of(uav).total_entropy())
    }
}

#[cfg(test)]
mod tests {
    use crate::policies::{ApfTeam, TeamPolicy};
    use crate::scenario::{CommunicationMode, Scenario};
    use crate::world::World;

    /// `own_target_view` gives what `information_value` and `measured_by` give, for every UAV
    /// and target, along APF episodes with one team belief and with each UAV's own knowledge
    /// (where a teammate's measurement is not yet known and V differs between UAVs).
    #[test]
    fn the_view_is_information_value_and_measured_by() {
        for mode in [CommunicationMode::Central, CommunicationMode::Local] {
            let mut scenario = Scenario::builtin("paper_heterogeneous").unwrap();
            scenario.communication.mode = mode;
            let mut world = World::new(scenario).unwrap();
            world.reset(5);
            let r = world.num_uavs();
            let mut team = ApfTeam::new(r, 1);
            let mut actions = vec![[0.0; 4]; r];
            let mut measured_seen = false;
            for _ in 0..200 {
                if world.is_done() {
                    break;
                }
                team.act(&world, &mut actions).unwrap();
                world.step(&actions).unwrap();
                for uav in 0..r {
                    let view = world.own_target_view(uav).unwrap();
                    for t in 0..world.num_targets() {
                        let expected = (
                            world.information_value(uav, t).unwrap(),
                            world.measured_by(uav, t).unwrap(),
                        );
                        assert_eq!(view(t), expected, "{mode:?}, uav {uav}, target {t}");
                        measured_seen |= expected.1;
                    }
                }
            }
            assert!(measured_seen, "{mode:?}: the episodes measured something");
        }
    }
}

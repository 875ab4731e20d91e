//! The part of a world's snapshot that older snapshots of the same format do not carry: the
//! redundant-reading count and the per-UAV knowledge. It travels after the episode state (see
//! [`crate::snapshot::encode_with_tail`]); a snapshot without it reads as a `central` world with
//! no redundant readings. On restore every log, clock, flag, belief copy and radio counter is
//! checked against the installed state (docs/reliability.md lists the checks), and what can be
//! derived (first readings, components) is recomputed.
use serde::{Deserialize, Serialize};

use super::beliefs::SharedBeliefs;
use super::knowledge::{Knowledge, Record, NO_READING};
use super::World;
use crate::snapshot::check_len;
use crate::{Error, Result};

/// What a world's snapshot carries after its episode state.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(crate) struct WorldExtras {
    redundant_measurements: u64,
    knowledge: Option<Knowledge>,
}

fn corrupt(message: String) -> Error {
    Error::Snapshot(format!("communication: {message}"))
}

impl WorldExtras {
    /// The per-UAV knowledge, for tests that forge snapshots.
    #[cfg(test)]
    pub(crate) fn knowledge_mut(&mut self) -> Option<&mut Knowledge> {
        self.knowledge.as_mut()
    }
}

/// [`WorldExtras`] borrowed from a world, for writing (the same bytes, no copy of the logs and
/// beliefs).
#[derive(Serialize)]
pub(crate) struct WorldExtrasRef<'a> {
    redundant_measurements: u64,
    knowledge: Option<&'a Knowledge>,
}

impl World {
    /// The state a snapshot carries after the episode state, as a copy.
    #[cfg(test)]
    pub(crate) fn episode_extras(&self) -> WorldExtras {
        WorldExtras {
            redundant_measurements: self.redundant_measurements,
            knowledge: self.knowledge.as_deref().cloned(),
        }
    }

    /// The state a snapshot carries after the episode state, borrowed for writing.
    pub(crate) fn episode_extras_ref(&self) -> WorldExtrasRef<'_> {
        WorldExtrasRef {
            redundant_measurements: self.redundant_measurements,
            knowledge: self.knowledge.as_deref(),
        }
    }

    /// Checks `extras` against this world (its episode state already installed), recomputing
    /// what derives from the logs (first readings, components).
    pub(crate) fn check_episode_extras(&self, extras: &mut WorldExtras) -> Result<()> {
        if extras.redundant_measurements > self.measurements {
            return Err(corrupt(format!(
                "{} redundant readings among {} readings",
                extras.redundant_measurements, self.measurements
            )));
        }
        match (
            extras.knowledge.as_mut(),
            self.scenario.communication.per_uav(),
        ) {
            (None, false) => Ok(()),
            (Some(knowledge), true) => self.check_knowledge(knowledge),
            (None, true) => Err(corrupt(
                "the scenario gives each UAV its own knowledge, the snapshot has none".into(),
            )),
            (Some(_), false) => Err(corrupt(
                "the snapshot has per-UAV knowledge, the scenario's mode is central".into(),
            )),
        }
    }

    /// Installs extras that [`check_episode_extras`](Self::check_episode_extras) accepted (their
    /// belief copies have no update pending, so nothing is left to recompute).
    pub(crate) fn install_episode_extras(&mut self, extras: WorldExtras) {
        self.redundant_measurements = extras.redundant_measurements;
        self.knowledge = extras.knowledge.map(Box::new);
    }

    /// The invariants of per-UAV knowledge (see the module doc).
    fn check_knowledge(&self, k: &mut Knowledge) -> Result<()> {
        let (r, n, m) = (self.num_uavs(), self.num_targets(), self.num_obstacles());
        let nodes = r + usize::from(self.scenario.communication.ground_station.is_some());
        check_len("communication logs", k.logs.len(), r)?;
        check_len("communication copies", k.own.len(), r)?;
        check_len("vector clocks", k.clocks.len(), nodes * r)?;
        check_len("first readings", k.first_reading.len(), r * n)?;
        let compiled = &self.fixed.compiled;
        let apriori_targets: Vec<bool> = self.scenario.targets.iter().map(|t| t.known).collect();
        let apriori_obstacles: Vec<bool> =
            self.scenario.obstacles.iter().map(|o| o.known).collect();
        let (mut union_targets, mut union_obstacles) =
            (apriori_targets.clone(), apriori_obstacles.clone());
        k.first_reading.fill(NO_READING);
        for (origin, log) in k.logs.iter().enumerate() {
            let readings = compiled.sensors[compiled.uav_sensor[origin]].num_readings();
            for (position, record) in log.iter().enumerate() {
                let fits = match *record {
                    Record::Measurement { target, reading } => {
                        let fits = (target as usize) < n && (reading as usize) < readings;
                        if fits {
                            let first = &mut k.first_reading[origin * n + target as usize];
                            *first = (*first).min(position as u32);
                        }
                        fits
                    }
                    Record::TargetFound(t) => {
                        (t as usize) < n && {
                            union_targets[t as usize] = true;
                            true
                        }
                    }
                    Record::ObstacleFound(o) => {
                        (o as usize) < m && {
                            union_obstacles[o as usize] = true;
                            true
                        }
                    }
                };
                if !fits {
                    return Err(corrupt(format!(
                        "uav_{origin}'s record {position} names an object or reading that does \
                         not exist"
                    )));
                }
            }
        }
        if union_targets != self.target_known || union_obstacles != self.obstacle_known {
            return Err(corrupt(
                "the team's discovery flags differ from the discoveries in the logs".into(),
            ));
        }
        for uav in 0..r {
            for t in 0..n {
                let read = k.first_reading[uav * n + t] != NO_READING;
                if read != self.measured_by[uav * n + t] {
                    return Err(corrupt(format!(
                        "uav_{uav}'s log and measured_by disagree on target {t}"
                    )));
                }
            }
        }
        for node in 0..nodes {
            for origin in 0..r {
                let held = k.clocks[node * r + origin] as usize;
                let own_records = node == origin && held != k.logs[origin].len();
                if held > k.logs[origin].len() || own_records {
                    return Err(corrupt(format!(
                        "node {node} holds {held} of uav_{origin}'s {} records",
                        k.logs[origin].len()
                    )));
                }
            }
        }
        for uav in 0..r {
            let Some(own) = k.own[uav].as_deref_mut() else {
                if !k.holds_everything(uav) {
                    return Err(corrupt(format!(
                        "uav_{uav} reads the team's beliefs without holding every record"
                    )));
                }
                continue;
            };
            own.beliefs
                .restore_checked(n, compiled.sensors.len(), self.scenario.num_classes)
                .map_err(|e| corrupt(format!("uav_{uav}: {e}")))?;
            let (mut targets, mut obstacles) = (apriori_targets.clone(), apriori_obstacles.clone());
            for origin in 0..r {
                let held = k.clocks[uav * r + origin] as usize;
                for record in &k.logs[origin][..held] {
                    match *record {
                        Record::TargetFound(t) => targets[t as usize] = true,
                        Record::ObstacleFound(o) => obstacles[o as usize] = true,
                        Record::Measurement { .. } => {}
                    }
                }
            }
            if own.target_known != targets || own.obstacle_known != obstacles {
                return Err(corrupt(format!(
                    "uav_{uav}'s discovery flags differ from the records it holds"
                )));
            }
        }
        let latency = u64::from(self.scenario.communication.latency_steps);
        let mut previous = 0;
        for message in &k.in_flight {
            let arrives = message.deliver_at;
            let fits = (message.receiver as usize) < nodes
                && message.clock.len() == r
                && message
                    .clock
                    .iter()
                    .zip(&k.logs)
                    .all(|(&c, log)| c as usize <= log.len())
                && arrives > self.steps
                && arrives <= self.steps + latency
                && arrives >= previous;
            if !fits {
                return Err(corrupt(
                    "a message in flight names another node, holds records that were never \
                     taken, or arrives outside the latency"
                        .into(),
                ));
            }
            previous = arrives;
        }
        if k.in_flight.len() > nodes.saturating_mul(latency as usize) {
            return Err(corrupt(format!(
                "{} messages in flight, at most {} with this latency",
                k.in_flight.len(),
                nodes * latency as usize
            )));
        }
        let live = |node: usize| self.uavs.get(node).is_none_or(|u| u.alive);
        let links_fit = k.links.windows(2).all(|w| w[0] < w[1])
            && k.links.iter().all(|&(a, b)| {
                a < b && (b as usize) < nodes && live(a as usize) && live(b as usize)
            });
        if !links_fit {
            return Err(corrupt(
                "the link graph names nodes that do not exist or are down".into(),
            ));
        }
        super::radio::components(nodes, &k.links, &mut k.component);
        self.check_log_meaning(k)?;
        self.check_radio_counters(k)?;
        let everything: Vec<u32> = k.logs.iter().map(|log| log.len() as u32).collect();
        self.check_beliefs_follow_records(k, &everything, &self.beliefs)
            .map_err(|e| corrupt(format!("the team's beliefs: {e}")))?;
        for (uav, own) in k.own.iter().enumerate() {
            if let Some(own) = own.as_deref() {
                self.check_beliefs_follow_records(k, k.clock(uav), &own.beliefs)
                    .map_err(|e| corrupt(format!("uav_{uav}'s own beliefs: {e}")))?;
            }
        }
        Ok(())
    }

    /// What the logs say against what the world counted: each UAV's log holds exactly the
    /// readings it counted, of targets it knew of, and discovers each object at most once and
    /// only if it was not known a priori (a UAV never discovers what it knows of).
    fn check_log_meaning(&self, k: &Knowledge) -> Result<()> {
        let (n, m) = (self.num_targets(), self.num_obstacles());
        let mut found_target = vec![false; n];
        let mut found_obstacle = vec![false; m];
        for (origin, log) in k.logs.iter().enumerate() {
            found_target.fill(false);
            found_obstacle.fill(false);
            let knows = |t: usize| match k.own[origin].as_deref() {
                Some(own) => own.target_known[t],
                None => self.target_known[t],
            };
            let mut readings = 0u64;
            for (position, record) in log.iter().enumerate() {
                let repeated = match *record {
                    Record::Measurement { target, .. } => {
                        readings += 1;
                        if !knows(target as usize) {
                            return Err(corrupt(format!(
                                "uav_{origin}'s record {position} reads target {target}, which it \
                                 does not know of"
                            )));
                        }
                        false
                    }
                    Record::TargetFound(t) => {
                        let t = t as usize;
                        let again = found_target[t] || self.scenario.targets[t].known;
                        found_target[t] = true;
                        again
                    }
                    Record::ObstacleFound(o) => {
                        let o = o as usize;
                        let again = found_obstacle[o] || self.scenario.obstacles[o].known;
                        found_obstacle[o] = true;
                        again
                    }
                };
                if repeated {
                    return Err(corrupt(format!(
                        "uav_{origin}'s record {position} discovers an object known a priori or \
                         already discovered by it"
                    )));
                }
            }
            let counted = u64::from(self.uavs[origin].measurements);
            if readings != counted {
                return Err(corrupt(format!(
                    "uav_{origin}'s log holds {readings} readings, the world counted {counted}"
                )));
            }
        }
        Ok(())
    }

    /// The radio's counters against what the steps so far could produce: at most one message
    /// each way per candidate link and step, a record reaching each node at most once, a sync
    /// bringing at least one record, a dropped link losing at most every record of both ends.
    fn check_radio_counters(&self, k: &Knowledge) -> Result<()> {
        let s = &k.stats;
        let nodes = k.num_nodes() as u128;
        let per_step = nodes * nodes.saturating_sub(1) / 2;
        // Messages are sent at each step's end; links are formed there and at the reset.
        let steps = u128::from(self.steps);
        let records: u128 = k.logs.iter().map(|log| log.len() as u128).sum();
        let held: u128 = k.clocks.iter().map(|&c| u128::from(c)).sum();
        let (messages, dropped) = (u128::from(s.messages), u128::from(s.links_dropped));
        let fits = [
            (
                "messages",
                messages % 2 == 0 && messages / 2 <= steps * per_step,
            ),
            (
                "links_dropped",
                messages / 2 + dropped <= (steps + 1) * per_step,
            ),
            (
                "records_sent",
                u128::from(s.records_sent) <= held.saturating_sub(records),
            ),
            ("syncs", s.syncs <= s.records_sent),
            (
                "records_lost",
                u128::from(s.records_lost) <= 2 * records * dropped,
            ),
        ];
        if let Some((field, _)) = fits.iter().find(|(_, fits)| !fits) {
            return Err(corrupt(format!(
                "the radio counter {field} ({s:?}) is more than {} steps of {nodes} nodes and \
                 {records} records can produce",
                self.steps
            )));
        }
        Ok(())
    }

    /// Checks that `beliefs` are the priors times the likelihoods of the readings of each
    /// origin's log up to `held[origin]` (eq. (4)). Bayes updates commute, but the rounding of
    /// their product depends on the order they arrived in, so a target with readings is compared
    /// within [`BELIEF_TOLERANCE`] of the product in log order; a target without any is the
    /// prior exactly.
    fn check_beliefs_follow_records(
        &self,
        k: &Knowledge,
        held: &[u32],
        beliefs: &SharedBeliefs,
    ) -> std::result::Result<(), String> {
        let compiled = &self.fixed.compiled;
        let mut readings: Vec<(u32, u32, usize)> = Vec::new();
        for (origin, log) in k.logs.iter().enumerate() {
            for record in &log[..held[origin] as usize] {
                if let Record::Measurement { target, reading } = *record {
                    readings.push((target, reading, compiled.uav_sensor[origin]));
                }
            }
        }
        // Stable: each target's readings stay in origin, then log, order.
        readings.sort_by_key(|&(target, _, _)| target);
        let priors = &self.fixed.initial_beliefs;
        let mut next = 0;
        for t in 0..self.num_targets() {
            let prior = priors.belief(t);
            let stored = beliefs.belief(t).probabilities();
            let end = next + readings[next..].partition_point(|r| r.0 as usize == t);
            if next == end {
                if stored != prior.probabilities() {
                    return Err(format!(
                        "target {t} has no reading but its belief is not its prior"
                    ));
                }
                continue;
            }
            let mut expected = prior.clone();
            for &(_, reading, sensor) in &readings[next..end] {
                // As a world's update: a reading with no posterior leaves the belief as it was.
                match expected.bayes_update(reading as usize, &compiled.sensors[sensor]) {
                    Ok(()) | Err(Error::ImpossibleReading { .. }) => {}
                    Err(other) => return Err(other.to_string()),
                }
            }
            next = end;
            let gap = expected
                .probabilities()
                .iter()
                .zip(stored)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if gap > BELIEF_TOLERANCE {
                return Err(format!(
                    "target {t}'s belief is {gap} away from its prior times the likelihoods of \
                     its readings"
                ));
            }
        }
        Ok(())
    }
}

/// Largest difference allowed between a restored belief and the prior times the likelihoods of
/// its readings: the rounding of one order of Bayes updates against another is many orders of
/// magnitude below it, a belief that differs in meaning far above it.
const BELIEF_TOLERANCE: f64 = 1e-6;

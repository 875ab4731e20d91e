//! Taking records and catching up: how a reading or a discovery enters the team's knowledge and,
//! with per-UAV knowledge, the knowledge of the UAVs that receive it (see [`super::knowledge`]).
use super::events::ObjectRef;
use super::knowledge::{Knowledge, OwnKnowledge, Record};
use super::state::World;
use crate::info::SensorModel;
use crate::Result;

impl Knowledge {
    /// The nodes that receive a record `origin` takes now, into `out`: its live component when
    /// records flood within the step (`flood`), else `origin` alone.
    fn receivers(&self, origin: usize, flood: bool, alive: &[bool], out: &mut Vec<usize>) {
        out.clear();
        if !flood {
            out.push(origin);
            return;
        }
        let r = self.num_uavs();
        let own_component = self.component[origin];
        out.extend(
            (0..self.num_nodes())
                .filter(|&n| self.component[n] == own_component && (n >= r || alive[n])),
        );
    }

    /// Gives every UAV that reads the union but does not receive the next record a copy of the
    /// union as it is now (before the record).
    fn copy_union_for_the_rest(
        &mut self,
        receivers: &[usize],
        union: &super::beliefs::SharedBeliefs,
        target_known: &[bool],
        obstacle_known: &[bool],
    ) {
        for (uav, own) in self.own.iter_mut().enumerate() {
            if own.is_none() && !receivers.contains(&uav) {
                *own = Some(Box::new(OwnKnowledge {
                    beliefs: union.clone(),
                    target_known: target_known.to_vec(),
                    obstacle_known: obstacle_known.to_vec(),
                }));
            }
        }
    }

    /// The nodes that receive a record `origin` takes now (see [`receivers`](Self::receivers)),
    /// after every UAV that reads the union but does not receive it got its own copy of the
    /// union as it is before the record (`union`: the team's beliefs and discovery flags).
    fn prepare_receivers(
        &mut self,
        origin: usize,
        flood: bool,
        alive: &[bool],
        union: (&super::beliefs::SharedBeliefs, &[bool], &[bool]),
    ) -> Vec<usize> {
        let mut receivers = Vec::new();
        self.receivers(origin, flood, alive, &mut receivers);
        self.copy_union_for_the_rest(&receivers, union.0, union.1, union.2);
        receivers
    }

    /// Appends `record` to `origin`'s log; every receiver now holds it.
    fn append(&mut self, origin: usize, record: Record, receivers: &[usize], num_targets: usize) {
        let r = self.num_uavs();
        let position = self.logs[origin].len() as u32;
        if let Record::Measurement { target, .. } = record {
            let first = &mut self.first_reading[origin * num_targets + target as usize];
            *first = (*first).min(position);
        }
        self.logs[origin].push(record);
        for &node in receivers {
            self.clocks[node * r + origin] += 1;
        }
        let others = receivers.len().saturating_sub(1) as u64;
        self.stats.records_sent = self.stats.records_sent.saturating_add(others);
    }
}

/// Applies `record` (taken by a UAV with sensor `sensor`) to a UAV's own copy.
fn apply(own: &mut OwnKnowledge, record: Record, sensor: &SensorModel) -> Result<()> {
    match record {
        Record::Measurement { target, reading } => {
            own.beliefs
                .update(target as usize, reading as usize, sensor)?;
        }
        Record::TargetFound(t) => own.target_known[t as usize] = true,
        Record::ObstacleFound(o) => own.obstacle_known[o as usize] = true,
    }
    Ok(())
}

impl World {
    /// UAV `origin` reads target `target` (column `reading` of its sensor model): the team
    /// belief takes the reading (eq. (4)), and with per-UAV knowledge so do the UAVs that
    /// receive it. Returns the entropy removed from `origin`'s own belief and from the team's,
    /// bits (the same number while `origin` holds every record).
    pub(super) fn take_reading(
        &mut self,
        origin: usize,
        target: usize,
        reading: usize,
    ) -> Result<(f64, f64)> {
        let fixed = &*self.fixed;
        let sensor = &fixed.compiled.sensors[fixed.compiled.uav_sensor[origin]];
        let Some(knowledge) = self.knowledge.as_deref_mut() else {
            let bits = self.beliefs.update(target, reading, sensor)?;
            return Ok((bits, bits));
        };
        let alive: Vec<bool> = self.uavs.iter().map(|u| u.alive).collect();
        let flood = self.scenario.communication.floods_within_step();
        let receivers = knowledge.prepare_receivers(
            origin,
            flood,
            &alive,
            (&self.beliefs, &self.target_known, &self.obstacle_known),
        );
        let union_bits = self.beliefs.update(target, reading, sensor)?;
        let mut own_bits = union_bits;
        for &node in &receivers {
            if let Some(own) = knowledge.own.get_mut(node).and_then(|o| o.as_deref_mut()) {
                let bits = own.beliefs.update(target, reading, sensor)?;
                if node == origin {
                    own_bits = bits;
                }
            }
        }
        let record = Record::Measurement {
            target: target as u32,
            reading: reading as u32,
        };
        knowledge.append(origin, record, &receivers, self.true_classes.len());
        Ok((own_bits, union_bits))
    }

    /// UAV `origin` discovers `object` (one it did not know of).
    pub(super) fn take_discovery(&mut self, origin: usize, object: ObjectRef) {
        let record = match object {
            ObjectRef::Target(t) => Record::TargetFound(t as u32),
            ObjectRef::Obstacle(o) => Record::ObstacleFound(o as u32),
        };
        let Some(knowledge) = self.knowledge.as_deref_mut() else {
            match object {
                ObjectRef::Target(t) => self.target_known[t] = true,
                ObjectRef::Obstacle(o) => self.obstacle_known[o] = true,
            }
            return;
        };
        let alive: Vec<bool> = self.uavs.iter().map(|u| u.alive).collect();
        let flood = self.scenario.communication.floods_within_step();
        let receivers = knowledge.prepare_receivers(
            origin,
            flood,
            &alive,
            (&self.beliefs, &self.target_known, &self.obstacle_known),
        );
        match object {
            ObjectRef::Target(t) => self.target_known[t] = true,
            ObjectRef::Obstacle(o) => self.obstacle_known[o] = true,
        }
        for &node in &receivers {
            if let Some(own) = knowledge.own.get_mut(node).and_then(|o| o.as_deref_mut()) {
                match object {
                    ObjectRef::Target(t) => own.target_known[t] = true,
                    ObjectRef::Obstacle(o) => own.obstacle_known[o] = true,
                }
            }
        }
        knowledge.append(origin, record, &receivers, self.true_classes.len());
    }

    /// Brings node `node` up to `clock` with the records of the logs it lacks; returns how many
    /// it received. A UAV that then holds every record reads the union again.
    pub(super) fn catch_up(&mut self, node: usize, clock: &[u32]) -> Result<u64> {
        let fixed = &*self.fixed;
        let Some(knowledge) = self.knowledge.as_deref_mut() else {
            return Ok(0);
        };
        let r = knowledge.num_uavs();
        let mut received = 0u64;
        for (origin, &offered) in clock.iter().enumerate().take(r) {
            let held = knowledge.clocks[node * r + origin] as usize;
            let to = (offered as usize).min(knowledge.logs[origin].len());
            if to <= held {
                continue;
            }
            if let Some(own) = knowledge.own.get_mut(node).and_then(|o| o.as_deref_mut()) {
                let sensor = &fixed.compiled.sensors[fixed.compiled.uav_sensor[origin]];
                for &record in &knowledge.logs[origin][held..to] {
                    apply(own, record, sensor)?;
                }
            }
            knowledge.clocks[node * r + origin] = to as u32;
            received += (to - held) as u64;
        }
        if node < r && knowledge.own[node].is_some() && knowledge.holds_everything(node) {
            knowledge.own[node] = None;
        }
        knowledge.stats.records_sent = knowledge.stats.records_sent.saturating_add(received);
        if received > 0 {
            knowledge.stats.syncs = knowledge.stats.syncs.saturating_add(1);
        }
        Ok(received)
    }
}

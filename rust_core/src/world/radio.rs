//! The radio (`communication.mode = "range"`): the link graph of a step and the exchange of
//! records over it at the step's end, with drops, latency and relaying.
use parry3d_f64::na::Point3;
use rand::Rng;

use super::events::{Event, StepOutcome};
use super::knowledge::Message;
use super::state::{obstacle_groups, World};
use crate::geometry::segment_blocked;
use crate::scenario::{CommunicationMode, RelayMode};
use crate::Result;

/// The smallest node of each node's component, given the links (union-find by smallest root).
pub(super) fn components(nodes: usize, links: &[(u32, u32)], out: &mut Vec<u32>) {
    out.clear();
    out.extend(0..nodes as u32);
    fn root(parent: &mut [u32], mut n: u32) -> u32 {
        while parent[n as usize] != n {
            let up = parent[parent[n as usize] as usize];
            parent[n as usize] = up;
            n = up;
        }
        n
    }
    for &(a, b) in links {
        let (ra, rb) = (root(out, a), root(out, b));
        let (low, high) = (ra.min(rb), ra.max(rb));
        out[high as usize] = low;
    }
    for n in 0..nodes as u32 {
        let r = root(out, n);
        out[n as usize] = r;
    }
}

impl World {
    /// Whether radio node `node` is on the air (a live UAV, or the ground station).
    fn node_live(&self, node: usize) -> bool {
        self.uavs.get(node).is_none_or(|u| u.alive)
    }

    /// Where radio node `node`'s antenna is, m.
    fn node_position(&self, node: usize) -> Point3<f64> {
        match self.uavs.get(node) {
            Some(uav) => Point3::from(uav.pose.translation.vector),
            None => {
                let station = self.scenario.communication.ground_station.as_ref();
                Point3::from(station.map_or([0.0; 3], |s| s.position))
            }
        }
    }

    /// This step's link graph from where the nodes are now: two live nodes within range (the
    /// station's radius for a UAV-station link), with a clear line of sight if required, each
    /// link lost with `drop_probability` (one draw per candidate link, in node order, only when
    /// that probability is positive).
    pub(super) fn form_links(&mut self) {
        let Some(knowledge) = self.knowledge.as_deref() else {
            return;
        };
        let spec = &self.scenario.communication;
        let r = self.uavs.len();
        let nodes = knowledge.num_nodes();
        let mut links = Vec::new();
        let (mut lost, mut dropped) = (0u64, 0u64);
        if spec.mode == CommunicationMode::Range {
            let fixed = &*self.fixed;
            let [(static_set, _), (moving_set, _)] =
                obstacle_groups(fixed, &self.moving_poses, &self.moving_phase);
            let sets = [static_set, moving_set];
            let station_radius = spec.ground_station.as_ref().map_or(0.0, |s| s.radius);
            let live: Vec<bool> = (0..nodes).map(|n| self.node_live(n)).collect();
            let at: Vec<Point3<f64>> = (0..nodes).map(|n| self.node_position(n)).collect();
            for a in (0..nodes).filter(|&a| live[a]) {
                let pa = at[a];
                for b in (a + 1..nodes).filter(|&b| live[b]) {
                    let pb = at[b];
                    let radius = if b >= r { station_radius } else { spec.radius };
                    if (pb - pa).norm() > radius
                        || (spec.line_of_sight && segment_blocked(&pa, &pb, &sets))
                    {
                        continue;
                    }
                    if spec.drop_probability > 0.0
                        && self.rng.random::<f64>() < spec.drop_probability
                    {
                        lost += knowledge.missing(a, knowledge.clock(b))
                            + knowledge.missing(b, knowledge.clock(a));
                        dropped += 1;
                        continue;
                    }
                    links.push((a as u32, b as u32));
                }
            }
        }
        let knowledge = self.knowledge.as_deref_mut().expect("checked above");
        components(nodes, &links, &mut knowledge.component);
        knowledge.links = links;
        knowledge.stats.records_lost = knowledge.stats.records_lost.saturating_add(lost);
        knowledge.stats.links_dropped = knowledge.stats.links_dropped.saturating_add(dropped);
    }

    /// The exchange at the end of a step: messages due now arrive, the link graph is formed from
    /// where the nodes are, and every live node sends what it holds over it (to its whole
    /// component, or to its neighbours with `relay = "hop"`), arriving now or `latency_steps`
    /// later. Syncs are reported in `outcome`.
    pub(super) fn exchange(&mut self, mut outcome: Option<&mut StepOutcome>) -> Result<()> {
        if self.knowledge.is_none() {
            return Ok(());
        }
        let last_substep = self.fixed.compiled.substeps.saturating_sub(1);
        let mut deliveries: Vec<(usize, Vec<u32>)> = Vec::new();
        let knowledge = self.knowledge.as_deref_mut().expect("checked above");
        while knowledge
            .in_flight
            .front()
            .is_some_and(|m| m.deliver_at <= self.steps)
        {
            let message = knowledge.in_flight.pop_front().expect("checked");
            deliveries.push((message.receiver as usize, message.clock));
        }
        for (node, clock) in deliveries.drain(..) {
            if self.node_live(node) {
                let received = self.catch_up(node, &clock)?;
                report(&mut outcome, node, self.uavs.len(), received, last_substep);
            }
        }
        self.form_links();
        let spec = &self.scenario.communication;
        let (relay, latency) = (spec.relay, spec.latency_steps);
        let knowledge = self.knowledge.as_deref_mut().expect("checked above");
        // Saturating: a counter stops at u64::MAX instead of wrapping (also for a restored one).
        let sent = 2 * knowledge.links.len() as u64;
        knowledge.stats.messages = knowledge.stats.messages.saturating_add(sent);
        let nodes = knowledge.num_nodes();
        let r = knowledge.num_uavs();
        // What each live node is sent: the elementwise maximum of its component's clocks, or of
        // its own and its neighbours' (all read before anything is applied).
        let mut offered: Vec<u32> = knowledge.clocks.clone();
        match relay {
            RelayMode::Component => {
                for node in 0..nodes {
                    let root = knowledge.component[node] as usize;
                    if root != node {
                        for origin in 0..r {
                            let value = offered[node * r + origin];
                            let best = &mut offered[root * r + origin];
                            *best = (*best).max(value);
                        }
                    }
                }
                for node in 0..nodes {
                    let root = knowledge.component[node] as usize;
                    if root != node {
                        offered.copy_within(root * r..(root + 1) * r, node * r);
                    }
                }
            }
            RelayMode::Hop => {
                for &(a, b) in &knowledge.links {
                    let (a, b) = (a as usize, b as usize);
                    for origin in 0..r {
                        let (ca, cb) = (
                            knowledge.clocks[a * r + origin],
                            knowledge.clocks[b * r + origin],
                        );
                        offered[a * r + origin] = offered[a * r + origin].max(cb);
                        offered[b * r + origin] = offered[b * r + origin].max(ca);
                    }
                }
            }
        }
        let live: Vec<bool> = (0..nodes).map(|n| self.node_live(n)).collect();
        for node in (0..nodes).filter(|&n| live[n]) {
            let knowledge = self.knowledge.as_deref_mut().expect("checked above");
            let clock = &offered[node * r..(node + 1) * r];
            if knowledge.missing(node, clock) == 0 {
                continue;
            }
            if latency == 0 {
                let received = self.catch_up(node, clock)?;
                report(&mut outcome, node, r, received, last_substep);
            } else {
                knowledge.in_flight.push_back(Message {
                    receiver: node as u32,
                    deliver_at: self.steps + u64::from(latency),
                    clock: clock.to_vec(),
                });
            }
        }
        self.refresh_own_beliefs()
    }

    /// Recomputes the information values of the UAVs' own copies where their beliefs changed.
    pub(super) fn refresh_own_beliefs(&mut self) -> Result<()> {
        let sensors = &self.fixed.compiled.sensors;
        if let Some(knowledge) = self.knowledge.as_deref_mut() {
            for own in knowledge.own.iter_mut().flatten() {
                own.beliefs.refresh(sensors)?;
            }
        }
        Ok(())
    }
}

/// Reports a sync of `received` records at UAV `node` (the station's are not events).
fn report(
    outcome: &mut Option<&mut StepOutcome>,
    node: usize,
    num_uavs: usize,
    received: u64,
    substep: u32,
) {
    if let Some(outcome) = outcome.as_deref_mut() {
        if node < num_uavs && received > 0 {
            outcome.events.push(Event::Sync {
                uav: node,
                records: received,
                substep,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::components;

    #[test]
    fn components_take_the_smallest_member() {
        let mut out = Vec::new();
        // 0-3, 3-4 and 1-2; 5 alone.
        components(6, &[(0, 3), (1, 2), (3, 4)], &mut out);
        assert_eq!(out, vec![0, 1, 1, 0, 0, 5]);
        components(3, &[], &mut out);
        assert_eq!(out, vec![0, 1, 2]);
    }
}

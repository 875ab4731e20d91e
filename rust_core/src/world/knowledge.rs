//! Each UAV's own knowledge (`communication.mode` `range` or `local`): the records every UAV
//! took itself, one log per originating UAV, and a vector clock per radio node (the UAVs, then
//! the ground station) of how many records of each origin it holds.
//!
//! A UAV's beliefs are the priors times the likelihoods of the readings it holds (eq. (4));
//! Bayes updates commute, so the order in which records arrive does not change the posterior.
//! Records of one origin are applied in their log order and a clock only grows, so a record is
//! never applied twice, and a sync that was lost is caught up by the next one.
//!
//! The union of all logs is the world's team belief (what a central station would hold), which
//! the world keeps updated as in `central` mode. A UAV that holds every record reads the union
//! itself (its copy is `None`); it gets a copy of its own the first time a record is taken that
//! it does not receive. That keeps the exact `central` numbers wherever knowledge is complete, and
//! costs nothing per UAV while it is.
use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::beliefs::SharedBeliefs;

/// One thing a UAV learned itself, as it travels between UAVs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Record {
    /// A reading of `target`: column `reading` of the originating UAV's sensor model.
    Measurement {
        /// The target's index.
        target: u32,
        /// The reading's column in the originating UAV's sensor model.
        reading: u32,
    },
    /// The originating UAV discovered target `0`.
    TargetFound(u32),
    /// The originating UAV discovered obstacle `0`.
    ObstacleFound(u32),
}

/// A UAV's own copy of the knowledge, while it differs from the union.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct OwnKnowledge {
    pub(crate) beliefs: SharedBeliefs,
    pub(crate) target_known: Vec<bool>,
    pub(crate) obstacle_known: Vec<bool>,
}

/// What node `receiver` will hold (per origin) once a message sent with latency arrives.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct Message {
    pub(crate) receiver: u32,
    /// The decision step (the world's step count) at whose end it arrives.
    pub(crate) deliver_at: u64,
    pub(crate) clock: Vec<u32>,
}

/// Counters of the radio traffic of an episode.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CommunicationStats {
    /// Messages sent: two per live link and step (one each way).
    pub messages: u64,
    /// Records that reached a node that did not hold them yet.
    pub records_sent: u64,
    /// Records that a dropped link would have carried (what either end lacked of the other's).
    pub records_lost: u64,
    /// Syncs: a node receiving at least one new record in one exchange.
    pub syncs: u64,
    /// Links of the step's graph that were dropped (`drop_probability`).
    pub links_dropped: u64,
}

/// The per-UAV knowledge of a world with a radio (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Knowledge {
    /// Per UAV: its own copy, or `None` while it holds every record (it reads the union).
    pub(crate) own: Vec<Option<Box<OwnKnowledge>>>,
    /// `clocks[node * num_uavs + origin]`: records of `origin` that `node` holds (nodes: the
    /// UAVs, then the ground station).
    pub(crate) clocks: Vec<u32>,
    /// Per originating UAV, the records it took, in order.
    pub(crate) logs: Vec<Vec<Record>>,
    /// `first_reading[origin * num_targets + target]`: the log position of `origin`'s first
    /// reading of `target` (`u32::MAX`: none), so that who knows of a reading is one comparison.
    pub(crate) first_reading: Vec<u32>,
    /// Messages on their way, in the order they arrive.
    pub(crate) in_flight: VecDeque<Message>,
    /// This step's live links `(a, b)`, `a < b` (node indices).
    pub(crate) links: Vec<(u32, u32)>,
    /// This step's connected component of each node (the smallest node index in it).
    pub(crate) component: Vec<u32>,
    pub(crate) stats: CommunicationStats,
}

/// A missing first reading.
pub(crate) const NO_READING: u32 = u32::MAX;

impl Knowledge {
    /// Empty knowledge for `num_uavs` UAVs (`nodes` radio nodes) and `num_targets` targets.
    pub(crate) fn new(num_uavs: usize, nodes: usize, num_targets: usize) -> Self {
        let mut knowledge = Knowledge {
            own: Vec::new(),
            clocks: Vec::new(),
            logs: vec![Vec::new(); num_uavs],
            first_reading: Vec::new(),
            in_flight: VecDeque::new(),
            links: Vec::new(),
            component: Vec::new(),
            stats: CommunicationStats::default(),
        };
        knowledge.reset(nodes, num_targets);
        knowledge
    }

    /// Back to an episode's start: every node holds exactly the priors (the union).
    pub(crate) fn reset(&mut self, nodes: usize, num_targets: usize) {
        let r = self.logs.len();
        self.own.clear();
        self.own.resize_with(r, || None);
        self.clocks.clear();
        self.clocks.resize(nodes * r, 0);
        for log in &mut self.logs {
            log.clear();
        }
        self.first_reading.clear();
        self.first_reading.resize(r * num_targets, NO_READING);
        self.in_flight.clear();
        self.links.clear();
        self.component.clear();
        self.component.extend(0..nodes as u32);
        self.stats = CommunicationStats::default();
    }

    pub(crate) fn num_uavs(&self) -> usize {
        self.logs.len()
    }

    pub(crate) fn num_nodes(&self) -> usize {
        self.clocks.len() / self.num_uavs().max(1)
    }

    /// Node `node`'s vector clock.
    pub(crate) fn clock(&self, node: usize) -> &[u32] {
        let r = self.num_uavs();
        &self.clocks[node * r..(node + 1) * r]
    }

    /// Whether node `node` holds every record taken so far.
    pub(crate) fn holds_everything(&self, node: usize) -> bool {
        self.clock(node)
            .iter()
            .zip(&self.logs)
            .all(|(&held, log)| held as usize == log.len())
    }

    /// Whether `viewer` holds `uav`'s first reading of `target` (`num_targets` per origin).
    pub(crate) fn holds_reading(
        &self,
        viewer: usize,
        uav: usize,
        target: usize,
        num_targets: usize,
    ) -> bool {
        self.first_reading[uav * num_targets + target] < self.clocks[viewer * self.num_uavs() + uav]
    }

    /// Records `clock` adds to node `node`'s (its positive part, summed over origins).
    pub(crate) fn missing(&self, node: usize, clock: &[u32]) -> u64 {
        self.clock(node)
            .iter()
            .zip(clock)
            .map(|(&held, &offered)| u64::from(offered.saturating_sub(held)))
            .sum()
    }
}

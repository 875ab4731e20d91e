//! Measures of the team's knowledge against each UAV's: what a central station would know (the
//! union), the UAVs' own entropies, their disagreement with the union, redundant readings and
//! the radio's traffic.
use super::knowledge::{CommunicationStats, Record};
use super::state::World;
use crate::info::divergence_bits;

impl World {
    /// Mean over the UAVs of the sum of their own entropies, bits (the team's total entropy in
    /// `central` mode).
    pub fn mean_own_entropy(&self) -> f64 {
        let r = self.uavs.len().max(1) as f64;
        (0..self.uavs.len())
            .map(|j| self.beliefs_of(j).total_entropy())
            .sum::<f64>()
            / r
    }

    /// Disagreement with the team, bits: the mean over the UAVs of `Σ_t D_KL(union_t ‖ own_t)`,
    /// the bits a UAV's own belief lacks of what the union of all logs knows (0 in `central`
    /// mode and for a UAV holding every record). Always finite: a class the UAV's belief rules
    /// out but the union's does not (a UAV certain of a wrong class) counts as the smallest
    /// positive probability, 2^-1074 (see [`divergence_bits`]), so each target adds at most
    /// 1074 bits.
    pub fn disagreement(&self) -> f64 {
        let Some(knowledge) = self.knowledge.as_deref() else {
            return 0.0;
        };
        let r = self.uavs.len().max(1) as f64;
        let mut total = 0.0;
        for own in knowledge.own.iter().flatten() {
            for t in 0..self.num_targets() {
                let union = self.beliefs.belief(t).probabilities();
                let mine = own.beliefs.belief(t).probabilities();
                total += divergence_bits(union, mine);
            }
        }
        total / r
    }

    /// Readings of a target whose team entropy was already at or below
    /// `communication.resolved_entropy` when it was read.
    pub fn redundant_measurements(&self) -> u64 {
        self.redundant_measurements
    }

    /// The radio's traffic in this episode (zeros without a radio).
    pub fn communication_stats(&self) -> CommunicationStats {
        self.knowledge
            .as_deref()
            .map_or_else(CommunicationStats::default, |k| k.stats)
    }

    /// This step's live links `(a, b)`, `a < b`, between radio nodes: the UAVs `0..num_uavs`,
    /// then the ground station (`num_uavs`). Empty in `central` and `local` mode.
    pub fn links(&self) -> Vec<(usize, usize)> {
        self.knowledge.as_deref().map_or_else(Vec::new, |k| {
            k.links
                .iter()
                .map(|&(a, b)| (a as usize, b as usize))
                .collect()
        })
    }

    /// Whether UAVs `a` and `b` are in contact now: always in `central` mode, never (but with
    /// themselves) in `local`, in `range` when this step's link graph connects them.
    pub fn in_contact(&self, a: usize, b: usize) -> bool {
        match self.knowledge.as_deref() {
            None => true,
            Some(k) => {
                a == b
                    || (a < k.component.len()
                        && b < k.component.len()
                        && k.component[a] == k.component[b])
            }
        }
    }

    /// The records UAV `origin` took, in order (`None` without per-UAV knowledge or for a UAV
    /// that does not exist).
    pub fn records(&self, origin: usize) -> Option<&[Record]> {
        let knowledge = self.knowledge.as_deref()?;
        knowledge.logs.get(origin).map(Vec::as_slice)
    }

    /// Records of each originating UAV that radio node `node` holds (its vector clock), or
    /// `None` without per-UAV knowledge or for a node that does not exist.
    pub fn vector_clock(&self, node: usize) -> Option<Vec<u32>> {
        let knowledge = self.knowledge.as_deref()?;
        (node < knowledge.num_nodes()).then(|| knowledge.clock(node).to_vec())
    }
}

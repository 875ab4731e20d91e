/// How long each target has been continuously measurable by one UAV, in physics sub-steps
/// (the paper's measuring mode). Sparse: only currently measurable targets are stored.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DwellTimer {
    /// (target, consecutive measurable sub-steps), sorted by target.
    counts: Vec<(usize, u32)>,
}

impl DwellTimer {
    /// Advances one sub-step. `measurable` lists the targets measurable in this sub-step, sorted
    /// ascending; every other target's count restarts from zero. Returns (appends to `completed`)
    /// the targets whose count reaches `needed` in this sub-step, and restarts their counts so that
    /// another measurement of the same target needs a whole new dwell.
    pub fn advance(&mut self, measurable: &[usize], needed: u32, completed: &mut Vec<usize>) {
        let mut next = Vec::with_capacity(measurable.len());
        let mut old = self.counts.iter().peekable();
        for &target in measurable {
            while old.peek().is_some_and(|(t, _)| *t < target) {
                old.next();
            }
            let previous = match old.peek() {
                Some(&&(t, count)) if t == target => count,
                _ => 0,
            };
            let count = previous + 1;
            if count >= needed {
                completed.push(target);
                next.push((target, 0));
            } else {
                next.push((target, count));
            }
        }
        self.counts = next;
    }

    /// Sub-steps target `target` has been continuously measurable (0 if it is not).
    pub fn count(&self, target: usize) -> u32 {
        self.counts
            .binary_search_by_key(&target, |(t, _)| *t)
            .map(|i| self.counts[i].1)
            .unwrap_or(0)
    }

    /// Snapshot validation: targets strictly ascending and below `num_targets`, every count
    /// below `needed` (a count that reaches it completes a measurement and restarts at 0).
    pub(crate) fn check_restorable(&self, num_targets: usize, needed: u32) -> crate::Result<()> {
        let ordered = self.counts.windows(2).all(|w| w[0].0 < w[1].0);
        if !ordered || self.counts.iter().any(|(t, _)| *t >= num_targets) {
            return Err(crate::Error::Snapshot(format!(
                "dwell counters name targets outside 0..{num_targets} or out of order"
            )));
        }
        if let Some(&(t, count)) = self.counts.iter().find(|(_, c)| *c >= needed.max(1)) {
            return Err(crate::Error::Snapshot(format!(
                "the dwell counter of target {t} is {count} sub-steps, a measurement completes \
                 at {needed}"
            )));
        }
        Ok(())
    }

    /// A timer with these counts, for tests that forge snapshots.
    #[cfg(test)]
    pub(crate) fn from_counts(counts: Vec<(usize, u32)>) -> Self {
        DwellTimer { counts }
    }

    /// Forgets every count.
    pub fn clear(&mut self) {
        self.counts.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn completes_on_the_needed_substep_and_restarts_on_interruption() {
        let mut timer = DwellTimer::default();
        let mut done = Vec::new();
        for _ in 0..2 {
            timer.advance(&[3, 7], 3, &mut done);
        }
        assert!(done.is_empty());
        assert_eq!(timer.count(7), 2);
        // Target 3 drops out for one sub-step; 7 completes on its third.
        timer.advance(&[7], 3, &mut done);
        assert_eq!(done, vec![7]);
        assert_eq!(timer.count(3), 0);
        done.clear();
        timer.advance(&[3], 3, &mut done);
        timer.advance(&[3], 3, &mut done);
        assert!(done.is_empty());
        timer.advance(&[3], 3, &mut done);
        assert_eq!(done, vec![3]);
    }
}

/// Scores closer than this (bits) count as equal: a candidate must gain more than float noise.
const SCORE_TOLERANCE: f64 = 1e-9;

/// A candidate's rollout scores against the base goal's over the same (common) rollouts: the
/// mean of the paired differences and its standard error (the sample standard deviation over
/// √n; 0 for a single rollout, where no spread can be estimated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairedDifference {
    /// Mean of `candidate[m] − base[m]`, bits.
    pub mean: f64,
    /// Standard error of that mean, bits.
    pub standard_error: f64,
}

impl PairedDifference {
    /// The paired difference of `candidate` and `base` (equal lengths, at least one).
    pub fn new(candidate: &[f64], base: &[f64]) -> PairedDifference {
        debug_assert!(candidate.len() == base.len() && !base.is_empty());
        let n = base.len() as f64;
        let differences = candidate.iter().zip(base).map(|(c, b)| c - b);
        let mean = differences.clone().sum::<f64>() / n;
        let standard_error = if base.len() < 2 {
            0.0
        } else {
            let squares: f64 = differences.map(|d| (d - mean).powi(2)).sum();
            (squares / (n - 1.0) / n).sqrt()
        };
        PairedDifference {
            mean,
            standard_error,
        }
    }

    /// Whether the candidate is to replace the base goal: better by more than one standard
    /// error (and by more than float noise). The switch that makes the planner never worse than
    /// its base policy up to the noise of its estimates (the multi-agent rollout's cost
    /// improvement, Bertsekas 2019).
    pub fn switches(&self) -> bool {
        self.mean > self.standard_error.max(SCORE_TOLERANCE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_standard_error_match_the_textbook_formulas() {
        // Differences 1, 2, 3, 6: mean 3, sample variance (4 + 1 + 0 + 9) / 3, se √(14/3/4).
        let d = PairedDifference::new(&[2.0, 4.0, 6.0, 10.0], &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(d.mean, 3.0);
        assert!((d.standard_error - (14.0f64 / 3.0 / 4.0).sqrt()).abs() < 1e-15);
        assert!(d.switches());
    }

    #[test]
    fn a_gain_within_one_standard_error_or_none_keeps_the_base_goal() {
        // Differences +3, −2: mean 0.5, se 2.5.
        assert!(!PairedDifference::new(&[4.0, 1.0], &[1.0, 3.0]).switches());
        // Identical rollouts: no gain, no switch.
        assert!(!PairedDifference::new(&[1.0, 2.0], &[1.0, 2.0]).switches());
        // One rollout: any gain beyond float noise switches; a loss never does.
        assert!(PairedDifference::new(&[1.5], &[1.0]).switches());
        assert!(!PairedDifference::new(&[1.0 + 1e-12], &[1.0]).switches());
        assert!(!PairedDifference::new(&[0.5], &[1.0]).switches());
    }
}

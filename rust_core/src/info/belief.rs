use super::entropy::entropy_bits;
use super::information::{expected_posterior_entropy_per_class, information_value};
use super::sensor_model::{check_class_count, check_pmf, SensorModel};
use crate::{Error, Result};

/// A target's class belief: a PMF over the classes `1..=K` (stored zero-based).
///
/// It stays a valid PMF forever: every update renormalises, and an update that would leave no
/// mass (a reading impossible under the belief) is refused with an error and leaves it as it was.
#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Belief {
    probabilities: Vec<f64>,
}

impl Clone for Belief {
    fn clone(&self) -> Self {
        Belief {
            probabilities: self.probabilities.clone(),
        }
    }

    /// Reuses `self`'s storage (a world's reset copies the priors back without allocating).
    fn clone_from(&mut self, source: &Self) {
        self.probabilities.clone_from(&source.probabilities);
    }
}

impl Belief {
    /// The uniform belief over `num_classes` classes (`2..=4096`).
    pub fn uniform(num_classes: usize) -> Result<Self> {
        check_class_count("num_classes", num_classes)?;
        Ok(Belief {
            probabilities: vec![1.0 / num_classes as f64; num_classes],
        })
    }

    /// A belief from an explicit prior PMF: finite, non-negative, summing to 1 within 1e-6
    /// (then renormalised exactly).
    pub fn from_prior(prior: &[f64]) -> Result<Self> {
        check_class_count("prior", prior.len())?;
        check_pmf("prior", prior)?;
        let total: f64 = prior.iter().sum();
        Ok(Belief {
            probabilities: prior.iter().map(|p| p / total).collect(),
        })
    }

    /// Number of classes K.
    pub fn num_classes(&self) -> usize {
        self.probabilities.len()
    }

    /// `p(x)` for the classes `1..=K` (index `x - 1`).
    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }

    /// The belief as versioned bytes ([`crate::snapshot`]).
    pub fn snapshot(&self) -> Result<Vec<u8>> {
        crate::snapshot::encode(crate::snapshot::Kind::Belief, &self.probabilities)
    }

    /// The belief of `bytes` (from [`snapshot`](Self::snapshot)), bit-identical to the original.
    /// Errors: [`Error::Snapshot`].
    pub fn from_snapshot(bytes: &[u8]) -> Result<Self> {
        let probabilities: Vec<f64> =
            crate::snapshot::decode(crate::snapshot::Kind::Belief, bytes)?;
        check_class_count("num_classes", probabilities.len())
            .map_err(|e| Error::Snapshot(e.to_string()))?;
        let belief = Belief { probabilities };
        belief.check_restorable("belief", belief.probabilities.len())?;
        Ok(belief)
    }

    /// Snapshot validation: a PMF (finite, non-negative, sum 1 within 1e-6) over `num_classes`.
    pub(crate) fn check_restorable(&self, what: &str, num_classes: usize) -> Result<()> {
        crate::snapshot::check_len(what, self.probabilities.len(), num_classes)?;
        check_pmf(what, &self.probabilities).map_err(|e| Error::Snapshot(e.to_string()))
    }

    /// Entropy `H(X)` in bits, eq. (5).
    pub fn entropy(&self) -> f64 {
        entropy_bits(&self.probabilities)
    }

    /// The maximum a-posteriori class label (1-based; the lowest label on ties).
    pub fn map_class(&self) -> i64 {
        let mut best = 0;
        for (i, &p) in self.probabilities.iter().enumerate() {
            if p > self.probabilities[best] {
                best = i;
            }
        }
        best as i64 + 1
    }

    /// Bayes' rule for the reading column `reading_index` of `sensor`, eq. (4):
    /// `p(x | z) ∝ p(z | x) p(x)`, with the sensor's modes λ already marginalised.
    ///
    /// Fails, leaving the belief unchanged, only when `p(z) = 0` exactly (no class with both
    /// `p(x) > 0` and `p(z | x) > 0`); an evidence that underflows f64 is handled in log space.
    /// The entropy is not computed here
    /// (it costs K logarithms); ask [`entropy`](Self::entropy) when it is needed.
    pub fn bayes_update(&mut self, reading_index: usize, sensor: &SensorModel) -> Result<()> {
        self.check_sensor(sensor)?;
        let width = sensor.num_readings();
        if reading_index >= width {
            return Err(Error::param(
                "reading",
                format!("column {reading_index} is outside 0..{width}"),
            ));
        }
        let column = sensor.column(reading_index);
        let evidence: f64 = self
            .probabilities
            .iter()
            .zip(column)
            .map(|(p, l)| p * l)
            .sum();
        if evidence >= f64::MIN_POSITIVE {
            // Dividing each term by the (rounded-up) sum keeps every entry in [0, 1].
            for (p, l) in self.probabilities.iter_mut().zip(column) {
                *p = *p * l / evidence;
            }
            return Ok(());
        }
        // The products underflow (a reading very unlikely under a sharp belief): normalise in
        // log space, log p + log l shifted by its maximum, so the posterior is still the exact
        // Bayes posterior rounded to f64. Only a reading with no class where both p and l are
        // positive has no posterior.
        let log_term = |p: f64, l: f64| {
            if p > 0.0 && l > 0.0 {
                p.ln() + l.ln()
            } else {
                f64::NEG_INFINITY
            }
        };
        let peak = self
            .probabilities
            .iter()
            .zip(column)
            .map(|(&p, &l)| log_term(p, l))
            .fold(f64::NEG_INFINITY, f64::max);
        if peak == f64::NEG_INFINITY {
            return Err(Error::ImpossibleReading {
                reading: sensor.readings()[reading_index],
            });
        }
        let mut total = 0.0;
        for (p, l) in self.probabilities.iter_mut().zip(column) {
            *p = (log_term(*p, *l) - peak).exp();
            total += *p;
        }
        // total >= 1 (the peak's own term is exp(0)), so this division is safe.
        self.probabilities.iter_mut().for_each(|p| *p /= total);
        Ok(())
    }

    /// [`bayes_update`](Self::bayes_update) for a reading given by its label; returns the
    /// entropy change `H(X) − H(X | z)` in bits (negative when a surprising reading spreads the
    /// belief).
    pub fn update(&mut self, reading: i64, sensor: &SensorModel) -> Result<f64> {
        let index = sensor.reading_index(reading)?;
        let before = self.entropy();
        self.bayes_update(index, sensor)?;
        Ok(before - self.entropy())
    }

    /// Expected information value of one more reading of `sensor`, eq. (7), in bits.
    pub fn information_value(&self, sensor: &SensorModel) -> Result<f64> {
        self.check_sensor(sensor)?;
        Ok(information_value(&self.probabilities, sensor))
    }

    /// For each true class, the expected entropy after one reading (paper Fig. 5).
    pub fn expected_entropy_per_class(&self, sensor: &SensorModel) -> Result<Vec<f64>> {
        self.check_sensor(sensor)?;
        Ok(expected_posterior_entropy_per_class(
            &self.probabilities,
            sensor,
        ))
    }

    fn check_sensor(&self, sensor: &SensorModel) -> Result<()> {
        if sensor.num_classes() != self.num_classes() {
            return Err(Error::param(
                "sensor",
                format!(
                    "has {} classes, the belief has {}",
                    sensor.num_classes(),
                    self.num_classes()
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// eq. (4) on a 3-class, 2-reading sensor against posteriors worked out by hand:
    /// p(x | z) = p(z | x) p(x) / Σ_x' p(z | x') p(x').
    #[test]
    fn bayes_update_is_the_likelihood_times_the_prior_normalised() {
        let sensor =
            SensorModel::table(&[vec![0.9, 0.1], vec![0.36, 0.64], vec![0.04, 0.96]]).unwrap();
        // Reading 1 (column 0): 0.9·0.5, 0.36·0.3, 0.04·0.2 = 0.45, 0.108, 0.008; sum 0.566.
        let mut b = Belief::from_prior(&[0.5, 0.3, 0.2]).unwrap();
        b.update(1, &sensor).unwrap();
        let expected = [0.45 / 0.566, 0.108 / 0.566, 0.008 / 0.566];
        for (p, e) in b.probabilities().iter().zip(expected) {
            assert!(
                (p - e).abs() < 1e-12,
                "{:?} vs {expected:?}",
                b.probabilities()
            );
        }
        // Reading 2 then: 0.1·0.795…, 0.64·0.190…, 0.96·0.0141… ∝ 0.1·0.45, 0.64·0.108, 0.96·0.008.
        b.update(2, &sensor).unwrap();
        let sum = 0.045 + 0.069_12 + 0.007_68;
        let expected = [0.045 / sum, 0.069_12 / sum, 0.007_68 / sum];
        for (p, e) in b.probabilities().iter().zip(expected) {
            assert!(
                (p - e).abs() < 1e-12,
                "{:?} vs {expected:?}",
                b.probabilities()
            );
        }
    }

    #[test]
    fn impossible_reading_is_an_error_and_leaves_the_belief() {
        let sensor = SensorModel::table(&[vec![1.0, 0.0], vec![1.0, 0.0]]).unwrap();
        let mut b = Belief::uniform(2).unwrap();
        let err = b.update(2, &sensor).unwrap_err();
        assert_eq!(err, Error::ImpossibleReading { reading: 2 });
        assert_eq!(b.probabilities(), &[0.5, 0.5]);
    }

    #[test]
    fn identity_reading_collapses_the_belief() {
        let sensor = SensorModel::table(&[vec![1.0, 0.0], vec![0.0, 1.0]]).unwrap();
        let mut b = Belief::uniform(2).unwrap();
        let gained = b.update(2, &sensor).unwrap();
        assert_eq!(b.probabilities(), &[0.0, 1.0]);
        assert_eq!(gained, 1.0);
        assert_eq!(b.map_class(), 2);
    }

    #[test]
    fn prior_is_validated() {
        let e = Belief::from_prior(&[0.5, -0.1, 0.6])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("prior[1]: must be >= 0"), "{e}");
        let e = Belief::from_prior(&[0.5, 0.6]).unwrap_err().to_string();
        assert!(e.starts_with("prior: must sum to 1"), "{e}");
    }

    #[test]
    fn sensor_class_count_must_match() {
        let sensor = SensorModel::gaussian(1.0, 8).unwrap();
        let b = Belief::uniform(4).unwrap();
        assert!(b.information_value(&sensor).is_err());
    }
}

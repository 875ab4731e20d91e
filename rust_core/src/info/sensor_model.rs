use rand::Rng;

use super::entropy::entropy_bits;
use super::sampling::sample_pmf_index;
use crate::{Error, Result};

/// The largest class count a sensor model or belief accepts (the likelihood matrix of a square
/// sensor at this size holds 16 M entries, 128 MiB).
pub const MAX_CLASSES: usize = 4096;

/// Label of the explicit "out of range" reading of [`OutsideRange::Symbol`](super::OutsideRange)
/// sensors. Classes and in-range readings are labelled from 1, so 0 is free.
pub const OUT_OF_RANGE_READING: i64 = 0;

/// Tolerance on "sums to 1" for user-given PMFs (table rows, priors, weights).
pub(crate) const SUM_TOLERANCE: f64 = 1e-6;

/// A sensor's measurement model `p(z | x)`, eq. (3), as a likelihood matrix built once.
///
/// Rows are the true classes `x = 1..K`, columns the possible readings, labelled by
/// [`readings`](Self::readings). Every row is a PMF over the readings. Sensors with several
/// modes λ are built with [`mixture`](Self::mixture), which marginalises λ over its prior
/// (eq. (3)/(4)). The entropy of each row, `H(Z | x)`, is precomputed so that the information
/// value needs one logarithm per reading instead of one per matrix entry.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorModel {
    num_classes: usize,
    readings: Vec<i64>,
    likelihood: Vec<f64>,
    /// The same matrix column-major, so that a Bayes update reads one contiguous column.
    columns: Vec<f64>,
    /// Per row, the half-open range of columns outside which the row is exactly zero: banded
    /// sensors (Gaussian rows) then cost O(band) per row instead of O(R).
    row_support: Vec<(usize, usize)>,
    row_entropy: Vec<f64>,
}

impl SensorModel {
    /// Builds a model from a row-major `num_classes × readings.len()` matrix whose rows are
    /// already PMFs (the crate's constructors guarantee it). Each row is renormalised exactly.
    pub(crate) fn from_rows(
        num_classes: usize,
        readings: Vec<i64>,
        mut likelihood: Vec<f64>,
    ) -> Self {
        let width = readings.len();
        debug_assert_eq!(likelihood.len(), num_classes * width);
        for row in likelihood.chunks_exact_mut(width) {
            let total: f64 = row.iter().sum();
            row.iter_mut().for_each(|v| *v /= total);
        }
        Self::from_normalised_rows(num_classes, readings, likelihood)
    }

    /// [`from_rows`](Self::from_rows) of rows already renormalised (kept bit for bit).
    fn from_normalised_rows(num_classes: usize, readings: Vec<i64>, likelihood: Vec<f64>) -> Self {
        let width = readings.len();
        let row_entropy = likelihood.chunks_exact(width).map(entropy_bits).collect();
        let columns = (0..width)
            .flat_map(|z| (0..num_classes).map(move |x| (x, z)))
            .map(|(x, z)| likelihood[x * width + z])
            .collect();
        let row_support = likelihood
            .chunks_exact(width)
            .map(|row| {
                let start = row.iter().position(|&v| v > 0.0).unwrap_or(0);
                let end = row.iter().rposition(|&v| v > 0.0).map_or(start, |i| i + 1);
                (start, end)
            })
            .collect();
        SensorModel {
            num_classes,
            readings,
            likelihood,
            columns,
            row_support,
            row_entropy,
        }
    }

    /// The model as versioned bytes ([`crate::snapshot`]): class count, reading labels and the
    /// likelihood matrix (the rest is derived again on restore).
    pub fn snapshot(&self) -> Result<Vec<u8>> {
        let parts = (self.num_classes, &self.readings, &self.likelihood);
        crate::snapshot::encode(crate::snapshot::Kind::SensorModel, &parts)
    }

    /// The model of `bytes` (from [`snapshot`](Self::snapshot)), bit-identical to the original.
    /// Errors: [`Error::Snapshot`] (also for a matrix whose rows are not PMFs).
    pub fn from_snapshot(bytes: &[u8]) -> Result<Self> {
        let (num_classes, readings, likelihood): (usize, Vec<i64>, Vec<f64>) =
            crate::snapshot::decode(crate::snapshot::Kind::SensorModel, bytes)?;
        let bad = |e: Error| Error::Snapshot(e.to_string());
        check_class_count("num_classes", num_classes).map_err(bad)?;
        if readings.is_empty() {
            return Err(Error::Snapshot("a sensor model without readings".into()));
        }
        crate::snapshot::check_len("likelihood", likelihood.len(), num_classes * readings.len())?;
        for (x, row) in likelihood.chunks_exact(readings.len()).enumerate() {
            check_pmf(&format!("likelihood[{x}]"), row).map_err(bad)?;
        }
        Ok(Self::from_normalised_rows(
            num_classes,
            readings,
            likelihood,
        ))
    }

    /// A sensor given by an explicit confusion matrix: `rows[x - 1][j] = p(z = j + 1 | x)`.
    ///
    /// Readings are labelled `1..=R`. Every entry must be finite and non-negative and every row
    /// must sum to 1 within 1e-6 (it is then renormalised exactly).
    pub fn table(rows: &[Vec<f64>]) -> Result<Self> {
        let num_classes = rows.len();
        check_class_count("matrix", num_classes)?;
        let width = rows[0].len();
        if width == 0 {
            return Err(Error::param(
                "matrix",
                "rows must have at least one reading",
            ));
        }
        let mut likelihood = Vec::with_capacity(num_classes * width);
        for (x, row) in rows.iter().enumerate() {
            if row.len() != width {
                return Err(Error::param(
                    format!("matrix[{x}]"),
                    format!("has {} readings, row 0 has {width}", row.len()),
                ));
            }
            check_pmf(&format!("matrix[{x}]"), row)?;
            likelihood.extend_from_slice(row);
        }
        Ok(Self::from_rows(
            num_classes,
            (1..=width as i64).collect(),
            likelihood,
        ))
    }

    /// A sensor with several modes λ: `p(z | x) = Σ_λ p(z | x, λ) p(λ)`, which is how eq. (4)
    /// marginalises the sensor parameter λ of eq. (3).
    ///
    /// All models must share the class count and the reading labels. `weights` is `p(λ)`:
    /// finite, non-negative, summing to 1 within 1e-6.
    pub fn mixture(models: &[SensorModel], weights: &[f64]) -> Result<Self> {
        let first = models
            .first()
            .ok_or_else(|| Error::param("models", "must not be empty"))?;
        if weights.len() != models.len() {
            return Err(Error::param(
                "weights",
                format!("has {} entries for {} models", weights.len(), models.len()),
            ));
        }
        check_pmf("weights", weights)?;
        let mut likelihood = vec![0.0; first.likelihood.len()];
        for (i, (model, &w)) in models.iter().zip(weights).enumerate() {
            if model.num_classes != first.num_classes {
                return Err(Error::param(
                    format!("models[{i}]"),
                    format!(
                        "has {} classes, models[0] has {}",
                        model.num_classes, first.num_classes
                    ),
                ));
            }
            if model.readings != first.readings {
                return Err(Error::param(
                    format!("models[{i}]"),
                    "has other readings than models[0]",
                ));
            }
            for (acc, &l) in likelihood.iter_mut().zip(&model.likelihood) {
                *acc += w * l;
            }
        }
        Ok(Self::from_rows(
            first.num_classes,
            first.readings.clone(),
            likelihood,
        ))
    }

    /// Number of classes K; classes are labelled `1..=K`.
    pub fn num_classes(&self) -> usize {
        self.num_classes
    }

    /// Number of possible readings R (columns of the likelihood matrix).
    pub fn num_readings(&self) -> usize {
        self.readings.len()
    }

    /// Label of each reading column (see the constructors for the labelling).
    pub fn readings(&self) -> &[i64] {
        &self.readings
    }

    /// Row-major `K × R` likelihood matrix, `p(z_j | x)` at `[(x - 1) * R + j]`.
    pub fn likelihood(&self) -> &[f64] {
        &self.likelihood
    }

    /// `p(z | x)` over the readings for the class at zero-based index `class_index`.
    pub fn row(&self, class_index: usize) -> &[f64] {
        let w = self.readings.len();
        &self.likelihood[class_index * w..(class_index + 1) * w]
    }

    /// The non-zero part of row `class_index`: `(first column, values)`.
    pub fn row_band(&self, class_index: usize) -> (usize, &[f64]) {
        let (start, end) = self.row_support[class_index];
        (start, &self.row(class_index)[start..end])
    }

    /// `p(z_j | x)` for every class `x` (column `j` of the likelihood matrix), contiguous.
    pub fn column(&self, reading_index: usize) -> &[f64] {
        let k = self.num_classes;
        &self.columns[reading_index * k..(reading_index + 1) * k]
    }

    /// `H(Z | x)` in bits for every class, precomputed.
    pub fn row_entropy(&self) -> &[f64] {
        &self.row_entropy
    }

    /// Column index of the reading with label `reading`.
    pub fn reading_index(&self, reading: i64) -> Result<usize> {
        // Most sensors label their readings with consecutive integers: try the O(1) lookup first.
        let first = self.readings[0];
        let guess = reading.wrapping_sub(first);
        if (0..self.readings.len() as i64).contains(&guess)
            && self.readings[guess as usize] == reading
        {
            return Ok(guess as usize);
        }
        self.readings
            .iter()
            .position(|&r| r == reading)
            .ok_or_else(|| {
                Error::param(
                    "reading",
                    format!("{reading} is not a reading of this sensor"),
                )
            })
    }

    /// Zero-based index of the class with label `class` (1..=K).
    pub fn class_index(&self, class: i64) -> Result<usize> {
        class_index(class, self.num_classes, "true_class")
    }

    /// Draws a reading column index for the true class at zero-based `class_index` from
    /// `p(z | x)` by inverting the row's CDF with one uniform variate.
    pub fn sample_index<R: Rng + ?Sized>(&self, class_index: usize, rng: &mut R) -> usize {
        sample_pmf_index(self.row(class_index), rng)
    }

    /// `n` readings (labels) drawn as [`sample_index`](Self::sample_index) does, one after
    /// another from `rng`. Errors: `size` above [`MAX_SAMPLES`](super::MAX_SAMPLES).
    pub fn sample_readings<R: Rng + ?Sized>(
        &self,
        class_index: usize,
        n: usize,
        rng: &mut R,
    ) -> Result<Vec<i64>> {
        super::check_sample_count("size", n)?;
        Ok((0..n)
            .map(|_| self.readings[self.sample_index(class_index, rng)])
            .collect())
    }
}

/// Checks that a class count is in `2..=MAX_CLASSES`.
pub(crate) fn check_class_count(field: &str, num_classes: usize) -> Result<()> {
    if !(2..=MAX_CLASSES).contains(&num_classes) {
        return Err(Error::param(
            field,
            format!("class count must be in 2..={MAX_CLASSES}, got {num_classes}"),
        ));
    }
    Ok(())
}

/// Zero-based index of a 1-based class label, or an error naming `field`.
pub(crate) fn class_index(class: i64, num_classes: usize, field: &str) -> Result<usize> {
    if class < 1 || class > num_classes as i64 {
        return Err(Error::param(
            field,
            format!("class {class} is outside 1..={num_classes}"),
        ));
    }
    Ok((class - 1) as usize)
}

/// Checks that `values` is a PMF: finite, non-negative entries summing to 1 within 1e-6.
pub(crate) fn check_pmf(field: &str, values: &[f64]) -> Result<()> {
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(Error::param(format!("{field}[{i}]"), "must be finite"));
    }
    if let Some(i) = values.iter().position(|&v| v < 0.0) {
        return Err(Error::param(
            format!("{field}[{i}]"),
            format!("must be >= 0, got {}", values[i]),
        ));
    }
    let total: f64 = values.iter().sum();
    if (total - 1.0).abs() > SUM_TOLERANCE {
        return Err(Error::param(
            field,
            format!("must sum to 1 (within {SUM_TOLERANCE}), sums to {total}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn table_rejects_rows_not_summing_to_one() {
        let err = SensorModel::table(&[vec![0.5, 0.5], vec![0.7, 0.2]]).unwrap_err();
        assert!(
            err.to_string().starts_with("matrix[1]: must sum to 1"),
            "{err}"
        );
    }

    #[test]
    fn table_rejects_negative_and_ragged_rows() {
        let err = SensorModel::table(&[vec![1.5, -0.5], vec![0.5, 0.5]]).unwrap_err();
        assert_eq!(err.to_string(), "matrix[0][1]: must be >= 0, got -0.5");
        let err = SensorModel::table(&[vec![1.0, 0.0], vec![1.0]]).unwrap_err();
        assert!(
            err.to_string().starts_with("matrix[1]: has 1 readings"),
            "{err}"
        );
    }

    #[test]
    fn mixture_averages_rows_with_the_mode_prior() {
        let a = SensorModel::table(&[vec![1.0, 0.0], vec![0.0, 1.0]]).unwrap();
        let b = SensorModel::table(&[vec![0.5, 0.5], vec![0.5, 0.5]]).unwrap();
        let m = SensorModel::mixture(&[a, b], &[0.25, 0.75]).unwrap();
        let expected = [0.625, 0.375, 0.375, 0.625];
        for (got, want) in m.likelihood().iter().zip(expected) {
            assert!((got - want).abs() < 1e-15);
        }
    }

    #[test]
    fn sampling_frequencies_follow_the_row() {
        let s = SensorModel::table(&[vec![0.2, 0.3, 0.5], vec![1.0, 0.0, 0.0]]).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 200_000;
        let mut counts = [0usize; 3];
        for _ in 0..n {
            counts[s.sample_index(0, &mut rng)] += 1;
        }
        for (c, p) in counts.iter().zip([0.2, 0.3, 0.5]) {
            // 5 standard deviations of a binomial proportion.
            let sd = (p * (1.0 - p) / n as f64).sqrt();
            assert!((*c as f64 / n as f64 - p).abs() < 5.0 * sd, "{counts:?}");
        }
        assert!((0..1000).all(|_| s.sample_index(1, &mut rng) == 0));
    }

    #[test]
    fn reading_and_class_labels_are_checked() {
        let s = SensorModel::table(&[vec![0.5, 0.5], vec![0.5, 0.5]]).unwrap();
        assert_eq!(s.reading_index(2).unwrap(), 1);
        assert!(s
            .reading_index(3)
            .unwrap_err()
            .to_string()
            .contains("reading"));
        assert!(s.class_index(0).is_err());
        assert_eq!(s.class_index(2).unwrap(), 1);
    }
}

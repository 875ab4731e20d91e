use std::f64::consts::SQRT_2;

use super::sensor_model::{check_class_count, SensorModel, OUT_OF_RANGE_READING};
use crate::{Error, Result};

/// What a [`SensorModel::range_limited`] sensor reads for a class outside its range `[lo, hi]`
/// (paper Sec. V-B: such a reading carries no information about the class).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutsideRange {
    /// Readings exist only in `[lo, hi]`; an outside class reads uniformly over `[lo, hi]`.
    Confined,
    /// Readings cover the whole domain `1..=K`; an outside class reads uniformly over it.
    Uniform,
    /// Readings are `[lo, hi]` plus the symbol [`OUT_OF_RANGE_READING`] (label 0), which an
    /// outside class always reads (the paper's suggested better model).
    Symbol,
}

impl std::str::FromStr for OutsideRange {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "confined" => Ok(Self::Confined),
            "uniform" => Ok(Self::Uniform),
            "symbol" => Ok(Self::Symbol),
            other => Err(Error::param(
                "outside",
                format!("must be 'confined', 'uniform' or 'symbol', got '{other}'"),
            )),
        }
    }
}

/// Probability that a normal variable of mean `mean` and std `sigma` falls in `[a, b]`.
///
/// Computed from whichever tail keeps full relative precision, so bins many σ away from the
/// mean get their tiny (non-zero) mass rather than a cancelled difference of two near-1 CDFs.
fn normal_interval_mass(mean: f64, sigma: f64, a: f64, b: f64) -> f64 {
    let lo = (a - mean) / (sigma * SQRT_2);
    let hi = (b - mean) / (sigma * SQRT_2);
    if lo >= 0.0 {
        0.5 * (libm::erfc(lo) - libm::erfc(hi))
    } else if hi <= 0.0 {
        0.5 * (libm::erfc(-hi) - libm::erfc(-lo))
    } else {
        1.0 - 0.5 * (libm::erfc(hi) + libm::erfc(-lo))
    }
}

/// Bins whose mass is below this fraction of the row's largest bin are set to exactly zero
/// (for a normal row, a truncation at about 8.3 σ). Rows become banded, so information values
/// cost O(band) per class; V moves by less than 1e-12 bits.
pub const NEGLIGIBLE_BIN_FRACTION: f64 = 1e-15;

/// Discretised normal row over the integer readings `first..=last`: reading `z` gets the mass
/// of `N(x, σ²)` on the unit bin `[z - ½, z + ½]`, negligible bins zeroed. The caller
/// renormalises the row, which puts the mass beyond the end bins back proportionally.
fn normal_row(x: f64, sigma: f64, first: i64, last: i64, row: &mut Vec<f64>) {
    let start = row.len();
    row.extend(
        (first..=last).map(|z| normal_interval_mass(x, sigma, z as f64 - 0.5, z as f64 + 0.5)),
    );
    let peak = row[start..].iter().copied().fold(0.0, f64::max);
    for v in &mut row[start..] {
        if *v < NEGLIGIBLE_BIN_FRACTION * peak {
            *v = 0.0;
        }
    }
}

fn check_sigma(sigma: f64) -> Result<()> {
    if !(sigma.is_finite() && sigma > 0.0) {
        return Err(Error::param(
            "sigma",
            format!("must be > 0 and finite, got {sigma}"),
        ));
    }
    Ok(())
}

impl SensorModel {
    /// The wide sensor of Sec. V-A: reading `z ∈ 1..=K` centred on the true class `x` with
    /// standard deviation `sigma` (classes).
    ///
    /// Discretisation convention: `p(z | x) ∝ Φ((z + ½ − x)/σ) − Φ((z − ½ − x)/σ)`, the normal's
    /// mass on the unit bin around `z`, renormalised per row over the domain `1..=K`, with bins
    /// below `NEGLIGIBLE_BIN_FRACTION` of the row's peak set to zero. With a
    /// uniform prior on K = 256 and σ = 5 this gives V = 3.6681 bits (the paper reports 3.6741).
    pub fn gaussian(sigma: f64, num_classes: usize) -> Result<Self> {
        check_sigma(sigma)?;
        check_class_count("num_classes", num_classes)?;
        let k = num_classes as i64;
        let mut likelihood = Vec::with_capacity(num_classes * num_classes);
        for x in 1..=k {
            normal_row(x as f64, sigma, 1, k, &mut likelihood);
        }
        Ok(Self::from_rows(num_classes, (1..=k).collect(), likelihood))
    }

    /// The precise sensor of Sec. V-B: for a true class in `[lo, hi]` the reading is the same
    /// discretised normal as [`gaussian`](Self::gaussian) (std `sigma`), renormalised over the
    /// readings of the variant; for a class outside `[lo, hi]` the reading carries no
    /// information about the class, in the way `outside` says ([`OutsideRange`]).
    ///
    /// Reading labels: `lo..=hi` (`Confined`), `1..=K` (`Uniform`), `lo..=hi` then `0`
    /// (`Symbol`). Uniform prior, K = 256, `[5, 25]`, σ = 0.1: V ≈ 0.3603, 0.6125, 0.7696 bits
    /// respectively (the paper reports 0.3591).
    pub fn range_limited(
        lo: i64,
        hi: i64,
        sigma: f64,
        num_classes: usize,
        outside: OutsideRange,
    ) -> Result<Self> {
        check_sigma(sigma)?;
        check_class_count("num_classes", num_classes)?;
        let k = num_classes as i64;
        if lo < 1 || lo > k {
            return Err(Error::param("lo", format!("must be in 1..={k}, got {lo}")));
        }
        if hi < lo || hi > k {
            return Err(Error::param(
                "hi",
                format!("must be in lo..={k} (lo = {lo}), got {hi}"),
            ));
        }
        let (first, last) = match outside {
            OutsideRange::Confined | OutsideRange::Symbol => (lo, hi),
            OutsideRange::Uniform => (1, k),
        };
        let mut readings: Vec<i64> = (first..=last).collect();
        if outside == OutsideRange::Symbol {
            readings.push(OUT_OF_RANGE_READING);
        }
        let width = readings.len();
        let mut likelihood = Vec::with_capacity(num_classes * width);
        for x in 1..=k {
            if (lo..=hi).contains(&x) {
                normal_row(x as f64, sigma, first, last, &mut likelihood);
                if outside == OutsideRange::Symbol {
                    likelihood.push(0.0);
                }
            } else if outside == OutsideRange::Symbol {
                likelihood.extend(std::iter::repeat_n(0.0, width - 1));
                likelihood.push(1.0);
            } else {
                likelihood.extend(std::iter::repeat_n(1.0, width));
            }
        }
        Ok(Self::from_rows(num_classes, readings, likelihood))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_mass_matches_known_normal_probabilities() {
        // P(|Z| <= 1) and P(|Z| <= 2) for a standard normal.
        assert!((normal_interval_mass(0.0, 1.0, -1.0, 1.0) - 0.682_689_492_137_086).abs() < 1e-14);
        assert!((normal_interval_mass(3.0, 2.0, -1.0, 7.0) - 0.954_499_736_103_642).abs() < 1e-14);
        // Far tail: P(Z > 30) ≈ 4.906e-198, kept with full relative precision.
        let tail = normal_interval_mass(0.0, 1.0, 30.0, f64::INFINITY);
        assert!(
            (tail / 4.906_713_927_148_187e-198 - 1.0).abs() < 1e-9,
            "{tail}"
        );
    }

    #[test]
    fn gaussian_rows_are_pmfs_centred_on_the_class() {
        let s = SensorModel::gaussian(5.0, 256).unwrap();
        for x in 0..256 {
            let row = s.row(x);
            assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            let argmax = (0..256).max_by(|&a, &b| row[a].total_cmp(&row[b])).unwrap();
            assert_eq!(argmax, x);
        }
    }

    #[test]
    fn range_limited_variants_have_their_reading_sets() {
        let c = SensorModel::range_limited(5, 25, 0.1, 256, OutsideRange::Confined).unwrap();
        assert_eq!(c.readings(), (5..=25).collect::<Vec<_>>().as_slice());
        let u = SensorModel::range_limited(5, 25, 0.1, 256, OutsideRange::Uniform).unwrap();
        assert_eq!(u.num_readings(), 256);
        let s = SensorModel::range_limited(5, 25, 0.1, 256, OutsideRange::Symbol).unwrap();
        assert_eq!(s.readings().last(), Some(&OUT_OF_RANGE_READING));
        // An outside class always reads the symbol; an inside one never does.
        assert_eq!(s.row(0).last(), Some(&1.0));
        assert_eq!(s.row(9).last(), Some(&0.0));
    }

    #[test]
    fn bad_parameters_name_the_argument() {
        let e = SensorModel::gaussian(-1.0, 256).unwrap_err().to_string();
        assert!(e.starts_with("sigma:"), "{e}");
        let e = SensorModel::range_limited(25, 5, 0.1, 256, OutsideRange::Confined)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("hi:"), "{e}");
        let e = SensorModel::gaussian(1.0, 1).unwrap_err().to_string();
        assert!(e.starts_with("num_classes:"), "{e}");
        assert!("sideways".parse::<OutsideRange>().is_err());
    }
}

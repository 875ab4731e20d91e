use rand::Rng;

/// Draws an index from the PMF `pmf` by inverting its CDF with one uniform variate (the one
/// sampling rule of the engine: sensor readings and true classes drawn from priors).
///
/// Entries with zero mass are never drawn; when rounding leaves the sum a hair below the variate,
/// the last entry with mass is returned.
pub fn sample_pmf_index<R: Rng + ?Sized>(pmf: &[f64], rng: &mut R) -> usize {
    let u: f64 = rng.random();
    let mut cumulative = 0.0;
    let mut last_possible = 0;
    for (i, &p) in pmf.iter().enumerate() {
        if p > 0.0 {
            cumulative += p;
            last_possible = i;
            if u < cumulative {
                return i;
            }
        }
    }
    last_possible
}

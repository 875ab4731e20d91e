use super::entropy::entropy_bits;
use super::sensor_model::SensorModel;

/// Predicted reading distribution `p(z) = Σ_x p(z | x) p(x)` (eq. (4)'s normaliser).
pub fn reading_distribution(prior: &[f64], sensor: &SensorModel) -> Vec<f64> {
    let mut pz = vec![0.0; sensor.num_readings()];
    for (x, &p) in prior.iter().enumerate() {
        if p > 0.0 {
            let (start, band) = sensor.row_band(x);
            for (acc, &l) in pz[start..start + band.len()].iter_mut().zip(band) {
                *acc += p * l;
            }
        }
    }
    pz
}

/// Conditional entropy `H(X | Z) = −Σ_x Σ_z p(x, z) log2 p(x | z)` in bits, eq. (6), evaluated
/// term by term (one logarithm per matrix entry). [`information_value`] gets the same quantity
/// for `V` with far fewer logarithms; this form is the definition, kept for checks and analysis.
pub fn conditional_entropy(prior: &[f64], sensor: &SensorModel) -> f64 {
    let pz = reading_distribution(prior, sensor);
    let mut h = 0.0;
    for (x, &p) in prior.iter().enumerate() {
        if p == 0.0 {
            continue;
        }
        for (z, &l) in sensor.row(x).iter().enumerate() {
            let joint = p * l;
            if joint > 0.0 {
                h -= joint * (joint / pz[z]).log2();
            }
        }
    }
    h
}

/// Expected information value of a reading, eq. (7): `V = I(X; Z | λ) = H(X) − H(X | Z, λ)`,
/// in bits.
///
/// Computed through the symmetric form `I = H(Z) − H(Z | X)`, with `H(Z | X) = Σ_x p(x) H(Z | x)`
/// from the sensor's precomputed row entropies: O(K·R) multiply-adds and only R logarithms.
/// Rounding can push an exact zero a few ulps below 0; the result is clamped at 0.
pub fn information_value(prior: &[f64], sensor: &SensorModel) -> f64 {
    let pz = reading_distribution(prior, sensor);
    let noise: f64 = prior
        .iter()
        .zip(sensor.row_entropy())
        .map(|(p, h)| p * h)
        .sum();
    (entropy_bits(&pz) - noise).max(0.0)
}

/// For each true class `x`, the expected entropy of the posterior after one reading:
/// `E_{z ~ p(z|x)} [H(X | z)]` (what the paper's Fig. 5 plots for the wide and precise sensors).
pub fn expected_posterior_entropy_per_class(prior: &[f64], sensor: &SensorModel) -> Vec<f64> {
    let width = sensor.num_readings();
    let pz = reading_distribution(prior, sensor);
    let likelihood = sensor.likelihood();
    let posterior_entropy: Vec<f64> = (0..width)
        .map(|z| {
            if pz[z] == 0.0 {
                return 0.0;
            }
            -prior
                .iter()
                .enumerate()
                .map(|(x, &p)| p * likelihood[x * width + z] / pz[z])
                .filter(|&q| q > 0.0)
                .map(|q| q * q.log2())
                .sum::<f64>()
        })
        .collect();
    (0..prior.len())
        .map(|x| {
            sensor
                .row(x)
                .iter()
                .zip(&posterior_entropy)
                .map(|(l, h)| l * h)
                .sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::info::{Belief, OutsideRange};
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn uniform(k: usize) -> Vec<f64> {
        vec![1.0 / k as f64; k]
    }

    #[test]
    fn paper_values_with_a_uniform_prior() {
        let wide = SensorModel::gaussian(5.0, 256).unwrap();
        let v = information_value(&uniform(256), &wide);
        assert!((v / 3.6741 - 1.0).abs() < 0.005, "wide V = {v}");
        let precise = SensorModel::range_limited(5, 25, 0.1, 256, OutsideRange::Confined).unwrap();
        let v = information_value(&uniform(256), &precise);
        assert!((v / 0.3591 - 1.0).abs() < 0.01, "precise V = {v}");
    }

    #[test]
    fn symbol_variant_is_the_entropy_of_the_reading() {
        // With σ = 0.01 the reading is (numerically) a function of the class, so V = H(Z):
        // 21 readings of mass 1/256 and the symbol with mass 235/256.
        let s = SensorModel::range_limited(5, 25, 0.01, 256, OutsideRange::Symbol).unwrap();
        let out: f64 = 235.0 / 256.0;
        let expected = 21.0 * 8.0 / 256.0 - out * out.log2();
        assert!((information_value(&uniform(256), &s) - expected).abs() < 1e-9);
    }

    fn random_sensor(rng: &mut ChaCha8Rng, k: usize, r: usize) -> SensorModel {
        use rand::Rng;
        let rows: Vec<Vec<f64>> = (0..k)
            .map(|_| {
                let raw: Vec<f64> = (0..r).map(|_| rng.random::<f64>().powi(3)).collect();
                let s: f64 = raw.iter().sum();
                raw.iter().map(|v| v / s).collect()
            })
            .collect();
        SensorModel::table(&rows).unwrap()
    }

    fn random_prior(rng: &mut ChaCha8Rng, k: usize) -> Vec<f64> {
        use rand::Rng;
        let raw: Vec<f64> = (0..k).map(|_| rng.random::<f64>().powi(4)).collect();
        let s: f64 = raw.iter().sum();
        raw.iter().map(|v| v / s).collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn information_value_is_bounded_and_matches_its_definition(
            seed in any::<u64>(), k in 2usize..40, r in 1usize..40,
        ) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let sensor = random_sensor(&mut rng, k, r);
            let prior = random_prior(&mut rng, k);
            let v = information_value(&prior, &sensor);
            let hx = entropy_bits(&prior);
            let hz = entropy_bits(&reading_distribution(&prior, &sensor));
            prop_assert!(v >= 0.0);
            prop_assert!(v <= hx.min(hz) + 1e-12, "V {} H(X) {} H(Z) {}", v, hx, hz);
            prop_assert!((v - (hx - conditional_entropy(&prior, &sensor))).abs() < 1e-12);
            prop_assert!(hx <= (k as f64).log2() + 1e-12);
        }

        #[test]
        fn equal_rows_carry_no_information(seed in any::<u64>(), k in 2usize..30, r in 1usize..30) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let row = random_prior(&mut rng, r.max(2));
            let sensor = SensorModel::table(&vec![row; k]).unwrap();
            let prior = random_prior(&mut rng, k);
            prop_assert!(information_value(&prior, &sensor).abs() < 1e-12);
        }

        #[test]
        fn a_noiseless_sensor_reveals_the_whole_entropy(seed in any::<u64>(), k in 2usize..60) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let identity: Vec<Vec<f64>> =
                (0..k).map(|i| (0..k).map(|j| f64::from(u8::from(i == j))).collect()).collect();
            let sensor = SensorModel::table(&identity).unwrap();
            let prior = random_prior(&mut rng, k);
            prop_assert!((information_value(&prior, &sensor) - entropy_bits(&prior)).abs() < 1e-12);
        }

        #[test]
        fn belief_stays_a_pmf_over_many_updates(seed in any::<u64>()) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let k = 16;
            let sensor = random_sensor(&mut rng, k, 8);
            let mut belief = Belief::uniform(k).unwrap();
            let truth = 3;
            for _ in 0..10_000 {
                let z = sensor.sample_index(truth, &mut rng);
                belief.bayes_update(z, &sensor).unwrap();
                let p = belief.probabilities();
                prop_assert!(p.iter().all(|&v| (0.0..=1.0).contains(&v)));
                prop_assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                let h = belief.entropy();
                prop_assert!((0.0..=(k as f64).log2() + 1e-12).contains(&h));
            }
        }
    }

    #[test]
    fn expected_entropy_per_class_averages_to_the_conditional_entropy() {
        let wide = SensorModel::gaussian(5.0, 64).unwrap();
        let prior = uniform(64);
        let per_class = expected_posterior_entropy_per_class(&prior, &wide);
        let mean: f64 = per_class.iter().zip(&prior).map(|(h, p)| h * p).sum();
        assert!((mean - conditional_entropy(&prior, &wide)).abs() < 1e-12);
    }
}

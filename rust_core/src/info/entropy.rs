/// Shannon entropy in bits of a PMF, eq. (5): `H(X) = -Σ p(x) log2 p(x)`, with `0 log 0 = 0`.
///
/// The input is not checked: callers pass PMFs the engine already validated.
pub fn entropy_bits(pmf: &[f64]) -> f64 {
    -pmf.iter()
        .filter(|&&p| p > 0.0)
        .map(|&p| p * p.log2())
        .sum::<f64>()
}

/// The probability a zero of `q` counts as in [`divergence_bits`]: the smallest positive f64,
/// 2^-1074, so that each class adds at most `p (log2 p + 1074)` bits.
pub const DIVERGENCE_FLOOR: f64 = 5e-324;

/// Kullback-Leibler divergence `D_KL(p ‖ q) = Σ_x p(x) log2 (p(x) / q(x))` in bits, with
/// `0 log 0 = 0`. A class where `q` is 0 and `p` is not (where `q` is certain of the wrong
/// classes, an infinite divergence) counts `q` as [`DIVERGENCE_FLOOR`], the smallest probability
/// an f64 PMF can hold: the result is finite, at most 1074 bits for PMFs, and monotone as `q`
/// falls to 0. Rounding can push an exact zero a few ulps below 0; the result is clamped at 0.
///
/// The inputs are not checked: callers pass PMFs of one length.
pub fn divergence_bits(p: &[f64], q: &[f64]) -> f64 {
    p.iter()
        .zip(q)
        .filter(|(&p, _)| p > 0.0)
        .map(|(&p, &q)| {
            let ratio = p / q;
            if ratio.is_finite() {
                p * ratio.log2()
            } else {
                // q is 0 or so small that p / q overflows: the same value through logarithms.
                p * (p.log2() - q.max(DIVERGENCE_FLOOR).log2())
            }
        })
        .sum::<f64>()
        .max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn divergence_of_a_maximally_wrong_pmf_is_finite_at_the_floor() {
        // Certain of class 0 against certain of class 1: q(0) = 0 counts as 2^-1074.
        assert_eq!(divergence_bits(&[1.0, 0.0], &[0.0, 1.0]), 1074.0);
        let (p, q) = ([0.25, 0.75, 0.0], [0.5, 0.0, 0.5]);
        let expected = 0.25 * (0.25f64 / 0.5).log2() + 0.75 * (0.75f64.log2() + 1074.0);
        assert!((divergence_bits(&p, &q) - expected).abs() < 1e-12);
        assert_eq!(divergence_bits(&p, &p), 0.0);
        // A tiny positive q gives no more than a zero one.
        assert!(divergence_bits(&[1.0, 0.0], &[1e-300, 1.0]) < 1074.0);
    }

    #[test]
    fn uniform_has_log2_k_bits() {
        for k in [2usize, 3, 256, 4096] {
            let p = vec![1.0 / k as f64; k];
            assert!((entropy_bits(&p) - (k as f64).log2()).abs() < 1e-12);
        }
    }

    #[test]
    fn point_mass_has_zero_bits() {
        assert_eq!(entropy_bits(&[0.0, 1.0, 0.0]), 0.0);
    }

    #[test]
    fn two_point_entropy_matches_closed_form() {
        let q: f64 = 0.3;
        let expected = -(q * q.log2() + (1.0 - q) * (1.0 - q).log2());
        assert!((entropy_bits(&[q, 1.0 - q]) - expected).abs() < 1e-15);
    }
}

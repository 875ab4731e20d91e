/// Shannon entropy in bits of a PMF, eq. (5): `H(X) = -Σ p(x) log2 p(x)`, with `0 log 0 = 0`.
///
/// The input is not checked: callers pass PMFs the engine already validated.
pub fn entropy_bits(pmf: &[f64]) -> f64 {
    -pmf.iter()
        .filter(|&&p| p > 0.0)
        .map(|&p| p * p.log2())
        .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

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

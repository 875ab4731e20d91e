/// Influence scale `s = σ · V · a` of a target's attraction (eq. (11)): its square root is the
/// distance at which the pull is strongest.
pub fn attraction_scale(information_value: f64, sigma: f64, a: f64) -> f64 {
    sigma * information_value * a
}

/// Attractive potential of a target, eq. (11): `U^a = η2 (1 − s e^{−ρ²/(2 s)})`, `s = σ V a`.
///
/// `rho` is the distance from the UAV's FOV at `q` to the target's C-target region (0 inside it).
/// The paper writes `s` both as prefactor and in the exponent; we keep that form, so the pull
/// `dU/dρ = η2 ρ e^{−ρ²/(2 s)}` peaks at `ρ = √s`. A target with `V = 0` exerts no pull (its
/// potential is the constant `η2`).
pub fn attractive_potential(
    rho: f64,
    information_value: f64,
    sigma: f64,
    a: f64,
    eta2: f64,
) -> f64 {
    let s = attraction_scale(information_value, sigma, a);
    if s <= 0.0 {
        return eta2;
    }
    eta2 * (1.0 - s * (-rho * rho / (2.0 * s)).exp())
}

/// `dU^a/dρ` of eq. (11): `η2 ρ e^{−ρ²/(2 s)}` (0 when `V = 0`).
pub fn attractive_potential_slope(
    rho: f64,
    information_value: f64,
    sigma: f64,
    a: f64,
    eta2: f64,
) -> f64 {
    let s = attraction_scale(information_value, sigma, a);
    if s <= 0.0 {
        return 0.0;
    }
    eta2 * rho * (-rho * rho / (2.0 * s)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_is_the_derivative_of_the_potential() {
        for rho in [0.0, 0.3, 2.0, 7.5, 40.0] {
            let h = 1e-6;
            let numeric = (attractive_potential(rho + h, 3.67, 2.0, 1.5, 0.7)
                - attractive_potential(rho - h, 3.67, 2.0, 1.5, 0.7))
                / (2.0 * h);
            let analytic = attractive_potential_slope(rho, 3.67, 2.0, 1.5, 0.7);
            assert!(
                (numeric - analytic).abs() < 1e-7,
                "rho {rho}: {numeric} vs {analytic}"
            );
        }
    }

    #[test]
    fn pull_peaks_at_the_square_root_of_the_scale() {
        let s = attraction_scale(4.0, 2.0, 3.0);
        let peak = s.sqrt();
        let at = |r: f64| attractive_potential_slope(r, 4.0, 2.0, 3.0, 1.0);
        assert!(at(peak) > at(peak * 0.9) && at(peak) > at(peak * 1.1));
    }

    #[test]
    fn a_target_without_information_does_not_pull() {
        assert_eq!(attractive_potential_slope(3.0, 0.0, 2.0, 1.0, 1.0), 0.0);
        assert_eq!(attractive_potential(3.0, 0.0, 2.0, 1.0, 1.0), 1.0);
    }

    #[test]
    fn higher_value_pulls_from_farther() {
        let far = 10.0;
        assert!(
            attractive_potential_slope(far, 4.0, 2.0, 1.0, 1.0)
                > attractive_potential_slope(far, 1.0, 2.0, 1.0, 1.0)
        );
    }
}

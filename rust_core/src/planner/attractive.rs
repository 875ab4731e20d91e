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

/// Whether a target worth `own` bits to a UAV takes part in its potential (and holds it in
/// measuring mode): any value it is the best-suited live UAV for, but a value below
/// `min_value` only if no teammate gains more there (`best_teammate`, bits). A low value that a
/// teammate's sensor would raise is left to that teammate: the paper's precise UAV "will tend to
/// move very slowly" until a wide reading makes a target worth measuring (Sec. V-B), while a
/// team of equal sensors still collects the small second readings nobody else gains more from.
pub fn attracts(own: f64, best_teammate: f64, min_value: f64) -> bool {
    own > 0.0 && (own >= min_value || own >= best_teammate)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn low_values_are_left_to_a_teammate_who_gains_more() {
        // The precise sensor on a uniform target (0.36 bits) beside a wide teammate (3.67).
        assert!(!attracts(0.36, 3.67, 1.0));
        // Equal sensors after one reading: nobody gains more, the second reading is collected.
        assert!(attracts(0.5, 0.5, 1.0));
        assert!(attracts(0.36, 0.0, 1.0));
        // Worthwhile values attract whatever the teammates; nothing attracts at V = 0.
        assert!(attracts(2.7, 3.67, 1.0));
        assert!(!attracts(0.0, 0.0, 1.0));
        // With the threshold at 0, every V > 0 attracts (eq. (8) as written).
        assert!(attracts(0.36, 3.67, 0.0));
    }

    /// eq. (11)'s well: depth `U(∞) − U(0) = η2 σ V a` and slope `η2 ρ e^{−ρ²/(2σVa)}`, against
    /// figures worked out by hand for η2 = 0.5, σ = 15, a = 2 and V = 3.67 bits (σVa = 110.1).
    #[test]
    fn well_depth_is_eta2_sigma_v_a_and_the_slope_its_closed_form() {
        let (v, sigma, a, eta2) = (3.67, 15.0, 2.0, 0.5);
        let u = |rho: f64| attractive_potential(rho, v, sigma, a, eta2);
        assert!(
            (u(1e4) - u(0.0) - 55.05).abs() < 1e-9,
            "depth {}",
            u(1e4) - u(0.0)
        );
        assert!((u(0.0) - (0.5 - 55.05)).abs() < 1e-9);
        // At ρ = √110.1 = 10.492855: 0.5 · 10.492855 · e^{−1/2} = 3.182119 m/s².
        let peak = attractive_potential_slope(110.1f64.sqrt(), v, sigma, a, eta2);
        assert!((peak - 3.182_119).abs() < 1e-6, "peak {peak}");
        // At ρ = 2 m: 0.5 · 2 · e^{−4/220.2} = 0.981999.
        let near = attractive_potential_slope(2.0, v, sigma, a, eta2);
        assert!((near - 0.981_999).abs() < 1e-6, "near {near}");
    }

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

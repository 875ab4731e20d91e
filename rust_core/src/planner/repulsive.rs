/// Distances below this (m) are treated as this when evaluating eq. (10), so the potential and
/// its slope stay finite at contact.
pub const MIN_REPULSION_DISTANCE: f64 = 1e-3;

/// Repulsive potential of an obstacle (or another UAV), eq. (10):
/// `U^r = ½ η1 (1/ζ − 1/d0)²` when `ζ ≤ d0`, else 0.
///
/// `zeta` is the distance from the UAV at `q` to the obstacle, `d0` the influence distance (m),
/// `eta1` the gain. The same form, with its own gains, repels from other UAVs (moving obstacles).
pub fn repulsive_potential(zeta: f64, d0: f64, eta1: f64) -> f64 {
    if zeta > d0 {
        return 0.0;
    }
    let inv = 1.0 / zeta.max(MIN_REPULSION_DISTANCE) - 1.0 / d0;
    0.5 * eta1 * inv * inv
}

/// `dU^r/dζ` of eq. (10): `−η1 (1/ζ − 1/d0) / ζ²` inside the influence distance, else 0.
pub fn repulsive_potential_slope(zeta: f64, d0: f64, eta1: f64) -> f64 {
    if zeta > d0 {
        return 0.0;
    }
    let z = zeta.max(MIN_REPULSION_DISTANCE);
    -eta1 * (1.0 / z - 1.0 / d0) / (z * z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vanishes_beyond_the_influence_distance_and_continuously_at_it() {
        assert_eq!(repulsive_potential(2.5, 2.0, 1.0), 0.0);
        assert_eq!(repulsive_potential_slope(2.5, 2.0, 1.0), 0.0);
        assert!(repulsive_potential(2.0 - 1e-9, 2.0, 1.0) < 1e-15);
    }

    #[test]
    fn slope_is_the_derivative_and_pushes_away() {
        for zeta in [0.05, 0.4, 1.2, 1.9] {
            let h = 1e-7;
            let numeric = (repulsive_potential(zeta + h, 2.0, 0.8)
                - repulsive_potential(zeta - h, 2.0, 0.8))
                / (2.0 * h);
            let analytic = repulsive_potential_slope(zeta, 2.0, 0.8);
            assert!(
                (numeric / analytic - 1.0).abs() < 1e-5,
                "{zeta}: {numeric} {analytic}"
            );
            assert!(analytic < 0.0);
        }
    }

    #[test]
    fn stays_finite_at_contact() {
        assert!(repulsive_potential(0.0, 2.0, 1.0).is_finite());
        assert!(repulsive_potential_slope(0.0, 2.0, 1.0).is_finite());
    }
}

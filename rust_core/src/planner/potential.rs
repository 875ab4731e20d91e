use super::attractive::attractive_potential;
use super::attractive::attractive_potential_slope;
use super::params::PlannerParams;
use super::repulsive::{repulsive_potential, repulsive_potential_slope};

/// A distance from the UAV at configuration `q = [x, y, z, θ]` to something, with its gradient
/// over `q` (the world computes both from parry's closest points).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DistanceSample {
    /// Distance (m).
    pub distance: f64,
    /// `∂distance/∂[x, y, z, θ]` (m/m and m/rad).
    pub gradient: [f64; 4],
}

/// A target's term of eq. (8): the distance ρ to its C-target region and its information value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TargetTerm {
    /// ρ_i(q) and its gradient; ρ = 0 inside the C-target region.
    pub rho: DistanceSample,
    /// The target's information value `V_i` for this UAV's sensor (bits; 0 once measured).
    pub information_value: f64,
}

/// Everything eq. (8) sums over, for one UAV at one configuration.
#[derive(Debug, Clone, Copy, Default)]
pub struct PotentialInputs<'a> {
    /// Known targets.
    pub targets: &'a [TargetTerm],
    /// Distances ζ_l to known obstacles (and the workspace's walls, if the world adds them).
    pub obstacles: &'a [DistanceSample],
    /// Distances to the other UAVs, repelled with their own gains.
    pub uavs: &'a [DistanceSample],
}

/// The potential of eq. (8), `U_j(q) = Σ_i U^a_i + Σ_l U^r_l + Σ_{k≠j} U^s_k`, and its gradient
/// over `[x, y, z, θ]`, eq. (9), by the chain rule through each term's distance gradient.
/// Targets worth less than `params.attraction_min_value` to this UAV add nothing.
pub fn total_potential(inputs: &PotentialInputs<'_>, params: &PlannerParams) -> (f64, [f64; 4]) {
    let mut value = 0.0;
    let mut gradient = [0.0; 4];
    let mut add = |u: f64, slope: f64, sample: &DistanceSample| {
        value += u;
        for (g, d) in gradient.iter_mut().zip(sample.gradient) {
            *g += slope * d;
        }
    };
    for t in inputs.targets {
        if t.information_value < params.attraction_min_value {
            continue;
        }
        let (v, rho) = (t.information_value, t.rho.distance);
        add(
            attractive_potential(rho, v, params.sigma, params.a, params.eta2),
            attractive_potential_slope(rho, v, params.sigma, params.a, params.eta2),
            &t.rho,
        );
    }
    for o in inputs.obstacles {
        add(
            repulsive_potential(o.distance, params.d0, params.eta1),
            repulsive_potential_slope(o.distance, params.d0, params.eta1),
            o,
        );
    }
    for u in inputs.uavs {
        add(
            repulsive_potential(u.distance, params.d0_uav, params.eta_uav),
            repulsive_potential_slope(u.distance, params.d0_uav, params.eta_uav),
            u,
        );
    }
    (value, gradient)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A point UAV, a ball target of radius 1 at the origin seen by a ball FOV of radius 2, and
    /// a ball obstacle: closed-form distances for checking eq. (9) by finite differences.
    fn inputs_at(q: [f64; 4]) -> (Vec<TargetTerm>, Vec<DistanceSample>) {
        let ball = |centre: [f64; 3], radius: f64| {
            let d = [q[0] - centre[0], q[1] - centre[1], q[2] - centre[2]];
            let norm = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let gradient = [d[0] / norm, d[1] / norm, d[2] / norm, 0.0];
            if norm > radius {
                DistanceSample {
                    distance: norm - radius,
                    gradient,
                }
            } else {
                DistanceSample {
                    distance: 0.0,
                    gradient: [0.0; 4],
                }
            }
        };
        let target = TargetTerm {
            rho: ball([0.0, 0.0, 0.0], 3.0),
            information_value: 3.67,
        };
        (vec![target], vec![ball([4.0, 1.0, 0.5], 1.0)])
    }

    proptest! {
        #[test]
        fn gradient_matches_central_differences(
            x in 4.0..12.0f64, y in -6.0..6.0f64, z in -6.0..6.0f64,
        ) {
            let params = PlannerParams { d0: 2.5, ..PlannerParams::default() };
            let eval = |q: [f64; 4]| {
                let (targets, obstacles) = inputs_at(q);
                let inputs = PotentialInputs { targets: &targets, obstacles: &obstacles, uavs: &[] };
                total_potential(&inputs, &params)
            };
            let q = [x, y, z, 0.3];
            let (targets, obstacles) = inputs_at(q);
            prop_assume!(obstacles[0].distance > 0.05);
            prop_assume!(targets[0].rho.distance > 0.0);
            let (_, gradient) = eval(q);
            for axis in 0..3 {
                let h = 1e-6;
                let mut hi = q;
                hi[axis] += h;
                let mut lo = q;
                lo[axis] -= h;
                let numeric = (eval(hi).0 - eval(lo).0) / (2.0 * h);
                let scale = gradient[axis].abs().max(1.0);
                prop_assert!((numeric - gradient[axis]).abs() < 1e-5 * scale,
                    "axis {}: {} vs {}", axis, numeric, gradient[axis]);
            }
        }
    }

    #[test]
    fn targets_below_the_attraction_threshold_do_not_pull() {
        let weak = [TargetTerm {
            rho: DistanceSample {
                distance: 2.0,
                gradient: [1.0, 0.0, 0.0, 0.0],
            },
            information_value: 0.36,
        }];
        let inputs = PotentialInputs {
            targets: &weak,
            ..Default::default()
        };
        let (_, g) = total_potential(&inputs, &PlannerParams::default());
        assert_eq!(g, [0.0; 4]);
        let every_value = PlannerParams {
            attraction_min_value: 0.0,
            ..PlannerParams::default()
        };
        let (_, g) = total_potential(&inputs, &every_value);
        // eq. (11)'s slope at ρ = 2 m: η2 ρ e^{−ρ²/(2σV)}.
        let expected = 0.5 * 2.0 * (-4.0f64 / (2.0 * 15.0 * 0.36)).exp();
        assert!((g[0] - expected).abs() < 1e-12, "{g:?}");
    }

    #[test]
    fn target_pulls_and_obstacle_pushes() {
        let params = PlannerParams::default();
        let towards_target = DistanceSample {
            distance: 5.0,
            gradient: [1.0, 0.0, 0.0, 0.0],
        };
        let t = [TargetTerm {
            rho: towards_target,
            information_value: 3.0,
        }];
        let (_, g) = total_potential(
            &PotentialInputs {
                targets: &t,
                ..Default::default()
            },
            &params,
        );
        // ρ grows with x, so descending the potential moves to smaller x (towards the target).
        assert!(g[0] > 0.0);
        let near_wall = [DistanceSample {
            distance: 0.5 * params.d0,
            gradient: [1.0, 0.0, 0.0, 0.0],
        }];
        let (_, g) = total_potential(
            &PotentialInputs {
                obstacles: &near_wall,
                ..Default::default()
            },
            &params,
        );
        // ζ grows with x, so descending the potential moves to larger x (away from the wall).
        assert!(g[0] < 0.0);
    }
}

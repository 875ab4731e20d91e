//! Random start poses: a UAV's optional `start_region` (a box and a yaw interval) from which its
//! start pose is drawn at every reset, collision-free, from the episode's generator.
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::na::{Isometry3, Vector3};
use parry3d_f64::query::intersection_test;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::field_error::at;
use crate::geometry::pose_at;
use crate::geometry::{Geometry, Workspace};
use crate::Result;

/// Where a UAV may start: at every reset its body centre is drawn uniformly in the box
/// `[min, max]` and its yaw uniformly in `[yaw[0], yaw[1]]`, rejecting draws whose body (grown by
/// [`START_CLEARANCE`]) touches an obstacle (at its start pose) or an earlier UAV's drawn start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartRegionSpec {
    /// Lower corner of the box, m. Required; the box grown by the body radius must lie inside the
    /// workspace, above the ground.
    pub min: [f64; 3],
    /// Upper corner of the box, m. Required; `max[k] >= min[k]` (equal pins that coordinate).
    pub max: [f64; 3],
    /// Yaw interval, rad, `yaw[0] <= yaw[1]`, both in `[-2π, 2π]`. Default `[-π, π]`.
    #[serde(default = "full_turn")]
    pub yaw: [f64; 2],
}

fn full_turn() -> [f64; 2] {
    [-std::f64::consts::PI, std::f64::consts::PI]
}

/// Free space a drawn start keeps around the UAV body from obstacles and other UAVs, m.
pub const START_CLEARANCE: f64 = 1.0;

/// Draws per UAV before the start falls back to the UAV's `position` and `yaw` (validated free).
/// Validation rejects regions in which none of this many draws is free.
pub const START_ATTEMPTS: usize = 256;

/// A compiled start region: the box, the yaw interval and the obstacles to keep clear of.
#[derive(Debug, Clone)]
pub(crate) struct StartSampler {
    min: [f64; 3],
    max: [f64; 3],
    yaw: [f64; 2],
    /// The body grown by [`START_CLEARANCE`].
    padded_body: Geometry,
    body_radius: f64,
}

/// The obstacles (shapes at their start poses) a drawn start must clear.
pub(crate) struct StartObstacles<'a> {
    pub shapes: &'a [Geometry],
    pub poses: &'a [Isometry3<f64>],
}

impl StartObstacles<'_> {
    fn touch(&self, body: &Geometry, pose: &Isometry3<f64>) -> bool {
        let aabb = body.aabb(pose);
        self.shapes.iter().zip(self.poses).any(|(shape, at)| {
            shape.aabb(at).intersects(&aabb)
                && intersection_test(
                    &shape.placed(at),
                    shape.shape(),
                    &body.placed(pose),
                    body.shape(),
                )
                .unwrap_or(true)
        })
    }
}

impl StartSampler {
    /// Checks `spec` (errors under `path`, e.g. `uavs[1].start_region`) for a UAV of
    /// `body_radius` m in `workspace`, and that some of [`START_ATTEMPTS`] draws are free.
    pub(crate) fn new(
        path: &str,
        spec: &StartRegionSpec,
        body_radius: f64,
        workspace: &Workspace,
        obstacles: &StartObstacles<'_>,
    ) -> Result<StartSampler> {
        for (field, values) in [("min", &spec.min[..]), ("max", &spec.max[..])] {
            if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                return Err(at(format!("{path}.{field}[{k}]"), "must be finite"));
            }
        }
        for k in 0..3 {
            if spec.max[k] < spec.min[k] {
                return Err(at(
                    format!("{path}.max[{k}]"),
                    format!("must be >= min[{k}] ({}), got {}", spec.min[k], spec.max[k]),
                ));
            }
            // A width beyond f64 (two corners near ±f64::MAX) cannot be sampled uniformly.
            if !(spec.max[k] - spec.min[k]).is_finite() {
                return Err(at(
                    format!("{path}.max[{k}]"),
                    "the box's width max - min must be finite",
                ));
            }
        }
        let turn = 2.0 * std::f64::consts::PI;
        let in_turn = |y: &f64| (-turn..=turn).contains(y);
        if !(spec.yaw.iter().all(in_turn) && spec.yaw[0] <= spec.yaw[1]) {
            return Err(at(
                format!("{path}.yaw"),
                "must be two angles in [-2π, 2π] with yaw[0] <= yaw[1]",
            ));
        }
        let body = Geometry::ball(body_radius, Vector3::zeros())?;
        let corners_inside = [spec.min, spec.max].iter().all(|corner| {
            let aabb = body.aabb(&pose_at(*corner, 0.0));
            workspace.contains_aabb(&aabb) && aabb.mins.z > workspace.ground()
        });
        if !corners_inside {
            return Err(at(
                path,
                "the box grown by the body radius must lie inside the workspace, above the ground",
            ));
        }
        let sampler = StartSampler {
            min: spec.min,
            max: spec.max,
            yaw: spec.yaw,
            padded_body: Geometry::ball(body_radius + START_CLEARANCE, Vector3::zeros())?,
            body_radius,
        };
        // A fixed generator: validation must not depend on any episode.
        let mut rng = crate::seeding::episode_rng(0, 0);
        if sampler.draw(&mut rng, obstacles, &[]).is_none() {
            return Err(at(
                path,
                format!(
                    "none of {START_ATTEMPTS} draws is {START_CLEARANCE} m clear of the obstacles"
                ),
            ));
        }
        Ok(sampler)
    }

    /// A free start pose `([x, y, z], yaw)` drawn from `rng`, clear of `obstacles` and of the
    /// bodies `(centre, radius)` in `others` (UAVs placed before this one); `None` when
    /// [`START_ATTEMPTS`] draws all fail.
    pub(crate) fn draw(
        &self,
        rng: &mut ChaCha8Rng,
        obstacles: &StartObstacles<'_>,
        others: &[([f64; 3], f64)],
    ) -> Option<([f64; 3], f64)> {
        let uniform = |rng: &mut ChaCha8Rng, lo: f64, hi: f64| {
            if hi > lo {
                rng.random_range(lo..=hi)
            } else {
                lo
            }
        };
        (0..START_ATTEMPTS).find_map(|_| {
            let position = [0, 1, 2].map(|k| uniform(rng, self.min[k], self.max[k]));
            let yaw = uniform(rng, self.yaw[0], self.yaw[1]);
            let clear_of_uavs = others.iter().all(|(centre, radius)| {
                (Vector3::from(*centre) - Vector3::from(position)).norm()
                    > radius + self.body_radius + START_CLEARANCE
            });
            let free =
                clear_of_uavs && !obstacles.touch(&self.padded_body, &pose_at(position, yaw));
            free.then_some((position, yaw))
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::Scenario;
    use crate::world::World;

    const BASE: &str = r#"
[workspace]
max = [40.0, 40.0, 20.0]

[[obstacles]]
position = [20.0, 20.0, 5.0]
shape = { kind = "cuboid", half_extents = [4.0, 4.0, 5.0] }
"#;

    fn scenario(uavs: &str) -> String {
        format!("{BASE}\n{uavs}")
    }

    const TWO_IN_ONE_BOX: &str = r#"
[[uavs]]
position = [5.0, 5.0, 5.0]
start_region = { min = [12.0, 12.0, 4.0], max = [28.0, 28.0, 12.0], yaw = [0.5, 1.0] }

[[uavs]]
position = [35.0, 5.0, 5.0]
start_region = { min = [12.0, 12.0, 4.0], max = [28.0, 28.0, 12.0] }
"#;

    fn starts(world: &World) -> Vec<[f64; 4]> {
        (0..world.num_uavs())
            .map(|u| world.configuration(u).unwrap())
            .collect()
    }

    fn path_of(text: &str) -> String {
        match Scenario::from_toml(text) {
            Err(crate::Error::Scenario { path, .. }) => path,
            other => panic!("expected a scenario error, got {other:?}"),
        }
    }

    #[test]
    fn drawn_starts_lie_in_the_box_clear_of_the_obstacle_and_of_each_other() {
        let mut world =
            World::new(Scenario::from_toml(&scenario(TWO_IN_ONE_BOX)).unwrap()).unwrap();
        for seed in 0..200 {
            world.reset(seed);
            let q = starts(&world);
            for p in &q {
                assert!(
                    (0..3).all(|k| p[k] >= [12.0, 12.0, 4.0][k] && p[k] <= [28.0, 28.0, 12.0][k])
                );
                // Farther from the obstacle than body radius + clearance (hand geometry: the
                // distance from a point to the box centred at (20, 20, 5), half-extents (4, 4, 5)).
                let outside = [
                    (p[0] - 20.0).abs() - 4.0,
                    (p[1] - 20.0).abs() - 4.0,
                    (p[2] - 5.0).abs() - 5.0,
                ];
                let distance = outside
                    .iter()
                    .map(|d| d.max(0.0).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    distance > 0.25 + super::START_CLEARANCE,
                    "seed {seed}: {p:?}"
                );
            }
            assert!((0.5..=1.0).contains(&q[0][3]), "yaw {}", q[0][3]);
            let gap = ((q[0][0] - q[1][0]).powi(2)
                + (q[0][1] - q[1][1]).powi(2)
                + (q[0][2] - q[1][2]).powi(2))
            .sqrt();
            assert!(gap > 0.5 + super::START_CLEARANCE, "seed {seed}: {gap}");
        }
    }

    #[test]
    fn same_seed_same_start_other_seeds_other_starts_whatever_else_was_reset() {
        let mut world = World::new(Scenario::builtin("paper_single").unwrap()).unwrap();
        let mut seen = Vec::new();
        for seed in 0..3 {
            world.reset(seed);
            seen.push(starts(&world)[0]);
        }
        assert!(
            seen[0] != seen[1] && seen[1] != seen[2] && seen[0] != seen[2],
            "{seen:?}"
        );
        let mut other = World::new(Scenario::builtin("paper_single").unwrap()).unwrap();
        other.reset(7);
        other.reset(1);
        assert_eq!(starts(&other)[0], seen[1]);
        other.reset_indexed(1, 3);
        assert_ne!(
            starts(&other)[0],
            seen[1],
            "another env index draws another start"
        );
    }

    #[test]
    fn without_a_region_the_uav_starts_at_its_position_every_episode() {
        let text = scenario("[[uavs]]\nposition = [5.0, 5.0, 5.0]\nyaw = 0.3");
        let mut world = World::new(Scenario::from_toml(&text).unwrap()).unwrap();
        for seed in [0, 1, 99] {
            world.reset(seed);
            let q = starts(&world)[0];
            let expected = [5.0, 5.0, 5.0, 0.3];
            assert!((0..4).all(|k| (q[k] - expected[k]).abs() < 1e-12), "{q:?}");
        }
    }

    #[test]
    fn generated_uavs_start_within_the_spread_of_their_placed_start() {
        use crate::scenario::{generate, GeneratorSpec};
        let spec = GeneratorSpec {
            start_spread: 5.0,
            ..GeneratorSpec::default()
        };
        let scenario = generate(&spec).unwrap();
        let fixed = generate(&GeneratorSpec::default()).unwrap();
        assert!(fixed.uavs.iter().all(|u| u.start_region.is_none()));
        let placed: Vec<[f64; 3]> = scenario.uavs.iter().map(|u| u.position).collect();
        let mut world = World::new(scenario).unwrap();
        let mut first = Vec::new();
        for seed in 0..20 {
            world.reset(seed);
            let q = starts(&world);
            for (p, centre) in q.iter().zip(&placed) {
                assert!(
                    (0..2).all(|k| (p[k] - centre[k]).abs() <= 5.0),
                    "{p:?} vs {centre:?}"
                );
                assert!((p[2] - centre[2]).abs() < 1e-9);
            }
            first.push(q[0]);
        }
        first.dedup();
        assert_eq!(first.len(), 20, "every seed draws another start");
    }

    #[test]
    fn bad_regions_name_the_field() {
        let uav = |region: &str| {
            scenario(&format!(
                "[[uavs]]\nposition = [5.0, 5.0, 5.0]\nstart_region = {region}"
            ))
        };
        assert_eq!(
            path_of(&uav("{ min = [5.0, 9.0, 5.0], max = [6.0, 8.0, 5.0] }")),
            "uavs[0].start_region.max[1]"
        );
        assert_eq!(
            path_of(&uav("{ min = [0.0, 5.0, 5.0], max = [6.0, 8.0, 5.0] }")),
            "uavs[0].start_region"
        );
        assert_eq!(
            path_of(&uav(
                "{ min = [5.0, 5.0, 5.0], max = [6.0, 8.0, 5.0], yaw = [1.0, 0.0] }"
            )),
            "uavs[0].start_region.yaw"
        );
        // Entirely inside the obstacle: no draw is free.
        assert_eq!(
            path_of(&uav("{ min = [18.0, 18.0, 2.0], max = [22.0, 22.0, 6.0] }")),
            "uavs[0].start_region"
        );
        let unknown = uav("{ min = [5.0, 5.0, 5.0], max = [6.0, 8.0, 5.0], size = 1.0 }");
        let err = Scenario::from_toml(&unknown).unwrap_err().to_string();
        assert!(err.contains("size"), "{err}");
        let missing = uav("{ min = [5.0, 5.0, 5.0] }");
        let err = Scenario::from_toml(&missing).unwrap_err().to_string();
        assert!(err.contains("max"), "{err}");
    }
}

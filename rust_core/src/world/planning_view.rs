use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::na::{Isometry3, Vector3};
use parry3d_f64::query::{cast_shapes, distance, ShapeCastOptions};

use super::state::World;
use crate::planner::{
    attracts, total_potential, value_is_zeroed, DistanceSample, PlannerParams, PlanningSpace,
    PotentialInputs, TargetTerm,
};
use crate::Result;

/// The world as one UAV's planner sees it (that UAV's knowledge: the targets and obstacles it
/// knows of, its beliefs; other live UAVs as moving obstacles), implementing the planner's
/// [`PlanningSpace`]. Build it with [`World::planning_view`].
pub struct PlanningView<'a> {
    world: &'a World,
    uav: usize,
    params: &'a PlannerParams,
}

impl World {
    /// UAV `uav`'s [`PlanningSpace`] with the scenario's `[planner]` parameters (or `params`).
    pub fn planning_view<'a>(
        &'a self,
        uav: usize,
        params: Option<&'a PlannerParams>,
    ) -> Result<PlanningView<'a>> {
        self.body(uav)?;
        Ok(PlanningView {
            world: self,
            uav,
            params: params.unwrap_or(&self.scenario().planner),
        })
    }

    /// UAV `uav`'s information value for target `target` as its planner sees it (bits): the
    /// [`information_value`](Self::information_value), and 0 when the planner's
    /// `value_zeroing` rule (Sec. V-A, [`value_is_zeroed`]) says a measurement made it worthless.
    pub fn planner_value(&self, uav: usize, target: usize, params: &PlannerParams) -> Result<f64> {
        self.check_uav(uav)?;
        self.check_target(target)?;
        Ok(self.planner_value_seen_by(uav, uav, target, params))
    }

    /// UAV `uav`'s planner value for `target` as `viewer` knows the team's readings and beliefs.
    fn planner_value_seen_by(
        &self,
        viewer: usize,
        uav: usize,
        target: usize,
        params: &PlannerParams,
    ) -> f64 {
        let sensors = &self.fixed.compiled.uav_sensor;
        let measured: Vec<bool> = (0..self.uavs.len())
            .map(|k| sensors[k] == sensors[uav] && self.knows_measured(viewer, k, target))
            .collect();
        if value_is_zeroed(params.value_zeroing, uav, &measured) {
            return 0.0;
        }
        self.value_seen_by(viewer, uav, target)
    }

    /// The value (bits) with which target `target` takes part in UAV `uav`'s potential: its
    /// [`planner_value`](Self::planner_value), or 0 when [`attracts`] leaves it to a live
    /// teammate that gains more (a value below the planner's `attraction_min_value`), judged on
    /// what `uav` knows.
    pub fn attracting_value(
        &self,
        uav: usize,
        target: usize,
        params: &PlannerParams,
    ) -> Result<f64> {
        let own = self.planner_value(uav, target, params)?;
        let best_teammate = (0..self.uavs.len())
            .filter(|&k| k != uav && self.uavs[k].alive)
            .map(|k| self.planner_value_seen_by(uav, k, target, params))
            .fold(0.0, f64::max);
        Ok(
            if attracts(own, best_teammate, params.attraction_min_value) {
                own
            } else {
                0.0
            },
        )
    }
}

fn sample(d: crate::geometry::CarriedDistance) -> DistanceSample {
    DistanceSample {
        distance: d.distance,
        gradient: d.gradient,
    }
}

impl PlanningView<'_> {
    /// eq. (8)-(9) at `q`: the whole potential (`full`), or only its repulsive terms.
    fn potential_of(&self, q: &[f64; 4], full: bool) -> (f64, [f64; 4]) {
        let (world, uav, params) = (self.world, self.uav, self.params);
        let mut targets = Vec::new();
        for t in (0..world.num_targets()).filter(|_| full) {
            let value = world.attracting_value(uav, t, params).unwrap_or(0.0);
            if value > 0.0 {
                if let Ok(rho) = world.target_distance(uav, t, q) {
                    targets.push(TargetTerm {
                        rho: sample(rho),
                        information_value: value,
                    });
                }
            }
        }
        let mut obstacles: Vec<DistanceSample> = self
            .nearby(q, params.d0)
            .into_iter()
            .filter_map(|o| world.obstacle_distance(uav, o, q, params.d0).ok())
            .filter(|d| d.distance.is_finite())
            .map(sample)
            .collect();
        obstacles.extend(self.workspace_faces(q, params.d0));
        let alive = world.alive();
        let uavs: Vec<DistanceSample> = (0..world.num_uavs())
            .filter(|&k| k != uav && alive[k])
            .filter_map(|k| world.uav_distance(uav, k, q, params.d0_uav).ok())
            .filter(|d| d.distance.is_finite())
            .map(sample)
            .collect();
        total_potential(
            &PotentialInputs {
                targets: &targets,
                obstacles: &obstacles,
                uavs: &uavs,
            },
            params,
        )
    }

    /// The known obstacles near the body at `q` (within `radius` m, broad phase).
    fn nearby(&self, q: &[f64; 4], radius: f64) -> Vec<usize> {
        let mut near = Vec::new();
        if self
            .world
            .obstacles_near(self.uav, q, radius, &mut near)
            .is_err()
        {
            near.clear();
        }
        near
    }

    /// The workspace's six faces (the ground among them) as obstacles of eq. (10): the distance
    /// from the body ball to a face of the box is the centre's distance minus the radius, its
    /// gradient the face's inward normal. Faces beyond `d0` are left out.
    fn workspace_faces(&self, q: &[f64; 4], d0: f64) -> Vec<DistanceSample> {
        let ws = self.world.workspace();
        let radius = self.body_radius();
        let mut faces = Vec::new();
        for k in 0..3 {
            for (distance, normal) in [(q[k] - ws.min[k], 1.0), (ws.max[k] - q[k], -1.0)] {
                if distance - radius <= d0 {
                    let mut gradient = [0.0; 4];
                    gradient[k] = normal;
                    faces.push(DistanceSample {
                        distance: (distance - radius).max(0.0),
                        gradient,
                    });
                }
            }
        }
        faces
    }

    fn body_radius(&self) -> f64 {
        self.world
            .body(self.uav)
            .map(|b| b.aabb(&Isometry3::identity()).half_extents().x)
            .unwrap_or(0.0)
    }

    fn inside_workspace(&self, position: &Vector3<f64>, margin: f64) -> bool {
        let ws = self.world.workspace();
        (0..3).all(|k| position[k] - margin > ws.min[k] && position[k] + margin < ws.max[k])
    }
}

impl PlanningSpace for PlanningView<'_> {
    /// eq. (8)-(9) at `q`: attraction of every known target with V > 0 for this UAV (ρ from its
    /// FOV), repulsion of the known obstacles and workspace faces within `d0` (ζ from its body)
    /// and of the other live UAVs within `d0_uav`, through the planner's `total_potential`.
    fn potential(&self, q: &[f64; 4]) -> (f64, [f64; 4]) {
        self.potential_of(q, true)
    }

    /// The gradient of the repulsive terms (obstacles, workspace faces, other UAVs): kept while
    /// following a roadmap, whose clearance alone does not absorb the controller's lag.
    fn repulsion(&self, q: &[f64; 4]) -> [f64; 4] {
        self.potential_of(q, false).1
    }

    /// The UAV's body at `position` keeps `clearance` m from every known obstacle (parry
    /// `distance`) and from the workspace faces.
    fn is_free(&self, position: &Vector3<f64>, clearance: f64) -> bool {
        let Ok(body) = self.world.body(self.uav) else {
            return false;
        };
        if !self.inside_workspace(position, self.body_radius() + clearance) {
            return false;
        }
        let q = [position.x, position.y, position.z, 0.0];
        let pose = Isometry3::translation(position.x, position.y, position.z);
        self.nearby(&q, clearance).into_iter().all(|o| {
            let (Ok(shape), Ok(obstacle_pose)) =
                (self.world.obstacle_shape(o), self.world.obstacle_pose(o))
            else {
                return false;
            };
            distance(
                &body.placed(&pose),
                body.shape(),
                &shape.placed(&obstacle_pose),
                shape.shape(),
            )
            .map(|d| d > clearance)
            .unwrap_or(false)
        })
    }

    /// The body swept from `from` to `to` keeps `clearance` m from every known obstacle (parry
    /// shape cast with `target_distance = clearance`) and both ends are free.
    fn segment_is_free(&self, from: &Vector3<f64>, to: &Vector3<f64>, clearance: f64) -> bool {
        if !(self.is_free(from, clearance) && self.is_free(to, clearance)) {
            return false;
        }
        let Ok(body) = self.world.body(self.uav) else {
            return false;
        };
        let start = Isometry3::translation(from.x, from.y, from.z);
        let end = Isometry3::translation(to.x, to.y, to.z);
        let swept = body
            .aabb(&start)
            .merged(&body.aabb(&end))
            .loosened(clearance);
        let centre = swept.center();
        let half = swept.half_extents();
        let q = [centre.x, centre.y, centre.z, 0.0];
        // obstacles_near loosens the body's box at q by the radius: cover the swept box.
        let near = self.nearby(&q, half.norm());
        let motion = to - from;
        let options = ShapeCastOptions {
            max_time_of_impact: 1.0,
            target_distance: clearance,
            stop_at_penetration: true,
            ..ShapeCastOptions::default()
        };
        near.into_iter().all(|o| {
            let (Ok(shape), Ok(obstacle_pose)) =
                (self.world.obstacle_shape(o), self.world.obstacle_pose(o))
            else {
                return false;
            };
            if !shape.aabb(&obstacle_pose).intersects(&swept) {
                return true;
            }
            cast_shapes(
                &body.placed(&start),
                &motion,
                body.shape(),
                &shape.placed(&obstacle_pose),
                &Vector3::zeros(),
                shape.shape(),
                options,
            )
            .map(|hit| hit.is_none())
            .unwrap_or(false)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn world() -> World {
        let text = r#"
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 40.0, 20.0]
[planner]
d0 = 4.0
[[uavs]]
position = [10.0, 10.0, 5.0]
fov = { shape = "ball", radius = 2.0, center = [0.0, 0.0, -3.0] }
[[uavs]]
position = [30.0, 30.0, 5.0]
[[targets]]
position = [25.0, 12.0, 0.5]
# A wall along y at x = 15, from y = 0 to 20.
[[obstacles]]
position = [15.0, 10.0, 10.0]
shape = { kind = "cuboid", half_extents = [0.5, 10.0, 10.0] }
"#;
        World::new(Scenario::from_toml(text).unwrap()).unwrap()
    }

    #[test]
    fn potential_gradient_matches_central_differences() {
        let world = world();
        let view = world.planning_view(0, None).unwrap();
        // 2 m from the wall face (inside d0 = 4), 10+ m from the target: every term is smooth.
        for q in [
            [12.25, 9.0, 6.0, 0.2],
            [11.0, 14.0, 8.0, -1.0],
            [17.5, 5.0, 4.0, 2.0],
        ] {
            let (_, gradient) = view.potential(&q);
            assert!(gradient.iter().any(|g| g.abs() > 1e-6));
            for k in 0..4 {
                let h = 1e-6;
                let (mut plus, mut minus) = (q, q);
                plus[k] += h;
                minus[k] -= h;
                let numeric = (view.potential(&plus).0 - view.potential(&minus).0) / (2.0 * h);
                assert!(
                    (gradient[k] - numeric).abs() < 1e-6,
                    "q {q:?} axis {k}: {gradient:?} vs {numeric}"
                );
            }
        }
    }

    /// eq. (9)'s θ row: with a box FOV offset from the body (3 m ahead, 1 m to the side), turning
    /// the UAV moves the FOV, so ρ and the potential depend on θ; ∂U/∂θ must match the central
    /// difference and be far from 0 (a yaw-symmetric FOV, as above, cannot tell).
    #[test]
    fn the_yaw_row_of_the_gradient_matches_central_differences() {
        let text = r#"
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 40.0, 20.0]
[[uavs]]
position = [10.0, 10.0, 5.0]
fov = { shape = "box", half_extents = [1.0, 0.5, 2.0], center = [3.0, 1.0, -3.0] }
[[targets]]
position = [25.0, 12.0, 0.5]
"#;
        let world = World::new(Scenario::from_toml(text).unwrap()).unwrap();
        let view = world.planning_view(0, None).unwrap();
        for q in [
            [12.0, 9.0, 6.0, 0.2],
            [20.0, 14.0, 5.0, -1.0],
            [18.0, 6.0, 4.0, 2.0],
        ] {
            let (_, gradient) = view.potential(&q);
            let h = 1e-6;
            let (mut plus, mut minus) = (q, q);
            plus[3] += h;
            minus[3] -= h;
            let numeric = (view.potential(&plus).0 - view.potential(&minus).0) / (2.0 * h);
            assert!(
                numeric.abs() > 1e-4,
                "q {q:?}: the potential does not depend on θ ({numeric})"
            );
            assert!(
                (gradient[3] - numeric).abs() < 1e-6 * numeric.abs().max(1.0),
                "q {q:?}: ∂U/∂θ {} vs {numeric}",
                gradient[3]
            );
        }
    }

    #[test]
    fn free_space_and_segments_respect_the_wall() {
        let world = world();
        let view = world.planning_view(0, None).unwrap();
        let p = |x: f64, y: f64| Vector3::new(x, y, 5.0);
        assert!(view.is_free(&p(10.0, 10.0), 0.5));
        // Body radius 0.25 + clearance 0.5 from the face at x = 14.5: free up to x < 13.75.
        assert!(view.is_free(&p(13.7, 10.0), 0.5));
        assert!(!view.is_free(&p(13.8, 10.0), 0.5));
        assert!(!view.is_free(&p(15.0, 10.0), 0.0));
        // Through the wall: blocked. Around its end (y = 20 + margin): free.
        assert!(!view.segment_is_free(&p(10.0, 10.0), &p(20.0, 10.0), 0.1));
        assert!(view.segment_is_free(&p(10.0, 22.0), &p(20.0, 22.0), 0.1));
        // Passing 1 m from the end of the wall keeps 0.5 m clearance, not 1.0 m.
        assert!(view.segment_is_free(&p(10.0, 21.25), &p(20.0, 21.25), 0.5));
        assert!(!view.segment_is_free(&p(10.0, 21.25), &p(20.0, 21.25), 1.0));
        assert!(world.planning_view(5, None).is_err());
    }
}

use parry3d_f64::na::{Isometry3, Point3};
use parry3d_f64::query::intersection_test;

use super::events::{Event, StepOutcome};
use super::state::{obstacle_groups, World};
use crate::geometry::{segment_blocked, Geometry, ObstacleSet};
use crate::info::SensorModel;
use crate::scenario::InformationReward;
use crate::Result;

/// Whether a UAV whose (gimbal-stabilised) body is at `body` can measure a target (docs/task.md):
/// its placed FOV intersects the target's shape (parry `intersection_test`) **and** the line of
/// sight from the sensor origin (the body origin) to the target's centre crosses no obstacle of
/// `obstacles` (parry ray casts through each set's BVH).
pub fn measurable(
    fov: &Geometry,
    body: &Isometry3<f64>,
    target: &Geometry,
    target_pose: &Isometry3<f64>,
    obstacles: &[ObstacleSet<'_>],
) -> bool {
    fov_overlaps(fov, body, target, target_pose)
        && line_of_sight(body, target, target_pose, obstacles)
}

/// Whether the FOV `fov` of a body at `body` intersects `target` at `target_pose`.
fn fov_overlaps(
    fov: &Geometry,
    body: &Isometry3<f64>,
    target: &Geometry,
    target_pose: &Isometry3<f64>,
) -> bool {
    intersection_test(
        &fov.placed(body),
        fov.shape(),
        &target.placed(target_pose),
        target.shape(),
    )
    .unwrap_or(false)
}

/// Whether the segment from the sensor origin (the body origin) to the target's centre crosses no
/// obstacle of `obstacles`.
fn line_of_sight(
    body: &Isometry3<f64>,
    target: &Geometry,
    target_pose: &Isometry3<f64>,
    obstacles: &[ObstacleSet<'_>],
) -> bool {
    let origin = Point3::from(body.translation.vector);
    !segment_blocked(&origin, &target.center(target_pose), obstacles)
}

/// What UAV `uav` sees of one target from where it is: the two conditions of [`measurable`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TargetView {
    /// Its placed FOV intersects the target's shape.
    pub in_fov: bool,
    /// The line of sight from its sensor origin to the target's centre crosses no obstacle (the
    /// moving ones where they are now), whether or not the target is in its FOV.
    pub line_of_sight: bool,
}

impl World {
    /// Per target, what UAV `uav` sees of it from its current pose (a disabled UAV: from where
    /// it stopped). A target it could measure now is `in_fov && line_of_sight`; dwell, knowledge
    /// and whether it measured the target already are not considered. A diagnostic for
    /// analyses (which targets obstacles hide, and from where), never read by the step.
    pub fn target_views(&self, uav: usize) -> Result<Vec<TargetView>> {
        let line_of_sight = self.target_lines_of_sight(uav)?;
        let body = self.uavs[uav].pose;
        let fixed = &*self.fixed;
        let fov = &fixed.compiled.uav_fovs[uav];
        (0..self.num_targets())
            .map(|t| {
                Ok(TargetView {
                    in_fov: fov_overlaps(
                        fov,
                        &body,
                        &fixed.compiled.target_shapes[t],
                        &fixed.target_poses[t],
                    ),
                    line_of_sight: line_of_sight(t)?,
                })
            })
            .collect()
    }

    /// [`TargetView::line_of_sight`] of UAV `uav` as a function of the target, with the obstacle
    /// sets gathered once: an observation with `observation.target_line_of_sight` asks it for
    /// every target slot.
    pub(crate) fn target_lines_of_sight(
        &self,
        uav: usize,
    ) -> Result<impl Fn(usize) -> Result<bool> + '_> {
        let body = *self.uav_pose(uav)?;
        let fixed = &*self.fixed;
        let [(static_set, _), (moving_set, _)] =
            obstacle_groups(fixed, &self.moving_poses, &self.moving_phase);
        let sets = [static_set, moving_set];
        Ok(move |target| {
            self.check_target(target)?;
            Ok(line_of_sight(
                &body,
                &fixed.compiled.target_shapes[target],
                &fixed.target_poses[target],
                &sets,
            ))
        })
    }

    /// Sub-step phase (5): sensing: dwell timers and measurements. A UAV dwells only on targets
    /// it knows of and (unless re-measurement is allowed) has not measured yet.
    pub(super) fn sense(&mut self, substep: u32, outcome: &mut StepOutcome) -> Result<()> {
        let mut hits = std::mem::take(&mut self.scratch);
        let mut in_view = std::mem::take(&mut self.scratch_in_view);
        let mut completed = std::mem::take(&mut self.scratch_completed);
        let result = (0..self.uavs.len()).try_for_each(|j| {
            self.sense_one(j, substep, outcome, &mut hits, &mut in_view, &mut completed)
        });
        self.scratch = hits;
        self.scratch_in_view = in_view;
        self.scratch_completed = completed;
        result
    }

    fn sense_one(
        &mut self,
        j: usize,
        substep: u32,
        outcome: &mut StepOutcome,
        hits: &mut Vec<usize>,
        in_view: &mut Vec<usize>,
        completed: &mut Vec<usize>,
    ) -> Result<()> {
        if !self.uavs[j].alive {
            return Ok(());
        }
        let needed = self.fixed.compiled.dwell_substeps;
        {
            let fixed = &*self.fixed;
            let [(static_set, _), (moving_set, _)] =
                obstacle_groups(fixed, &self.moving_poses, &self.moving_phase);
            let sets = [static_set, moving_set];
            let num_targets = self.true_classes.len();
            let allow_again = self.scenario.allow_remeasurement;
            let body = self.uavs[j].pose;
            let fov = &fixed.compiled.uav_fovs[j];
            fixed.target_phase.overlaps_sorted(&fov.aabb(&body), hits);
            in_view.clear();
            for &t in hits.iter() {
                if !self.knows_target(j, t)
                    || (!allow_again && self.measured_by[j * num_targets + t])
                {
                    continue;
                }
                if measurable(
                    fov,
                    &body,
                    &fixed.compiled.target_shapes[t],
                    &fixed.target_poses[t],
                    &sets,
                ) {
                    in_view.push(t);
                }
            }
        }
        completed.clear();
        self.uavs[j].dwell.advance(in_view, needed, completed);
        let sensor_index = self.fixed.compiled.uav_sensor[j];
        let num_targets = self.true_classes.len();
        let resolved = self.scenario.communication.resolved_entropy;
        let reward_on_union = self.scenario.communication.reward == InformationReward::Union;
        for &t in completed.iter() {
            let class_index = (self.true_classes[t] - 1) as usize;
            let sensor: &SensorModel = &self.fixed.compiled.sensors[sensor_index];
            let reading_index = sensor.sample_index(class_index, &mut self.rng);
            let reading = sensor.readings()[reading_index];
            if self.beliefs.entropy(t) <= resolved {
                self.redundant_measurements += 1;
            }
            let (own_bits, union_bits) = self.take_reading(j, t, reading_index)?;
            let bits = if reward_on_union {
                union_bits
            } else {
                own_bits
            };
            self.measured_by[j * num_targets + t] = true;
            self.measurements += 1;
            let uav = &mut self.uavs[j];
            uav.information_gain += bits;
            uav.measurements = uav.measurements.saturating_add(1);
            outcome.information_gain[j] += bits;
            outcome.events.push(Event::Measurement {
                uav: j,
                target: t,
                reading,
                bits: union_bits,
                substep,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{planar_pose, BroadPhase};
    use parry3d_f64::na::Vector3;

    /// A downward cone of half-angle α and range h at altitude h sees a ball of radius r resting
    /// with its centre on the ground (z = 0) iff the centre is within h·tan α + r horizontally:
    /// in the base plane the nearest point of the cone is the base rim (radius h·tan α).
    #[test]
    fn downward_cone_sees_a_ball_up_to_h_tan_alpha_plus_r() {
        let (alpha, h, r) = (0.5f64, 10.0, 0.7);
        let fov = Geometry::downward_cone(alpha, h).unwrap();
        let target = Geometry::ball(r, Vector3::zeros()).unwrap();
        let reach = h * alpha.tan() + r;
        let body = planar_pose(&[0.0, 0.0, h, 0.3]);
        for (direction, yaw) in [(0.0f64, 0.0), (1.0, 0.0), (2.5, 1.0)] {
            let at = |d: f64| planar_pose(&[d * direction.cos(), d * direction.sin(), 0.0, yaw]);
            assert!(measurable(&fov, &body, &target, &at(reach - 1e-6), &[]));
            assert!(!measurable(&fov, &body, &target, &at(reach + 1e-6), &[]));
        }
    }

    proptest::proptest! {
        /// The same law at random half-angles, altitudes, radii, bearings and yaws (margins
        /// relative to the size so that GJK's tolerance does not matter).
        #[test]
        fn cone_reach_law_holds_everywhere(
            alpha in 0.1..1.2f64, h in 1.0..30.0f64, r in 0.1..2.0f64,
            bearing in -3.1..3.1f64, yaw in -3.1..3.1f64,
        ) {
            let fov = Geometry::downward_cone(alpha, h).unwrap();
            let target = Geometry::ball(r, Vector3::zeros()).unwrap();
            let reach = h * alpha.tan() + r;
            let body = planar_pose(&[1.0, -2.0, h, yaw]);
            let margin = 1e-6 * (h + reach);
            let at = |d: f64| planar_pose(&[1.0 + d * bearing.cos(), -2.0 + d * bearing.sin(), 0.0, 0.0]);
            proptest::prop_assert!(measurable(&fov, &body, &target, &at(reach - margin), &[]));
            proptest::prop_assert!(!measurable(&fov, &body, &target, &at(reach + margin), &[]));
        }
    }

    #[test]
    fn a_wall_between_uav_and_target_blocks_the_measurement() {
        let fov = Geometry::downward_cone(0.6, 12.0).unwrap();
        let target = Geometry::ball(0.5, Vector3::zeros()).unwrap();
        let body = planar_pose(&[0.0, 0.0, 10.0, 0.0]);
        let target_pose = planar_pose(&[5.0, 0.0, 0.5, 0.0]);
        assert!(measurable(&fov, &body, &target, &target_pose, &[]));
        // A thin tall wall at x = 2.5 cuts the line from (0, 0, 10) to (5, 0, 0.5).
        let wall = vec![Geometry::cuboid(Vector3::new(0.05, 5.0, 6.0), Vector3::zeros()).unwrap()];
        let poses = vec![planar_pose(&[2.5, 0.0, 6.0, 0.0])];
        let phase = BroadPhase::new(vec![wall[0].aabb(&poses[0])]);
        let set = [ObstacleSet {
            shapes: &wall,
            poses: &poses,
            broad_phase: &phase,
        }];
        assert!(!measurable(&fov, &body, &target, &target_pose, &set));
        // The same wall moved aside (y = 20) no longer blocks.
        let poses_aside = vec![planar_pose(&[2.5, 20.0, 6.0, 0.0])];
        let phase_aside = BroadPhase::new(vec![wall[0].aabb(&poses_aside[0])]);
        let set_aside = [ObstacleSet {
            shapes: &wall,
            poses: &poses_aside,
            broad_phase: &phase_aside,
        }];
        assert!(measurable(&fov, &body, &target, &target_pose, &set_aside));
    }

    /// One hovering UAV: target 0 right below it, target 1 below it behind a slab, target 2 far
    /// away in the open. The views say so, and the step measures exactly the target they call
    /// visible.
    #[test]
    fn target_views_say_what_the_step_can_measure() {
        let text = r#"
[workspace]
min = [0.0, 0.0, 0.0]
max = [40.0, 40.0, 20.0]
[[uavs]]
position = [10.0, 20.0, 8.0]
dynamics = "kinematic"
[[targets]]
position = [10.0, 20.0, 0.5]
known = true
[[targets]]
position = [12.0, 20.0, 0.5]
known = true
[[targets]]
position = [35.0, 35.0, 0.5]
known = true
[[obstacles]]
position = [11.5, 20.0, 3.0]
shape = { kind = "cuboid", half_extents = [1.0, 1.0, 0.5] }
"#;
        let mut world = World::new(crate::scenario::Scenario::from_toml(text).unwrap()).unwrap();
        world.reset(0);
        let view = |in_fov, line_of_sight| TargetView {
            in_fov,
            line_of_sight,
        };
        assert_eq!(
            world.target_views(0).unwrap(),
            vec![view(true, true), view(true, false), view(false, true)]
        );
        assert!(world.target_views(1).is_err(), "UAV 1 does not exist");
        for _ in 0..20 {
            world.step(&[[0.0; 4]]).unwrap();
        }
        let measured: Vec<bool> = (0..3).map(|t| world.measured_by(0, t).unwrap()).collect();
        assert_eq!(measured, vec![true, false, false]);
    }
}

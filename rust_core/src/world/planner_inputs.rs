//! The planner's inputs (eq. (10)-(11)): distances and broad-phase and free-space tests for a
//! UAV placed at any configuration q.
use parry3d_f64::bounding_volume::BoundingVolume;

use super::contact::{environment_collision, CollisionWith};
use super::state::{obstacle_groups, World};
use crate::geometry::{carried_distance, planar_pose, Aabb, CarriedDistance, Workspace};
use crate::Result;

impl World {
    /// ρ_i(q) of eq. (11) with its gradient over q: the distance between UAV `uav`'s FOV placed
    /// at `q` and target `target` (0 inside the C-target region). See [`carried_distance`].
    pub fn target_distance(
        &self,
        uav: usize,
        target: usize,
        q: &[f64; 4],
    ) -> Result<CarriedDistance> {
        self.check_uav(uav)?;
        self.check_target(target)?;
        let fixed = &self.fixed;
        carried_distance(
            &fixed.compiled.uav_fovs[uav],
            q,
            &fixed.compiled.target_shapes[target],
            &fixed.target_poses[target],
            f64::MAX,
        )
    }

    /// ζ_l(q) of eq. (10) with its gradient over q: the distance between UAV `uav`'s body at `q`
    /// and obstacle `obstacle` where it is now. Beyond `max_distance` m it is `INFINITY`.
    pub fn obstacle_distance(
        &self,
        uav: usize,
        obstacle: usize,
        q: &[f64; 4],
        max_distance: f64,
    ) -> Result<CarriedDistance> {
        let pose = self.obstacle_pose(obstacle)?;
        let body = self.body(uav)?;
        carried_distance(
            body,
            q,
            &self.fixed.compiled.obstacle_shapes[obstacle],
            &pose,
            max_distance,
        )
    }

    /// Distance between UAV `uav`'s body at `q` and UAV `other`'s body where it is now, with its
    /// gradient over q (the other UAV as a moving obstacle). Beyond `max_distance` m: `INFINITY`.
    pub fn uav_distance(
        &self,
        uav: usize,
        other: usize,
        q: &[f64; 4],
        max_distance: f64,
    ) -> Result<CarriedDistance> {
        self.check_uav(other)?;
        let body = self.body(uav)?;
        let other_pose = self.uavs[other].pose;
        carried_distance(
            body,
            q,
            &self.fixed.compiled.uav_bodies[other],
            &other_pose,
            max_distance,
        )
    }

    /// Scenario indices (ascending) of the **known** obstacles whose bounding box comes within
    /// `radius` m of UAV `uav`'s body placed at `q` (broad phase only: a superset of those
    /// within `radius`). The planner evaluates ζ only for these.
    pub fn obstacles_near(
        &self,
        uav: usize,
        q: &[f64; 4],
        radius: f64,
        out: &mut Vec<usize>,
    ) -> Result<()> {
        let body = self.body(uav)?;
        let aabb = body.aabb(&planar_pose(q)).loosened(radius.max(0.0));
        self.known_obstacles_in(uav, &aabb, out, &mut Vec::new());
        Ok(())
    }

    /// Scenario indices (ascending) of the obstacles UAV `uav` knows of whose box meets `aabb`
    /// (`hits` is scratch).
    pub(super) fn known_obstacles_in(
        &self,
        uav: usize,
        aabb: &Aabb,
        out: &mut Vec<usize>,
        hits: &mut Vec<usize>,
    ) {
        out.clear();
        let fixed = &self.fixed;
        fixed.static_phase.overlaps_sorted(aabb, hits);
        out.extend(hits.iter().map(|&s| fixed.static_ids[s]));
        self.moving_phase.overlaps_sorted(aabb, hits);
        out.extend(hits.iter().map(|&m| fixed.moving_ids[m]));
        out.retain(|&o| self.knows_obstacle(uav, o));
        out.sort_unstable();
    }

    /// Whether UAV `uav`'s body placed at `q` is free of known obstacles (as they are now), the
    /// ground and the workspace boundary: the roadmap's milestone and edge test.
    pub fn configuration_free(&self, uav: usize, q: &[f64; 4]) -> Result<bool> {
        let body = self.body(uav)?;
        let pose = planar_pose(q);
        let fixed = &self.fixed;
        let groups = obstacle_groups(fixed, &self.moving_poses, &self.moving_phase);
        let mut scratch = Vec::new();
        Ok(
            match environment_collision(body, &pose, &fixed.workspace, &groups, &mut scratch) {
                None => true,
                // An unknown obstacle is invisible to the planner.
                Some(CollisionWith::Obstacle(o)) => !self.knows_obstacle(uav, o),
                Some(_) => false,
            },
        )
    }

    /// The workspace box.
    pub fn workspace(&self) -> Workspace {
        self.fixed.workspace
    }
}

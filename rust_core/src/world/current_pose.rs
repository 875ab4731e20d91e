//! What a UAV observes now (its current pose, no trigonometry per query).
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::na::{Isometry3, Vector3};

use super::state::{obstacle_groups, World};
use crate::geometry::{separation, separation_distance, DistancesFrom, Geometry, Separation};
use crate::{Error, Result};

fn no_distance_query() -> Error {
    Error::param("shape", "parry has no distance query for this shape pair")
}

impl World {
    /// The world pose of UAV `uav`'s body now: its configuration's yaw-only [`planar_pose`]
    /// (the pose sensing places the FOV with).
    ///
    /// [`planar_pose`]: crate::geometry::planar_pose
    pub fn uav_pose(&self, uav: usize) -> Result<&Isometry3<f64>> {
        self.check_uav(uav)?;
        Ok(&self.uavs[uav].pose)
    }

    /// World-frame velocity of UAV `uav`, m/s (`uav_state(uav).velocity`, cheaper).
    pub fn uav_velocity(&self, uav: usize) -> Result<Vector3<f64>> {
        self.check_uav(uav)?;
        Ok(self.uavs[uav].vehicle.velocity())
    }

    /// Whether UAV `uav` is still flying.
    pub fn uav_alive(&self, uav: usize) -> Result<bool> {
        self.check_uav(uav)?;
        Ok(self.uavs[uav].alive)
    }

    /// ρ_i of eq. (11) at UAV `uav`'s current pose, without its gradient: the [`separation`]
    /// between its FOV and target `target` (distance 0 inside the C-target region). Equal to
    /// [`target_distance`](Self::target_distance) at the current configuration.
    pub fn current_target_separation(&self, uav: usize, target: usize) -> Result<Separation> {
        self.fov_target_query(uav, target, separation)
    }

    /// The distance alone of [`current_target_separation`](Self::current_target_separation),
    /// m (the same value, cheaper: see [`separation_distance`]).
    pub fn current_target_distance(&self, uav: usize, target: usize) -> Result<f64> {
        self.fov_target_query(uav, target, separation_distance)
    }

    /// [`current_target_distance`](Self::current_target_distance) of UAV `uav` as a function
    /// of the target, with what depends on the UAV alone (its FOV placed where it is) found
    /// once: an observation asks it for every target. The same values.
    pub(crate) fn current_target_distances(
        &self,
        uav: usize,
    ) -> Result<impl Fn(usize) -> Result<f64> + '_> {
        self.check_uav(uav)?;
        let fixed = &*self.fixed;
        let from = DistancesFrom::new(&fixed.compiled.uav_fovs[uav], &self.uavs[uav].pose);
        Ok(move |target| {
            self.check_target(target)?;
            from.to(
                &fixed.compiled.target_shapes[target],
                &fixed.target_poses[target],
                f64::MAX,
            )
            .ok_or_else(no_distance_query)
        })
    }

    /// `query(fov, pose, target shape, target pose, f64::MAX)` for UAV `uav`'s FOV where it is
    /// now and target `target`.
    fn fov_target_query<T>(
        &self,
        uav: usize,
        target: usize,
        query: impl Fn(&Geometry, &Isometry3<f64>, &Geometry, &Isometry3<f64>, f64) -> Option<T>,
    ) -> Result<T> {
        self.check_uav(uav)?;
        self.check_target(target)?;
        let fixed = &self.fixed;
        query(
            &fixed.compiled.uav_fovs[uav],
            &self.uavs[uav].pose,
            &fixed.compiled.target_shapes[target],
            &fixed.target_poses[target],
            f64::MAX,
        )
        .ok_or_else(no_distance_query)
    }

    /// ζ_l of eq. (10) at UAV `uav`'s current pose, without its gradient: the [`separation`]
    /// between its body and obstacle `obstacle` where it is now (`INFINITY` beyond
    /// `max_distance` m). Equal to [`obstacle_distance`](Self::obstacle_distance) at the current
    /// configuration.
    pub fn current_obstacle_separation(
        &self,
        uav: usize,
        obstacle: usize,
        max_distance: f64,
    ) -> Result<Separation> {
        let pose = self.obstacle_pose(obstacle)?;
        separation(
            self.body(uav)?,
            &self.uavs[uav].pose,
            &self.fixed.compiled.obstacle_shapes[obstacle],
            &pose,
            max_distance,
        )
        .ok_or_else(no_distance_query)
    }

    /// [`obstacles_near`](Self::obstacles_near) at UAV `uav`'s current pose (`hits` is scratch).
    pub fn obstacles_near_now(
        &self,
        uav: usize,
        radius: f64,
        out: &mut Vec<usize>,
        hits: &mut Vec<usize>,
    ) -> Result<()> {
        let body = self.body(uav)?;
        let aabb = body.aabb(&self.uavs[uav].pose).loosened(radius.max(0.0));
        self.known_obstacles_in(uav, &aabb, out, hits);
        Ok(())
    }

    /// Every known obstacle within `max_distance` m of UAV `uav`'s body now, as (scenario index,
    /// [`current_obstacle_separation`](Self::current_obstacle_separation)), into `out` (in no
    /// particular order; `hits` is scratch). The same set as
    /// [`obstacles_near_now`](Self::obstacles_near_now) with `radius = max_distance`, filtered
    /// to the finite separations, without looking each obstacle's pose up again.
    pub fn current_obstacle_separations(
        &self,
        uav: usize,
        max_distance: f64,
        hits: &mut Vec<usize>,
        out: &mut Vec<(usize, Separation)>,
    ) -> Result<()> {
        let body = self.body(uav)?;
        let pose = &self.uavs[uav].pose;
        let aabb = body.aabb(pose).loosened(max_distance.max(0.0));
        out.clear();
        let groups = obstacle_groups(&self.fixed, &self.moving_poses, &self.moving_phase);
        for (set, ids) in &groups {
            set.broad_phase.wide_overlaps_sorted(&aabb, hits);
            for &local in hits.iter() {
                let index = ids[local];
                if !self.knows_obstacle(uav, index) {
                    continue;
                }
                let s = separation(
                    body,
                    pose,
                    &set.shapes[local],
                    &set.poses[local],
                    max_distance,
                )
                .ok_or_else(no_distance_query)?;
                if s.distance.is_finite() {
                    out.push((index, s));
                }
            }
        }
        Ok(())
    }
}

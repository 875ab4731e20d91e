use std::sync::Arc;

use parry3d_f64::na::Point3;

use super::distance_field::DistanceField;
use super::occupancy_grid::OccupancyGrid;
use crate::geometry::planar_pose;
use crate::interrupt::Poll;
use crate::world::World;
use crate::Result;

/// How far (m, horizontally along x and y) the UAV may drift from a measuring cell's centre and
/// still see the target: a cell counts as measuring only if the target stays in the FOV there.
pub const TRACKING_MARGIN: f64 = 0.5;

/// Where UAVs with one FOV can measure one target, and the path lengths to there.
#[derive(Debug, Clone)]
pub struct TargetGoal {
    /// The free cells from whose centres (± [`TRACKING_MARGIN`]) the target is in the FOV with a
    /// clear line of sight to it; empty when there are none.
    pub cells: Vec<usize>,
    /// The measuring cell nearest to straight above the target at the group's start altitude
    /// (where a visit is taken to end, for the lengths between targets).
    pub representative: Option<usize>,
    /// Path lengths (m) from every cell to the nearest measuring cell.
    pub field: DistanceField,
}

/// The occupancy grid of the obstacles a baseline plans around, and per FOV group (UAVs whose
/// FOV is equal, and their start yaw unless the FOV is symmetric about the vertical) and target the [`TargetGoal`], built when first asked for.
#[derive(Debug, Clone)]
pub struct TargetFields {
    grid: OccupancyGrid,
    /// Per UAV, its group; per group, the first UAV in it.
    group_of_uav: Vec<usize>,
    group_uav: Vec<usize>,
    /// `[group * num_targets + target]`; shared between clones (a look-ahead's rollouts clone
    /// the fields and read the goals, each several hundred kB).
    goals: Vec<Option<Arc<TargetGoal>>>,
    num_targets: usize,
}

impl TargetFields {
    /// The fields over `grid` for `world`'s UAVs and targets.
    pub fn new(world: &World, grid: OccupancyGrid) -> TargetFields {
        let uavs = &world.scenario().uavs;
        let mut group_of_uav = Vec::new();
        let mut group_uav: Vec<usize> = Vec::new();
        // Yaw only matters for FOVs that turn with the UAV (cones and balls do not).
        let symmetric = |u: usize| world.fov(u).is_ok_and(|f| f.yaw_symmetric());
        for (u, spec) in uavs.iter().enumerate() {
            let same =
                |&g: &usize| uavs[g].fov == spec.fov && (uavs[g].yaw == spec.yaw || symmetric(u));
            match group_uav.iter().position(same) {
                Some(g) => group_of_uav.push(g),
                None => {
                    group_of_uav.push(group_uav.len());
                    group_uav.push(u);
                }
            }
        }
        let num_targets = world.num_targets();
        TargetFields {
            grid,
            goals: vec![None; group_uav.len() * num_targets],
            group_of_uav,
            group_uav,
            num_targets,
        }
    }

    /// The grid planned on.
    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// UAV `uav`'s FOV group.
    pub fn group(&self, uav: usize) -> usize {
        self.group_of_uav[uav]
    }

    /// Adds the fixed obstacles newly known to the team (`known(o)`) to the grid; when any is
    /// added every goal is recomputed on demand. Returns whether any was added. Interrupted
    /// (`poll`), the goals are dropped already and the obstacles not yet added are added by the
    /// next call.
    pub fn add_known_obstacles(&mut self, world: &World, poll: &mut Poll) -> Result<bool> {
        let mut new = Vec::new();
        for o in 0..world.num_obstacles() {
            if !self.grid.includes(o) && world.obstacle_known(o)? && !world.obstacle_moving(o)? {
                new.push(o);
            }
        }
        if new.is_empty() {
            return Ok(false);
        }
        self.goals.iter_mut().for_each(|g| *g = None);
        for o in new {
            self.grid.add_obstacle(world, o, poll)?;
        }
        Ok(true)
    }

    /// Where UAV `uav`'s group measures target `target`, computed on first use (`poll` counting
    /// the work; interrupted, nothing is kept).
    pub fn goal(
        &mut self,
        world: &World,
        uav: usize,
        target: usize,
        poll: &mut Poll,
    ) -> Result<&TargetGoal> {
        let g = self.group_of_uav[uav];
        let slot = g * self.num_targets + target;
        if self.goals[slot].is_none() {
            let goal = self.compute_goal(world, self.group_uav[g], target, poll)?;
            self.goals[slot] = Some(Arc::new(goal));
        }
        Ok(self.goals[slot].as_deref().expect("just computed"))
    }

    /// The goal of group `group` and `target` if already computed.
    pub fn cached_goal(&self, group: usize, target: usize) -> Option<&TargetGoal> {
        self.goals[group * self.num_targets + target].as_deref()
    }

    /// Path length (m) from `position` to UAV `uav`'s measuring cells of `target` (`INFINITY`
    /// outside the grid or where none is reachable).
    pub fn length_from(
        &mut self,
        world: &World,
        uav: usize,
        target: usize,
        position: &Point3<f64>,
        poll: &mut Poll,
    ) -> Result<f64> {
        let Some(cell) = self.grid.cell_of(position) else {
            return Ok(f64::INFINITY);
        };
        let grid_free = self.grid.is_free(cell);
        let goal = self.goal(world, uav, target, poll)?;
        if grid_free {
            return Ok(goal.field.at(cell));
        }
        // From a blocked cell: through its best free neighbour.
        let mut moves = Vec::new();
        self.grid.free_moves(cell, &mut moves);
        let goal = self.goals[self.group_of_uav[uav] * self.num_targets + target]
            .as_deref()
            .expect("computed above");
        Ok(moves
            .iter()
            .map(|&(n, step)| goal.field.at(n) + step)
            .fold(f64::INFINITY, f64::min))
    }

    fn compute_goal(
        &self,
        world: &World,
        uav: usize,
        target: usize,
        poll: &mut Poll,
    ) -> Result<TargetGoal> {
        let grid = &self.grid;
        let target_pose = world.target_pose(target)?;
        let p = target_pose.translation.vector;
        let target_shape = world.target_shape(target)?;
        let target_centre = target_shape.center(&target_pose);
        let spec = &world.scenario().uavs[uav];
        let m = TRACKING_MARGIN;
        // The FOV can only touch the target from UAV positions in the target's box minus the
        // FOV's box (the UAV at the origin with its yaw): the whole C-target region, and only
        // the cells of that box are tested (not the whole grid).
        let fov = world.fov(uav)?;
        let fov_box = fov
            .shape()
            .compute_aabb(&fov.placed(&planar_pose(&[0.0, 0.0, 0.0, spec.yaw])));
        let target_box = target_shape
            .shape()
            .compute_aabb(&target_shape.placed(&target_pose));
        let lo = Point3::from(target_box.mins - fov_box.maxs);
        let hi = Point3::from(target_box.maxs - fov_box.mins);
        let mut cells = Vec::new();
        // Work per cell: the five FOV tests, and a ray per rasterised obstacle.
        let work = 5 + grid.num_included();
        for cell in grid.cells_in_box(lo, hi) {
            poll.work(work)?;
            if !grid.is_free(cell) {
                continue;
            }
            let c = grid.center(cell);
            let sees = |dx: f64, dy: f64| -> Result<bool> {
                let q = [c.x + dx, c.y + dy, c.z, spec.yaw];
                Ok(world.target_distance(uav, target, &q)?.distance <= 0.0)
            };
            if sees(0.0, 0.0)?
                && sees(m, 0.0)?
                && sees(-m, 0.0)?
                && sees(0.0, m)?
                && sees(0.0, -m)?
                && grid.line_of_sight(world, &c, &target_centre)
            {
                cells.push(cell);
            }
        }
        let altitude = spec.position[2];
        let representative = cells.iter().copied().min_by(|&a, &b| {
            let key = |cell: usize| {
                let c = grid.center(cell);
                let horizontal = ((c.x - p.x).powi(2) + (c.y - p.y).powi(2)).sqrt();
                horizontal + (c.z - altitude).abs()
            };
            key(a).total_cmp(&key(b)).then(a.cmp(&b))
        });
        let field = DistanceField::new(grid, &cells, poll)?;
        Ok(TargetGoal {
            cells,
            representative,
            field,
        })
    }
}

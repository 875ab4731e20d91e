use parry3d_f64::na::{Point3, Vector3};
use parry3d_f64::query::Ray;

use super::params::BaselineParams;
use crate::interrupt::Poll;
use crate::world::World;
use crate::{Error, Result};

/// The 26 steps to a cell's neighbours.
const MOVES: [[i64; 3]; 26] = {
    let mut moves = [[0; 3]; 26];
    let mut n = 0;
    let mut code = 0;
    while code < 27 {
        let d = [code % 3 - 1, (code / 3) % 3 - 1, code / 9 - 1];
        if code != 13 {
            moves[n] = d;
            n += 1;
        }
        code += 1;
    }
    moves
};

/// A 3-D occupancy grid of cubic cells over the workspace for the grid-planning baselines.
///
/// A cell is **free** when its centre is farther than the inflation (the largest UAV body
/// radius + `clearance` + half the cell's diagonal) from every included fixed obstacle and from
/// every workspace face; so a UAV body anywhere inside a free cell keeps `clearance` from them.
/// Moving obstacles are never in the grid (the path follower avoids them locally).
#[derive(Debug, Clone)]
pub struct OccupancyGrid {
    origin: Point3<f64>,
    cell_size: f64,
    dims: [usize; 3],
    blocked: Vec<bool>,
    inflation: f64,
    /// Per scenario obstacle: whether it has been rasterised into `blocked`.
    included: Vec<bool>,
}

impl OccupancyGrid {
    /// The grid over `world`'s workspace with the fixed obstacles for which `include(o)` holds,
    /// one unit of `poll`'s work per cell tested ([`Error::Interrupted`] when it stops).
    pub fn new(
        world: &World,
        params: &BaselineParams,
        include: impl Fn(usize) -> bool,
        poll: &mut Poll,
    ) -> Result<OccupancyGrid> {
        params.validate()?;
        let ws = world.workspace();
        let size = ws.max - ws.min;
        let dims = [0, 1, 2].map(|k| ((size[k] / params.cell_size).ceil() as usize).max(1));
        let cells = dims[0].saturating_mul(dims[1]).saturating_mul(dims[2]);
        if cells > BaselineParams::MAX_CELLS {
            return Err(Error::param(
                "cell_size",
                format!(
                    "{} m gives {cells} cells over the workspace, more than {}",
                    params.cell_size,
                    BaselineParams::MAX_CELLS
                ),
            ));
        }
        let body = (0..world.num_uavs())
            .filter_map(|u| world.body(u).ok().and_then(|b| b.ball_radius()))
            .fold(0.0, f64::max);
        let mut grid = OccupancyGrid {
            origin: ws.min,
            cell_size: params.cell_size,
            dims,
            blocked: vec![false; cells],
            inflation: body + params.clearance + 0.5 * params.cell_size * 3f64.sqrt(),
            included: vec![false; world.num_obstacles()],
        };
        for cell in 0..cells {
            poll.work(1)?;
            let c = grid.center(cell);
            let near_face = (0..3)
                .any(|k| c[k] - ws.min[k] < grid.inflation || ws.max[k] - c[k] < grid.inflation);
            grid.blocked[cell] = near_face;
        }
        for o in 0..world.num_obstacles() {
            if include(o) {
                grid.add_obstacle(world, o, poll)?;
            }
        }
        Ok(grid)
    }

    /// Rasterises fixed obstacle `o` (once; moving obstacles are ignored), one unit of `poll`'s
    /// work per cell tested. Interrupted, `o` is not yet included and some of its cells may be
    /// blocked already: adding it again completes it.
    pub fn add_obstacle(&mut self, world: &World, o: usize, poll: &mut Poll) -> Result<()> {
        if self.included[o] || world.obstacle_moving(o)? {
            return Ok(());
        }
        let shape = world.obstacle_shape(o)?;
        let pose = shape.placed(&world.obstacle_pose(o)?);
        let aabb = shape.shape().compute_aabb(&pose);
        let lo = self.index_range(aabb.mins - Vector3::repeat(self.inflation));
        let hi = self.index_range(aabb.maxs + Vector3::repeat(self.inflation));
        for i in lo[0]..=hi[0] {
            for j in lo[1]..=hi[1] {
                for k in lo[2]..=hi[2] {
                    poll.work(1)?;
                    let cell = self.index([i, j, k]);
                    if !self.blocked[cell] {
                        let d = shape
                            .shape()
                            .distance_to_point(&pose, &self.center(cell), true);
                        self.blocked[cell] = d < self.inflation;
                    }
                }
            }
        }
        self.included[o] = true;
        Ok(())
    }

    /// Number of obstacles rasterised.
    pub fn num_included(&self) -> usize {
        self.included.iter().filter(|&&i| i).count()
    }

    /// Whether obstacle `o` is rasterised.
    pub fn includes(&self, o: usize) -> bool {
        self.included.get(o).copied().unwrap_or(false)
    }

    /// Number of cells.
    pub fn num_cells(&self) -> usize {
        self.blocked.len()
    }

    /// Cells along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Edge of a cell, m.
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }

    /// Whether `cell` is free.
    pub fn is_free(&self, cell: usize) -> bool {
        !self.blocked[cell]
    }

    /// The centre of `cell`.
    pub fn center(&self, cell: usize) -> Point3<f64> {
        let [i, j, k] = self.coordinates(cell);
        let s = self.cell_size;
        self.origin + Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * s
    }

    /// The cell containing `p`, if `p` is inside the grid.
    pub fn cell_of(&self, p: &Point3<f64>) -> Option<usize> {
        let mut ijk = [0; 3];
        for k in 0..3 {
            let x = ((p[k] - self.origin[k]) / self.cell_size).floor();
            if !(x >= 0.0 && (x as usize) < self.dims[k]) {
                return None;
            }
            ijk[k] = x as usize;
        }
        Some(self.index(ijk))
    }

    /// The moves from `cell` to its free neighbours (of the 26) along which the UAV stays in
    /// free cells: every cell the straight step between the centres passes through (the cell
    /// plus any subset of the step's components) is free, so no corner of an obstacle is cut.
    /// Each with its length, m. From a blocked `cell` only the cells moved into must be free.
    pub fn free_moves(&self, cell: usize, out: &mut Vec<(usize, f64)>) {
        out.clear();
        let c = self.coordinates(cell).map(|v| v as i64);
        let inside = |n: [i64; 3]| (0..3).all(|k| n[k] >= 0 && (n[k] as usize) < self.dims[k]);
        let free_at = |n: [i64; 3]| !self.blocked[self.index(n.map(|v| v as usize))];
        for d in MOVES {
            let n = [c[0] + d[0], c[1] + d[1], c[2] + d[2]];
            if !inside(n) {
                continue;
            }
            // The sub-steps: each non-empty subset of the step's non-zero components.
            let clear = (1u8..8).all(|mask| {
                let sub = [0, 1, 2].map(|k| if mask & (1 << k) != 0 { d[k] } else { 0 });
                let used = (0..3).all(|k| mask & (1 << k) == 0 || d[k] != 0);
                !used || free_at([c[0] + sub[0], c[1] + sub[1], c[2] + sub[2]])
            });
            if clear {
                let steps = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) as f64;
                out.push((
                    self.index(n.map(|v| v as usize)),
                    steps.sqrt() * self.cell_size,
                ));
            }
        }
    }

    /// Whether every point of the segment `a`–`b` lies in a free cell (sampled every quarter
    /// cell, both ends included).
    pub fn segment_free(&self, a: &Point3<f64>, b: &Point3<f64>) -> bool {
        let steps = ((b - a).norm() / (0.25 * self.cell_size)).ceil().max(1.0) as usize;
        (0..=steps).all(|s| {
            let p = a + (b - a) * (s as f64 / steps as f64);
            self.cell_of(&p).is_some_and(|c| self.is_free(c))
        })
    }

    /// Whether the segment `from`–`to` crosses none of the rasterised obstacles (parry ray
    /// casts: the line of sight a measurement needs, docs/task.md).
    pub fn line_of_sight(&self, world: &World, from: &Point3<f64>, to: &Point3<f64>) -> bool {
        let ray = Ray::new(*from, to - from);
        (0..self.included.len())
            .filter(|&o| self.included[o])
            .all(
                |o| match (world.obstacle_shape(o), world.obstacle_pose(o)) {
                    (Ok(shape), Ok(pose)) => {
                        !shape
                            .shape()
                            .intersects_ray(&shape.placed(&pose), &ray, 1.0)
                    }
                    _ => false,
                },
            )
    }

    /// The cells whose centres lie in the box `lo`–`hi` (possibly none).
    pub fn cells_in_box(
        &self,
        lo: Point3<f64>,
        hi: Point3<f64>,
    ) -> impl Iterator<Item = usize> + '_ {
        let (first, last) = (self.index_range(lo), self.index_range(hi));
        (first[2]..=last[2])
            .flat_map(move |k| (first[1]..=last[1]).map(move |j| (j, k)))
            .flat_map(move |(j, k)| (first[0]..=last[0]).map(move |i| self.index([i, j, k])))
            .filter(move |&cell| {
                let c = self.center(cell);
                (0..3).all(|k| c[k] >= lo[k] && c[k] <= hi[k])
            })
    }

    fn coordinates(&self, cell: usize) -> [usize; 3] {
        let [nx, ny, _] = self.dims;
        [cell % nx, (cell / nx) % ny, cell / (nx * ny)]
    }

    fn index(&self, [i, j, k]: [usize; 3]) -> usize {
        i + self.dims[0] * (j + self.dims[1] * k)
    }

    /// Per axis, the index of the cell holding `p`, clamped to the grid.
    fn index_range(&self, p: Point3<f64>) -> [usize; 3] {
        [0, 1, 2].map(|k| {
            let x = ((p[k] - self.origin[k]) / self.cell_size).floor();
            x.clamp(0.0, (self.dims[k] - 1) as f64) as usize
        })
    }
}

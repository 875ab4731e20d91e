//! Procedural scenarios: random placements by rejection sampling, never in collision.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::schema::{
    MotionSpec, ObstacleSpec, Scenario, SensorSpec, ShapeSpec, TargetSpec, UavSpec, WorkspaceSpec,
};
use super::start_region::StartRegionSpec;
use crate::{Error, Result};

/// What to generate. All lengths in m, speeds in m/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GeneratorSpec {
    /// Number of UAVs. Default 4.
    pub num_uavs: usize,
    /// Number of targets (balls resting on the ground). Default 10.
    pub num_targets: usize,
    /// Number of fixed obstacles (random boxes and cylinders standing on the ground). Default 20.
    pub num_static_obstacles: usize,
    /// Number of moving obstacles (balls bouncing at `moving_speed`). Default 4.
    pub num_moving_obstacles: usize,
    /// Workspace size `[x, y, z]`, m (the workspace is `[0, size]`). Default `[100, 100, 30]`.
    pub workspace_size: [f64; 3],
    /// Range of obstacle footprint half-widths, m. Default `[1, 4]`.
    pub obstacle_half_width: [f64; 2],
    /// Range of fixed-obstacle heights, m: within `(0, workspace_size[2]]`; obstacles as tall as
    /// the workspace reach its top, the flight ceiling, so no UAV can overfly them. Default
    /// `[3, 15]`.
    pub obstacle_height: [f64; 2],
    /// Radius of the moving balls, m. Default 1.
    pub moving_radius: f64,
    /// Speed of the moving obstacles, m/s. Default 1.
    pub moving_speed: f64,
    /// Target radius, m. Default 0.5.
    pub target_radius: f64,
    /// UAV start altitude, m. Default 10.
    pub uav_altitude: f64,
    /// Fraction of UAVs with the precise `range_limited(5, 25, σ=0.1)` sensor; the others carry
    /// the wide `gaussian(σ=5)`. Default 0.
    pub precise_fraction: f64,
    /// Clearance kept between generated objects, m. Default 1.
    pub clearance: f64,
    /// Seed of the placement generator (ChaCha8), any `u64`. Default 0.
    #[serde(serialize_with = "super::strict::serialize_u64")]
    pub seed: u64,
    /// Half-width (m) of each UAV's `start_region`: a box of ±`start_spread` in x and y around
    /// its placed start (cut to the workspace), at `uav_altitude`, any yaw, so that every episode
    /// seed draws other starts on this layout. 0 gives fixed starts (no region). Default 0;
    /// valid range `[0, ∞)`.
    pub start_spread: f64,
    /// Fixed obstacles placed around each target, beyond `num_static_obstacles` (same shapes and
    /// heights), their centres `clutter_distance` m from the target horizontally: the clutter in
    /// which local minima between a target and obstacles arise. Default 0 (the other placements
    /// are then exactly those without this field); valid range `[0, MAX_OBSTACLES]` in total.
    pub target_clutter: usize,
    /// Range `[lo, hi]` (m) of the horizontal distance from a target to the centre of its clutter
    /// obstacles. Default `[4, 9]`; `0 < lo <= hi`.
    pub clutter_distance: [f64; 2],
}

impl Default for GeneratorSpec {
    fn default() -> Self {
        GeneratorSpec {
            num_uavs: 4,
            num_targets: 10,
            num_static_obstacles: 20,
            num_moving_obstacles: 4,
            workspace_size: [100.0, 100.0, 30.0],
            obstacle_half_width: [1.0, 4.0],
            obstacle_height: [3.0, 15.0],
            moving_radius: 1.0,
            moving_speed: 1.0,
            target_radius: 0.5,
            uav_altitude: 10.0,
            precise_fraction: 0.0,
            clearance: 1.0,
            seed: 0,
            start_spread: 0.0,
            target_clutter: 0,
            clutter_distance: [4.0, 9.0],
        }
    }
}

/// An axis-aligned footprint box used only to keep generated objects apart (conservative: the
/// exact no-collision check is the scenario validation run at the end).
#[derive(Clone, Copy)]
struct Reserved {
    min: [f64; 3],
    max: [f64; 3],
}

impl Reserved {
    fn around(center: [f64; 3], half: [f64; 3], clearance: f64) -> Self {
        Reserved {
            min: [0, 1, 2].map(|k| center[k] - half[k] - clearance),
            max: [0, 1, 2].map(|k| center[k] + half[k] + clearance),
        }
    }

    fn overlaps(&self, other: &Reserved) -> bool {
        (0..3).all(|k| self.min[k] <= other.max[k] && other.min[k] <= self.max[k])
    }
}

const ATTEMPTS_PER_OBJECT: usize = 1000;

/// The reserved boxes, hashed on a uniform grid of their footprints (x, y) so that a candidate
/// is tested against its neighbours only: placement costs O(objects), not O(objects²).
struct ReservedGrid {
    cell: f64,
    cells: std::collections::HashMap<(i64, i64), Vec<usize>>,
    boxes: Vec<Reserved>,
}

impl ReservedGrid {
    /// `cell`: the grid pitch, m (about the largest object footprint, so a box spans few cells).
    fn new(cell: f64) -> Self {
        ReservedGrid {
            cell,
            cells: Default::default(),
            boxes: Vec::new(),
        }
    }

    fn cell_range(&self, b: &Reserved) -> impl Iterator<Item = (i64, i64)> {
        let index = |v: f64| (v / self.cell).floor() as i64;
        let (x0, x1, y0, y1) = (
            index(b.min[0]),
            index(b.max[0]),
            index(b.min[1]),
            index(b.max[1]),
        );
        (x0..=x1).flat_map(move |x| (y0..=y1).map(move |y| (x, y)))
    }

    fn overlaps(&self, candidate: &Reserved) -> bool {
        self.cell_range(candidate).any(|key| {
            self.cells
                .get(&key)
                .is_some_and(|list| list.iter().any(|&i| self.boxes[i].overlaps(candidate)))
        })
    }

    fn insert(&mut self, b: Reserved) {
        let index = self.boxes.len();
        let keys: Vec<_> = self.cell_range(&b).collect();
        for key in keys {
            self.cells.entry(key).or_default().push(index);
        }
        self.boxes.push(b);
    }
}

/// Places one object by rejection sampling: `propose` draws a (centre, half-size) until it clears
/// every reserved box, or fails naming `what`.
fn place(
    rng: &mut ChaCha8Rng,
    reserved: &mut ReservedGrid,
    clearance: f64,
    what: &str,
    mut propose: impl FnMut(&mut ChaCha8Rng) -> ([f64; 3], [f64; 3]),
) -> Result<[f64; 3]> {
    for _ in 0..ATTEMPTS_PER_OBJECT {
        let (center, half) = propose(rng);
        let candidate = Reserved::around(center, half, clearance);
        if !reserved.overlaps(&candidate) {
            reserved.insert(Reserved::around(center, half, 0.0));
            return Ok(center);
        }
    }
    Err(Error::param(
        what,
        "could not place every object without collision; use fewer or smaller objects or a larger workspace",
    ))
}

/// Largest workspace edge the generator accepts, m.
pub const MAX_GENERATED_WORKSPACE: f64 = 1e5;

fn check_length(field: &str, value: f64, low_exclusive: f64, high: f64) -> Result<()> {
    if !(value.is_finite() && value > low_exclusive && value <= high) {
        return Err(Error::param(
            field,
            format!("must be finite, > {low_exclusive} and <= {high}, got {value}"),
        ));
    }
    Ok(())
}

fn check_count(field: &str, value: usize, high: usize) -> Result<()> {
    if value > high {
        return Err(Error::param(
            field,
            format!("must be at most {high}, got {value}"),
        ));
    }
    Ok(())
}

/// Checks every field of `spec`; the error names the field at fault.
fn check_spec(spec: &GeneratorSpec) -> Result<()> {
    use super::limits::{MAX_OBSTACLES, MAX_TARGETS, MAX_UAVS};
    let size = spec.workspace_size;
    for (axis, &s) in size.iter().enumerate() {
        check_length(
            &format!("workspace_size[{axis}]"),
            s,
            0.0,
            MAX_GENERATED_WORKSPACE,
        )?;
    }
    if spec.num_uavs == 0 {
        return Err(Error::param("num_uavs", "must be >= 1"));
    }
    check_count("num_uavs", spec.num_uavs, MAX_UAVS)?;
    check_count("num_targets", spec.num_targets, MAX_TARGETS)?;
    check_count(
        "num_static_obstacles",
        spec.num_static_obstacles,
        MAX_OBSTACLES,
    )?;
    let clutter = spec.target_clutter.saturating_mul(spec.num_targets);
    check_count(
        "target_clutter",
        clutter,
        MAX_OBSTACLES - spec.num_static_obstacles,
    )?;
    check_count(
        "num_moving_obstacles",
        spec.num_moving_obstacles,
        MAX_OBSTACLES - spec.num_static_obstacles - clutter,
    )?;
    let horizontal = size[0].min(size[1]);
    for (field, [lo, hi], top) in [
        (
            "obstacle_half_width",
            spec.obstacle_half_width,
            0.5 * horizontal,
        ),
        ("obstacle_height", spec.obstacle_height, size[2]),
    ] {
        check_length(&format!("{field}[0]"), lo, 0.0, top)?;
        check_length(&format!("{field}[1]"), hi, 0.0, top)?;
        if lo > hi {
            return Err(Error::param(
                field,
                format!("must be ordered (lo <= hi), got [{lo}, {hi}]"),
            ));
        }
    }
    let [near, far] = spec.clutter_distance;
    check_length("clutter_distance[0]", near, 0.0, horizontal)?;
    check_length("clutter_distance[1]", far, 0.0, horizontal)?;
    if near > far {
        return Err(Error::param(
            "clutter_distance",
            format!("must be ordered (lo <= hi), got [{near}, {far}]"),
        ));
    }
    if !(spec.uav_altitude > 0.5 && spec.uav_altitude < size[2] - 0.5) {
        return Err(Error::param(
            "uav_altitude",
            format!(
                "must be inside the workspace height (0.5, {}), got {}",
                size[2] - 0.5,
                spec.uav_altitude
            ),
        ));
    }
    if !(0.0..=1.0).contains(&spec.precise_fraction) {
        return Err(Error::param(
            "precise_fraction",
            format!("must be in [0, 1], got {}", spec.precise_fraction),
        ));
    }
    let largest = horizontal.min(size[2]);
    check_length("moving_radius", spec.moving_radius, 0.0, 0.5 * largest)?;
    check_length("target_radius", spec.target_radius, 0.0, 0.5 * largest)?;
    if !(spec.start_spread.is_finite()
        && spec.start_spread >= 0.0
        && spec.start_spread <= horizontal)
    {
        return Err(Error::param(
            "start_spread",
            format!(
                "must be finite and in [0, {horizontal}], got {}",
                spec.start_spread
            ),
        ));
    }
    if !(spec.moving_speed.is_finite() && (0.0..=100.0).contains(&spec.moving_speed)) {
        return Err(Error::param(
            "moving_speed",
            format!("must be finite and in [0, 100], got {}", spec.moving_speed),
        ));
    }
    if !(spec.clearance.is_finite() && spec.clearance >= 0.0 && spec.clearance <= horizontal) {
        return Err(Error::param(
            "clearance",
            format!(
                "must be finite and in [0, {horizontal}], got {}",
                spec.clearance
            ),
        ));
    }
    Ok(())
}

/// A random scenario from `spec`; the same spec (seed included) gives the same scenario, and it
/// always validates (no object starts in collision).
pub fn generate(spec: &GeneratorSpec) -> Result<Scenario> {
    generate_interruptible(spec, &mut || Ok(()))
}

/// [`generate`], calling `interrupt` every few hundred objects: its error (e.g. the caller's
/// Ctrl-C) aborts the generation.
pub fn generate_interruptible(
    spec: &GeneratorSpec,
    interrupt: &mut dyn FnMut() -> Result<()>,
) -> Result<Scenario> {
    check_spec(spec)?;
    let size = spec.workspace_size;
    let [w_lo, w_hi] = spec.obstacle_half_width;
    let [h_lo, h_hi] = spec.obstacle_height;
    let mut placed = 0usize;
    let mut tick = move || -> Result<()> {
        placed += 1;
        if placed % 256 == 0 {
            interrupt()?;
        }
        Ok(())
    };

    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let c = spec.clearance;
    let pitch = 2.0
        * (w_hi
            .max(spec.moving_radius)
            .max(spec.target_radius)
            .max(1.25)
            + c);
    let mut reserved = ReservedGrid::new(pitch);
    let mut scenario = Scenario {
        name: format!("generated_{}", spec.seed),
        description: format!(
            "Procedural: {} UAVs, {} targets, {} fixed + {} moving obstacles, seed {}",
            spec.num_uavs,
            spec.num_targets,
            spec.num_static_obstacles,
            spec.num_moving_obstacles,
            spec.seed
        ),
        workspace: WorkspaceSpec {
            min: [0.0; 3],
            max: size,
        },
        ..Scenario::default()
    };
    // Horizontal coordinate keeping a half-width `half` (plus clearance) inside the workspace.
    let inside = |rng: &mut ChaCha8Rng, axis: usize, half: f64| -> f64 {
        let lo = half + c;
        let hi = size[axis] - half - c;
        if lo >= hi {
            0.5 * size[axis]
        } else {
            rng.random_range(lo..hi)
        }
    };

    // UAVs first, so the start positions get the clearance from everything placed later.
    let uav_radius = UavSpec::default().body_radius;
    for i in 0..spec.num_uavs {
        let half = [uav_radius + 1.0; 3];
        tick()?;
        let position = place(&mut rng, &mut reserved, c, "num_uavs", |rng| {
            let center = [
                inside(rng, 0, half[0]),
                inside(rng, 1, half[1]),
                spec.uav_altitude,
            ];
            (center, half)
        })?;
        let precise = (i as f64 + 0.5) / spec.num_uavs as f64 > 1.0 - spec.precise_fraction;
        let sensor = if precise {
            SensorSpec::RangeLimited {
                lo: 5,
                hi: 25,
                sigma: 0.1,
                outside: Default::default(),
            }
        } else {
            SensorSpec::Gaussian { sigma: 5.0 }
        };
        let margin = uav_radius + 0.5;
        let start_region = (spec.start_spread > 0.0).then(|| {
            // Kept `margin` inside the workspace; an edge too short for that pins the coordinate
            // (the scenario's validation then judges the UAV's fit).
            let around = |k: usize, sign: f64| {
                let (lo, hi) = (margin, size[k] - margin);
                if lo > hi {
                    position[k]
                } else {
                    (position[k] + sign * spec.start_spread).clamp(lo, hi)
                }
            };
            StartRegionSpec {
                min: [around(0, -1.0), around(1, -1.0), position[2]],
                max: [around(0, 1.0), around(1, 1.0), position[2]],
                yaw: [-std::f64::consts::PI, std::f64::consts::PI],
            }
        });
        scenario.uavs.push(UavSpec {
            position,
            yaw: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            start_region,
            sensor,
            ..UavSpec::default()
        });
    }
    // A random fixed obstacle (box or cylinder) standing on the ground, centred at `at(rng, half)`.
    let fixed_obstacle = |rng: &mut ChaCha8Rng,
                          reserved: &mut ReservedGrid,
                          what: &str,
                          at: &dyn Fn(&mut ChaCha8Rng, [f64; 3]) -> [f64; 2]|
     -> Result<ObstacleSpec> {
        let box_shaped = rng.random_bool(0.5);
        let mut shape = ShapeSpec::Ball { radius: 1.0 };
        let position = place(rng, reserved, c, what, |rng| {
            let (hx, hy) = (rng.random_range(w_lo..=w_hi), rng.random_range(w_lo..=w_hi));
            let half_height = 0.5 * rng.random_range(h_lo..=h_hi);
            shape = if box_shaped {
                ShapeSpec::Cuboid {
                    half_extents: [hx, hy, half_height],
                }
            } else {
                ShapeSpec::Cylinder {
                    radius: hx,
                    half_height,
                }
            };
            let half = if box_shaped {
                [hx, hy, half_height]
            } else {
                [hx, hx, half_height]
            };
            let [x, y] = at(rng, half);
            ([x, y, half_height], half)
        })?;
        Ok(ObstacleSpec {
            position,
            shape,
            ..ObstacleSpec::default()
        })
    };
    for _ in 0..spec.num_static_obstacles {
        tick()?;
        let anywhere = |rng: &mut ChaCha8Rng, half: [f64; 3]| {
            [inside(rng, 0, half[0]), inside(rng, 1, half[1])]
        };
        let obstacle = fixed_obstacle(&mut rng, &mut reserved, "num_static_obstacles", &anywhere)?;
        scenario.obstacles.push(obstacle);
    }
    for _ in 0..spec.num_targets {
        let r = spec.target_radius;
        tick()?;
        let position = place(&mut rng, &mut reserved, c, "num_targets", |rng| {
            ([inside(rng, 0, r), inside(rng, 1, r), r], [r; 3])
        })?;
        scenario.targets.push(TargetSpec {
            position,
            shape: ShapeSpec::Ball { radius: r },
            ..TargetSpec::default()
        });
    }
    let [near, far] = spec.clutter_distance;
    for t in 0..spec.num_targets {
        let centre = scenario.targets[t].position;
        for _ in 0..spec.target_clutter {
            tick()?;
            // A point at the drawn distance that keeps the obstacle inside the workspace (a few
            // draws; near a wall the last one is clamped inside).
            let around = |rng: &mut ChaCha8Rng, half: [f64; 3]| {
                let lo = [half[0] + c, half[1] + c];
                let hi = [size[0] - half[0] - c, size[1] - half[1] - c];
                let mut point = [centre[0], centre[1]];
                for _ in 0..64 {
                    let r = rng.random_range(near..=far);
                    let angle = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                    point = [centre[0] + r * angle.cos(), centre[1] + r * angle.sin()];
                    if (0..2).all(|k| point[k] >= lo[k] && point[k] <= hi[k]) {
                        return point;
                    }
                }
                [0, 1].map(|k| point[k].clamp(lo[k], hi[k].max(lo[k])))
            };
            let obstacle = fixed_obstacle(&mut rng, &mut reserved, "target_clutter", &around)?;
            scenario.obstacles.push(obstacle);
        }
    }
    for _ in 0..spec.num_moving_obstacles {
        let r = spec.moving_radius;
        tick()?;
        let position = place(&mut rng, &mut reserved, c, "num_moving_obstacles", |rng| {
            let z = rng.random_range(r + c..(size[2] - r - c).max(r + c + 1e-3));
            ([inside(rng, 0, r), inside(rng, 1, r), z], [r; 3])
        })?;
        let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let v = spec.moving_speed;
        scenario.obstacles.push(ObstacleSpec {
            position,
            shape: ShapeSpec::Ball { radius: r },
            motion: MotionSpec::Bounce {
                velocity: [v * heading.cos(), v * heading.sin(), 0.0],
            },
            ..ObstacleSpec::default()
        });
    }
    scenario.validate()?;
    Ok(scenario)
}

use parry3d_f64::na::Vector3;

use crate::geometry::Separation;
use crate::scenario::target_slot_count;
use crate::world::World;
use crate::Result;

/// Reusable buffers of one observation pass (no allocation per step once warmed up).
#[derive(Debug, Clone, Default)]
pub struct ObservationScratch {
    hits: Vec<usize>,
    ranked: Vec<(f64, usize)>,
    /// ρ of each ranked target, in rank order.
    rho: Vec<f64>,
    obstacles: Vec<(usize, Separation)>,
    targets: Vec<KnownTarget>,
}

/// A target an agent knows of, as it sees it (gathered once per world when every agent knows the
/// same, in `central` mode).
#[derive(Debug, Clone, Copy)]
struct KnownTarget {
    index: usize,
    /// World position, m.
    position: Vector3<f64>,
    /// Normalised entropy, as written.
    entropy: f32,
}

fn clip(value: f64, low: f64, high: f64) -> f32 {
    // `value.clamp(low, high)`, except that NaN (impossible for finite worlds) maps to the low
    // bound rather than leak; written as two selects that compile without branches.
    let below_high = if value > high { high } else { value };
    let clipped = if below_high >= low { below_high } else { low };
    clipped as f32
}

/// The scales of the normalised values, as reciprocals (the hot loops multiply).
struct Normaliser {
    centre: Vector3<f64>,
    /// 1 / the workspace's half-size, 1/m per axis.
    per_half: Vector3<f64>,
    /// 1 / the length relative positions are divided by (`observation.relative_scale`, by
    /// default the workspace's diagonal), 1/m.
    per_diagonal: f64,
    /// 1 / log2 K, 1/bit.
    per_max_entropy: f64,
}

impl Normaliser {
    fn new(world: &World) -> Self {
        let ws = world.workspace();
        let size = ws.size();
        let half = size / 2.0;
        Normaliser {
            centre: ws.min.coords + half,
            per_half: half.map(|h| 1.0 / h),
            per_diagonal: 1.0 / world.scenario().observation.relative_length(size.norm()),
            per_max_entropy: 1.0 / (world.scenario().num_classes as f64).log2(),
        }
    }

    fn position(&self, p: &Vector3<f64>, out: &mut [f32]) {
        for k in 0..3 {
            out[k] = clip((p[k] - self.centre[k]) * self.per_half[k], -1.0, 1.0);
        }
    }
}

/// Writes UAV `uav`'s observation into `out` (length [`agent_layout`](super::agent_layout)'s
/// size), in the layout's order. A disabled UAV sees its last state with `own.alive = 0`.
pub fn write_agent_observation(
    world: &World,
    uav: usize,
    scratch: &mut ObservationScratch,
    out: &mut [f32],
) -> Result<()> {
    world.uav_pose(uav)?;
    let norm = Normaliser::new(world);
    gather_known_targets(world, &norm, uav, &mut scratch.targets)?;
    write_one(world, &norm, uav, scratch, out)
}

/// Writes every UAV's observation into `out` (`num_uavs` rows of
/// [`agent_layout`](super::agent_layout)'s size, UAV-major): the same values as
/// [`write_agent_observation`] for each, with what they share (scales, the known targets)
/// gathered once.
pub fn write_agent_observations(
    world: &World,
    scratch: &mut ObservationScratch,
    out: &mut [f32],
) -> Result<()> {
    let r = world.num_uavs();
    let norm = Normaliser::new(world);
    let own_knowledge = world.has_own_knowledge();
    if !own_knowledge {
        gather_known_targets(world, &norm, 0, &mut scratch.targets)?;
    }
    let size = out.len() / r.max(1);
    for (uav, row) in out.chunks_exact_mut(size).enumerate().take(r) {
        if own_knowledge {
            gather_known_targets(world, &norm, uav, &mut scratch.targets)?;
        }
        write_one(world, &norm, uav, scratch, row)?;
    }
    Ok(())
}

/// The targets UAV `viewer` knows of, with the entropies of its own beliefs.
fn gather_known_targets(
    world: &World,
    norm: &Normaliser,
    viewer: usize,
    targets: &mut Vec<KnownTarget>,
) -> Result<()> {
    targets.clear();
    for t in 0..world.num_targets() {
        if world.uav_knows_target(viewer, t)? {
            targets.push(KnownTarget {
                index: t,
                position: world.target_pose(t)?.translation.vector,
                entropy: clip(
                    world.uav_entropy(viewer, t)? * norm.per_max_entropy,
                    0.0,
                    1.0,
                ),
            });
        }
    }
    Ok(())
}

/// UAV `uav`'s row, `scratch.targets` holding the targets it knows of.
fn write_one(
    world: &World,
    norm: &Normaliser,
    uav: usize,
    scratch: &mut ObservationScratch,
    out: &mut [f32],
) -> Result<()> {
    let scenario = world.scenario();
    let spec = &scenario.uavs[uav];
    // The pose the world holds (refreshed after every sub-step): no trigonometry here.
    let pose = world.uav_pose(uav)?;
    let here = pose.translation.vector;
    let velocity = world.uav_velocity(uav)?;
    let q = world.configuration(uav)?;
    let q_dot = world.configuration_rate(uav)?;
    let max_speed = spec.limits.max_speed;
    let range = spec.detection_range;
    let (per_speed, per_relative_speed) = (1.0 / max_speed, 1.0 / (2.0 * max_speed));
    let per_range = 1.0 / range;
    out.fill(0.0);

    norm.position(&here, &mut out[0..3]);
    for k in 0..3 {
        out[3 + k] = clip(velocity[k] * per_speed, -1.0, 1.0);
    }
    out[6] = q[3].sin() as f32;
    out[7] = q[3].cos() as f32;
    out[8] = clip(q_dot[3] / spec.limits.max_yaw_rate, -1.0, 1.0);
    out[9] = f32::from(u8::from(world.uav_alive(uav)?));
    let mut cursor = 10;

    // Targets: by index when every target has a slot, otherwise the nearest known ones.
    let slots = target_slot_count(scenario);
    let n = world.num_targets();
    let ranked = &mut scratch.ranked;
    ranked.clear();
    if slots < n {
        for (k, target) in scratch.targets.iter().enumerate() {
            ranked.push(((target.position - here).norm(), k));
        }
        let targets = &scratch.targets;
        ranked.sort_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(targets[a.1].index.cmp(&targets[b.1].index))
        });
        ranked.truncate(slots);
    } else {
        ranked.extend((0..scratch.targets.len()).map(|k| (0.0, k)));
    }
    // The ρ first, in a loop of their own: each is a chain of square roots and a division, and
    // independent chains overlap in the processor when nothing else sits between them.
    let target_distance = world.current_target_distances(uav)?;
    let rho = &mut scratch.rho;
    rho.clear();
    for &(_, k) in ranked.iter() {
        rho.push(target_distance(scratch.targets[k].index)?);
    }
    let slots_out = &mut out[cursor..];
    let by_rank = slots < n;
    // One monomorphised writer per layout, chosen once per row.
    let write_targets = if scenario.observation.target_line_of_sight {
        write_target_slots::<true>
    } else {
        write_target_slots::<false>
    };
    let targets = (&ranked[..], &rho[..], &scratch.targets[..]);
    let width = write_targets(world, uav, norm, &here, targets, by_rank, slots_out)?;
    cursor += width * slots;

    // Obstacles: nearest known within the detection range (broad phase, then exact distance),
    // nearest first, ties by scenario index.
    world.current_obstacle_separations(uav, range, &mut scratch.hits, &mut scratch.obstacles)?;
    let obstacles = &mut scratch.obstacles;
    obstacles.sort_by(|a, b| a.1.distance.total_cmp(&b.1.distance).then(a.0.cmp(&b.0)));
    let obstacle_slots = scenario.observation.obstacle_slots;
    for (slot, (_, separation)) in obstacles.iter().take(obstacle_slots).enumerate() {
        let o = &mut out[cursor + 5 * slot..cursor + 5 * (slot + 1)];
        for (value, towards) in o.iter_mut().zip(separation.towards.iter()) {
            *value = clip(towards * per_range, -1.0, 1.0);
        }
        o[3] = clip(separation.distance * per_range, 0.0, 1.0);
        o[4] = 1.0;
    }
    cursor += 5 * obstacle_slots;

    // Other UAVs: nearest live ones.
    ranked.clear();
    for other in 0..world.num_uavs() {
        if other != uav && world.uav_alive(other)? {
            let d = (world.uav_pose(other)?.translation.vector - here).norm();
            ranked.push((d, other));
        }
    }
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let uav_slots = scenario.observation.uav_slots;
    for (slot, &(_, other)) in ranked.iter().take(uav_slots).enumerate() {
        let o = &mut out[cursor + 7 * slot..cursor + 7 * (slot + 1)];
        let rel = world.uav_pose(other)?.translation.vector - here;
        let rel_v = world.uav_velocity(other)? - velocity;
        for k in 0..3 {
            o[k] = clip(rel[k] * norm.per_diagonal, -1.0, 1.0);
            o[3 + k] = clip(rel_v[k] * per_relative_speed, -1.0, 1.0);
        }
        o[6] = 1.0;
    }
    Ok(())
}

/// The target slots of UAV `uav`'s row (`out` from its first target slot): `ranked` holds the
/// indices into `targets` (the targets it knows of) in slot order, `rho` their ρ; slot = rank
/// when `by_rank`, else the target's index. `SIGHT` adds each slot's line of sight before its
/// mask. It is a constant so that the default slots are written at fixed offsets, as fast as
/// before the option existed. Returns the slot width.
fn write_target_slots<const SIGHT: bool>(
    world: &World,
    uav: usize,
    norm: &Normaliser,
    here: &Vector3<f64>,
    (ranked, rho, targets): (&[(f64, usize)], &[f64], &[KnownTarget]),
    by_rank: bool,
    out: &mut [f32],
) -> Result<usize> {
    let width = 8 + usize::from(SIGHT);
    let own_view = world.own_target_view(uav)?;
    let sight = if SIGHT {
        Some(world.target_lines_of_sight(uav)?)
    } else {
        None
    };
    for (rank, (&(_, k), &rho)) in ranked.iter().zip(rho.iter()).enumerate() {
        let target = &targets[k];
        let t = target.index;
        let slot = if by_rank { rank } else { t };
        let o = &mut out[width * slot..width * (slot + 1)];
        let rel = target.position - here;
        for k in 0..3 {
            o[k] = clip(rel[k] * norm.per_diagonal, -1.0, 1.0);
        }
        o[3] = clip(rho * norm.per_diagonal, 0.0, 1.0);
        o[4] = target.entropy;
        let (value, measured) = own_view(t);
        o[5] = clip(value * norm.per_max_entropy, 0.0, 1.0);
        o[6] = f32::from(u8::from(measured));
        if let Some(sight) = &sight {
            o[7] = f32::from(u8::from(sight(t)?));
        }
        o[width - 1] = 1.0;
    }
    Ok(width)
}

/// Writes the global state (layout [`state_layout`](super::state_layout)) into `out`.
pub fn write_state(world: &World, out: &mut [f32]) -> Result<()> {
    let norm = Normaliser::new(world);
    let alive = world.alive();
    let mut cursor = 0;
    for (i, spec) in world.scenario().uavs.iter().enumerate() {
        let state = world.uav_state(i)?;
        let yaw = world.configuration(i)?[3];
        let o = &mut out[cursor..cursor + 9];
        norm.position(&state.position, &mut o[0..3]);
        for k in 0..3 {
            o[3 + k] = clip(state.velocity[k] / spec.limits.max_speed, -1.0, 1.0);
        }
        o[6] = yaw.sin() as f32;
        o[7] = yaw.cos() as f32;
        o[8] = f32::from(u8::from(alive[i]));
        cursor += 9;
    }
    for t in 0..world.num_targets() {
        let o = &mut out[cursor..cursor + 5];
        norm.position(&world.target_pose(t)?.translation.vector, &mut o[0..3]);
        o[3] = clip(world.entropy(t)? * norm.per_max_entropy, 0.0, 1.0);
        o[4] = f32::from(u8::from(world.target_known(t)?));
        cursor += 5;
    }
    for ob in 0..world.num_obstacles() {
        let o = &mut out[cursor..cursor + 4];
        norm.position(&world.obstacle_pose(ob)?.translation.vector, &mut o[0..3]);
        o[3] = f32::from(u8::from(world.obstacle_known(ob)?));
        cursor += 4;
    }
    Ok(())
}

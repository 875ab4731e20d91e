use nalgebra::Vector3;
use parry3d_f64::na::Point3;

use super::params::BaselineParams;
use super::target_fields::TargetFields;
use crate::interrupt::Poll;
use crate::policies::commands::velocity_tracking_action;
use crate::world::World;
use crate::Result;

/// Time constant (s) with which a UAV in a measuring cell is pulled to the cell's centre.
const HOVER_TIME_CONSTANT: f64 = 1.0;

/// Flies each UAV of a world along the shortest grid path to the measuring cells of its goal
/// target and hovers there, for the grid-planning baselines: it steers at the farthest cell of
/// the path within `lookahead` that it can reach in a straight line through free cells, slows so
/// that it could stop at that point, and is pushed away from other UAVs and known moving
/// obstacles within `avoid_distance`. A UAV that hovers in a target's measuring cells for
/// `hold_timeout` without the target's value changing gives the target up for the episode.
#[derive(Debug, Clone)]
pub struct GridPilot {
    pub(in crate::policies) params: BaselineParams,
    pub(in crate::policies) fields: TargetFields,
    /// Per UAV: the goal being held, since when (s hovering) and its value then.
    holding: Vec<Option<(usize, f64, f64)>>,
    /// `[uav * num_targets + target]`: given up for the episode.
    given_up: Vec<bool>,
    num_targets: usize,
    moves: Vec<(usize, f64)>,
}

/// What a [`GridPilot`] has learnt during an episode (its holds and the targets given up),
/// kept by a team to put back when a decision is interrupted (and in a look-ahead's snapshot).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PilotProgress {
    holding: Vec<Option<(usize, f64, f64)>>,
    given_up: Vec<bool>,
}

impl PilotProgress {
    /// Whether this progress fits a world of `num_uavs` UAVs and `num_targets` targets (a
    /// restored snapshot's check): [`Error::Snapshot`](crate::Error::Snapshot) otherwise.
    pub(crate) fn check_fits(&self, num_uavs: usize, num_targets: usize) -> crate::Result<()> {
        let fits = self.holding.len() == num_uavs
            && self.given_up.len() == num_uavs * num_targets
            && self.holding.iter().flatten().all(|&(t, since, value)| {
                t < num_targets && since.is_finite() && value.is_finite()
            });
        if !fits {
            return Err(crate::Error::Snapshot(
                "the grid pilot's holds do not fit the world".into(),
            ));
        }
        Ok(())
    }
}

impl GridPilot {
    /// A pilot for `world`'s UAVs, every UAV free (holding no target), flying over `fields`.
    pub fn new(world: &World, params: &BaselineParams, fields: TargetFields) -> GridPilot {
        GridPilot {
            params: params.clone(),
            fields,
            holding: vec![None; world.num_uavs()],
            given_up: vec![false; world.num_uavs() * world.num_targets()],
            num_targets: world.num_targets(),
            moves: Vec::with_capacity(26),
        }
    }

    /// What the pilot has learnt this episode.
    pub fn progress(&self) -> PilotProgress {
        PilotProgress {
            holding: self.holding.clone(),
            given_up: self.given_up.clone(),
        }
    }

    /// Puts `progress` back (`None`: as new, nothing learnt).
    pub fn set_progress(&mut self, progress: Option<PilotProgress>) {
        match progress {
            Some(p) => (self.holding, self.given_up) = (p.holding, p.given_up),
            None => {
                self.holding.iter_mut().for_each(|h| *h = None);
                self.given_up.iter_mut().for_each(|g| *g = false);
            }
        }
    }

    /// Whether UAV `uav` has given target `target` up.
    pub fn given_up(&self, uav: usize, target: usize) -> bool {
        self.given_up[uav * self.num_targets + target]
    }

    /// The path length (m) from UAV `uav` to its measuring cells of `target`.
    pub fn length_to(
        &mut self,
        world: &World,
        uav: usize,
        target: usize,
        poll: &mut Poll,
    ) -> Result<f64> {
        let p = Point3::from(world.uav_pose(uav)?.translation.vector);
        self.fields.length_from(world, uav, target, &p, poll)
    }

    /// Every live UAV's action towards `goals[uav]` (a braking action without a goal) into
    /// `actions`; zeros for disabled UAVs. Returns whether a UAV gave its goal up (re-plan).
    /// The goals' fields are computed first (`poll` counting the work), so an interrupted
    /// call has changed no hold.
    pub fn fly(
        &mut self,
        world: &World,
        goals: &[Option<usize>],
        actions: &mut [[f64; 4]],
        poll: &mut Poll,
    ) -> Result<bool> {
        let alive = world.alive();
        for uav in (0..world.num_uavs()).filter(|&u| alive[u]) {
            if let Some(target) = goals[uav] {
                self.fields.goal(world, uav, target, poll)?;
            }
        }
        let mut gave_up = false;
        for uav in 0..world.num_uavs() {
            actions[uav] = [0.0; 4];
            if !alive[uav] {
                continue;
            }
            let desired = match goals[uav] {
                Some(target) => {
                    let (velocity, hovering) = self.steer(world, uav, target)?;
                    gave_up |= self.track_hold(world, uav, target, hovering)?;
                    velocity
                }
                None => {
                    self.holding[uav] = None;
                    Vector3::zeros()
                }
            };
            let desired = desired + self.avoidance(world, uav)?;
            let max_speed = world.scenario().uavs[uav].limits.max_speed;
            let desired = if desired.norm() > max_speed {
                desired * (max_speed / desired.norm())
            } else {
                desired
            };
            actions[uav] = velocity_tracking_action(world, uav, &desired)?;
        }
        Ok(gave_up)
    }

    /// The velocity along the path to `target`'s measuring cells, and whether the UAV is in one.
    fn steer(&mut self, world: &World, uav: usize, target: usize) -> Result<(Vector3<f64>, bool)> {
        let spec = &world.scenario().uavs[uav];
        let p = Point3::from(world.uav_pose(uav)?.translation.vector);
        let fields = &self.fields;
        let grid = fields.grid();
        let goal = fields
            .cached_goal(fields.group(uav), target)
            .expect("fly computes the goals first");
        let Some(cell) = grid.cell_of(&p) else {
            return Ok((Vector3::zeros(), false));
        };
        if grid.is_free(cell) && goal.field.at(cell) == 0.0 {
            let to_centre = grid.center(cell) - p;
            return Ok((to_centre / HOVER_TIME_CONSTANT, true));
        }
        // Walk the shortest path up to `lookahead`, keeping the farthest cell in line of sight.
        let mut aim = None;
        let (mut at, mut walked) = (cell, 0.0);
        while walked < self.params.lookahead {
            let Some(next) = goal.field.next_cell(grid, at, &mut self.moves) else {
                break;
            };
            walked += (grid.center(next) - grid.center(at)).norm();
            at = next;
            let c = grid.center(at);
            if aim.is_none() || grid.segment_free(&p, &c) {
                aim = Some(at);
            }
        }
        let Some(aim) = aim else {
            return Ok((Vector3::zeros(), false));
        };
        let offset = grid.center(aim) - p;
        let distance = offset.norm();
        if distance <= 0.0 {
            return Ok((Vector3::zeros(), false));
        }
        // Slow enough to stop (at half the acceleration bound) before the aim point's remaining
        // path ends, so corners are taken without leaving the free cells.
        let remaining = distance + goal.field.at(aim);
        let speed = spec
            .limits
            .max_speed
            .min((spec.limits.max_accel * remaining).sqrt())
            .min((spec.limits.max_accel * distance).sqrt().max(0.5));
        Ok((offset * (speed / distance), false))
    }

    /// Counts the time hovering over `target`; gives it up after `hold_timeout` at one value.
    fn track_hold(
        &mut self,
        world: &World,
        uav: usize,
        target: usize,
        hovering: bool,
    ) -> Result<bool> {
        let value = world.information_value(uav, target)?;
        let dt = world.scenario().decision_period;
        let held = match self.holding[uav] {
            Some((t, time, v)) if t == target && v == value && hovering => time + dt,
            _ if hovering => dt,
            _ => {
                self.holding[uav] = None;
                return Ok(false);
            }
        };
        self.holding[uav] = Some((target, held, value));
        if held >= self.params.hold_timeout {
            self.given_up[uav * self.num_targets + target] = true;
            self.holding[uav] = None;
            return Ok(true);
        }
        Ok(false)
    }

    /// The push (m/s) away from the other live UAVs and known moving obstacles within
    /// `avoid_distance`: up to the UAV's max speed, growing linearly as the gap closes.
    fn avoidance(&self, world: &World, uav: usize) -> Result<Vector3<f64>> {
        let reach = self.params.avoid_distance;
        if reach <= 0.0 {
            return Ok(Vector3::zeros());
        }
        let q = world.configuration(uav)?;
        let max_speed = world.scenario().uavs[uav].limits.max_speed;
        let alive = world.alive();
        let mut push = Vector3::zeros();
        let mut add = |distance: f64, gradient: [f64; 4]| {
            if distance.is_finite() && distance < reach {
                let away = Vector3::new(gradient[0], gradient[1], gradient[2]);
                push += away * (max_speed * (1.0 - distance / reach));
            }
        };
        for other in (0..world.num_uavs()).filter(|&k| k != uav && alive[k]) {
            let d = world.uav_distance(uav, other, &q, reach)?;
            add(d.distance, d.gradient);
        }
        for o in 0..world.num_obstacles() {
            if world.obstacle_moving(o)? && world.uav_knows_obstacle(uav, o)? {
                let d = world.obstacle_distance(uav, o, &q, reach)?;
                add(d.distance, d.gradient);
            }
        }
        Ok(push)
    }
}

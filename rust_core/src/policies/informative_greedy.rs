use super::grid::{BaselineParams, GridPilot, OccupancyGrid, TargetFields};
use super::team_policy::{check_team, TeamPolicy};
use crate::world::World;
use crate::Result;

/// What the UAVs knew when they last chose goals; a change means choosing again.
#[derive(Debug, Clone, PartialEq)]
struct Knowledge {
    measurements: u64,
    alive: Vec<bool>,
    /// Targets known, summed over the UAVs' own knowledge.
    known_targets: usize,
}

fn knowledge(world: &World) -> Result<Knowledge> {
    let mut known_targets = 0;
    for uav in 0..world.num_uavs() {
        for t in 0..world.num_targets() {
            known_targets += usize::from(world.uav_knows_target(uav, t)?);
        }
    }
    Ok(Knowledge {
        measurements: world.measurements(),
        alive: world.alive(),
        known_targets,
    })
}

/// The obstacle-aware informative greedy baseline: every live UAV, in index order, takes the
/// known target with the highest information value per path length, `V / (L + length_offset)`,
/// among those no earlier UAV in contact with it has taken (any target when all are taken;
/// every UAV is in contact in `central` mode, see [`World::in_contact`]), `L` the shortest path
/// through the fixed obstacles known to the team (one shared [`OccupancyGrid`]) to where its FOV
/// sees the target; values and targets are the UAV's own knowledge; it flies there with a [`GridPilot`] and hovers until the reading. Goals are chosen
/// again whenever a reading arrives (beliefs change), an object is discovered (newly known
/// obstacles enter the grid), a UAV is lost or a UAV gives its goal up. Deterministic.
#[derive(Debug, Clone)]
pub struct InformativeGreedyTeam {
    params: BaselineParams,
    num_uavs: usize,
    pilot: Option<GridPilot>,
    goals: Vec<Option<usize>>,
    planned_with: Option<Knowledge>,
}

impl InformativeGreedyTeam {
    /// The team for `num_uavs` UAVs; refuses `params` out of their documented ranges.
    pub fn new(num_uavs: usize, params: BaselineParams) -> Result<Self> {
        crate::scenario::check_team_size("num_uavs", num_uavs)?;
        params.validate()?;
        Ok(InformativeGreedyTeam {
            params,
            num_uavs,
            pilot: None,
            goals: vec![None; num_uavs],
            planned_with: None,
        })
    }

    /// Each UAV's goal target.
    pub fn goals(&self) -> &[Option<usize>] {
        &self.goals
    }

    fn choose_goals(&mut self, world: &World) -> Result<()> {
        let pilot = self.pilot.as_mut().expect("built before choosing");
        let alive = world.alive();
        for (uav, &flying) in alive.iter().enumerate() {
            self.goals[uav] = None;
            if !flying {
                continue;
            }
            // Goals are exclusive among UAVs in contact (all of them in `central` mode).
            let mut taken = vec![false; world.num_targets()];
            for earlier in (0..uav).filter(|&k| world.in_contact(uav, k)) {
                if let Some(t) = self.goals[earlier] {
                    taken[t] = true;
                }
            }
            let mut best: Option<(bool, f64, usize)> = None;
            for (t, &already_taken) in taken.iter().enumerate() {
                let value = world.information_value(uav, t)?;
                if value <= 0.0 || pilot.given_up(uav, t) {
                    continue;
                }
                let length = pilot.length_to(world, uav, t)?;
                if !length.is_finite() {
                    continue;
                }
                let score = value / (length + self.params.length_offset);
                // Untaken targets first, then the best score (the lower index among equals).
                let key = (!already_taken, score, t);
                if best.is_none_or(|(free, s, _)| (key.0, key.1) > (free, s)) {
                    best = Some(key);
                }
            }
            if let Some((_, _, t)) = best {
                self.goals[uav] = Some(t);
            }
        }
        Ok(())
    }
}

impl TeamPolicy for InformativeGreedyTeam {
    fn reset(&mut self, _seed: u64) {
        self.pilot = None;
        self.goals.iter_mut().for_each(|g| *g = None);
        self.planned_with = None;
    }

    fn act(&mut self, world: &World, actions: &mut [[f64; 4]]) -> Result<()> {
        check_team(world, self.num_uavs, actions)?;
        let mut discovered = false;
        match self.pilot.as_mut() {
            None => {
                let grid = OccupancyGrid::new(world, &self.params, |o| {
                    world.obstacle_known(o).unwrap_or(false)
                })?;
                let fields = TargetFields::new(world, grid);
                self.pilot = Some(GridPilot::new(world, &self.params, fields));
            }
            Some(pilot) => discovered = pilot.fields.add_known_obstacles(world)?,
        }
        let now = knowledge(world)?;
        let stale = self.goals.iter().enumerate().any(|(uav, g)| {
            g.is_some_and(|t| world.information_value(uav, t).unwrap_or(0.0) <= 0.0)
        });
        if discovered || stale || self.planned_with.as_ref() != Some(&now) {
            self.choose_goals(world)?;
            self.planned_with = Some(now);
        }
        let pilot = self.pilot.as_mut().expect("built above");
        // A UAV that gave its goal up hovers this step and takes another from the next.
        if pilot.fly(world, &self.goals, actions)? {
            self.choose_goals(world)?;
        }
        Ok(())
    }
}

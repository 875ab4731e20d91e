use super::grid::{BaselineParams, GridPilot, OccupancyGrid, PilotProgress, TargetFields};
use super::team_policy::{check_team, TeamPolicy};
use crate::interrupt::Poll;
use crate::world::World;
use crate::Result;

/// What the UAVs knew when they last chose goals; a change means choosing again.
#[derive(Debug, Clone, PartialEq)]
struct Knowledge {
    measurements: u64,
    alive: Vec<bool>,
    /// Targets known, summed over the UAVs' own knowledge.
    known_targets: usize,
    /// Fixed obstacles in the grid.
    obstacles: usize,
}

fn knowledge(world: &World, obstacles: usize) -> Result<Knowledge> {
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
        obstacles,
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

    /// Chooses every UAV's goal (see the type's doc); interrupted (`poll`), the goals are as
    /// they were.
    fn choose_goals(&mut self, world: &World, poll: &mut Poll) -> Result<()> {
        let pilot = self.pilot.as_mut().expect("built before choosing");
        let alive = world.alive();
        let mut goals: Vec<Option<usize>> = vec![None; self.num_uavs];
        for (uav, &flying) in alive.iter().enumerate() {
            if !flying {
                continue;
            }
            // Goals are exclusive among UAVs in contact (all of them in `central` mode).
            let mut taken = vec![false; world.num_targets()];
            for earlier in (0..uav).filter(|&k| world.in_contact(uav, k)) {
                if let Some(t) = goals[earlier] {
                    taken[t] = true;
                }
            }
            let mut best: Option<(bool, f64, usize)> = None;
            for (t, &already_taken) in taken.iter().enumerate() {
                let value = world.information_value(uav, t)?;
                if value <= 0.0 || pilot.given_up(uav, t) {
                    continue;
                }
                let length = pilot.length_to(world, uav, t, poll)?;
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
                goals[uav] = Some(t);
            }
        }
        self.goals = goals;
        Ok(())
    }
}

/// An [`InformativeGreedyTeam`]'s [`TeamPolicy::Progress`].
#[derive(Debug, Clone, PartialEq)]
pub struct GreedyProgress {
    goals: Vec<Option<usize>>,
    planned_with: Option<Knowledge>,
    pilot: Option<PilotProgress>,
}

impl TeamPolicy for InformativeGreedyTeam {
    type Progress = GreedyProgress;

    fn reset(&mut self, _seed: u64) {
        self.pilot = None;
        self.goals.iter_mut().for_each(|g| *g = None);
        self.planned_with = None;
    }

    fn decide(&mut self, world: &World, actions: &mut [[f64; 4]], poll: &mut Poll) -> Result<()> {
        check_team(world, self.num_uavs, actions)?;
        let pilot = match self.pilot.as_mut() {
            None => {
                let known = |o| world.obstacle_known(o).unwrap_or(false);
                let grid = OccupancyGrid::new(world, &self.params, known, poll)?;
                let fields = TargetFields::new(world, grid);
                self.pilot
                    .insert(GridPilot::new(world, &self.params, fields))
            }
            Some(pilot) => {
                // A newly added obstacle changes the knowledge below: goals are chosen again.
                pilot.fields.add_known_obstacles(world, poll)?;
                pilot
            }
        };
        let now = knowledge(world, pilot.fields.grid().num_included())?;
        let stale = self.goals.iter().enumerate().any(|(uav, g)| {
            g.is_some_and(|t| world.information_value(uav, t).unwrap_or(0.0) <= 0.0)
        });
        if stale || self.planned_with.as_ref() != Some(&now) {
            self.choose_goals(world, poll)?;
            self.planned_with = Some(now);
        }
        let pilot = self.pilot.as_mut().expect("built above");
        // A UAV that gave its goal up hovers this step and takes another from the next.
        if pilot.fly(world, &self.goals, actions, poll)? {
            self.choose_goals(world, poll)?;
        }
        Ok(())
    }

    fn progress(&self) -> GreedyProgress {
        GreedyProgress {
            goals: self.goals.clone(),
            planned_with: self.planned_with.clone(),
            pilot: self.pilot.as_ref().map(GridPilot::progress),
        }
    }

    fn set_progress(&mut self, progress: GreedyProgress) {
        // The grid and the fields computed stay (caches of the fixed obstacles).
        (self.goals, self.planned_with) = (progress.goals, progress.planned_with);
        if let Some(pilot) = self.pilot.as_mut() {
            pilot.set_progress(progress.pilot);
        }
    }
}

use super::grid::{BaselineParams, GridPilot, OccupancyGrid, PilotProgress, TargetFields};
use super::team_policy::{check_team, TeamPolicy};
use crate::interrupt::Poll;
use crate::world::World;
use crate::Result;

/// What the UAVs knew when they last chose goals; a change means choosing again.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// A restored pilot's progress, put into the pilot when it is built (a snapshot keeps no
    /// grid: it is rebuilt from the obstacles known then, the same cells).
    pending_pilot: Option<PilotProgress>,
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
            pending_pilot: None,
        })
    }

    /// Each UAV's goal target.
    pub fn goals(&self) -> &[Option<usize>] {
        &self.goals
    }

    /// Chooses every UAV's goal (see the type's doc); interrupted (`poll`), the goals are as
    /// they were.
    pub(crate) fn choose_goals(&mut self, world: &World, poll: &mut Poll) -> Result<()> {
        let alive = world.alive();
        let mut goals: Vec<Option<usize>> = vec![None; self.num_uavs];
        for uav in (0..self.num_uavs).filter(|&u| alive[u]) {
            goals[uav] = self
                .ranked_goals(world, uav, &goals, 1, poll)?
                .first()
                .copied();
        }
        self.goals = goals;
        Ok(())
    }

    /// UAV `uav`'s `k` best goal targets, best first, in the order the greedy ranks them: targets
    /// no earlier UAV in contact with it has taken in `goals` (only `goals[..uav]` is read)
    /// first, then the higher `V / (L + length_offset)`, then the lower index. The first is the
    /// greedy's own choice; empty when no target is worth flying to. Needs the pilot
    /// ([`prepare`](Self::prepare) first).
    pub(crate) fn ranked_goals(
        &mut self,
        world: &World,
        uav: usize,
        goals: &[Option<usize>],
        k: usize,
        poll: &mut Poll,
    ) -> Result<Vec<usize>> {
        let pilot = self.pilot.as_mut().expect("built before choosing");
        // Goals are exclusive among UAVs in contact (all of them in `central` mode).
        let mut taken = vec![false; world.num_targets()];
        for earlier in (0..uav).filter(|&e| world.in_contact(uav, e)) {
            if let Some(t) = goals[earlier] {
                taken[t] = true;
            }
        }
        // Kept sorted best first; a new key goes after the keys it does not beat (so equal keys
        // stay in index order, and with k = 1 the best is replaced only by a strictly better one).
        let mut best: Vec<(bool, f64, usize)> = Vec::with_capacity(k + 1);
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
            let at = best
                .iter()
                .position(|&(free, s, _)| (key.0, key.1) > (free, s))
                .unwrap_or(best.len());
            if at < k {
                best.insert(at, key);
                best.truncate(k);
            }
        }
        Ok(best.into_iter().map(|(_, _, t)| t).collect())
    }

    /// Builds the grid and pilot at the first decision and adds newly known obstacles to the
    /// grid; returns what the team knows now (`poll` counting the work).
    fn prepare(&mut self, world: &World, poll: &mut Poll) -> Result<Knowledge> {
        let pilot = match self.pilot.as_mut() {
            None => {
                let known = |o| world.obstacle_known(o).unwrap_or(false);
                let grid = OccupancyGrid::new(world, &self.params, known, poll)?;
                let fields = TargetFields::new(world, grid);
                let mut pilot = GridPilot::new(world, &self.params, fields);
                if let Some(restored) = self.pending_pilot.take() {
                    self.check_restored(world, &restored)?;
                    pilot.set_progress(Some(restored));
                }
                self.pilot.insert(pilot)
            }
            Some(pilot) => {
                // A newly added obstacle changes the knowledge below: goals are chosen again.
                pilot.fields.add_known_obstacles(world, poll)?;
                pilot
            }
        };
        knowledge(world, pilot.fields.grid().num_included())
    }

    /// A restored progress's check against the world it now plays (nothing panics later on a
    /// forged snapshot): [`Error::Snapshot`](crate::Error::Snapshot) when it does not fit.
    fn check_restored(&self, world: &World, pilot: &PilotProgress) -> Result<()> {
        let n = world.num_targets();
        pilot.check_fits(self.num_uavs, n)?;
        if self.goals.len() != self.num_uavs || self.goals.iter().flatten().any(|&t| t >= n) {
            return Err(crate::Error::Snapshot(
                "the restored goals do not fit the world".into(),
            ));
        }
        Ok(())
    }

    /// Whether goals are to be chosen again: what the team knows changed since they were
    /// chosen (`now`), or some goal is worth nothing any more.
    fn needs_goals(&self, world: &World, now: &Knowledge) -> bool {
        let stale = self.goals.iter().enumerate().any(|(uav, g)| {
            g.is_some_and(|t| world.information_value(uav, t).unwrap_or(0.0) <= 0.0)
        });
        stale || self.planned_with.as_ref() != Some(now)
    }

    /// Flies every UAV to its goal (actions into `actions`); returns whether a UAV gave its
    /// goal up (goals are to be chosen again, for the next step).
    fn fly(&mut self, world: &World, actions: &mut [[f64; 4]], poll: &mut Poll) -> Result<bool> {
        let pilot = self.pilot.as_mut().expect("built before flying");
        pilot.fly(world, &self.goals, actions, poll)
    }

    /// One decision in which `choose` sets the goals whenever the greedy would choose its own
    /// (see the type's doc): the informative greedy's decision with `choose` =
    /// [`choose_goals`](Self::choose_goals), a planner over it with its own rule. `choose` is
    /// given this team with its grid up to date and must leave [`goals`](Self::goals) set.
    pub(crate) fn decide_choosing(
        &mut self,
        world: &World,
        actions: &mut [[f64; 4]],
        poll: &mut Poll,
        choose: &mut dyn FnMut(&mut Self, &World, &mut Poll) -> Result<()>,
    ) -> Result<()> {
        check_team(world, self.num_uavs, actions)?;
        let now = self.prepare(world, poll)?;
        if self.needs_goals(world, &now) {
            choose(self, world, poll)?;
            self.planned_with = Some(now);
        }
        // A UAV that gave its goal up hovers this step and takes another from the next.
        if self.fly(world, actions, poll)? {
            choose(self, world, poll)?;
        }
        Ok(())
    }

    /// Sets the goals as chosen for what the team knows in `world` now (no choice is made
    /// until that changes): a rollout's start from goals a planner fixed. Needs the pilot.
    pub(crate) fn commit_goals(&mut self, world: &World, goals: Vec<Option<usize>>) -> Result<()> {
        let included = self
            .pilot
            .as_ref()
            .expect("built before committing")
            .fields
            .grid()
            .num_included();
        self.planned_with = Some(knowledge(world, included)?);
        self.goals = goals;
        Ok(())
    }

    /// Sets the goals (a planner's choice at a re-plan event).
    pub(crate) fn set_goals(&mut self, goals: Vec<Option<usize>>) {
        self.goals = goals;
    }

    /// The number of UAVs planned for.
    pub(crate) fn num_uavs(&self) -> usize {
        self.num_uavs
    }

    /// The parameters.
    pub(crate) fn params(&self) -> &BaselineParams {
        &self.params
    }

    /// The path length (m) from UAV `uav` to its measuring cells of `target` (`INFINITY` where
    /// none is reachable). Needs the pilot.
    pub(crate) fn path_length(
        &mut self,
        world: &World,
        uav: usize,
        target: usize,
        poll: &mut Poll,
    ) -> Result<f64> {
        let pilot = self.pilot.as_mut().expect("built before choosing");
        pilot.length_to(world, uav, target, poll)
    }
}

/// An [`InformativeGreedyTeam`]'s [`TeamPolicy::Progress`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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
        self.pending_pilot = None;
    }

    fn decide(&mut self, world: &World, actions: &mut [[f64; 4]], poll: &mut Poll) -> Result<()> {
        self.decide_choosing(world, actions, poll, &mut |team, world, poll| {
            team.choose_goals(world, poll)
        })
    }

    fn progress(&self) -> GreedyProgress {
        GreedyProgress {
            goals: self.goals.clone(),
            planned_with: self.planned_with.clone(),
            pilot: match &self.pilot {
                Some(pilot) => Some(pilot.progress()),
                None => self.pending_pilot.clone(),
            },
        }
    }

    fn set_progress(&mut self, progress: GreedyProgress) {
        // The grid and the fields computed stay (caches of the fixed obstacles).
        (self.goals, self.planned_with) = (progress.goals, progress.planned_with);
        match self.pilot.as_mut() {
            Some(pilot) => pilot.set_progress(progress.pilot),
            None => self.pending_pilot = progress.pilot,
        }
    }
}

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::grid::{
    BaselineParams, GridPilot, OccupancyGrid, PilotProgress, RouteProblem, TargetFields,
};
use super::team_policy::{check_team, TeamPolicy};
use crate::info::SensorModel;
use crate::interrupt::Poll;
use crate::world::World;
use crate::Result;

/// Stream of the privileged routing's route sampler, apart from the world's and the APF's streams.
const ROUTING_STREAM: u64 = 0x4f52_4143_4c45_5254; // "ORACLERT": the seed stream of the routes, kept so that routes stay the same

/// Privileged joint routing (`privileged_routing` on the leaderboard and in Python) —
/// **not a fair competitor, and not an upper bound** (its routes are heuristic): it knows every target and every fixed
/// obstacle from the start (discovered or not) and plans the whole team's visiting order. Each
/// time a reading arrives or a UAV is lost or gives a target up, it solves a [`RouteProblem`]
/// from the UAVs' current positions (value of each (UAV, target) from the current beliefs — the
/// prior's for targets not yet discovered; path lengths through all fixed obstacles) with
/// `restarts` orderings, and every UAV flies to the first target of its route with a
/// [`GridPilot`]. Deterministic per seed (the orderings are drawn from ChaCha8 seeded by it).
#[derive(Debug, Clone)]
pub struct PrivilegedRoutingTeam {
    params: BaselineParams,
    num_uavs: usize,
    seed: u64,
    rng: ChaCha8Rng,
    pilot: Option<GridPilot>,
    sensors: Vec<SensorModel>,
    routes: Vec<Vec<usize>>,
    planned_with: Option<(u64, Vec<bool>)>,
}

impl PrivilegedRoutingTeam {
    /// Privileged routing for `num_uavs` UAVs, route sampling seeded by `seed`; refuses `params` out of
    /// their documented ranges.
    pub fn new(num_uavs: usize, seed: u64, params: BaselineParams) -> Result<Self> {
        crate::scenario::check_team_size("num_uavs", num_uavs)?;
        params.validate()?;
        let mut team = PrivilegedRoutingTeam {
            params,
            num_uavs,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            pilot: None,
            sensors: Vec::new(),
            routes: vec![Vec::new(); num_uavs],
            planned_with: None,
        };
        team.reset(seed);
        Ok(team)
    }

    /// Each UAV's planned visiting order (target indices).
    pub fn routes(&self) -> &[Vec<usize>] {
        &self.routes
    }

    /// What UAV `uav` gains by measuring `target` now (bits), discovered or not.
    fn value(&self, world: &World, uav: usize, target: usize) -> Result<f64> {
        if world.target_known(target)? {
            world.union_information_value(uav, target)
        } else {
            world.belief(target)?.information_value(&self.sensors[uav])
        }
    }

    /// Solves the routing problem from now (`poll` counting the work).
    fn plan(&mut self, world: &World, poll: &mut Poll) -> Result<()> {
        let alive = world.alive();
        let (r, n) = (world.num_uavs(), world.num_targets());
        let mut problem = RouteProblem {
            value: vec![vec![0.0; n]; r],
            start: vec![vec![f64::INFINITY; n]; r],
            between: vec![vec![vec![f64::INFINITY; n]; n]; r],
            horizon: self.params.horizon,
        };
        for uav in (0..r).filter(|&u| alive[u]) {
            for t in 0..n {
                problem.value[uav][t] = self.value(world, uav, t)?;
            }
        }
        let pilot = self.pilot.as_mut().expect("built before planning");
        for uav in (0..r).filter(|&u| alive[u]) {
            for t in 0..n {
                if pilot.given_up(uav, t) {
                    problem.value[uav][t] = 0.0;
                }
                if problem.value[uav][t] > 0.0 {
                    problem.start[uav][t] = pilot.length_to(world, uav, t, poll)?;
                }
            }
            for a in 0..n {
                let Some(from) = pilot.fields.goal(world, uav, a, poll)?.representative else {
                    continue;
                };
                let from = pilot.fields.grid().center(from);
                for b in (0..n).filter(|&b| b != a && problem.value[uav][b] > 0.0) {
                    problem.between[uav][a][b] =
                        pilot.fields.length_from(world, uav, b, &from, poll)?;
                }
            }
        }
        self.routes = problem.solve(self.params.restarts, &mut self.rng, poll)?;
        Ok(())
    }
}

/// An [`PrivilegedRoutingTeam`]'s [`TeamPolicy::Progress`].
#[derive(Debug, Clone, PartialEq)]
pub struct PrivilegedRoutingProgress {
    routes: Vec<Vec<usize>>,
    rng: ChaCha8Rng,
    planned_with: Option<(u64, Vec<bool>)>,
    pilot: Option<PilotProgress>,
}

impl TeamPolicy for PrivilegedRoutingTeam {
    type Progress = PrivilegedRoutingProgress;

    fn reset(&mut self, seed: u64) {
        self.seed = seed;
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.rng.set_stream(ROUTING_STREAM);
        self.pilot = None;
        self.routes.iter_mut().for_each(Vec::clear);
        self.planned_with = None;
    }

    fn decide(&mut self, world: &World, actions: &mut [[f64; 4]], poll: &mut Poll) -> Result<()> {
        check_team(world, self.num_uavs, actions)?;
        if self.pilot.is_none() {
            let k = world.scenario().num_classes;
            self.sensors = world
                .scenario()
                .uavs
                .iter()
                .map(|u| u.sensor.model(k))
                .collect::<Result<_>>()?;
            let grid = OccupancyGrid::new(world, &self.params, |_| true, poll)?;
            let fields = TargetFields::new(world, grid);
            self.pilot = Some(GridPilot::new(world, &self.params, fields));
        }
        let now = (world.measurements(), world.alive());
        let finished = (0..self.num_uavs).any(|u| {
            self.routes[u]
                .first()
                .is_some_and(|&t| self.value(world, u, t).unwrap_or(0.0) <= 0.0)
        });
        if finished || self.planned_with.as_ref() != Some(&now) {
            self.plan(world, poll)?;
            self.planned_with = Some(now);
        }
        let goals: Vec<Option<usize>> = self.routes.iter().map(|r| r.first().copied()).collect();
        let pilot = self.pilot.as_mut().expect("built above");
        if pilot.fly(world, &goals, actions, poll)? {
            self.plan(world, poll)?;
        }
        Ok(())
    }

    fn progress(&self) -> PrivilegedRoutingProgress {
        PrivilegedRoutingProgress {
            routes: self.routes.clone(),
            rng: self.rng.clone(),
            planned_with: self.planned_with.clone(),
            pilot: self.pilot.as_ref().map(GridPilot::progress),
        }
    }

    fn set_progress(&mut self, progress: PrivilegedRoutingProgress) {
        // The grid and the fields computed stay (caches of the fixed obstacles).
        (self.routes, self.rng) = (progress.routes, progress.rng);
        self.planned_with = progress.planned_with;
        if let Some(pilot) = self.pilot.as_mut() {
            pilot.set_progress(progress.pilot);
        }
    }
}

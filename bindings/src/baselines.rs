//! `uav_info_env._core.GridBaselineTeam` and `BatchTeams`: the grid-planning reference baselines
//! of `rust_core::policies` (the informative greedy and privileged joint routing) for one world,
//! and every team policy (those and the APF) for every world of a `BatchWorld` in one call (GIL
//! released).
use numpy::{IntoPyArray, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rust_core::batch::{apf_seed, BatchTeams};
use rust_core::interrupt::Poll;
use rust_core::policies::goal_features::GOAL_FEATURES;
use rust_core::policies::{
    ApfTeam, BaselineParams, GreedyProgress, InformativeGreedyTeam, LearnedSwitchParams,
    LearnedSwitchProgress, LearnedSwitchTeam, LookaheadParams, LookaheadProgress, LookaheadTeam,
    PrivilegedRoutingProgress, PrivilegedRoutingTeam, ScoredChoice, TeamPolicy,
};
use rust_core::world::World;

use crate::errors::{parameter_error, IntoPyResult};
use crate::policy::actions_array;
use crate::serde_dict::from_py_dict;
use crate::signals::Signals;
use crate::vector::PyBatchWorld;
use crate::world::PyWorld;

/// The grid baselines' kinds ([`GridBaselineTeam`](PyGridBaselineTeam)).
const GRID_KINDS: [&str; 4] = [
    "informative_greedy",
    "privileged_routing",
    "lookahead",
    "learned_switch",
];

/// The parameters of a grid baseline: the look-ahead's or the learned switch rule's own, or the
/// others' `BaselineParams`.
enum TeamParams {
    Grid(BaselineParams),
    Lookahead(LookaheadParams),
    LearnedSwitch(Box<LearnedSwitchParams>),
}

/// `kind` checked against [`GRID_KINDS`] and its parameters from the dict `params` (None: the
/// defaults), validated (`ParameterError` naming the field).
fn team_params(kind: &str, params: Option<&Bound<'_, PyAny>>) -> PyResult<TeamParams> {
    if !GRID_KINDS.contains(&kind) {
        return Err(parameter_error(
            "kind",
            format!("must be one of {GRID_KINDS:?}, got {kind:?}"),
        ));
    }
    let given = params.filter(|p| !p.is_none());
    if kind == "lookahead" {
        let params: LookaheadParams = match given {
            Some(p) => from_py_dict(p, "params")?,
            None => LookaheadParams::default(),
        };
        params.validate().py_err()?;
        return Ok(TeamParams::Lookahead(params));
    }
    if kind == "learned_switch" {
        let params: LearnedSwitchParams = match given {
            Some(p) => from_py_dict(p, "params")?,
            None => LearnedSwitchParams::default(),
        };
        params.validate().py_err()?;
        return Ok(TeamParams::LearnedSwitch(Box::new(params)));
    }
    let params: BaselineParams = match given {
        Some(p) => from_py_dict(p, "params")?,
        None => BaselineParams::default(),
    };
    params.validate().py_err()?;
    Ok(TeamParams::Grid(params))
}

/// One of the grid baselines, chosen by name.
/// (Boxed: the teams differ much in size.)
#[derive(Clone)]
pub(crate) enum Team {
    InformativeGreedy(Box<InformativeGreedyTeam>),
    PrivilegedRouting(Box<PrivilegedRoutingTeam>),
    Lookahead(Box<LookaheadTeam>),
    LearnedSwitch(Box<LearnedSwitchTeam>),
}

impl Team {
    /// The grid baseline of `kind` (checked by [`team_params`], which made `params`).
    fn new(kind: &str, num_uavs: usize, seed: u64, params: &TeamParams) -> rust_core::Result<Self> {
        Ok(match (kind, params) {
            (_, TeamParams::Lookahead(params)) => Team::Lookahead(Box::new(LookaheadTeam::new(
                num_uavs,
                seed,
                params.clone(),
            )?)),
            (_, TeamParams::LearnedSwitch(params)) => Team::LearnedSwitch(Box::new(
                LearnedSwitchTeam::new(num_uavs, (**params).clone())?,
            )),
            ("informative_greedy", TeamParams::Grid(params)) => Team::InformativeGreedy(Box::new(
                InformativeGreedyTeam::new(num_uavs, params.clone())?,
            )),
            (_, TeamParams::Grid(params)) => Team::PrivilegedRouting(Box::new(
                PrivilegedRoutingTeam::new(num_uavs, seed, params.clone())?,
            )),
        })
    }

    fn goals(&self) -> Vec<Option<usize>> {
        match self {
            Team::InformativeGreedy(team) => team.goals().to_vec(),
            Team::PrivilegedRouting(team) => {
                team.routes().iter().map(|r| r.first().copied()).collect()
            }
            Team::Lookahead(team) => team.goals().to_vec(),
            Team::LearnedSwitch(team) => team.goals().to_vec(),
        }
    }
}

/// A [`Team`]'s progress (boxed, as the teams).
pub(crate) enum TeamProgress {
    InformativeGreedy(Box<GreedyProgress>),
    PrivilegedRouting(Box<PrivilegedRoutingProgress>),
    Lookahead(Box<LookaheadProgress>),
    LearnedSwitch(Box<LearnedSwitchProgress>),
}

impl TeamPolicy for Team {
    type Progress = TeamProgress;

    fn reset(&mut self, seed: u64) {
        match self {
            Team::InformativeGreedy(team) => team.reset(seed),
            Team::PrivilegedRouting(team) => team.reset(seed),
            Team::Lookahead(team) => team.reset(seed),
            Team::LearnedSwitch(team) => team.reset(seed),
        }
    }

    fn decide(
        &mut self,
        world: &World,
        actions: &mut [[f64; 4]],
        poll: &mut Poll,
    ) -> rust_core::Result<()> {
        match self {
            Team::InformativeGreedy(team) => team.decide(world, actions, poll),
            Team::PrivilegedRouting(team) => team.decide(world, actions, poll),
            Team::Lookahead(team) => team.decide(world, actions, poll),
            Team::LearnedSwitch(team) => team.decide(world, actions, poll),
        }
    }

    fn progress(&self) -> TeamProgress {
        match self {
            Team::InformativeGreedy(team) => {
                TeamProgress::InformativeGreedy(Box::new(team.progress()))
            }
            Team::PrivilegedRouting(team) => {
                TeamProgress::PrivilegedRouting(Box::new(team.progress()))
            }
            Team::Lookahead(team) => TeamProgress::Lookahead(Box::new(team.progress())),
            Team::LearnedSwitch(team) => TeamProgress::LearnedSwitch(Box::new(team.progress())),
        }
    }

    fn set_progress(&mut self, progress: TeamProgress) {
        match (self, progress) {
            (Team::InformativeGreedy(team), TeamProgress::InformativeGreedy(p)) => {
                team.set_progress(*p)
            }
            (Team::PrivilegedRouting(team), TeamProgress::PrivilegedRouting(p)) => {
                team.set_progress(*p)
            }
            (Team::Lookahead(team), TeamProgress::Lookahead(p)) => team.set_progress(*p),
            (Team::LearnedSwitch(team), TeamProgress::LearnedSwitch(p)) => team.set_progress(*p),
            _ => unreachable!("a team's progress is of its own kind"),
        }
    }
}

/// The planner counts of a look-ahead team as a dict.
fn stats_dict(
    stats: rust_core::policies::LookaheadStats,
) -> std::collections::BTreeMap<&'static str, u64> {
    [
        ("decisions", stats.decisions),
        ("choices", stats.choices),
        ("switches", stats.switches),
        ("rollouts", stats.rollouts),
    ]
    .into_iter()
    .collect()
}

/// A grid baseline for every UAV of one world: `kind` "informative_greedy",
/// "privileged_routing" (privileged joint routing knows every target and obstacle from the
/// start: not a fair competitor), "lookahead" (the look-ahead search planner over the
/// informative greedy) or "learned_switch" (the look-ahead's choice with each candidate's gain
/// predicted by a network); `params` a dict of the fields to change (`LookaheadParams` for the
/// look-ahead, `LearnedSwitchParams` for the learned switch rule, `BaselineParams` for the
/// others).
#[pyclass(name = "GridBaselineTeam", module = "uav_info_env._core")]
pub struct PyGridBaselineTeam {
    inner: Team,
    num_uavs: usize,
}

#[pymethods]
impl PyGridBaselineTeam {
    #[new]
    #[pyo3(signature = (kind, num_uavs, seed = 0, params = None))]
    fn new(
        kind: &str,
        num_uavs: usize,
        seed: u64,
        params: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let params = team_params(kind, params)?;
        Ok(PyGridBaselineTeam {
            inner: Team::new(kind, num_uavs, seed, &params).py_err()?,
            num_uavs,
        })
    }

    /// Back to the start of an episode (privileged routing's orderings reseeded).
    #[pyo3(signature = (seed = 0))]
    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
    }

    /// One decision for every UAV: (num_uavs, 4) float32 env actions (zeros for disabled UAVs).
    /// Ctrl-C stops it (KeyboardInterrupt) with the team as it was before the call.
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        world: PyRef<'py, PyWorld>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let world = &world.inner;
        let team = &mut self.inner;
        let mut actions = vec![[0.0; 4]; self.num_uavs];
        let mut signals = Signals::default();
        let result = py
            .detach(|| team.act_interruptible(world, &mut actions, &mut || signals.interrupted()));
        signals.result(result)?;
        actions_array(py, actions)
    }

    /// Each UAV's current goal target (index), or None.
    fn goals(&self) -> Vec<Option<usize>> {
        self.inner.goals()
    }

    /// The look-ahead's counts this episode (re-plan events planned with rollouts, UAV choices
    /// among two or more candidates, switches away from the greedy's goal, rollouts), the
    /// learned switch rule's (the same but rollouts); None for the other kinds.
    fn stats(&self) -> Option<std::collections::BTreeMap<&'static str, u64>> {
        match &self.inner {
            Team::Lookahead(team) => Some(stats_dict(team.stats())),
            Team::LearnedSwitch(team) => Some(switch_stats_dict(team.stats())),
            _ => None,
        }
    }

    /// Starts (`True`, nothing recorded yet) or stops recording the look-ahead's scored choices
    /// (`take_choices`). `ParameterError` for the other kinds.
    fn record_choices(&mut self, on: bool) -> PyResult<()> {
        match &mut self.inner {
            Team::Lookahead(team) => {
                team.record_choices(on);
                Ok(())
            }
            _ => Err(not_lookahead()),
        }
    }

    /// The look-ahead's choices scored by rollouts since the last call, as a dict of numpy
    /// arrays over the n choices: `uav`, `greedy_goal`, `candidate` (n,) int64; `features`
    /// (n, 2 × GOAL_FEATURES) float64 (the greedy's goal's features, then the candidate's);
    /// `gain` and `standard_error` (n,) float64, bits. Empty when not recording.
    fn take_choices<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let Team::Lookahead(team) = &mut self.inner else {
            return Err(not_lookahead());
        };
        let choices = team.take_choices();
        let n = choices.len();
        let index = |f: fn(&ScoredChoice) -> usize| -> Vec<i64> {
            choices.iter().map(|c| f(c) as i64).collect()
        };
        let d = PyDict::new(py);
        d.set_item("uav", index(|c| c.uav).into_pyarray(py))?;
        d.set_item("greedy_goal", index(|c| c.greedy_goal).into_pyarray(py))?;
        d.set_item("candidate", index(|c| c.candidate).into_pyarray(py))?;
        let features: Vec<f64> = choices.iter().flat_map(|c| c.features).collect();
        d.set_item(
            "features",
            features.into_pyarray(py).reshape([n, 2 * GOAL_FEATURES])?,
        )?;
        let gain: Vec<f64> = choices.iter().map(|c| c.gain).collect();
        d.set_item("gain", gain.into_pyarray(py))?;
        let se: Vec<f64> = choices.iter().map(|c| c.standard_error).collect();
        d.set_item("standard_error", se.into_pyarray(py))?;
        Ok(d)
    }
}

fn not_lookahead() -> PyErr {
    parameter_error("kind", "only the look-ahead records scored choices")
}

/// The learned switch rule's counts as a dict.
fn switch_stats_dict(
    stats: rust_core::policies::LearnedSwitchStats,
) -> std::collections::BTreeMap<&'static str, u64> {
    [
        ("decisions", stats.decisions),
        ("choices", stats.choices),
        ("switches", stats.switches),
    ]
    .into_iter()
    .collect()
}

/// The teams of a [`PyBatchTeams`]: the APF's or the look-ahead's (both snapshotted as bytes)
/// or another grid baseline's.
#[derive(Clone)]
pub(crate) enum Teams {
    Apf(BatchTeams<ApfTeam>),
    Grid(BatchTeams<Team>),
    Lookahead(BatchTeams<LookaheadTeam>),
}

/// A team policy for every UAV of every world of `batch`: `kind` "apf", "informative_greedy",
/// "privileged_routing", "lookahead" or "learned_switch", `params` the grid baselines', the
/// look-ahead's or the learned switch rule's (None
/// for the APF, whose gains are the scenario's). Each world's team is reset whenever the world starts an episode, seeded
/// `apf_seed(episode_seed(seed, k), i)`.
#[pyclass(name = "BatchTeams", module = "uav_info_env._core")]
pub struct PyBatchTeams {
    pub(crate) inner: Teams,
    actions: Vec<[f64; 4]>,
}

impl PyBatchTeams {
    pub(crate) fn from_teams(inner: Teams) -> Self {
        PyBatchTeams {
            inner,
            actions: Vec::new(),
        }
    }

    fn num_teams(&self) -> usize {
        match &self.inner {
            Teams::Apf(teams) => teams.num_envs(),
            Teams::Grid(teams) => teams.num_envs(),
            Teams::Lookahead(teams) => teams.num_envs(),
        }
    }

    fn outside(&self, index: usize) -> PyErr {
        parameter_error(
            "index",
            format!("world {index} is outside 0..{}", self.num_teams()),
        )
    }
}

#[pymethods]
impl PyBatchTeams {
    #[new]
    #[pyo3(signature = (kind, batch, params = None))]
    fn new(
        kind: &str,
        batch: PyRef<'_, PyBatchWorld>,
        params: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let r = batch.inner.num_agents();
        let inner = if kind == "apf" {
            if params.is_some_and(|p| !p.is_none()) {
                return Err(parameter_error(
                    "params",
                    "the APF takes its gains from the scenario's [planner] table, not params",
                ));
            }
            Teams::Apf(BatchTeams::new(&batch.inner, || Ok(ApfTeam::new(r, 0))).py_err()?)
        } else {
            match team_params(kind, params)? {
                TeamParams::Lookahead(params) => {
                    let make = || LookaheadTeam::new(r, 0, params.clone());
                    Teams::Lookahead(BatchTeams::new(&batch.inner, make).py_err()?)
                }
                params => {
                    let make = || Team::new(kind, r, 0, &params);
                    Teams::Grid(BatchTeams::new(&batch.inner, make).py_err()?)
                }
            }
        };
        Ok(PyBatchTeams::from_teams(inner))
    }

    /// One decision for every UAV of every world of `batch` (the batch these teams were built
    /// for): (N, agents, 4) float64 env actions, zeros for disabled UAVs. Ctrl-C stops it
    /// (KeyboardInterrupt) with every team as it was before the call.
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        batch: PyRef<'py, PyBatchWorld>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let world = &batch.inner;
        let (n, r) = (world.num_envs(), world.num_agents());
        self.actions.resize(n * r, [0.0; 4]);
        let (teams, actions) = (&mut self.inner, &mut self.actions);
        let mut signals = Signals::default();
        let result = py.detach(|| {
            let mut interrupted = || signals.interrupted();
            match teams {
                Teams::Apf(teams) => teams.act_interruptible(world, actions, &mut interrupted),
                Teams::Grid(teams) => teams.act_interruptible(world, actions, &mut interrupted),
                Teams::Lookahead(teams) => {
                    teams.act_interruptible(world, actions, &mut interrupted)
                }
            }
        });
        signals.result(result)?;
        let flat: Vec<f64> = self.actions.iter().flatten().copied().collect();
        flat.into_pyarray(py).reshape([n, r, 4])
    }

    /// Each UAV's planner mode in world `index` (the APF's: gradient_navigation, measuring or
    /// minimum_escaping).
    fn modes(&self, index: usize) -> PyResult<Vec<&'static str>> {
        match &self.inner {
            Teams::Apf(teams) => {
                let team = teams.team(index).ok_or_else(|| self.outside(index))?;
                Ok(team.modes().into_iter().map(|m| m.as_str()).collect())
            }
            Teams::Grid(_) | Teams::Lookahead(_) => {
                Err(parameter_error("kind", "only the APF has planner modes"))
            }
        }
    }

    /// Each UAV's current goal target (index) in world `index`, or None (the grid baselines).
    fn goals(&self, index: usize) -> PyResult<Vec<Option<usize>>> {
        match &self.inner {
            Teams::Grid(teams) => Ok(teams
                .team(index)
                .ok_or_else(|| self.outside(index))?
                .goals()),
            Teams::Lookahead(teams) => Ok(teams
                .team(index)
                .ok_or_else(|| self.outside(index))?
                .goals()
                .to_vec()),
            Teams::Apf(_) => Err(parameter_error("kind", "the APF has no goal targets")),
        }
    }

    /// The look-ahead's counts this episode in world `index` (see `GridBaselineTeam.stats`);
    /// None for the other kinds.
    fn stats(
        &self,
        index: usize,
    ) -> PyResult<Option<std::collections::BTreeMap<&'static str, u64>>> {
        match &self.inner {
            Teams::Lookahead(teams) => Ok(Some(stats_dict(
                teams
                    .team(index)
                    .ok_or_else(|| self.outside(index))?
                    .stats(),
            ))),
            Teams::Grid(teams) => match teams.team(index).ok_or_else(|| self.outside(index))? {
                Team::LearnedSwitch(team) => Ok(Some(switch_stats_dict(team.stats()))),
                _ => Ok(None),
            },
            _ if index >= self.num_teams() => Err(self.outside(index)),
            _ => Ok(None),
        }
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.num_teams()
    }
}

/// The seed of the team of world `index` in an episode with world seed `world_seed` (world 0
/// keeps `world_seed`, as `APFPolicy.reset(seed)` after `env.reset(seed)`).
#[pyfunction]
#[pyo3(name = "apf_seed")]
pub fn apf_seed_py(world_seed: u64, index: usize) -> u64 {
    apf_seed(world_seed, index)
}

//! `uav_info_env._core.GridBaselineTeam` and `BatchGridBaseline`: the grid-planning reference
//! baselines of `rust_core::policies` (the informative greedy and privileged joint routing, "oracle") for
//! one world, and for every world of a `BatchWorld` in one call (GIL released).
use numpy::{IntoPyArray, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use rust_core::batch::BatchTeams;
use rust_core::interrupt::Poll;
use rust_core::policies::{
    BaselineParams, GreedyProgress, InformativeGreedyTeam, OracleProgress, OracleTeam, TeamPolicy,
};
use rust_core::world::World;

use crate::errors::IntoPyResult;
use crate::policy::actions_array;
use crate::serde_dict::from_py_dict;
use crate::signals::Signals;
use crate::vector::PyBatchWorld;
use crate::world::PyWorld;

/// One of the grid baselines, chosen by name.
/// (Boxed: the two teams differ much in size.)
enum GridTeam {
    InformativeGreedy(Box<InformativeGreedyTeam>),
    Oracle(Box<OracleTeam>),
}

impl GridTeam {
    fn new(
        kind: &str,
        num_uavs: usize,
        seed: u64,
        params: &BaselineParams,
    ) -> rust_core::Result<Self> {
        Ok(match kind {
            "informative_greedy" => GridTeam::InformativeGreedy(Box::new(
                InformativeGreedyTeam::new(num_uavs, params.clone())?,
            )),
            "oracle" => {
                GridTeam::Oracle(Box::new(OracleTeam::new(num_uavs, seed, params.clone())?))
            }
            other => {
                return Err(rust_core::Error::param(
                    "kind",
                    format!("must be \"informative_greedy\" or \"oracle\", got {other:?}"),
                ))
            }
        })
    }

    fn goals(&self) -> Vec<Option<usize>> {
        match self {
            GridTeam::InformativeGreedy(team) => team.goals().to_vec(),
            GridTeam::Oracle(team) => team.routes().iter().map(|r| r.first().copied()).collect(),
        }
    }
}

/// A [`GridTeam`]'s progress (boxed, as the teams).
enum GridProgress {
    InformativeGreedy(Box<GreedyProgress>),
    Oracle(Box<OracleProgress>),
}

impl TeamPolicy for GridTeam {
    type Progress = GridProgress;

    fn reset(&mut self, seed: u64) {
        match self {
            GridTeam::InformativeGreedy(team) => team.reset(seed),
            GridTeam::Oracle(team) => team.reset(seed),
        }
    }

    fn decide(
        &mut self,
        world: &World,
        actions: &mut [[f64; 4]],
        poll: &mut Poll,
    ) -> rust_core::Result<()> {
        match self {
            GridTeam::InformativeGreedy(team) => team.decide(world, actions, poll),
            GridTeam::Oracle(team) => team.decide(world, actions, poll),
        }
    }

    fn progress(&self) -> GridProgress {
        match self {
            GridTeam::InformativeGreedy(team) => {
                GridProgress::InformativeGreedy(Box::new(team.progress()))
            }
            GridTeam::Oracle(team) => GridProgress::Oracle(Box::new(team.progress())),
        }
    }

    fn set_progress(&mut self, progress: GridProgress) {
        match (self, progress) {
            (GridTeam::InformativeGreedy(team), GridProgress::InformativeGreedy(p)) => {
                team.set_progress(*p)
            }
            (GridTeam::Oracle(team), GridProgress::Oracle(p)) => team.set_progress(*p),
            _ => unreachable!("a team's progress is of its own kind"),
        }
    }
}

fn params_from(params: Option<&Bound<'_, PyAny>>) -> PyResult<BaselineParams> {
    let params: BaselineParams = match params {
        Some(p) if !p.is_none() => from_py_dict(p, "params")?,
        _ => BaselineParams::default(),
    };
    params.validate().py_err()?;
    Ok(params)
}

/// A grid baseline for every UAV of one world: `kind` "informative_greedy" or "oracle" (the
/// oracle, privileged joint routing, knows every target and obstacle from the start: not a fair
/// competitor); `params` a dict of `BaselineParams` fields to change.
#[pyclass(name = "GridBaselineTeam", module = "uav_info_env._core")]
pub struct PyGridBaselineTeam {
    inner: GridTeam,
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
        let params = params_from(params)?;
        Ok(PyGridBaselineTeam {
            inner: GridTeam::new(kind, num_uavs, seed, &params).py_err()?,
            num_uavs,
        })
    }

    /// Back to the start of an episode (the oracle's orderings reseeded).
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
}

/// A grid baseline for every UAV of every world of `batch`, each world's team reset whenever
/// the world starts an episode (seeded `apf_seed(episode_seed(seed, k), i)` as `BatchApf`).
#[pyclass(name = "BatchGridBaseline", module = "uav_info_env._core")]
pub struct PyBatchGridBaseline {
    inner: BatchTeams<GridTeam>,
    actions: Vec<[f64; 4]>,
}

#[pymethods]
impl PyBatchGridBaseline {
    #[new]
    #[pyo3(signature = (kind, batch, params = None))]
    fn new(
        kind: &str,
        batch: PyRef<'_, PyBatchWorld>,
        params: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let params = params_from(params)?;
        let r = batch.inner.num_agents();
        let inner =
            BatchTeams::new(&batch.inner, || GridTeam::new(kind, r, 0, &params)).py_err()?;
        Ok(PyBatchGridBaseline {
            inner,
            actions: vec![[0.0; 4]; batch.inner.num_worlds() * r],
        })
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
        let (n, r) = (world.num_worlds(), world.num_agents());
        self.actions.resize(n * r, [0.0; 4]);
        let (teams, actions) = (&mut self.inner, &mut self.actions);
        let mut signals = Signals::default();
        let result =
            py.detach(|| teams.act_interruptible(world, actions, &mut || signals.interrupted()));
        signals.result(result)?;
        let flat: Vec<f64> = self.actions.iter().flatten().copied().collect();
        flat.into_pyarray(py).reshape([n, r, 4])
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.num_worlds()
    }
    /// Deprecated alias of `num_envs`.
    #[getter]
    fn num_worlds(&self, py: Python<'_>) -> PyResult<usize> {
        crate::vector::warn_num_worlds(py)?;
        Ok(self.inner.num_worlds())
    }
}

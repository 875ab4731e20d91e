//! The ParallelEnv's step in one call: `World.step_agents(actions, refuse_done)` reads the
//! per-agent action dict (names, done agents, missing agents and each action under the one
//! action policy of `actions.rs`), steps the world (which checks finiteness, per agent) and
//! returns what the env reports per agent as Python objects, so the env's Python does no
//! per-agent array work. Also the episode totals (`World.episode_totals()`) and the info numbers
//! of every agent (`World.agent_info_rows()`), and one action read and checked as a step would
//! (`World.read_action(agent, action)`).
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use rust_core::world::{check_action_finite, CollisionWith, Event, StepOutcome, World};
use rust_core::Error;

use crate::actions::read_actions;
use crate::errors::{to_py_err, IntoPyResult};
use crate::events::event_dict;
use crate::signals::Signals;
use crate::world::PyWorld;

fn action_error(agent: impl Into<String>, message: impl Into<String>) -> PyErr {
    to_py_err(Error::InvalidAction {
        agent: agent.into(),
        message: message.into(),
    })
}

/// The index of the agent named `name` (`uav_<i>`, `i < num_uavs`, no leading zero).
fn agent_index(name: &str, num_uavs: usize) -> Option<usize> {
    let digits = name.strip_prefix("uav_")?;
    let canonical = digits == "0" || (!digits.starts_with('0') && !digits.is_empty());
    if !canonical || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok().filter(|&i| i < num_uavs)
}

/// The possible agents as Python prints their list: `['uav_0', 'uav_1']`.
fn agents_list(num_uavs: usize) -> String {
    let names: Vec<String> = (0..num_uavs).map(|j| format!("'uav_{j}'")).collect();
    format!("[{}]", names.join(", "))
}

/// `value` as one agent's action: a float32/float64 array of shape (4,) is read directly,
/// anything else under the action policy (`read_actions`), errors naming `agent`.
fn read_one(value: &Bound<'_, PyAny>, agent: &str) -> PyResult<[f64; 4]> {
    if let Ok(array) = value.cast::<PyArray1<f64>>() {
        let array = array.readonly();
        let view = array.as_array();
        if view.len() == 4 {
            return Ok([view[0], view[1], view[2], view[3]]);
        }
    } else if let Ok(array) = value.cast::<PyArray1<f32>>() {
        let array = array.readonly();
        let view = array.as_array();
        if view.len() == 4 {
            return Ok([view[0], view[1], view[2], view[3]].map(f64::from));
        }
    }
    let values = read_actions(value, &[4], agent)?;
    Ok([values[0], values[1], values[2], values[3]])
}

/// What an agent's info holds, in the env's order: this step's information gain (bits),
/// measurements and collision (0/1), then the episode's totals (information gain, distance,
/// thrust impulse, measurements) and return.
fn info_row<'py>(
    py: Python<'py>,
    world: &World,
    uav: usize,
    step: Option<(&StepOutcome, u64)>,
) -> PyResult<Bound<'py, PyTuple>> {
    let totals = world.episode_totals();
    let (gain, measurements, collided) = match step {
        Some((outcome, measured)) => (
            outcome.information_gain[uav],
            measured,
            u8::from(outcome.collided[uav]),
        ),
        None => (0.0, 0, 0),
    };
    (
        gain,
        measurements,
        collided,
        totals.information_gain[uav],
        totals.distance_flown[uav],
        totals.thrust_impulse[uav],
        totals.measurements[uav],
        totals.episode_return[uav],
    )
        .into_pyobject(py)
}

impl PyWorld {
    /// Reads the action dict into `self.action_rows` (zeros for the agents that do not act).
    fn stack_agent_actions(
        &mut self,
        actions: &Bound<'_, PyAny>,
        refuse_done: bool,
    ) -> PyResult<()> {
        let actions = actions.cast::<PyDict>().map_err(|_| {
            let name = actions
                .get_type()
                .name()
                .map_or_else(|_| "?".to_string(), |n| n.to_string());
            action_error(
                "actions",
                format!("expected a dict {{agent: action}}, got {name}"),
            )
        })?;
        let r = self.inner.num_uavs();
        let alive = self.inner.alive();
        let rows = &mut self.action_rows;
        rows.clear();
        rows.resize(r, [0.0; 4]);
        let mut given = vec![false; r];
        for (key, value) in actions.iter() {
            let name = key
                .cast::<PyString>()
                .ok()
                .map(|k| k.to_cow())
                .transpose()?;
            let Some((j, name)) = name.and_then(|n| agent_index(&n, r).map(|j| (j, n))) else {
                let shown = key.repr()?.to_string();
                return Err(action_error(
                    shown,
                    format!("unknown agent; possible agents are {}", agents_list(r)),
                ));
            };
            given[j] = true;
            if !alive[j] {
                if !refuse_done {
                    continue; // a dead UAV kept by dead_uavs="stay": its action is ignored
                }
                return Err(action_error(
                    name,
                    "this agent is done (terminated or truncated) and takes no action; make the \
                     env with dead_uavs='stay' (collided UAVs stay in agents, their actions \
                     ignored) or done_agent_actions='ignore' for libraries that send an action \
                     for every possible agent",
                ));
            }
            rows[j] = read_one(&value, &name)?;
        }
        let missing: Vec<String> = (0..r)
            .filter(|&j| alive[j] && !given[j])
            .map(|j| format!("uav_{j}"))
            .collect();
        if !missing.is_empty() {
            return Err(action_error(
                missing.join(", "),
                "missing action (every live agent must act each step)",
            ));
        }
        Ok(())
    }
}

#[pymethods]
impl PyWorld {
    /// The ParallelEnv's step: `actions` a dict {agent: action} with one action per flying
    /// agent (a done agent's action is ignored, or refused with `refuse_done`). Errors, before
    /// anything moves: `ActionError` naming the agent (not a dict, an unknown agent, a done one
    /// with `refuse_done`, a missing one, a malformed action, a non-finite entry). Returns
    /// `(rewards, info_rows, left_play, events, terminated, truncated)`: per UAV the reward
    /// (float), its info numbers (`agent_info_rows`' tuple), whether it left play this step
    /// (collided or spent its budget) and the list of its events (a UAV-UAV collision in both
    /// UAVs' lists).
    fn step_agents<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        refuse_done: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        self.stack_agent_actions(actions, refuse_done)?;
        let world = &mut self.inner;
        let (rows, outcome) = (&self.action_rows, &mut self.outcome);
        let mut signals = Signals::default();
        let result = py
            .detach(|| world.step_into_interruptible(rows, outcome, &mut || signals.interrupted()));
        signals.result(result)?;
        let (world, outcome) = (&self.inner, &self.outcome);
        let r = world.num_uavs();
        let mut measured = vec![0u64; r];
        let events: Vec<Bound<'py, PyList>> = (0..r).map(|_| PyList::empty(py)).collect();
        for event in &outcome.events {
            let d = event_dict(py, event)?;
            let uav = match event {
                Event::Measurement { uav, .. } => {
                    measured[*uav] += 1;
                    *uav
                }
                Event::Collision { uav, with, .. } => {
                    if let CollisionWith::Uav(hit) = with {
                        if hit != uav {
                            events[*hit].append(&d)?;
                        }
                    }
                    *uav
                }
                Event::Discovery { uav, .. } | Event::Sync { uav, .. } => *uav,
            };
            events[uav].append(&d)?;
        }
        let info_rows = (0..r)
            .map(|j| info_row(py, world, j, Some((outcome, measured[j]))))
            .collect::<PyResult<Vec<_>>>()?;
        let left_play: Vec<bool> = (0..r)
            .map(|j| outcome.collided[j] || outcome.budget_spent[j])
            .collect();
        (
            PyList::new(py, world.last_rewards())?,
            PyList::new(py, info_rows)?,
            PyList::new(py, left_play)?,
            PyList::new(py, events)?,
            outcome.terminated,
            outcome.truncated,
        )
            .into_pyobject(py)
    }

    /// Every UAV's info numbers with this step's at zero (after a reset): tuples of
    /// `(information_gain, measurements, collided, total_information_gain, total_distance,
    /// total_thrust_impulse, total_measurements, episode_return)`.
    fn agent_info_rows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let rows = (0..self.inner.num_uavs())
            .map(|j| info_row(py, &self.inner, j, None))
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, rows)
    }

    /// Each UAV's totals over the episode so far, summed step by step from the reset: a dict of
    /// arrays `information_gain` (bits), `distance_flown` (m), `thrust_impulse` (N·s),
    /// `episode_return` (float64) and `collisions`, `measurements` (int64).
    fn episode_totals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.inner.episode_totals();
        let d = PyDict::new(py);
        d.set_item(
            "information_gain",
            t.information_gain.clone().into_pyarray(py),
        )?;
        d.set_item("distance_flown", t.distance_flown.clone().into_pyarray(py))?;
        d.set_item("thrust_impulse", t.thrust_impulse.clone().into_pyarray(py))?;
        d.set_item("episode_return", t.episode_return.clone().into_pyarray(py))?;
        let counts = |v: &[u64]| v.iter().map(|&c| c as i64).collect::<Vec<i64>>();
        d.set_item("collisions", counts(&t.collisions).into_pyarray(py))?;
        d.set_item("measurements", counts(&t.measurements).into_pyarray(py))?;
        Ok(d)
    }

    /// `action` read as agent `agent`'s (4,) float64 action and checked as a step checks it
    /// (the action policy, then the engine's finiteness check), before anything moves.
    /// Errors: `ActionError` naming the agent.
    fn read_action<'py>(
        &self,
        py: Python<'py>,
        agent: &str,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = self.inner.num_uavs();
        let Some(j) = agent_index(agent, r) else {
            return Err(action_error(
                format!("'{agent}'"),
                format!("unknown agent; possible agents are {}", agents_list(r)),
            ));
        };
        let values = read_one(action, agent)?;
        check_action_finite(j, &values).py_err()?;
        Ok(values.to_vec().into_pyarray(py))
    }
}

//! `World`'s per-UAV knowledge and radio: each UAV's own beliefs and discoveries, the team's
//! disagreement, redundant readings, the link graph, vector clocks and record logs.
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rust_core::world::Record;

use crate::errors::{parameter_error, IntoPyResult};
use crate::world::PyWorld;

/// A record as Python sees it: (kind, object index, reading label or None).
type RecordTuple = (&'static str, u32, Option<i64>);

#[pymethods]
impl PyWorld {
    /// Whether each UAV holds knowledge of its own (`communication.mode` `range` or `local`).
    #[getter]
    fn has_own_knowledge(&self) -> bool {
        self.inner.has_own_knowledge()
    }

    /// UAV `uav`'s own belief of target `target`, (num_classes,) PMF (the shared one in
    /// `central` mode).
    fn own_belief<'py>(
        &self,
        py: Python<'py>,
        uav: usize,
        target: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let belief = self.inner.uav_belief(uav, target).py_err()?;
        Ok(belief.probabilities().to_vec().into_pyarray(py))
    }

    /// (num_targets,) entropies of UAV `uav`'s own beliefs, bits.
    fn own_entropies<'py>(
        &self,
        py: Python<'py>,
        uav: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self
            .per_target(|t| self.inner.uav_entropy(uav, t))?
            .into_pyarray(py))
    }

    /// (num_targets,) bool: the targets UAV `uav` knows of.
    fn own_target_known<'py>(
        &self,
        py: Python<'py>,
        uav: usize,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        Ok(self
            .per_target(|t| self.inner.uav_knows_target(uav, t))?
            .into_pyarray(py))
    }

    /// Mean over the UAVs of the sum of their own entropies, bits.
    fn mean_own_entropy(&self) -> f64 {
        self.inner.mean_own_entropy()
    }

    /// Mean over the UAVs of sum_t KL(union_t || own_t), bits (0 in `central` mode).
    fn disagreement(&self) -> f64 {
        self.inner.disagreement()
    }

    /// Readings of a target the team had already resolved (`communication.resolved_entropy`).
    #[getter]
    fn redundant_measurements(&self) -> u64 {
        self.inner.redundant_measurements()
    }

    /// The radio's traffic this episode: messages, records_sent, records_lost, syncs,
    /// links_dropped (all 0 without a radio).
    fn communication_stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let stats = self.inner.communication_stats();
        let d = PyDict::new(py);
        d.set_item("messages", stats.messages)?;
        d.set_item("records_sent", stats.records_sent)?;
        d.set_item("records_lost", stats.records_lost)?;
        d.set_item("syncs", stats.syncs)?;
        d.set_item("links_dropped", stats.links_dropped)?;
        Ok(d)
    }

    /// This step's live radio links [(a, b)], a < b: UAV indices, the ground station being
    /// `num_uavs`.
    fn links(&self) -> Vec<(usize, usize)> {
        self.inner.links()
    }

    /// Whether UAVs `a` and `b` are in contact now (always in `central` mode).
    fn in_contact(&self, a: usize, b: usize) -> PyResult<bool> {
        let r = self.inner.num_uavs();
        if a >= r || b >= r {
            let (field, index) = if a >= r { ("a", a) } else { ("b", b) };
            return Err(parameter_error(
                field,
                format!("index {index} is outside 0..{r}"),
            ));
        }
        Ok(self.inner.in_contact(a, b))
    }

    /// Records of each originating UAV that radio node `node` holds (uint32, num_uavs), or
    /// None without per-UAV knowledge.
    fn vector_clock<'py>(
        &self,
        py: Python<'py>,
        node: usize,
    ) -> PyResult<Option<Bound<'py, PyArray1<u32>>>> {
        if !self.inner.has_own_knowledge() {
            return Ok(None);
        }
        match self.inner.vector_clock(node) {
            Some(clock) => Ok(Some(clock.into_pyarray(py))),
            None => Err(parameter_error(
                "node",
                format!("index {node} is not a radio node of this world"),
            )),
        }
    }

    /// The records UAV `origin` took, in order: ("measurement", target, reading label),
    /// ("target", index, None) or ("obstacle", index, None); None without per-UAV knowledge.
    fn records(&self, origin: usize) -> PyResult<Option<Vec<RecordTuple>>> {
        let r = self.inner.num_uavs();
        if origin >= r {
            return Err(parameter_error(
                "origin",
                format!("index {origin} is outside 0..{r}"),
            ));
        }
        let Some(records) = self.inner.records(origin) else {
            return Ok(None);
        };
        let sensor = self.inner.sensor_model(origin).py_err()?;
        Ok(Some(
            records
                .iter()
                .map(|record| match *record {
                    Record::Measurement { target, reading } => (
                        "measurement",
                        target,
                        Some(sensor.readings()[reading as usize]),
                    ),
                    Record::TargetFound(t) => ("target", t, None),
                    Record::ObstacleFound(o) => ("obstacle", o, None),
                })
                .collect(),
        ))
    }
}

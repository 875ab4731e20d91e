//! `uav_info_env.Belief`: a target's class PMF with Bayes updates and information, eq. (4)-(7).
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLike1};
use pyo3::prelude::*;
use rust_core::info::Belief;

use crate::errors::{parameter_error, IntoPyResult};
use crate::sensor_model::PySensorModel;

/// A PMF over the classes 1..K, updated by Bayes' rule from sensor readings.
#[pyclass(name = "Belief", module = "uav_info_env")]
#[derive(Clone)]
pub struct PyBelief {
    pub(crate) inner: Belief,
}

#[pymethods]
impl PyBelief {
    /// `Belief(prior=None, num_classes=None)`: uniform over `num_classes` (default 256), or
    /// the given prior PMF (its length is K).
    #[new]
    #[pyo3(signature = (prior = None, num_classes = None))]
    fn new(
        prior: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
        num_classes: Option<usize>,
    ) -> PyResult<Self> {
        let inner = match prior {
            None => Belief::uniform(num_classes.unwrap_or(256)).py_err()?,
            Some(p) => {
                let p = p.as_array().to_vec();
                if let Some(k) = num_classes.filter(|&k| k != p.len()) {
                    return Err(parameter_error(
                        "num_classes",
                        format!("is {k} but the prior has {} entries", p.len()),
                    ));
                }
                Belief::from_prior(&p).py_err()?
            }
        };
        Ok(PyBelief { inner })
    }

    /// Number of classes K.
    #[getter]
    fn num_classes(&self) -> usize {
        self.inner.num_classes()
    }

    /// A copy of p(x) for x = 1..K (index x - 1).
    #[getter]
    fn probabilities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.probabilities().to_vec().into_pyarray(py)
    }

    /// Entropy H(X) in bits, eq. (5).
    fn entropy(&self) -> f64 {
        self.inner.entropy()
    }

    /// The MAP class label (1..K).
    fn map_class(&self) -> i64 {
        self.inner.map_class()
    }

    /// Bayes update with a reading label of `sensor`, eq. (4). Returns H(before) - H(after).
    fn update(&mut self, reading: i64, sensor: PyRef<'_, PySensorModel>) -> PyResult<f64> {
        self.inner.update(reading, &sensor.inner).py_err()
    }

    /// D_KL(self || other) in bits: the term of `World.disagreement` for one target. A class
    /// `other` rules out and `self` does not counts as probability 2^-1074 (finite, at most 1074
    /// bits). Errors: `ParameterError` naming `other` when the class counts differ.
    fn divergence_from(&self, other: PyRef<'_, PyBelief>) -> PyResult<f64> {
        let (k, k_other) = (self.inner.num_classes(), other.inner.num_classes());
        if k != k_other {
            return Err(parameter_error(
                "other",
                format!("has {k_other} classes, this belief {k}"),
            ));
        }
        Ok(rust_core::info::divergence_bits(
            self.inner.probabilities(),
            other.inner.probabilities(),
        ))
    }

    /// Expected information value V = I(X; Z) of one reading of `sensor`, eq. (7), in bits.
    fn information_value(&self, sensor: PyRef<'_, PySensorModel>) -> PyResult<f64> {
        self.inner.information_value(&sensor.inner).py_err()
    }

    /// Expected posterior entropy after one reading, for each true class (Fig. 5).
    fn expected_entropy_per_class<'py>(
        &self,
        py: Python<'py>,
        sensor: PyRef<'_, PySensorModel>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self
            .inner
            .expected_entropy_per_class(&sensor.inner)
            .py_err()?
            .into_pyarray(py))
    }

    /// An independent copy.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Belief(num_classes={}, entropy={:.4} bits, map_class={})",
            self.inner.num_classes(),
            self.inner.entropy(),
            self.inner.map_class()
        )
    }
}

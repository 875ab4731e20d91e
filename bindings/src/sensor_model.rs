//! `uav_info_env.SensorModel`: the engine's likelihood models, eq. (3).
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods,
};
use pyo3::prelude::*;
use rust_core::info::{OutsideRange, SensorModel};

use crate::errors::IntoPyResult;
use crate::rng::rng_from_py;

/// A sensor's measurement model p(z | x): a K x R likelihood matrix built once.
#[pyclass(name = "SensorModel", module = "uav_info_env", frozen)]
pub struct PySensorModel {
    pub(crate) inner: SensorModel,
    pub(crate) description: String,
}

impl PySensorModel {
    pub(crate) fn new(inner: SensorModel, description: String) -> Self {
        PySensorModel { inner, description }
    }
}

#[pymethods]
impl PySensorModel {
    /// Wide sensor: reading centred on the class with std `sigma`, over 1..K.
    #[staticmethod]
    #[pyo3(signature = (sigma, num_classes = 256))]
    fn gaussian(sigma: f64, num_classes: usize) -> PyResult<Self> {
        let inner = SensorModel::gaussian(sigma, num_classes).py_err()?;
        Ok(Self::new(
            inner,
            format!("gaussian(sigma={sigma}, num_classes={num_classes})"),
        ))
    }

    /// Precise sensor on [lo, hi]; `outside` in {"confined", "uniform", "symbol"}.
    #[staticmethod]
    #[pyo3(signature = (lo, hi, sigma, num_classes = 256, outside = "confined"))]
    fn range_limited(
        lo: i64,
        hi: i64,
        sigma: f64,
        num_classes: usize,
        outside: &str,
    ) -> PyResult<Self> {
        let mode: OutsideRange = outside.parse().py_err()?;
        let inner = SensorModel::range_limited(lo, hi, sigma, num_classes, mode).py_err()?;
        Ok(Self::new(
            inner,
            format!(
                "range_limited(lo={lo}, hi={hi}, sigma={sigma}, num_classes={num_classes}, outside={outside:?})"
            ),
        ))
    }

    /// Explicit confusion matrix: `matrix[x - 1, j] = p(z = j + 1 | x)`.
    #[staticmethod]
    fn table(matrix: PyArrayLike2<'_, f64, AllowTypeChange>) -> PyResult<Self> {
        let view = matrix.as_array();
        let rows: Vec<Vec<f64>> = view.rows().into_iter().map(|r| r.to_vec()).collect();
        let inner = SensorModel::table(&rows).py_err()?;
        let (k, r) = view.dim();
        Ok(Self::new(
            inner,
            format!("table({k} classes x {r} readings)"),
        ))
    }

    /// Sensor with modes: p(z | x) = sum_l weights[l] * p(z | x, l).
    #[staticmethod]
    fn mixture(
        models: Vec<PyRef<'_, PySensorModel>>,
        weights: PyArrayLike1<'_, f64, AllowTypeChange>,
    ) -> PyResult<Self> {
        let inners: Vec<SensorModel> = models.iter().map(|m| m.inner.clone()).collect();
        let weights = weights.as_array().to_vec();
        let inner = SensorModel::mixture(&inners, &weights).py_err()?;
        let parts: Vec<String> = models
            .iter()
            .zip(&weights)
            .map(|(m, w)| format!("{w} * {}", m.description))
            .collect();
        Ok(Self::new(inner, format!("mixture({})", parts.join(" + "))))
    }

    /// Number of classes K (labels 1..K).
    #[getter]
    fn num_classes(&self) -> usize {
        self.inner.num_classes()
    }

    /// Number of possible readings R.
    #[getter]
    fn num_readings(&self) -> usize {
        self.inner.num_readings()
    }

    /// Label of each reading column (0 is the out-of-range symbol).
    #[getter]
    fn readings<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.inner.readings().to_vec().into_pyarray(py)
    }

    /// A copy of the K x R likelihood matrix.
    fn likelihood<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (k, r) = (self.inner.num_classes(), self.inner.num_readings());
        self.inner
            .likelihood()
            .to_vec()
            .into_pyarray(py)
            .reshape([k, r])
    }

    /// Draws reading label(s) for `true_class` (1..K).
    #[pyo3(signature = (true_class, rng_or_seed, size = None))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        true_class: i64,
        rng_or_seed: &Bound<'py, PyAny>,
        size: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let x = self.inner.class_index(true_class).py_err()?;
        let mut rng = rng_from_py(rng_or_seed)?;
        let labels = self.inner.readings();
        match size {
            None => Ok(labels[self.inner.sample_index(x, &mut rng)]
                .into_pyobject(py)?
                .into_any()),
            Some(n) => {
                let draws = self.inner.sample_readings(x, n, &mut rng).py_err()?;
                Ok(draws.into_pyarray(py).into_any())
            }
        }
    }

    fn __repr__(&self) -> String {
        format!("SensorModel.{}", self.description)
    }
}

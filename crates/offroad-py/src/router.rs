//! `offroad._core.Router`: the core's [`Router`] (exact repeated queries
//! with landmarks) as a Python class. It owns copies of the layers it reads
//! (taken from the terrain at construction); every search runs with the GIL
//! released. The public face is `offroad.Router` (python/offroad/router.py),
//! which drives [`PyRouter::add_landmark`] for its progress bar.

use std::panic::AssertUnwindSafe;
use std::path::PathBuf;

use numpy::PyReadonlyArray2;
use offroad_core::grid::Cell;
use offroad_core::heading::Gradient;
use offroad_core::planners::{PlanOptions, Router};
use offroad_core::Vehicle;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::config::{plan_options, vehicle as read_vehicle};
use crate::errors::{guard, InvalidInputError};
use crate::interrupt::interruptible;
use crate::planning::{cell_arg, result_dict};
use crate::view::{check_shape, slice2, to_2d, Layers};

/// Landmark distances and the kept graph of `optimal` for one terrain.
#[pyclass(module = "offroad._core", name = "Router")]
pub struct PyRouter {
    inner: Router,
}

/// What a constructor or a load reads: the layers, the gradient, the options, the vehicle.
type Inputs<'py> = (Layers<'py>, Option<(Vec<f64>, Vec<f64>)>, PlanOptions, Vehicle);

/// The layers, the gradient (only when the vehicle's heading limits read
/// it) and the parsed options of a constructor or a load.
fn inputs<'py>(
    terrain: &Bound<'py, PyAny>,
    options: &Bound<'py, PyAny>,
    vehicle: Option<&Bound<'py, PyAny>>,
) -> PyResult<Inputs<'py>> {
    let opts = plan_options(options)?;
    let vehicle = vehicle.map(read_vehicle).transpose()?.unwrap_or_default();
    let layers = Layers::from_terrain(terrain)?;
    let gradient = layers.gradient_for(terrain, &vehicle)?;
    Ok((layers, gradient, opts, vehicle))
}

#[pymethods]
impl PyRouter {
    /// The graph of `optimal` for `options` and `vehicle` on `terrain`, with
    /// room for `landmarks` landmarks (none computed yet).
    #[new]
    #[pyo3(signature = (terrain, options, vehicle=None, landmarks=8))]
    fn new(
        py: Python<'_>,
        terrain: &Bound<'_, PyAny>,
        options: &Bound<'_, PyAny>,
        vehicle: Option<&Bound<'_, PyAny>>,
        landmarks: usize,
    ) -> PyResult<Self> {
        let (layers, gradient, opts, vehicle) = inputs(terrain, options, vehicle)?;
        let view = layers.view()?;
        let grad = gradient.as_ref().map(|(east, north)| Gradient { east, north });
        let inner = interruptible(py, view.shape.len(), || {
            guard(|| Router::new(&view, grad, &opts, &vehicle, landmarks))
        })?;
        Ok(Self { inner })
    }

    /// Computes the next landmark (around the map's border; its two floods on two
    /// threads when `threads >= 2`); `None` when the set is complete.
    #[pyo3(signature = (threads=2))]
    fn add_landmark(&mut self, py: Python<'_>, threads: usize) -> PyResult<Option<Cell>> {
        let inner = &mut self.inner;
        interruptible(py, usize::MAX, || guard(AssertUnwindSafe(|| inner.add_landmark(threads))))
    }

    /// The landmark cells computed so far.
    #[getter]
    fn landmarks(&self) -> Vec<Cell> {
        self.inner.landmarks().cells().to_vec()
    }

    /// The stored distances of landmark `i` (float32, rounded up): from it
    /// to every cell and from every cell to it, two rows × cols arrays.
    fn distances<'py>(&self, py: Python<'py>, i: usize) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let marks = self.inner.landmarks();
        let (fwd, bwd) = marks.distances(i).ok_or_else(|| {
            InvalidInputError::new_err(format!("no landmark {i}: {} computed", marks.cells().len()))
        })?;
        Ok((to_2d(py, fwd, marks.shape())?, to_2d(py, bwd, marks.shape())?))
    }

    /// Bytes of landmark distances per cell (4 per landmark and direction).
    #[getter]
    fn bytes_per_cell(&self) -> usize {
        self.inner.landmarks().bytes_per_cell()
    }

    /// Exact `optimal` query; returns the dict of `_core.plan`.
    fn plan<'py>(
        &self,
        py: Python<'py>,
        start: (i64, i64),
        goal: (i64, i64),
        options: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let opts = plan_options(options)?;
        let shape = self.inner.landmarks().shape();
        let (start, goal) = (cell_arg("start", start, shape)?, cell_arg("goal", goal, shape)?);
        let r = interruptible(py, shape.len(), || guard(|| self.inner.plan(start, goal, &opts)))?;
        result_dict(py, r, shape)
    }

    /// Queries on `threads` threads (`None`: all), dicts in the order of
    /// `pairs`; the first failing query's error is raised.
    #[pyo3(signature = (pairs, options, threads=None))]
    fn plan_many<'py>(
        &self,
        py: Python<'py>,
        pairs: Vec<((i64, i64), (i64, i64))>,
        options: &Bound<'py, PyAny>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyList>> {
        let opts = plan_options(options)?;
        let shape = self.inner.landmarks().shape();
        let cells = pairs
            .into_iter()
            .map(|(s, g)| Ok((cell_arg("start", s, shape)?, cell_arg("goal", g, shape)?)))
            .collect::<PyResult<Vec<_>>>()?;
        let results = interruptible(py, usize::MAX, || Ok(self.inner.plan_many(&cells, &opts, threads)))?;
        let out = PyList::empty(py);
        for r in results {
            out.append(result_dict(py, guard(|| r)?, shape)?)?;
        }
        Ok(out)
    }

    /// New obstacles (`mask`: True = now impassable): costs only increase,
    /// the landmarks are kept.
    #[allow(clippy::needless_pass_by_value)] // pyo3 hands the array over by value
    fn block(&mut self, py: Python<'_>, mask: PyReadonlyArray2<'_, bool>) -> PyResult<()> {
        check_shape("obstacles", &mask, self.inner.landmarks().shape())?;
        let mask = slice2(&mask, "obstacles")?;
        let mut inner = AssertUnwindSafe(&mut self.inner);
        py.detach(move || guard(move || inner.block(mask)))
    }

    /// Writes the landmarks to `path` (the caller makes it atomic).
    #[allow(clippy::needless_pass_by_value)] // pyo3 hands the path over by value
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| guard(|| self.inner.save(&path)))
    }

    /// A router read back from `path`, checked against `terrain`, `options`
    /// and `vehicle`.
    #[staticmethod]
    #[pyo3(signature = (path, terrain, options, vehicle=None))]
    #[allow(clippy::needless_pass_by_value)] // pyo3 hands the path over by value
    fn load(
        py: Python<'_>,
        path: PathBuf,
        terrain: &Bound<'_, PyAny>,
        options: &Bound<'_, PyAny>,
        vehicle: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (layers, gradient, opts, vehicle) = inputs(terrain, options, vehicle)?;
        let view = layers.view()?;
        let grad = gradient.as_ref().map(|(east, north)| Gradient { east, north });
        let inner = py.detach(|| guard(|| Router::load(&path, &view, grad, &opts, &vehicle)))?;
        Ok(Self { inner })
    }
}

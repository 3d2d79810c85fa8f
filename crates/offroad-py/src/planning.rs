//! `plan` and `plan_on_costmap`: terrain layers or a cost raster (numpy) →
//! core planners → dict.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2};
use offroad_core::grid::{Cell, GridShape};
use offroad_core::heading::Gradient;
use offroad_core::planners::{self, PlanResult};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::config::{cell_size, plan_options, vehicle as read_vehicle};
use crate::errors::{guard, GoalOutsideMapError, InvalidInputError, StartOutsideMapError};
use crate::interrupt::interruptible;
use crate::view::{cells_array, shape_of, slice2, to_2d, Layers};
use offroad_core::params::Vehicle;

pub(crate) fn cell_arg(what: &str, c: (i64, i64), shape: GridShape) -> PyResult<Cell> {
    let inside = |v: i64, n: usize| usize::try_from(v).ok().filter(|&u| u < n);
    if let (Some(r), Some(col)) = (inside(c.0, shape.rows), inside(c.1, shape.cols)) {
        Ok((r, col))
    } else {
        let msg = format!("{what} {c:?} is outside the map of {} rows x {} columns", shape.rows, shape.cols);
        Err(if what == "start" {
            StartOutsideMapError::new_err(msg)
        } else {
            GoalOutsideMapError::new_err(msg)
        })
    }
}

pub(crate) fn result_dict(py: Python<'_>, r: PlanResult, shape: GridShape) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("cells", cells_array(py, &r.cells)?)?;
    d.set_item("search_nodes", r.search_nodes)?;
    d.set_item("forward_nodes", r.forward_nodes)?;
    d.set_item("backward_nodes", r.backward_nodes)?;
    d.set_item("pushes", r.pushes)?;
    d.set_item("reopenings", r.reopenings)?;
    d.set_item("cost_j", r.cost_j)?;
    d.set_item("terrain_cost", r.terrain_cost)?;
    d.set_item("risk", r.risk)?;
    d.set_item("search_cost", r.search_cost)?;
    d.set_item("meeting_cell", r.meeting_cell)?;
    d.set_item("search_time_ms", r.search_time_ms)?;
    d.set_item("lower_bound", r.lower_bound)?;
    d.set_item("gap_bound", r.gap_bound)?;
    if r.closed.is_empty() {
        d.set_item("closed_by", py.None())?;
    } else {
        let a = Array2::from_shape_vec((shape.rows, shape.cols), r.closed)
            .map_err(|e| InvalidInputError::new_err(e.to_string()))?;
        d.set_item("closed_by", a.into_pyarray(py))?;
    }
    Ok(d)
}

/// Plans on the terrain layers for `vehicle` (`None`: the default vehicle;
/// it matters with `inflate_by_vehicle`). Returns a dict (see `offroad.planning`).
#[pyfunction]
#[pyo3(signature = (terrain, start, goal, options, vehicle=None))]
pub fn plan<'py>(
    py: Python<'py>,
    terrain: &Bound<'py, PyAny>,
    start: (i64, i64),
    goal: (i64, i64),
    options: &Bound<'py, PyAny>,
    vehicle: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = plan_options(options)?;
    let vehicle = vehicle.map(read_vehicle).transpose()?.unwrap_or_default();
    let layers = Layers::from_terrain(terrain)?;
    let view = layers.view()?;
    let shape = view.shape;
    let (start, goal) = (cell_arg("start", start, shape)?, cell_arg("goal", goal, shape)?);
    // The heading limits read the DEM gradient (computed only when they are on).
    let gradient = layers.gradient_for(terrain, &vehicle)?;
    let grad = gradient.as_ref().map(|(east, north)| Gradient { east, north });
    let r = interruptible(py, shape.len(), || {
        guard(|| planners::plan_with_gradient(&view, grad, start, goal, &opts, &vehicle))
    })?;
    result_dict(py, r, shape)
}

/// The impassable mask the planners search with `inflate_by_vehicle` for
/// `vehicle` (rows × cols booleans).
#[pyfunction]
pub fn inflated_mask<'py>(
    py: Python<'py>,
    terrain: &Bound<'py, PyAny>,
    vehicle: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let vehicle: Vehicle = read_vehicle(vehicle)?;
    let layers = Layers::from_terrain(terrain)?;
    let view = layers.view()?;
    let mask = py.detach(|| {
        guard(|| {
            vehicle.validate()?;
            Ok(planners::inflated_mask(&view, vehicle.required_clearance_m()))
        })
    })?;
    to_2d(py, mask, view.shape)
}

/// Exact search on a user's cost raster of cells `cell_size_m = (dx, dy)`
/// metres (lengths and costs in metres). Returns a dict (see `offroad.planning`).
#[pyfunction]
#[pyo3(signature = (cost, start, goal, corner_cutting, options, cell_size_m=(1.0, 1.0)))]
#[allow(clippy::needless_pass_by_value)] // pyo3 hands the array over by value
pub fn plan_on_costmap<'py>(
    py: Python<'py>,
    cost: PyReadonlyArray2<'py, f64>,
    start: (i64, i64),
    goal: (i64, i64),
    corner_cutting: bool,
    options: &Bound<'py, PyAny>,
    cell_size_m: (f64, f64),
) -> PyResult<Bound<'py, PyDict>> {
    let opts = plan_options(options)?;
    let cell = cell_size("cell_size_m", cell_size_m)?;
    let shape = shape_of(&cost);
    let data = slice2(&cost, "cost")?;
    let (start, goal) = (cell_arg("start", start, shape)?, cell_arg("goal", goal, shape)?);
    let r = interruptible(py, shape.len(), || {
        guard(|| planners::plan_on_costmap(data, shape, start, goal, cell, corner_cutting, &opts))
    })?;
    result_dict(py, r, shape)
}

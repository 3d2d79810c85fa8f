//! `plan` and `plan_on_costmap`: terrain layers (numpy) → core planners → dict.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2, PyUntypedArrayMethods};
use offroad_core::grid::{Cell, CellSize, GridShape};
use offroad_core::planners::{self, PlanOptions, PlanResult, PlannerKind};
use offroad_core::terrain::TerrainView;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{guard, to_py, InvalidInputError};
use crate::terrain::slice2;

fn opt<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<T> {
    obj.getattr(name)?.extract::<T>().map_err(Into::into)
}

/// Reads an `offroad.PlanOptions` (same field names as the Rust struct).
pub fn plan_options(obj: &Bound<'_, PyAny>) -> PyResult<PlanOptions> {
    let planner: String = opt(obj, "planner")?;
    Ok(PlanOptions {
        planner: PlannerKind::parse(&planner).map_err(to_py)?,
        alpha: opt(obj, "alpha")?,
        beta: opt(obj, "beta")?,
        gamma: opt(obj, "gamma")?,
        w: opt(obj, "w")?,
        g_balance: opt(obj, "g_balance")?,
        safety_distance_m: opt(obj, "safety_distance_m")?,
        bidirectional: opt(obj, "bidirectional")?,
        variable_neighbourhood: opt(obj, "variable_neighbourhood")?,
        exponential_weighting: opt(obj, "exponential_weighting")?,
        risk_weight: opt(obj, "risk_weight")?,
        max_expansions: opt(obj, "max_expansions")?,
        max_time_ms: opt(obj, "max_time_ms")?,
        record_closed: opt(obj, "record_closed")?,
        optimal_neighbourhood: opt(obj, "optimal_neighbourhood")?,
    })
}

fn cell_arg(what: &str, c: (i64, i64), shape: GridShape) -> PyResult<Cell> {
    let inside = |v: i64, n: usize| usize::try_from(v).ok().filter(|&u| u < n);
    if let (Some(r), Some(col)) = (inside(c.0, shape.rows), inside(c.1, shape.cols)) {
        Ok((r, col))
    } else {
        let msg = format!("{what} {c:?} is outside the map of {} rows x {} columns", shape.rows, shape.cols);
        Err(if what == "start" {
            crate::errors::StartOutsideMapError::new_err(msg)
        } else {
            crate::errors::GoalOutsideMapError::new_err(msg)
        })
    }
}

fn result_dict(py: Python<'_>, r: PlanResult, shape: GridShape) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let n = r.cells.len();
    let mut flat = Vec::with_capacity(2 * n);
    for &(a, b) in &r.cells {
        flat.push(a as i64);
        flat.push(b as i64);
    }
    let cells =
        Array2::from_shape_vec((n, 2), flat).map_err(|e| InvalidInputError::new_err(e.to_string()))?;
    d.set_item("cells", cells.into_pyarray(py))?;
    d.set_item("search_nodes", r.search_nodes)?;
    d.set_item("forward_nodes", r.forward_nodes)?;
    d.set_item("backward_nodes", r.backward_nodes)?;
    d.set_item("pushes", r.pushes)?;
    d.set_item("reopenings", r.reopenings)?;
    d.set_item("cost_J", r.cost_j)?;
    d.set_item("terrain_cost", r.terrain_cost)?;
    d.set_item("risk", r.risk)?;
    d.set_item("search_cost", r.search_cost)?;
    d.set_item("meeting_cell", r.meeting_cell)?;
    d.set_item("search_time_ms", r.search_time_ms)?;
    if r.closed.is_empty() {
        d.set_item("closed_by", py.None())?;
    } else {
        let a = Array2::from_shape_vec((shape.rows, shape.cols), r.closed)
            .map_err(|e| InvalidInputError::new_err(e.to_string()))?;
        d.set_item("closed_by", a.into_pyarray(py))?;
    }
    Ok(d)
}

/// Plans on the terrain layers. Returns a dict (see `offroad.planning`).
#[pyfunction]
#[pyo3(signature = (elevation, theta, impassable, surface_cost, slope_penalty, potential, dx, dy, start, goal, options))]
#[allow(clippy::needless_pass_by_value)]
pub fn plan<'py>(
    py: Python<'py>,
    elevation: PyReadonlyArray2<'py, f64>,
    theta: PyReadonlyArray2<'py, f64>,
    impassable: PyReadonlyArray2<'py, bool>,
    surface_cost: PyReadonlyArray2<'py, f64>,
    slope_penalty: PyReadonlyArray2<'py, f64>,
    potential: PyReadonlyArray2<'py, f64>,
    dx: f64,
    dy: f64,
    start: (i64, i64),
    goal: (i64, i64),
    options: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = plan_options(options)?;
    let s = elevation.shape();
    let shape = GridShape::new(s[0], s[1]);
    let cell = CellSize::new(dx, dy).map_err(to_py)?;
    let view = TerrainView::new(
        shape,
        cell,
        slice2(&elevation, "elevation")?,
        slice2(&theta, "theta")?,
        slice2(&impassable, "impassable")?,
        slice2(&surface_cost, "surface_cost")?,
        slice2(&slope_penalty, "slope_penalty")?,
        slice2(&potential, "potential")?,
    )
    .map_err(to_py)?;
    let (start, goal) = (cell_arg("start", start, shape)?, cell_arg("goal", goal, shape)?);
    let r = py.detach(|| guard(|| planners::plan(&view, start, goal, &opts)))?;
    result_dict(py, r, shape)
}

/// Exact search on a user's cost raster. Returns a dict (see `offroad.planning`).
#[pyfunction]
#[pyo3(signature = (cost, start, goal, corner_cutting, options))]
#[allow(clippy::needless_pass_by_value)]
pub fn plan_on_costmap<'py>(
    py: Python<'py>,
    cost: PyReadonlyArray2<'py, f64>,
    start: (i64, i64),
    goal: (i64, i64),
    corner_cutting: bool,
    options: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = plan_options(options)?;
    let s = cost.shape();
    let shape = GridShape::new(s[0], s[1]);
    let data = slice2(&cost, "cost")?;
    let (start, goal) = (cell_arg("start", start, shape)?, cell_arg("goal", goal, shape)?);
    let r =
        py.detach(|| guard(|| planners::plan_on_costmap(data, shape, start, goal, corner_cutting, &opts)))?;
    result_dict(py, r, shape)
}

//! `plan` and `plan_on_costmap`: terrain layers (numpy) → core planners → dict.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2, PyUntypedArrayMethods};
use offroad_core::grid::{Cell, GridShape};
use offroad_core::planners::{self, PlanOptions, PlanResult, PlannerKind};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{guard, to_py, InvalidInputError};
use crate::terrain::slice2;
use crate::view::{field, Layers};

/// Reads an `offroad.PlanOptions` (same field names as the Rust struct).
pub fn plan_options(obj: &Bound<'_, PyAny>) -> PyResult<PlanOptions> {
    let planner: String = field(obj, "planner")?;
    Ok(PlanOptions {
        planner: PlannerKind::parse(&planner).map_err(to_py)?,
        alpha: field(obj, "alpha")?,
        beta: field(obj, "beta")?,
        gamma: field(obj, "gamma")?,
        w: field(obj, "w")?,
        g_balance: field(obj, "g_balance")?,
        safety_distance_m: field(obj, "safety_distance_m")?,
        bidirectional: field(obj, "bidirectional")?,
        variable_neighbourhood: field(obj, "variable_neighbourhood")?,
        exponential_weighting: field(obj, "exponential_weighting")?,
        risk_weight: field(obj, "risk_weight")?,
        max_expansions: field(obj, "max_expansions")?,
        max_time_ms: field(obj, "max_time_ms")?,
        record_closed: field(obj, "record_closed")?,
        optimal_neighbourhood: field(obj, "optimal_neighbourhood")?,
        parallel: field(obj, "parallel")?,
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
    d.set_item("cost_j", r.cost_j)?;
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
#[pyo3(signature = (terrain, start, goal, options))]
#[allow(clippy::needless_pass_by_value)]
pub fn plan<'py>(
    py: Python<'py>,
    terrain: &Bound<'py, PyAny>,
    start: (i64, i64),
    goal: (i64, i64),
    options: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = plan_options(options)?;
    let layers = Layers::from_terrain(terrain)?;
    let view = layers.view()?;
    let shape = view.shape;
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

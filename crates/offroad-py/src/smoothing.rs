//! `smooth_path`, `evaluate_cells`, `evaluate_points`: a path (numpy) → core
//! filtering, smoothing and metrics → dicts.

use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use offroad_core::grid::{Cell, GridShape};
use offroad_core::heading::{Gradient, Heading};
use offroad_core::metrics::{self, PathMetrics};
use offroad_core::smooth::{self, Smoother, ViolationKind};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{guard, to_py, InvalidInputError};
use crate::view::{array1, cells_array, slice2, Layers};

fn cells_of(a: &PyReadonlyArray2<'_, i64>, shape: GridShape) -> PyResult<Vec<Cell>> {
    let s = a.shape();
    if s[1] != 2 || s[0] == 0 {
        return Err(InvalidInputError::new_err(format!(
            "a path must be a non-empty n x 2 array of (row, col), got shape ({}, {})",
            s[0], s[1]
        )));
    }
    let flat = slice2(a, "path")?;
    flat.chunks_exact(2)
        .map(|p| match (usize::try_from(p[0]), usize::try_from(p[1])) {
            (Ok(r), Ok(c)) if r < shape.rows && c < shape.cols => Ok((r, c)),
            _ => Err(InvalidInputError::new_err(format!(
                "path cell ({}, {}) is outside the map of {} rows x {} columns",
                p[0], p[1], shape.rows, shape.cols
            ))),
        })
        .collect()
}

fn kind_name(k: ViolationKind) -> &'static str {
    match k {
        ViolationKind::Curvature => "curvature",
        ViolationKind::Clearance => "clearance",
        ViolationKind::Cost => "cost",
        ViolationKind::Collision => "collision",
        ViolationKind::PitchUp => "pitch_up",
        ViolationKind::PitchDown => "pitch_down",
        ViolationKind::Roll => "roll",
    }
}

/// Filters and smooths a grid path. Returns a dict (see `offroad.smoothing`).
#[pyfunction]
#[pyo3(signature = (terrain, cells, vehicle, smoother, filter_params, smooth_params))]
#[allow(clippy::needless_pass_by_value)] // pyo3 hands the array over by value
pub fn smooth_path<'py>(
    py: Python<'py>,
    terrain: &Bound<'py, PyAny>,
    cells: PyReadonlyArray2<'py, i64>,
    vehicle: &Bound<'py, PyAny>,
    smoother: &str,
    filter_params: &Bound<'py, PyAny>,
    smooth_params: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let layers = Layers::from_terrain(terrain)?;
    let view = layers.view()?;
    let path = cells_of(&cells, view.shape)?;
    let vehicle = crate::config::vehicle(vehicle)?;
    let smoother = Smoother::parse(smoother).map_err(to_py)?;
    let filter = crate::config::filter_params(filter_params)?;
    let params = crate::config::smooth_params(smooth_params)?;
    let gradient = if vehicle.heading_limits().limits_on() { Some(layers.gradient(terrain)?) } else { None };
    let heading = gradient.as_ref().map(|(east, north)| Heading {
        gradient: Gradient { east, north },
        limits: vehicle.heading_limits(),
    });
    let r = py.detach(|| {
        guard(|| {
            smooth::smooth_path_with_heading(
                &view,
                heading.as_ref(),
                &path,
                &vehicle,
                smoother,
                &filter,
                &params,
            )
        })
    })?;
    let d = PyDict::new(py);
    d.set_item("key_cells", cells_array(py, &r.key_cells)?)?;
    d.set_item("x", array1(py, r.x))?;
    d.set_item("y", array1(py, r.y))?;
    d.set_item("z", array1(py, r.z))?;
    d.set_item("heading", array1(py, r.heading))?;
    d.set_item("curvature", array1(py, r.curvature))?;
    d.set_item("s", array1(py, r.s))?;
    d.set_item("feasible", r.feasible)?;
    let v: Vec<(usize, &str, f64, f64)> =
        r.violations.iter().map(|v| (v.sample, kind_name(v.kind), v.value, v.limit)).collect();
    d.set_item("violations", v)?;
    d.set_item("filter_time_ms", r.filter_time_ms)?;
    d.set_item("smooth_time_ms", r.smooth_time_ms)?;
    d.set_item("sample_spacing_m", r.sample_spacing_m)?;
    Ok(d)
}

fn metrics_dict(py: Python<'_>, m: PathMetrics) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("length_2d_m", m.length_2d_m)?;
    d.set_item("length_3d_m", m.length_3d_m)?;
    d.set_item("max_slope_percent", m.max_slope_percent)?;
    d.set_item("max_turn_deg", m.max_turn_deg)?;
    d.set_item("max_curvature", m.max_curvature)?;
    d.set_item("max_steering_deg", m.max_steering_deg)?;
    d.set_item("terrain_cost", m.terrain_cost)?;
    d.set_item("cost_j", m.cost_j)?;
    d.set_item("risk", m.risk)?;
    d.set_item("min_clearance_m", m.min_clearance_m)?;
    d.set_item("max_pitch_up_percent", m.max_pitch_up_percent)?;
    d.set_item("max_pitch_down_percent", m.max_pitch_down_percent)?;
    d.set_item("max_roll_percent", m.max_roll_percent)?;
    d.set_item("profile_s", array1(py, m.profile_s))?;
    d.set_item("profile_kappa", array1(py, m.profile_kappa))?;
    Ok(d)
}

/// Metrics of a grid path with the exact D4 cost of each move.
#[pyfunction]
#[pyo3(signature = (terrain, cells, vehicle, risk_weight))]
#[allow(clippy::needless_pass_by_value)] // pyo3 hands the array over by value
pub fn evaluate_cells<'py>(
    py: Python<'py>,
    terrain: &Bound<'py, PyAny>,
    cells: PyReadonlyArray2<'py, i64>,
    vehicle: &Bound<'py, PyAny>,
    risk_weight: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let layers = Layers::from_terrain(terrain)?;
    let view = layers.view()?;
    let path = cells_of(&cells, view.shape)?;
    let vehicle = crate::config::vehicle(vehicle)?;
    let (east, north) = layers.gradient(terrain)?;
    let grad = Some(Gradient { east: &east, north: &north });
    let m = py.detach(|| {
        guard(|| metrics::evaluate_cells_with_gradient(&view, grad, &path, &vehicle, risk_weight))
    })?;
    metrics_dict(py, m)
}

/// Metrics of a polyline of points in local metres (origin = the DEM's top-left corner).
#[pyfunction]
#[pyo3(signature = (terrain, points, vehicle, risk_weight))]
#[allow(clippy::needless_pass_by_value)] // pyo3 hands the array over by value
pub fn evaluate_points<'py>(
    py: Python<'py>,
    terrain: &Bound<'py, PyAny>,
    points: PyReadonlyArray2<'py, f64>,
    vehicle: &Bound<'py, PyAny>,
    risk_weight: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let layers = Layers::from_terrain(terrain)?;
    let view = layers.view()?;
    let s = points.shape();
    if s[1] != 2 || s[0] == 0 {
        return Err(InvalidInputError::new_err(format!(
            "points must be a non-empty n x 2 array, got shape ({}, {})",
            s[0], s[1]
        )));
    }
    let pts: Vec<(f64, f64)> = slice2(&points, "points")?.chunks_exact(2).map(|p| (p[0], p[1])).collect();
    let vehicle = crate::config::vehicle(vehicle)?;
    let (east, north) = layers.gradient(terrain)?;
    let grad = Some(Gradient { east: &east, north: &north });
    let m =
        py.detach(|| guard(|| metrics::evaluate_with_gradient(&view, grad, &pts, &vehicle, risk_weight)))?;
    metrics_dict(py, m)
}

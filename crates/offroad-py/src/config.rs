//! Python config objects → core structs: every reader of the binding. The
//! Python dataclasses carry the same field names as the Rust structs (a test
//! keeps the two in step); the fields are read by name, so a renamed field
//! fails loudly here and in `tests/test_config.py`.

use offroad_core::grid::CellSize;
use offroad_core::params::{CostParams, SlopeMethod, SurfaceClass, UndulationMethod, Vehicle};
use offroad_core::planners::{OptimalNeighbourhood, PlanOptions, PlannerKind};
use offroad_core::smooth::{FilterParams, SmoothParams};
use pyo3::prelude::*;

use crate::errors::{to_py, InvalidParameterError};

/// Reads an attribute of a Python object and converts it.
pub fn field<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<T> {
    obj.getattr(name)?.extract::<T>().map_err(Into::into)
}

/// Reads a config field: a value the Rust field cannot hold (a negative
/// count, a string for a number) is an `InvalidParameterError` naming the
/// field; a missing attribute stays an `AttributeError`.
fn param<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<T> {
    let value = obj.getattr(name)?;
    value.extract::<T>().map_err(|e| {
        let e: PyErr = e.into();
        match value.repr() {
            Ok(repr) => InvalidParameterError::new_err(format!("{name} cannot be {repr}: {e}")),
            Err(repr_error) => repr_error,
        }
    })
}

/// Reads `max_expansions`: `None` or a count of at least 1 (0 is refused by
/// the core's check, a negative or huge integer here, with the same rule).
fn max_expansions(obj: &Bound<'_, PyAny>) -> PyResult<Option<u64>> {
    let value = obj.getattr("max_expansions")?;
    value.extract::<Option<u64>>().map_err(|_| match value.repr() {
        Ok(repr) => InvalidParameterError::new_err(format!("max_expansions must be at least 1, got {repr}")),
        Err(repr_error) => repr_error,
    })
}

/// Reads an `offroad.CostParams` (or any object with its fields).
pub fn cost_params(obj: &Bound<'_, PyAny>) -> PyResult<CostParams> {
    let mut surfaces = Vec::new();
    for s in obj.getattr("surfaces")?.try_iter()? {
        let s = s?;
        surfaces.push(SurfaceClass {
            name: param(&s, "name")?,
            code: param(&s, "code")?,
            fr_min: param(&s, "fr_min")?,
            fr_max: param(&s, "fr_max")?,
            k0: param(&s, "k0")?,
        });
    }
    let slope: String = param(obj, "slope_method")?;
    let und: String = param(obj, "undulation_method")?;
    let params = CostParams {
        c: param(obj, "c")?,
        k: param(obj, "k")?,
        epsilon: param(obj, "epsilon")?,
        rho_obs_m: param(obj, "rho_obs_m")?,
        rho_und_m: param(obj, "rho_und_m")?,
        undulation_threshold_m: param(obj, "undulation_threshold_m")?,
        max_gradeability_percent: param(obj, "max_gradeability_percent")?,
        water_level_m: param(obj, "water_level_m")?,
        surfaces,
        default_surface: param(obj, "default_surface")?,
        slope_method: SlopeMethod::parse(&slope).map_err(to_py)?,
        undulation_method: UndulationMethod::parse(&und).map_err(to_py)?,
    };
    Ok(params)
}

/// Reads an `offroad.Vehicle`.
pub fn vehicle(obj: &Bound<'_, PyAny>) -> PyResult<Vehicle> {
    Ok(Vehicle {
        width_m: param(obj, "width_m")?,
        wheelbase_m: param(obj, "wheelbase_m")?,
        max_steering_deg: param(obj, "max_steering_deg")?,
        max_curvature_per_m: param(obj, "max_curvature_per_m")?,
        safety_distance_m: param(obj, "safety_distance_m")?,
        max_pitch_up_percent: param(obj, "max_pitch_up_percent")?,
        max_pitch_down_percent: param(obj, "max_pitch_down_percent")?,
        max_roll_percent: param(obj, "max_roll_percent")?,
        roll_penalty: param(obj, "roll_penalty")?,
    })
}

/// Reads `optimal_neighbourhood`, the Python int 8 or 24.
fn optimal_neighbourhood(obj: &Bound<'_, PyAny>) -> PyResult<OptimalNeighbourhood> {
    let value = obj.getattr("optimal_neighbourhood")?;
    match value.extract::<i64>() {
        Ok(count) => OptimalNeighbourhood::from_count(count).map_err(to_py),
        Err(_) => Err(InvalidParameterError::new_err(format!(
            "optimal_neighbourhood must be 8 or 24, got {}",
            value.repr()?
        ))),
    }
}

/// Reads an `offroad.PlanOptions` (same field names as the Rust struct).
pub fn plan_options(obj: &Bound<'_, PyAny>) -> PyResult<PlanOptions> {
    let planner: String = param(obj, "planner")?;
    Ok(PlanOptions {
        planner: PlannerKind::parse(&planner).map_err(to_py)?,
        alpha: param(obj, "alpha")?,
        beta: param(obj, "beta")?,
        gamma: param(obj, "gamma")?,
        w: param(obj, "w")?,
        g_balance: param(obj, "g_balance")?,
        safety_distance_m: param(obj, "safety_distance_m")?,
        bidirectional: param(obj, "bidirectional")?,
        variable_neighbourhood: param(obj, "variable_neighbourhood")?,
        exponential_weighting: param(obj, "exponential_weighting")?,
        risk_weight: param(obj, "risk_weight")?,
        max_expansions: max_expansions(obj)?,
        max_time_ms: param(obj, "max_time_ms")?,
        record_closed: param(obj, "record_closed")?,
        optimal_neighbourhood: optimal_neighbourhood(obj)?,
        parallel: param(obj, "parallel")?,
        inflate_by_vehicle: param(obj, "inflate_by_vehicle")?,
        suboptimality: param(obj, "suboptimality")?,
    })
}

/// Reads an `offroad.FilterParams` (the deprecated `clearance_cells` too: it
/// is still accepted and validated).
#[allow(deprecated)]
pub fn filter_params(obj: &Bound<'_, PyAny>) -> PyResult<FilterParams> {
    Ok(FilterParams {
        clearance_cells: param(obj, "clearance_cells")?,
        cost_ratio_max: param(obj, "cost_ratio_max")?,
        max_turn_deg: param(obj, "max_turn_deg")?,
        cost_step_cells: param(obj, "cost_step_cells")?,
    })
}

/// Reads an `offroad.SmoothParams` (the deprecated `clearance_cells` too).
#[allow(deprecated)]
pub fn smooth_params(obj: &Bound<'_, PyAny>) -> PyResult<SmoothParams> {
    Ok(SmoothParams {
        sample_spacing_m: param(obj, "sample_spacing_m")?,
        alpha_start: param(obj, "alpha_start")?,
        alpha_step: param(obj, "alpha_step")?,
        alpha_min: param(obj, "alpha_min")?,
        clearance_cells: param(obj, "clearance_cells")?,
        cost_ratio_max: param(obj, "cost_ratio_max")?,
        g2_start_kappa_fraction: param(obj, "g2_start_kappa_fraction")?,
        repair_corners: param(obj, "repair_corners")?,
    })
}

/// A cell size argument `(dx, dy)` in metres: both finite and positive, else
/// `InvalidParameterError` naming the argument.
pub fn cell_size(what: &str, (dx, dy): (f64, f64)) -> PyResult<CellSize> {
    if [dx, dy].iter().all(|v| v.is_finite() && *v > 0.0) {
        CellSize::new(dx, dy).map_err(to_py)
    } else {
        Err(InvalidParameterError::new_err(format!(
            "{what} must be a pair of finite numbers of metres > 0, got ({dx}, {dy})"
        )))
    }
}

/// Validates a `CostParams` with the core's rules (the dataclass calls this).
#[pyfunction]
pub fn validate_cost_params(obj: &Bound<'_, PyAny>) -> PyResult<()> {
    cost_params(obj)?.validate().map_err(to_py)
}

/// Validates a `Vehicle` with the core's rules (the dataclass calls this).
#[pyfunction]
pub fn validate_vehicle(obj: &Bound<'_, PyAny>) -> PyResult<()> {
    vehicle(obj)?.validate().map_err(to_py)
}

/// Validates a `PlanOptions` with the core's rules (planner name, weights,
/// limits, `optimal_neighbourhood`).
#[pyfunction]
pub fn validate_plan_options(obj: &Bound<'_, PyAny>) -> PyResult<()> {
    offroad_core::planners::validate_options(&plan_options(obj)?).map_err(to_py)
}

/// Validates a `FilterParams` with the core's rules.
#[pyfunction]
pub fn validate_filter_params(obj: &Bound<'_, PyAny>) -> PyResult<()> {
    filter_params(obj)?.validate().map_err(to_py)
}

/// Validates a `SmoothParams` with the core's rules.
#[pyfunction]
pub fn validate_smooth_params(obj: &Bound<'_, PyAny>) -> PyResult<()> {
    smooth_params(obj)?.validate().map_err(to_py)
}

/// The `Debug` text of the core's default configs, from which tests read the
/// Rust field names and default values.
#[pyfunction]
pub fn core_defaults_debug() -> Vec<(String, String)> {
    vec![
        ("CostParams".to_string(), format!("{:?}", CostParams::default())),
        ("Vehicle".to_string(), format!("{:?}", Vehicle::default())),
        ("PlanOptions".to_string(), format!("{:?}", PlanOptions::default())),
        ("FilterParams".to_string(), format!("{:?}", FilterParams::default())),
        ("SmoothParams".to_string(), format!("{:?}", SmoothParams::default())),
    ]
}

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

/// Reads an `offroad.CostParams` (or any object with its fields).
pub fn cost_params(obj: &Bound<'_, PyAny>) -> PyResult<CostParams> {
    let mut surfaces = Vec::new();
    for s in obj.getattr("surfaces")?.try_iter()? {
        let s = s?;
        surfaces.push(SurfaceClass {
            name: field(&s, "name")?,
            code: field(&s, "code")?,
            fr_min: field(&s, "fr_min")?,
            fr_max: field(&s, "fr_max")?,
            k0: field(&s, "k0")?,
        });
    }
    let slope: String = field(obj, "slope_method")?;
    let und: String = field(obj, "undulation_method")?;
    let params = CostParams {
        c: field(obj, "c")?,
        k: field(obj, "k")?,
        epsilon: field(obj, "epsilon")?,
        rho_obs_m: field(obj, "rho_obs_m")?,
        rho_und_m: field(obj, "rho_und_m")?,
        undulation_threshold_m: field(obj, "undulation_threshold_m")?,
        max_gradeability_percent: field(obj, "max_gradeability_percent")?,
        water_level_m: field(obj, "water_level_m")?,
        surfaces,
        default_surface: field(obj, "default_surface")?,
        slope_method: SlopeMethod::parse(&slope).map_err(to_py)?,
        undulation_method: UndulationMethod::parse(&und).map_err(to_py)?,
    };
    Ok(params)
}

/// Reads an `offroad.Vehicle`.
pub fn vehicle(obj: &Bound<'_, PyAny>) -> PyResult<Vehicle> {
    Ok(Vehicle {
        width_m: field(obj, "width_m")?,
        wheelbase_m: field(obj, "wheelbase_m")?,
        max_steering_deg: field(obj, "max_steering_deg")?,
        max_curvature_per_m: field(obj, "max_curvature_per_m")?,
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
        optimal_neighbourhood: optimal_neighbourhood(obj)?,
        parallel: field(obj, "parallel")?,
    })
}

/// Reads an `offroad.FilterParams`.
pub fn filter_params(obj: &Bound<'_, PyAny>) -> PyResult<FilterParams> {
    Ok(FilterParams {
        clearance_cells: field(obj, "clearance_cells")?,
        cost_ratio_max: field(obj, "cost_ratio_max")?,
        max_turn_deg: field(obj, "max_turn_deg")?,
        cost_step_cells: field(obj, "cost_step_cells")?,
    })
}

/// Reads an `offroad.SmoothParams`.
pub fn smooth_params(obj: &Bound<'_, PyAny>) -> PyResult<SmoothParams> {
    Ok(SmoothParams {
        sample_spacing_m: field(obj, "sample_spacing_m")?,
        alpha_start: field(obj, "alpha_start")?,
        alpha_step: field(obj, "alpha_step")?,
        alpha_min: field(obj, "alpha_min")?,
        clearance_cells: field(obj, "clearance_cells")?,
        cost_ratio_max: field(obj, "cost_ratio_max")?,
        g2_start_kappa_fraction: field(obj, "g2_start_kappa_fraction")?,
        repair_corners: field(obj, "repair_corners")?,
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

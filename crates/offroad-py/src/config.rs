//! Python config objects → core structs. The Python dataclasses carry the
//! same field names as the Rust structs (STYLE habit 4); the fields are read
//! by name, so a renamed field fails loudly here and in `tests/test_config.py`.

use offroad_core::params::{CostParams, SlopeMethod, SurfaceClass, UndulationMethod, Vehicle};
use pyo3::prelude::*;

use crate::errors::to_py;
use crate::view::field;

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

/// The `Debug` text of the core's default configs, from which tests read the
/// Rust field names and default values.
#[pyfunction]
pub fn core_defaults_debug() -> Vec<(String, String)> {
    vec![
        ("CostParams".to_string(), format!("{:?}", CostParams::default())),
        ("Vehicle".to_string(), format!("{:?}", Vehicle::default())),
        ("PlanOptions".to_string(), format!("{:?}", offroad_core::planners::PlanOptions::default())),
    ]
}

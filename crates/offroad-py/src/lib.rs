//! The native module `offroad._core`: numpy arrays in → `offroad-core` → numpy
//! arrays out, with errors mapped to the `offroad.OffroadError` hierarchy.
//! No algorithm lives here: each function extracts its arguments, runs one
//! core function with the GIL released, and converts the result.
//!
//! `config` reads the Python config objects, `view` converts arrays and
//! borrows the terrain layers, `errors` maps errors and guards panics;
//! `terrain`, `planning`, `smoothing` and `asc` hold the functions.

use offroad_core::planners::moves;
use pyo3::prelude::*;

mod asc;
mod config;
mod errors;
mod interrupt;
mod planning;
mod router;
mod smoothing;
mod surface;
mod terrain;
mod view;

/// The native module. Its public face is the `offroad` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_function(wrap_pyfunction!(config::validate_cost_params, m)?)?;
    m.add_function(wrap_pyfunction!(config::validate_vehicle, m)?)?;
    m.add_function(wrap_pyfunction!(config::validate_plan_options, m)?)?;
    m.add_function(wrap_pyfunction!(config::validate_filter_params, m)?)?;
    m.add_function(wrap_pyfunction!(config::validate_smooth_params, m)?)?;
    m.add_function(wrap_pyfunction!(config::core_defaults_debug, m)?)?;
    m.add_function(wrap_pyfunction!(terrain::build_terrain, m)?)?;
    m.add_function(wrap_pyfunction!(terrain::terrain_bytes_estimate, m)?)?;
    m.add_function(wrap_pyfunction!(planning::plan, m)?)?;
    m.add_function(wrap_pyfunction!(planning::inflated_mask, m)?)?;
    m.add_function(wrap_pyfunction!(planning::plan_on_costmap, m)?)?;
    m.add_class::<router::PyRouter>()?;
    // The 24 moves of `optimal` in the core's order (the 8 neighbours first): the
    // steps of the cost surfaces' direction codes.
    let steps: Vec<(isize, isize)> = moves::EIGHT.iter().chain(moves::RING16.iter()).copied().collect();
    m.add("STEPS_24", steps)?;
    m.add_function(wrap_pyfunction!(surface::cost_surface, m)?)?;
    m.add_function(wrap_pyfunction!(surface::cost_surface_on_costmap, m)?)?;
    m.add_function(wrap_pyfunction!(surface::flood_window, m)?)?;
    m.add_function(wrap_pyfunction!(smoothing::smooth_path, m)?)?;
    m.add_function(wrap_pyfunction!(smoothing::evaluate_cells, m)?)?;
    m.add_function(wrap_pyfunction!(smoothing::evaluate_points, m)?)?;
    m.add_function(wrap_pyfunction!(asc::parse_asc, m)?)?;
    Ok(())
}

//! `build_terrain`: numpy DEM (+ optional rasters) → every layer as numpy arrays.

use numpy::PyReadonlyArray2;
use offroad_core::grid::{CellSize, GridShape};
use offroad_core::terrain::{self, TerrainInput};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{guard, to_py};
use crate::interrupt::interruptible;
use crate::view::{check_shape, shape_of, slice2, to_2d};

/// Builds all terrain layers of a DEM with cells of `cell_size_m = (dx, dy)`
/// metres; returns a dict of name → 2-D array.
#[pyfunction]
#[pyo3(signature = (elevation, cell_size_m, params, seed, surface=None, rolling_resistance=None, obstacles=None))]
#[allow(clippy::needless_pass_by_value)] // pyo3 hands the arrays over by value
pub fn build_terrain<'py>(
    elevation: PyReadonlyArray2<'py, f64>,
    cell_size_m: (f64, f64),
    params: &Bound<'py, PyAny>,
    seed: u64,
    surface: Option<PyReadonlyArray2<'py, u8>>,
    rolling_resistance: Option<PyReadonlyArray2<'py, f64>>,
    obstacles: Option<PyReadonlyArray2<'py, bool>>,
) -> PyResult<Bound<'py, PyDict>> {
    let py = params.py();
    let params = crate::config::cost_params(params)?;
    let shape = shape_of(&elevation);
    let cell = CellSize::new(cell_size_m.0, cell_size_m.1).map_err(to_py)?;
    if let Some(a) = &surface {
        check_shape("surface", a, shape)?;
    }
    if let Some(a) = &rolling_resistance {
        check_shape("rolling_resistance", a, shape)?;
    }
    if let Some(a) = &obstacles {
        check_shape("obstacles", a, shape)?;
    }
    let input = TerrainInput {
        shape,
        cell,
        elevation: slice2(&elevation, "elevation")?,
        surface: surface.as_ref().map(|a| slice2(a, "surface")).transpose()?,
        rolling_resistance: rolling_resistance
            .as_ref()
            .map(|a| slice2(a, "rolling_resistance"))
            .transpose()?,
        obstacles: obstacles.as_ref().map(|a| slice2(a, "obstacles")).transpose()?,
    };
    // Ctrl-C stops the build between its stages (and inside the potential's tiles).
    let t = interruptible(py, shape.len(), || guard(|| terrain::build_terrain(&input, &params, seed)))?;
    let out = PyDict::new(py);
    out.set_item("slope_percent", to_2d(py, t.slope_percent, shape)?)?;
    out.set_item("theta", to_2d(py, t.theta, shape)?)?;
    out.set_item("impassable", to_2d(py, t.impassable, shape)?)?;
    out.set_item("surface", to_2d(py, t.surface, shape)?)?;
    out.set_item("rolling_resistance", to_2d(py, t.rolling_resistance, shape)?)?;
    out.set_item("surface_cost", to_2d(py, t.surface_cost, shape)?)?;
    out.set_item("slope_penalty", to_2d(py, t.slope_penalty, shape)?)?;
    out.set_item("sigma", to_2d(py, t.sigma, shape)?)?;
    out.set_item("roughness", to_2d(py, t.roughness, shape)?)?;
    out.set_item("undulating", to_2d(py, t.undulating, shape)?)?;
    out.set_item("potential", to_2d(py, t.potential, shape)?)?;
    Ok(out)
}

/// Peak bytes `build_terrain` needs for a DEM of this shape.
#[pyfunction]
pub fn terrain_bytes_estimate(rows: usize, cols: usize) -> u64 {
    terrain::estimate_bytes(GridShape::new(rows, cols))
}

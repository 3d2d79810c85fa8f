//! `build_terrain`: numpy DEM (+ optional rasters) → every layer as numpy arrays.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2, PyUntypedArrayMethods};
use offroad_core::grid::{CellSize, GridShape};
use offroad_core::terrain::{self, TerrainInput};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{guard, to_py, InvalidInputError};

/// A contiguous slice of a read-only 2-D array, or a clear error.
pub fn slice2<'a, T: numpy::Element>(a: &'a PyReadonlyArray2<'_, T>, what: &str) -> PyResult<&'a [T]> {
    a.as_slice().map_err(|_| InvalidInputError::new_err(format!("{what} must be a C-contiguous array")))
}

fn shape_of<T: numpy::Element>(a: &PyReadonlyArray2<'_, T>) -> GridShape {
    let s = a.shape();
    GridShape::new(s[0], s[1])
}

fn check_shape<T: numpy::Element>(what: &str, a: &PyReadonlyArray2<'_, T>, shape: GridShape) -> PyResult<()> {
    let s = shape_of(a);
    if s == shape {
        Ok(())
    } else {
        Err(InvalidInputError::new_err(format!(
            "{what} has shape ({}, {}) but the DEM has shape ({}, {})",
            s.rows, s.cols, shape.rows, shape.cols
        )))
    }
}

fn to_2d<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
    shape: GridShape,
) -> PyResult<Bound<'py, PyAny>> {
    let a = Array2::from_shape_vec((shape.rows, shape.cols), v)
        .map_err(|e| InvalidInputError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py).into_any())
}

/// Builds all terrain layers; returns a dict of name → 2-D array.
#[pyfunction]
#[pyo3(signature = (elevation, dx, dy, params, seed, surface=None, rolling_resistance=None, obstacles=None))]
#[allow(clippy::needless_pass_by_value)]
pub fn build_terrain<'py>(
    py: Python<'py>,
    elevation: PyReadonlyArray2<'py, f64>,
    dx: f64,
    dy: f64,
    params: &Bound<'py, PyAny>,
    seed: u64,
    surface: Option<PyReadonlyArray2<'py, u8>>,
    rolling_resistance: Option<PyReadonlyArray2<'py, f64>>,
    obstacles: Option<PyReadonlyArray2<'py, bool>>,
) -> PyResult<Bound<'py, PyDict>> {
    let params = crate::config::cost_params(params)?;
    let shape = shape_of(&elevation);
    let cell = CellSize::new(dx, dy).map_err(to_py)?;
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
    let t = py.detach(|| guard(|| terrain::build_terrain(&input, &params, seed)))?;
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

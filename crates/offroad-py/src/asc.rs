//! `parse_asc`: ESRI ASCII grid bytes → the core parser → a dict with numpy
//! values.

use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use offroad_core::asc;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::errors::{guard, InvalidInputError};

/// Parses an ESRI ASCII grid; returns `values` (rows × cols float64, NaN at
/// nodata), `cell_size` `(dx, dy)`, `lower_left` `(x, y)`, `origin` (the
/// top-left corner) and `nodata` (or `None`).
#[pyfunction]
pub fn parse_asc<'py>(py: Python<'py>, data: &Bound<'py, PyBytes>) -> PyResult<Bound<'py, PyDict>> {
    let bytes = data.as_bytes();
    let g = py.detach(|| guard(|| asc::parse(bytes)))?;
    let out = PyDict::new(py);
    out.set_item("cell_size", (g.dx, g.dy))?;
    out.set_item("lower_left", (g.x_ll, g.y_ll))?;
    out.set_item("origin", g.origin())?;
    out.set_item("nodata", g.nodata)?;
    let values = Array2::from_shape_vec((g.rows, g.cols), g.values)
        .map_err(|e| InvalidInputError::new_err(e.to_string()))?;
    out.set_item("values", values.into_pyarray(py))?;
    Ok(out)
}

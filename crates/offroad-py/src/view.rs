//! Array views between numpy and the core: contiguous slices of read-only
//! arrays, shape checks, 2-D arrays and cell lists out, and the layers a
//! planner, smoother or metric reads, taken from an `offroad.Terrain` (any
//! object with the layer attributes and `cell_size_m`), borrowed read-only.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2, PyUntypedArrayMethods};
use offroad_core::grid::{Cell, CellSize, GridShape};
use offroad_core::terrain::slope::compute_gradient;
use offroad_core::terrain::TerrainView;
use offroad_core::SlopeMethod;
use pyo3::prelude::*;

use crate::config::field;
use crate::errors::{to_py, InvalidInputError};

/// A contiguous slice of a read-only 2-D array, or a clear error.
pub fn slice2<'a, T: numpy::Element>(a: &'a PyReadonlyArray2<'_, T>, what: &str) -> PyResult<&'a [T]> {
    a.as_slice().map_err(|_| InvalidInputError::new_err(format!("{what} must be a C-contiguous array")))
}

/// The shape of a 2-D array as rows × columns.
pub fn shape_of<T: numpy::Element>(a: &PyReadonlyArray2<'_, T>) -> GridShape {
    let s = a.shape();
    GridShape::new(s[0], s[1])
}

/// Checks that a raster has the DEM's shape.
pub fn check_shape<T: numpy::Element>(
    what: &str,
    a: &PyReadonlyArray2<'_, T>,
    shape: GridShape,
) -> PyResult<()> {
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

/// A row-major layer as a 2-D numpy array of `shape`.
pub fn to_2d<T: numpy::Element>(py: Python<'_>, v: Vec<T>, shape: GridShape) -> PyResult<Bound<'_, PyAny>> {
    let a = Array2::from_shape_vec((shape.rows, shape.cols), v)
        .map_err(|e| InvalidInputError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py).into_any())
}

/// Cells as an `n × 2` int64 array of `(row, col)`.
pub fn cells_array<'py>(py: Python<'py>, cells: &[Cell]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<i64> = cells.iter().flat_map(|&(r, c)| [r as i64, c as i64]).collect();
    let a = Array2::from_shape_vec((cells.len(), 2), flat)
        .map_err(|e| InvalidInputError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py).into_any())
}

/// A vector as a 1-D float64 array.
pub fn array1(py: Python<'_>, v: Vec<f64>) -> Bound<'_, PyAny> {
    v.into_pyarray(py).into_any()
}

/// The six layers of a `TerrainView`, as read-only numpy arrays, and the cell size.
pub struct Layers<'py> {
    elevation: PyReadonlyArray2<'py, f64>,
    theta: PyReadonlyArray2<'py, f64>,
    impassable: PyReadonlyArray2<'py, bool>,
    surface_cost: PyReadonlyArray2<'py, f64>,
    slope_penalty: PyReadonlyArray2<'py, f64>,
    potential: PyReadonlyArray2<'py, f64>,
    cell: CellSize,
}

impl<'py> Layers<'py> {
    /// Borrows the layers of an `offroad.Terrain`.
    pub fn from_terrain(terrain: &Bound<'py, PyAny>) -> PyResult<Self> {
        let (dx, dy): (f64, f64) = field(terrain, "cell_size_m")?;
        Ok(Self {
            elevation: field(terrain, "elevation")?,
            theta: field(terrain, "theta")?,
            impassable: field(terrain, "impassable")?,
            surface_cost: field(terrain, "surface_cost")?,
            slope_penalty: field(terrain, "slope_penalty")?,
            potential: field(terrain, "potential")?,
            cell: CellSize::new(dx, dy).map_err(to_py)?,
        })
    }

    /// The DEM gradient `(east, north)` for the heading limits, from the
    /// elevation with the slope method of the terrain's `params` (the same
    /// window and rules as its slope layer).
    pub fn gradient(&self, terrain: &Bound<'py, PyAny>) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let method: String = field(&terrain.getattr("params")?, "slope_method")?;
        let method = SlopeMethod::parse(&method).map_err(to_py)?;
        let elevation = slice2(&self.elevation, "elevation")?;
        Ok(compute_gradient(shape_of(&self.elevation), self.cell, elevation, method))
    }

    /// [`Layers::gradient`] when `vehicle`'s heading limits read it, else `None`
    /// (the gradient costs a pass over the DEM).
    pub fn gradient_for(
        &self,
        terrain: &Bound<'py, PyAny>,
        vehicle: &offroad_core::Vehicle,
    ) -> PyResult<Option<(Vec<f64>, Vec<f64>)>> {
        if vehicle.heading_limits().is_on() {
            Ok(Some(self.gradient(terrain)?))
        } else {
            Ok(None)
        }
    }

    /// The core's view of the layers (every length checked).
    pub fn view(&self) -> PyResult<TerrainView<'_>> {
        let view = TerrainView {
            shape: shape_of(&self.elevation),
            cell: self.cell,
            elevation: slice2(&self.elevation, "elevation")?,
            theta: slice2(&self.theta, "theta")?,
            impassable: slice2(&self.impassable, "impassable")?,
            surface_cost: slice2(&self.surface_cost, "surface_cost")?,
            slope_penalty: slice2(&self.slope_penalty, "slope_penalty")?,
            potential: slice2(&self.potential, "potential")?,
        };
        view.validate().map_err(to_py)?;
        Ok(view)
    }
}

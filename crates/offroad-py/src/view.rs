//! The layers a planner, smoother or metric reads, taken from an `offroad.Terrain`
//! (any object with the layer attributes and `cell_size_m`), borrowed read-only.

use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use offroad_core::grid::{CellSize, GridShape};
use offroad_core::terrain::TerrainView;
use pyo3::prelude::*;

use crate::errors::to_py;
use crate::terrain::slice2;

/// Reads an attribute of a Python object and converts it.
pub fn field<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<T> {
    obj.getattr(name)?.extract::<T>().map_err(Into::into)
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

    /// The core's view of the layers (every length checked).
    pub fn view(&self) -> PyResult<TerrainView<'_>> {
        let s = self.elevation.shape();
        TerrainView::new(
            GridShape::new(s[0], s[1]),
            self.cell,
            slice2(&self.elevation, "elevation")?,
            slice2(&self.theta, "theta")?,
            slice2(&self.impassable, "impassable")?,
            slice2(&self.surface_cost, "surface_cost")?,
            slice2(&self.slope_penalty, "slope_penalty")?,
            slice2(&self.potential, "potential")?,
        )
        .map_err(to_py)
    }
}

//! Terrain layers (Sec. 2, D1–D6): from a DEM to slope, surface cost,
//! undulation, impassability and the repulsive potential field.
//!
//! [`build_terrain`] computes every layer into an owned [`Terrain`];
//! planners, smoothers and metrics read the map only through the borrowed
//! [`TerrainView`], which the Python binding builds straight from numpy arrays.

use crate::error::Result;
use crate::grid::{CellSize, GridShape};
use crate::params::CostParams;

/// The inputs of [`build_terrain`], borrowed. All slices are row-major and
/// hold `shape.len()` cells.
#[derive(Debug, Clone, Copy)]
pub struct TerrainInput<'a> {
    /// Rows and columns.
    pub shape: GridShape,
    /// Cell size in metres.
    pub cell: CellSize,
    /// Elevation in metres; NaN marks nodata (impassable).
    pub elevation: &'a [f64],
    /// Surface class codes (D3); `None` = the params' default surface everywhere.
    pub surface: Option<&'a [u8]>,
    /// Rolling resistance `f_r` per cell; `None` = sampled from `seed` inside
    /// each class's range.
    pub rolling_resistance: Option<&'a [f64]>,
    /// Obstacle mask (true = impassable).
    pub obstacles: Option<&'a [bool]>,
}

/// Every layer of the cost model, owned, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    /// Rows and columns.
    pub shape: GridShape,
    /// Cell size in metres.
    pub cell: CellSize,
    /// Elevation, metres (a copy of the input).
    pub elevation: Vec<f64>,
    /// Slope `S = 100·sqrt(fx² + fy²)`, percent (Eq. 5).
    pub slope_percent: Vec<f64>,
    /// Slope angle `θ = atan(sqrt(fx² + fy²))`, radians (Eq. 4).
    pub theta: Vec<f64>,
    /// Obstacle ∪ water ∪ too steep ∪ nodata.
    pub impassable: Vec<bool>,
    /// Surface class code per cell (D3; 6 = water, 7 = obstacle).
    pub surface: Vec<u8>,
    /// Rolling resistance coefficient `f_r` (NaN on water and obstacle codes).
    pub rolling_resistance: Vec<f64>,
    /// `P_surface = C·f_r` (Eq. 7).
    pub surface_cost: Vec<f64>,
    /// Uphill slope penalty `k0` of each cell's class (Eq. 6, Table 1).
    pub slope_penalty: Vec<f64>,
    /// Population standard deviation of the 3×3 window, metres (D5).
    pub sigma: Vec<f64>,
    /// Residual standard deviation of a least-squares plane over the 3×3
    /// window, metres: zero on any plane.
    pub roughness: Vec<f64>,
    /// Passable cells whose undulation measure exceeds `T`.
    pub undulating: Vec<bool>,
    /// Repulsive potential `P(n)` of Eq. (8) (D6).
    pub potential: Vec<f64>,
}

impl Terrain {
    /// The borrowed view that planners and smoothers read.
    pub fn view(&self) -> TerrainView<'_> {
        TerrainView {
            shape: self.shape,
            cell: self.cell,
            elevation: &self.elevation,
            theta: &self.theta,
            impassable: &self.impassable,
            surface_cost: &self.surface_cost,
            slope_penalty: &self.slope_penalty,
            potential: &self.potential,
        }
    }
}

/// What a planner, smoother or metric needs of the map, borrowed.
#[derive(Debug, Clone, Copy)]
pub struct TerrainView<'a> {
    /// Rows and columns.
    pub shape: GridShape,
    /// Cell size in metres.
    pub cell: CellSize,
    /// Elevation, metres.
    pub elevation: &'a [f64],
    /// Slope angle θ, radians.
    pub theta: &'a [f64],
    /// True where the vehicle cannot go.
    pub impassable: &'a [bool],
    /// `P_surface = C·f_r`.
    pub surface_cost: &'a [f64],
    /// Uphill penalty `k0`.
    pub slope_penalty: &'a [f64],
    /// Repulsive potential `P`.
    pub potential: &'a [f64],
}

impl<'a> TerrainView<'a> {
    /// A view over existing layers, with every length checked.
    ///
    /// # Errors
    /// [`crate::OffroadError::InvalidInput`] when a layer has the wrong length.
    pub fn new(
        shape: GridShape,
        cell: CellSize,
        elevation: &'a [f64],
        theta: &'a [f64],
        impassable: &'a [bool],
        surface_cost: &'a [f64],
        slope_penalty: &'a [f64],
        potential: &'a [f64],
    ) -> Result<Self> {
        shape.check_len("elevation", elevation)?;
        shape.check_len("theta", theta)?;
        shape.check_len("impassable", impassable)?;
        shape.check_len("surface_cost", surface_cost)?;
        shape.check_len("slope_penalty", slope_penalty)?;
        shape.check_len("potential", potential)?;
        Ok(Self { shape, cell, elevation, theta, impassable, surface_cost, slope_penalty, potential })
    }

    /// True when the cell at row-major index `i` can be driven on.
    #[inline]
    pub fn passable(&self, i: usize) -> bool {
        !self.impassable[i]
    }
}

/// Peak bytes [`build_terrain`] allocates for a DEM of this shape (the owned
/// layers plus working buffers), so callers can refuse a DEM that is too large
/// before allocating.
pub fn estimate_bytes(shape: GridShape) -> u64 {
    let _ = shape;
    todo!("terrain layers: implemented by the terrain work package")
}

/// Builds every terrain layer from a DEM (D1–D6).
///
/// # Errors
/// [`crate::OffroadError::InvalidInput`] for an empty or one-row DEM, an
/// all-NaN DEM, arrays of another shape, an unknown surface code or `f_r`
/// outside (0, 1); [`crate::OffroadError::InvalidParameter`] for bad params.
pub fn build_terrain(input: &TerrainInput<'_>, params: &CostParams, seed: u64) -> Result<Terrain> {
    let _ = (input, params, seed);
    todo!("terrain layers: implemented by the terrain work package")
}

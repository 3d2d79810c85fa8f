//! Terrain layers (Sec. 2, D1–D6): from a DEM to slope, surface cost,
//! undulation, impassability and the repulsive potential field.
//!
//! [`build_terrain`] computes every layer into an owned [`Terrain`];
//! planners, smoothers and metrics read the map only through the borrowed
//! [`TerrainView`], which the Python binding builds straight from numpy arrays.

pub mod potential;
pub mod slope;
pub mod undulation;

mod fft;
mod kernel;
pub(crate) mod par;
mod surface;
mod validate;

pub use potential::{compute_potential, PotentialMethod};
pub use surface::is_blocking_code;

use crate::error::Result;
use crate::grid::{CellSize, GridShape};
use crate::params::{CostParams, UndulationMethod};
use crate::search::cancel::check as check_cancelled;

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

/// What a planner, smoother or metric needs of the map, borrowed: build it
/// as a struct literal (named fields) and check it with [`TerrainView::validate`].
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

impl TerrainView<'_> {
    /// Checks that every layer holds `shape.len()` cells. A view is built as
    /// a struct literal over borrowed layers; every public entry point that
    /// takes one (planners, smoothing, metrics) calls this first.
    ///
    /// ```
    /// use offroad_core::{CellSize, GridShape, TerrainView};
    /// let (zero, open) = (vec![0.0; 6], vec![false; 6]);
    /// let view = TerrainView {
    ///     shape: GridShape::new(2, 3),
    ///     cell: CellSize::square(1.0).unwrap(),
    ///     elevation: &zero,
    ///     theta: &zero,
    ///     impassable: &open,
    ///     surface_cost: &zero,
    ///     slope_penalty: &zero,
    ///     potential: &zero,
    /// };
    /// assert!(view.validate().is_ok());
    /// let short = TerrainView { potential: &zero[..5], ..view };
    /// assert!(short.validate().unwrap_err().to_string().contains("potential has 5 cells"));
    /// ```
    ///
    /// # Errors
    /// [`crate::OffroadError::InvalidInput`] naming the first layer of the wrong length.
    pub fn validate(&self) -> Result<()> {
        let shape = self.shape;
        shape.check_len("elevation", self.elevation)?;
        shape.check_len("theta", self.theta)?;
        shape.check_len("impassable", self.impassable)?;
        shape.check_len("surface_cost", self.surface_cost)?;
        shape.check_len("slope_penalty", self.slope_penalty)?;
        shape.check_len("potential", self.potential)
    }

    /// True when the cell at row-major index `i` can be driven on.
    #[inline]
    pub fn passable(&self, i: usize) -> bool {
        !self.impassable[i]
    }
}

/// Bytes per cell of the owned [`Terrain`] layers: nine `f64` layers
/// (elevation, slope, θ, `f_r`, surface cost, `k0`, σ, roughness, potential)
/// and three one-byte layers (impassable, surface, undulating).
pub const LAYER_BYTES_PER_CELL: u64 = 9 * 8 + 3;

/// The peak bytes [`build_terrain`] allocates for a DEM of `shape`: the
/// output layers plus the fixed work buffers of the potential field (default
/// FFT tile, one set per thread). No full-size temporary is allocated beyond
/// the layers. Radii much larger than the default tile grow the tile buffers
/// beyond this estimate. Callers can refuse a DEM before allocating.
pub fn estimate_bytes(shape: GridShape) -> u64 {
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    shape.len() as u64 * LAYER_BYTES_PER_CELL + potential::fft_workspace_bytes(threads)
}

/// Builds every terrain layer from a DEM (D1–D6).
///
/// Steps: validate; slope and θ (D2, `params.slope_method`); σ and roughness
/// (D5); surface class, `f_r` (given, or sampled from `seed`), `C·f_r` and
/// `k0` (D3); `impassable` = obstacle mask ∪ codes 6/7 ∪ below
/// `water_level_m` ∪ steeper than `max_gradeability_percent` ∪ NaN
/// elevation; `undulating` = passable with the measure of
/// `params.undulation_method` above `undulation_threshold_m`; the potential
/// field of Eq. (8) (D6).
///
/// # Errors
/// [`crate::OffroadError::InvalidInput`] for a DEM with fewer than 2 rows or
/// columns, an all-NaN DEM, an infinite elevation, arrays of another shape,
/// an unknown surface code or a given `f_r` outside (0, 1);
/// [`crate::OffroadError::InvalidParameter`] for bad params.
///
/// # Example
/// ```
/// use offroad_core::{build_terrain, CellSize, CostParams, GridShape, TerrainInput};
/// let elevation = [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
/// let input = TerrainInput {
///     shape: GridShape::new(3, 3),
///     cell: CellSize::square(1.0).unwrap(),
///     elevation: &elevation,
///     surface: None,
///     rolling_resistance: None,
///     obstacles: None,
/// };
/// let t = build_terrain(&input, &CostParams::default(), 7).unwrap();
/// assert_eq!(t.slope_percent[4], 0.0); // symmetric bump: fx = fy = 0
/// // Cell (0, 1): rows (0, 0, 1) by edge replication, fx = (0 − 1)/6, fy = 0.
/// assert!((t.slope_percent[1] - 100.0 / 6.0).abs() < 1e-12);
/// assert!(!t.impassable[1]);
/// ```
pub fn build_terrain(input: &TerrainInput<'_>, params: &CostParams, seed: u64) -> Result<Terrain> {
    params.validate()?;
    let table = surface::class_table(params);
    validate::validate_input(input, &table)?;
    validate::validate_kernel_extent(input.cell, params)?;
    let (shape, cell) = (input.shape, input.cell);
    let n = shape.len();
    // The copy is made in parallel bands: first touch of fresh pages is
    // costly, so no full layer is written by one thread alone.
    let mut elevation = vec![0.0; n];
    par::for_row_bands(shape.cols, &mut elevation, |r0, band| {
        band.copy_from_slice(&input.elevation[r0 * shape.cols..r0 * shape.cols + band.len()]);
    });

    let mut slope_percent = vec![0.0; n];
    let mut theta = vec![0.0; n];
    slope::compute_slope(shape, cell, &elevation, params.slope_method, &mut slope_percent, &mut theta);
    check_cancelled()?;

    let mut sigma = vec![0.0; n];
    let mut roughness = vec![0.0; n];
    undulation::compute_undulation(shape, cell, &elevation, &mut sigma, &mut roughness);
    check_cancelled()?;

    let (mut surface, mut rolling_resistance, mut surface_cost, mut slope_penalty) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    surface::fill_surface(
        n,
        input.surface,
        input.rolling_resistance,
        params,
        &table,
        seed,
        &mut surface::SurfaceLayers {
            surface: &mut surface,
            rolling_resistance: &mut rolling_resistance,
            surface_cost: &mut surface_cost,
            slope_penalty: &mut slope_penalty,
        },
    );

    // Impassable (D2, D3): NaN ∪ obstacle ∪ codes 6/7 ∪ water ∪ too steep.
    let mut impassable = vec![false; n];
    par::for_row_bands(shape.cols, &mut impassable, |r0, band| {
        let first = r0 * shape.cols;
        for (k, b) in band.iter_mut().enumerate() {
            let i = first + k;
            let z = elevation[i];
            *b = z.is_nan()
                || input.obstacles.is_some_and(|o| o[i])
                || is_blocking_code(surface[i])
                || params.water_level_m.is_some_and(|w| z < w)
                || slope_percent[i] > params.max_gradeability_percent;
        }
    });
    // Undulating (D5): passable and above the threshold.
    let measure = match params.undulation_method {
        UndulationMethod::Sigma => &sigma,
        UndulationMethod::Roughness => &roughness,
    };
    let mut undulating = vec![false; n];
    par::for_row_bands(shape.cols, &mut undulating, |r0, band| {
        let first = r0 * shape.cols;
        for (k, u) in band.iter_mut().enumerate() {
            let i = first + k;
            *u = !impassable[i] && measure[i] > params.undulation_threshold_m;
        }
    });

    let mut potential = vec![0.0; n];
    compute_potential(shape, cell, &impassable, &undulating, params, PotentialMethod::Auto, &mut potential);
    check_cancelled()?; // Ctrl-C in the binding: between stages (the potential also polls inside)

    Ok(Terrain {
        shape,
        cell,
        elevation,
        slope_percent,
        theta,
        impassable,
        surface,
        rolling_resistance,
        surface_cost,
        slope_penalty,
        sigma,
        roughness,
        undulating,
        potential,
    })
}

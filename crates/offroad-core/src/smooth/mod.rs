//! Post-processing of a grid path (Sec. 5): node filtering (D11), a corner
//! repair where no curve could bend the key polyline ([`repair_keys`],
//! docs/smoothing.md), then a curvature-bounded smoother — the paper's Bézier curves (D12) or a
//! curvature-continuous G2 alternative — and an independent re-check of every
//! output sample, so that a path is never reported feasible when it is not.
//!
//! Everything works in the local metric frame of D1 with origin 0 (x east,
//! y north, cell `(r, c)` centred at `((c + 0.5)·dx, −(r + 0.5)·dy)`, see
//! [`crate::geom`]); the Python side adds the DEM origin. Costs are those of
//! [`crate::cost`].
//!
//! Layout: `params` (the smoother and its parameters), `filter` (D11, with
//! [`FilterParams`]) and `keys` (the cost-aware choice of key nodes it
//! makes), `repair` (the corner repair), `cubic` (Bézier pieces
//! and sampled tracks), `bezier` (D12) and `g2` (the G2 corner blend),
//! `check` (the re-check); this module runs them in order.
//!
//! ```
//! use offroad_core::{grid::{CellSize, GridShape}, params::Vehicle, TerrainView};
//! use offroad_core::smooth::{smooth_path, FilterParams, SmoothParams, Smoother};
//! let (zero, one, open) = (vec![0.0; 120], vec![1.0; 120], vec![false; 120]);
//! let view = TerrainView {
//!     shape: GridShape::new(3, 40),
//!     cell: CellSize::square(1.0).unwrap(),
//!     elevation: &zero,
//!     theta: &zero,
//!     impassable: &open,
//!     surface_cost: &one,
//!     slope_penalty: &zero,
//!     potential: &zero,
//! };
//! let cells: Vec<_> = (0..40).map(|c| (1, c)).collect();
//! let out = smooth_path(&view, &cells, &Vehicle::default(), Smoother::G2,
//!                       &FilterParams::default(), &SmoothParams::default()).unwrap();
//! assert_eq!(out.key_cells, vec![(1, 0), (1, 39)]);
//! assert!(out.feasible);
//! assert!((out.s.last().unwrap() - 39.0).abs() < 1e-9);
//! ```

mod bezier;
mod check;
mod cubic;
mod filter;
mod g2;
mod keys;
mod params;
mod poly;
mod repair;

pub use bezier::paper_cubic;
pub use check::{Violation, ViolationKind};
pub use cubic::{CubicBezier, MAX_TURN_PER_SAMPLE_RAD};
pub use filter::{filter_nodes, turn_fits, FilterParams};
pub use g2::{g2_blend, g2_c4};
pub use params::{auto_sample_spacing_m, SmoothParams, Smoother};
pub use repair::repair_keys;

use crate::cost::{heading_violations, HeadingLimitKind};
use crate::error::{invalid, OffroadError, Result};
use crate::geom::{cell_center, elevation_at, Point};
use crate::grid::Cell;
use crate::heading::Heading;
use crate::params::Vehicle;
use crate::terrain::TerrainView;
use std::time::Instant;

/// The smoothed path: dense samples and an honest verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothResult {
    /// Key nodes kept by filtering (D11), start first, goal last.
    pub key_cells: Vec<Cell>,
    /// Sample x, metres east of the DEM origin.
    pub x: Vec<f64>,
    /// Sample y, metres north of the DEM origin (negative inside the map).
    pub y: Vec<f64>,
    /// Sample elevation, bilinear on the DEM, metres.
    pub z: Vec<f64>,
    /// Heading, radians, 0 = east, counter-clockwise positive.
    pub heading: Vec<f64>,
    /// Signed curvature, 1/m (positive = left); `±∞` at a corner left sharp.
    pub curvature: Vec<f64>,
    /// Arc length from the start, metres (sum of sample-to-sample distances).
    pub s: Vec<f64>,
    /// True only when `violations` is empty.
    pub feasible: bool,
    /// Every failed check of the independent re-check, in sample order.
    pub violations: Vec<Violation>,
    /// Wall time of node filtering and the corner repair, milliseconds.
    pub filter_time_ms: f64,
    /// Wall time of smoothing and re-checking, milliseconds.
    pub smooth_time_ms: f64,
    /// The sample spacing used, metres: `SmoothParams::sample_spacing_m`, or
    /// the automatic [`auto_sample_spacing_m`] of the map's cells.
    pub sample_spacing_m: f64,
}

/// Checks the view's layers and a path: non-empty, inside the map, no cell
/// repeated consecutively, and with `grid_moves`, moves of at most 2 cells
/// along each axis (D10).
fn validate_cells(view: &TerrainView<'_>, cells: &[Cell], grid_moves: bool) -> Result<()> {
    view.validate()?;
    if cells.is_empty() {
        return Err(invalid("the path is empty"));
    }
    if let Some(c) = cells.iter().find(|c| c.0 >= view.shape.rows || c.1 >= view.shape.cols) {
        return Err(invalid(format!(
            "path cell {c:?} is outside the map of {} rows x {} columns",
            view.shape.rows, view.shape.cols
        )));
    }
    for (i, w) in cells.windows(2).enumerate() {
        let (dr, dc) = (w[0].0.abs_diff(w[1].0), w[0].1.abs_diff(w[1].1));
        if (grid_moves && dr.max(dc) > 2) || dr + dc == 0 {
            return Err(invalid(format!(
                "path move {i} from {:?} to {:?} is not a grid move (at most 2 cells along each axis, D10)",
                w[0], w[1]
            )));
        }
    }
    Ok(())
}

/// The most samples a smoothed path may have (about `length / sample_spacing_m`).
pub const MAX_SAMPLES: f64 = 1e7;

/// Refuses, before sampling, a path whose samples would not fit in memory: a
/// tiny `sample_spacing_m` or an absurd cell size (the `smooth_polyline` fuzz
/// target found a 1e231 m cell that made smoothing run practically forever).
fn check_sample_count(view: &TerrainView<'_>, key_cells: &[Cell], params: &SmoothParams) -> Result<()> {
    let length: f64 = key_cells.windows(2).map(|w| view.cell.dist_m(w[0], w[1])).sum();
    let spacing = params.spacing_for(view.cell);
    let samples = length / spacing;
    if samples <= MAX_SAMPLES {
        Ok(())
    } else {
        Err(OffroadError::TooLarge(format!(
            "the path is {length:.3e} m long: at sample_spacing_m = {spacing} that is {samples:.3e} samples, \
             more than the {MAX_SAMPLES:e} supported; use a larger spacing"
        )))
    }
}

/// Filters a grid path (D11), repairs corners no smoother could blend (with
/// `params.repair_corners`, [`repair_keys`]), smooths it with `smoother` and
/// re-checks every sample (D12). The samples start exactly at the start cell's centre and end
/// exactly at the goal cell's centre, at most `sample_spacing_m` apart (the automatic
/// [`auto_sample_spacing_m`] when it is `None`), closer on curves
/// ([`MAX_TURN_PER_SAMPLE_RAD`]); every check holds between samples too (`check`).
///
/// # Errors
/// [`OffroadError::InvalidInput`] for an empty path, a cell outside the map,
/// a repeated cell or a jump of more than 2 cells;
/// [`OffroadError::InvalidParameter`] for bad parameters or vehicle.
pub fn smooth_path(
    view: &TerrainView<'_>,
    cells: &[Cell],
    vehicle: &Vehicle,
    smoother: Smoother,
    filter: &FilterParams,
    params: &SmoothParams,
) -> Result<SmoothResult> {
    validate_cells(view, cells, true)?;
    params.validate()?;
    // The grid path is at least as long as any key polyline or curve built on it, so this
    // bounds every sampling below, the corner repair's trial curves included.
    check_sample_count(view, cells, params)?;
    let t0 = Instant::now();
    filter.validate()?;
    vehicle.validate()?;
    let bezier = (smoother == Smoother::Bezier).then_some(params);
    let mut key_idx = filter::filter_for(view, cells, vehicle, filter, bezier);
    if params.repair_corners {
        key_idx = repair_keys(view, cells, &key_idx, vehicle, smoother, filter, params)?;
    }
    let filter_time_ms = t0.elapsed().as_secs_f64() * 1e3;
    let key_cells: Vec<Cell> = key_idx.iter().map(|&i| cells[i]).collect();
    let mut out = smooth_keys(view, &key_cells, vehicle, smoother, params)?;
    out.filter_time_ms = filter_time_ms;
    Ok(out)
}

/// [`smooth_path`], then the vehicle's heading limits checked along the
/// samples on the DEM gradient (every segment's crossed cells, as the
/// planners check their moves): each breach is a [`ViolationKind::PitchUp`],
/// [`ViolationKind::PitchDown`] or [`ViolationKind::Roll`] violation at the
/// segment's end sample and makes the result infeasible. With no limit on
/// (or no gradient) it is [`smooth_path`].
///
/// # Errors
/// As [`smooth_path`]; `InvalidInput` when the gradient does not match the map.
pub fn smooth_path_with_heading(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    cells: &[Cell],
    vehicle: &Vehicle,
    smoother: Smoother,
    filter: &FilterParams,
    params: &SmoothParams,
) -> Result<SmoothResult> {
    let mut out = smooth_path(view, cells, vehicle, smoother, filter, params)?;
    let Some(h) = heading.filter(|h| h.limits.limits_on()) else { return Ok(out) };
    h.validate(view.shape)?;
    let pts: Vec<Point> = out.x.iter().zip(&out.y).map(|(&x, &y)| (x, y)).collect();
    for (sample, kind, value, limit) in heading_violations(view, h, &pts) {
        let kind = match kind {
            HeadingLimitKind::PitchUp => ViolationKind::PitchUp,
            HeadingLimitKind::PitchDown => ViolationKind::PitchDown,
            HeadingLimitKind::Roll => ViolationKind::Roll,
        };
        out.violations.push(Violation { sample, kind, value, limit });
        out.feasible = false;
    }
    Ok(out)
}

/// Smooths already-filtered key nodes (no filtering; consecutive keys may be
/// any distance apart) and re-checks every sample: the composable part behind
/// [`smooth_path`]. `filter_time_ms` of the result is 0.
///
/// # Errors
/// [`OffroadError::InvalidInput`] for no key, a key outside the map or a key
/// repeated consecutively; [`OffroadError::InvalidParameter`] for bad
/// parameters or vehicle.
pub fn smooth_keys(
    view: &TerrainView<'_>,
    key_cells: &[Cell],
    vehicle: &Vehicle,
    smoother: Smoother,
    params: &SmoothParams,
) -> Result<SmoothResult> {
    validate_cells(view, key_cells, false)?;
    params.validate()?;
    vehicle.validate()?;
    check_sample_count(view, key_cells, params)?;
    let t1 = Instant::now();
    let key_cells = key_cells.to_vec();
    let keys: Vec<Point> = key_cells.iter().map(|&c| cell_center(c, view.cell)).collect();
    let lim = check::Limits {
        max_curvature: vehicle.max_curvature_per_m,
        clearance_m: vehicle.required_clearance_m(),
        cost_ratio_max: params.cost_ratio_max,
    };
    let track = match smoother {
        Smoother::Bezier => bezier::smooth_bezier(view, &keys, params, &lim),
        Smoother::G2 => g2::smooth_g2(view, &keys, params, &lim),
    };
    let violations = check::recheck(view, &track, &lim);
    let n = track.samples.len();
    let (mut x, mut y, mut z) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut heading, mut curvature, mut s) =
        (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let mut acc = 0.0;
    for (i, smp) in track.samples.iter().enumerate() {
        if i > 0 {
            let q = track.samples[i - 1].p;
            acc += (smp.p.0 - q.0).hypot(smp.p.1 - q.1);
        }
        x.push(smp.p.0);
        y.push(smp.p.1);
        z.push(elevation_at(view, smp.p));
        heading.push(smp.heading);
        curvature.push(smp.kappa);
        s.push(acc);
    }
    let smooth_time_ms = t1.elapsed().as_secs_f64() * 1e3;
    Ok(SmoothResult {
        key_cells,
        x,
        y,
        z,
        heading,
        curvature,
        s,
        feasible: violations.is_empty(),
        violations,
        filter_time_ms: 0.0,
        smooth_time_ms,
        sample_spacing_m: params.spacing_for(view.cell),
    })
}

//! Path metrics (D13) of a polyline in the local metric frame of D1 (origin 0,
//! see [`crate::geom::cell_center`]), or of a grid path with the exact D4
//! step cost per move ([`crate::cost`]).
//!
//! Conventions, chosen here and used by every table:
//! - The terrain cost and risk are the D4 integral of [`crate::cost`]: for a
//!   polyline [`crate::cost::curve_costs`] (every cell paid for the length
//!   the path drives on it, exactly, not sampled), for a grid path the sum of
//!   [`crate::cost::move_cost`] over its moves, which is the same integral on
//!   cell centres. A path that drives on an impassable cell has infinite
//!   terrain cost.
//! - Curvature at an interior vertex is the signed turn angle divided by the
//!   mean length of its two segments (positive = left); 0 at both ends. For a
//!   raw grid path this discrete κ is large (a 45° turn over 1 m gives
//!   ≈ 0.65 1/m, i.e. a "steering angle" of ≈ 61° for L = 2.8 m): the paper's
//!   "max steering angle" for raw grid paths is the turn angle
//!   (`max_turn_deg`, 45° or 90°), while `max_steering_deg = atan(L·max κ)` is
//!   the meaningful figure for dense smoothed paths.
//! - `min_clearance_m` is the smallest distance from any point of the path
//!   (its segments, not only its vertices) to the square of the nearest
//!   impassable cell, metres: the edge distance the vehicle's footprint is
//!   held to ([`crate::clearance::path_clearance`]; 0 on such a cell, `∞`
//!   when the map has none). A path is feasible for a vehicle only when it is
//!   at least `Vehicle::required_clearance_m`.

use crate::clearance::path_clearance;
use crate::cost::{curve_costs_heading, heading_extremes, path_costs_heading, MoveCells, PathCosts};
use crate::error::{invalid, Result};
use crate::geom::{cell_center, elevation_at, point_to_cell};
use crate::grid::Cell;
use crate::heading::{Gradient, Heading};
use crate::params::Vehicle;
use crate::terrain::TerrainView;

/// The metrics of one path (D13).
#[derive(Debug, Clone, PartialEq)]
pub struct PathMetrics {
    /// Planar length, metres.
    pub length_2d_m: f64,
    /// Length over the terrain, `Σ sqrt(d² + Δz²)`, metres.
    pub length_3d_m: f64,
    /// Largest `100·tan θ` of the cells under the path's vertices, percent.
    pub max_slope_percent: f64,
    /// Largest turn between consecutive segments, degrees.
    pub max_turn_deg: f64,
    /// Largest `|κ|` of the discrete curvature profile, 1/m.
    pub max_curvature: f64,
    /// `atan(L·max_curvature)` in degrees, `L` the wheelbase.
    pub max_steering_deg: f64,
    /// `Σ` D4 step cost (Eq. 10).
    pub terrain_cost: f64,
    /// `∫ P ds`: potential of the cell under each step's end × step length.
    pub risk: f64,
    /// `terrain_cost + risk_weight·risk`.
    pub cost_j: f64,
    /// Distance from the path to the nearest impassable cell's square, metres.
    pub min_clearance_m: f64,
    /// Largest uphill pitch along the heading over the cells each segment
    /// crosses, percent ([`crate::heading`]; NaN without the DEM gradient).
    pub max_pitch_up_percent: f64,
    /// Largest downhill pitch (as a positive percent; NaN without the gradient).
    pub max_pitch_down_percent: f64,
    /// Largest roll across the heading, percent (NaN without the gradient).
    pub max_roll_percent: f64,
    /// Arc length at each vertex, metres.
    pub profile_s: Vec<f64>,
    /// Signed discrete curvature at each vertex, 1/m.
    pub profile_kappa: Vec<f64>,
}

/// Signed angle from direction `a` to direction `b`, radians.
fn signed_turn(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 * b.1 - a.1 * b.0).atan2(a.0 * b.0 + a.1 * b.1)
}

/// The common core: vertices, the cell under each, and the elevation used.
fn metrics_of(
    view: &TerrainView<'_>,
    pts: &[(f64, f64)],
    cells: &[Cell],
    z: &[f64],
    vehicle: &Vehicle,
    costs: PathCosts,
    [up, down, roll]: [f64; 3],
) -> PathMetrics {
    let n = pts.len();
    let seg: Vec<(f64, f64)> = pts.windows(2).map(|w| (w[1].0 - w[0].0, w[1].1 - w[0].1)).collect();
    let len: Vec<f64> = seg.iter().map(|v| (v.0 * v.0 + v.1 * v.1).sqrt()).collect();
    let (mut l2, mut l3) = (0.0, 0.0);
    let mut profile_s = vec![0.0; n];
    for i in 1..n {
        let (d, dz) = (len[i - 1], z[i] - z[i - 1]);
        l2 += d;
        l3 += d.hypot(if dz.is_finite() { dz } else { 0.0 });
        profile_s[i] = l2;
    }
    let mut profile_kappa = vec![0.0; n];
    let mut max_turn = 0.0f64;
    for i in 1..n.saturating_sub(1) {
        if len[i - 1] > 0.0 && len[i] > 0.0 {
            let phi = signed_turn(seg[i - 1], seg[i]);
            max_turn = max_turn.max(phi.abs().to_degrees());
            profile_kappa[i] = phi / (0.5 * (len[i - 1] + len[i]));
        }
    }
    let max_curvature = profile_kappa.iter().fold(0.0f64, |m, k| m.max(k.abs()));
    let max_slope_percent =
        cells.iter().map(|&c| 100.0 * view.theta[view.shape.idx(c)].tan()).fold(0.0f64, f64::max);
    PathMetrics {
        length_2d_m: l2,
        length_3d_m: l3,
        max_slope_percent,
        max_turn_deg: max_turn,
        max_curvature,
        max_steering_deg: vehicle.steering_deg(max_curvature),
        terrain_cost: costs.terrain,
        risk: costs.risk,
        cost_j: costs.j,
        min_clearance_m: path_clearance(view, pts),
        max_pitch_up_percent: up,
        max_pitch_down_percent: down,
        max_roll_percent: roll,
        profile_s,
        profile_kappa,
    }
}

fn check_common(view: &TerrainView<'_>, vehicle: &Vehicle, risk_weight: f64, n: usize) -> Result<()> {
    view.validate()?;
    vehicle.validate()?;
    if !(risk_weight.is_finite() && risk_weight >= 0.0) {
        return Err(crate::error::bad_param(format!("risk_weight must be >= 0, got {risk_weight}")));
    }
    if n == 0 {
        return Err(invalid("the path is empty"));
    }
    Ok(())
}

/// Metrics (D13) of a polyline of points in local metres: the costs are the
/// D4 integral along it ([`crate::cost::curve_costs`]), `z` (for the 3D
/// length) is bilinear on the DEM. Without the DEM gradient the pitch and
/// roll fields are NaN ([`evaluate_with_gradient`]).
///
/// # Errors
/// [`crate::OffroadError::InvalidInput`] for an empty path or a point off the
/// map; [`crate::OffroadError::InvalidParameter`] for a bad vehicle or a
/// negative `risk_weight`.
pub fn evaluate(
    view: &TerrainView<'_>,
    points: &[(f64, f64)],
    vehicle: &Vehicle,
    risk_weight: f64,
) -> Result<PathMetrics> {
    evaluate_with_gradient(view, None, points, vehicle, risk_weight)
}

/// [`evaluate`] with the DEM gradient: the largest pitch up, pitch down and
/// roll over the cells each segment crosses, for its heading, and the
/// vehicle's roll penalty in the costs ([`crate::heading`]).
///
/// # Errors
/// As [`evaluate`]; `InvalidInput` for a gradient of the wrong length.
pub fn evaluate_with_gradient(
    view: &TerrainView<'_>,
    gradient: Option<Gradient<'_>>,
    points: &[(f64, f64)],
    vehicle: &Vehicle,
    risk_weight: f64,
) -> Result<PathMetrics> {
    check_common(view, vehicle, risk_weight, points.len())?;
    let heading = heading_of(view, gradient, vehicle)?;
    let cells = points
        .iter()
        .map(|&(x, y)| {
            point_to_cell(x, y, view).ok_or_else(|| invalid(format!("point ({x}, {y}) is off the map")))
        })
        .collect::<Result<Vec<_>>>()?;
    let z: Vec<f64> = points.iter().map(|&p| elevation_at(view, p)).collect();
    let c = curve_costs_heading(view, heading.as_ref(), points)
        .ok_or_else(|| invalid("the path leaves the map"))?;
    let costs = PathCosts { terrain: c.terrain, risk: c.risk, j: c.terrain + risk_weight * c.risk };
    let extremes = extremes_of(view, heading.as_ref(), points)?;
    Ok(metrics_of(view, points, &cells, &z, vehicle, costs, extremes))
}

/// The heading model of `vehicle` on `gradient` (checked), if a gradient is given.
fn heading_of<'a>(
    view: &TerrainView<'_>,
    gradient: Option<Gradient<'a>>,
    vehicle: &Vehicle,
) -> Result<Option<Heading<'a>>> {
    let Some(gradient) = gradient else { return Ok(None) };
    let h = Heading { gradient, limits: vehicle.heading_limits() };
    h.validate(view.shape)?;
    Ok(Some(h))
}

/// Pitch up, pitch down and roll extremes of a polyline (NaN without a gradient).
fn extremes_of(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    pts: &[(f64, f64)],
) -> Result<[f64; 3]> {
    match heading {
        None => Ok([f64::NAN; 3]),
        Some(h) => heading_extremes(view, &h.gradient, pts).ok_or_else(|| invalid("the path leaves the map")),
    }
}

/// Metrics (D13) of a grid path, with the D4 cost of each move
/// ([`crate::cost::path_costs`]: every crossed cell paid, `H` of the cells);
/// geometry through cell centres. Infinite terrain cost when a move crosses
/// an impassable cell. Without the DEM gradient the pitch and roll fields
/// are NaN ([`evaluate_cells_with_gradient`]).
///
/// # Errors
/// [`crate::OffroadError::InvalidInput`] for an empty path, a cell outside the
/// map or a move longer than 2 cells along an axis; as [`evaluate`] otherwise.
pub fn evaluate_cells(
    view: &TerrainView<'_>,
    cells: &[Cell],
    vehicle: &Vehicle,
    risk_weight: f64,
) -> Result<PathMetrics> {
    evaluate_cells_with_gradient(view, None, cells, vehicle, risk_weight)
}

/// [`evaluate_cells`] with the DEM gradient (as [`evaluate_with_gradient`]).
///
/// # Errors
/// As [`evaluate_cells`]; `InvalidInput` for a gradient of the wrong length.
pub fn evaluate_cells_with_gradient(
    view: &TerrainView<'_>,
    gradient: Option<Gradient<'_>>,
    cells: &[Cell],
    vehicle: &Vehicle,
    risk_weight: f64,
) -> Result<PathMetrics> {
    check_common(view, vehicle, risk_weight, cells.len())?;
    let heading = heading_of(view, gradient, vehicle)?;
    if let Some(c) = cells.iter().find(|c| c.0 >= view.shape.rows || c.1 >= view.shape.cols) {
        return Err(invalid(format!("path cell {c:?} is outside the map")));
    }
    for w in cells.windows(2) {
        if w[0].0.abs_diff(w[1].0).max(w[0].1.abs_diff(w[1].1)) > 2 {
            return Err(invalid(format!("path move {:?} -> {:?} is longer than 2 cells", w[0], w[1])));
        }
    }
    let pts: Vec<(f64, f64)> = cells.iter().map(|&c| cell_center(c, view.cell)).collect();
    let z: Vec<f64> = cells.iter().map(|&c| view.elevation[view.shape.idx(c)]).collect();
    let mut costs = path_costs_heading(view, heading.as_ref(), cells, risk_weight);
    if !drives_passable(view, cells) {
        (costs.terrain, costs.j) = (f64::INFINITY, f64::INFINITY);
    }
    let extremes = extremes_of(view, heading.as_ref(), &pts)?;
    Ok(metrics_of(view, &pts, cells, &z, vehicle, costs, extremes))
}

/// True when every cell each move of `cells` crosses (start and end
/// included) is passable and its rate finite.
fn drives_passable(view: &TerrainView<'_>, cells: &[Cell]) -> bool {
    let ok = |i: usize| view.passable(i) && crate::cost::cost_per_m(view, i).is_finite();
    cells.first().is_none_or(|&c| ok(view.shape.idx(c)))
        && cells.windows(2).all(|w| {
            let (dr, dc) = (w[1].0 as isize - w[0].0 as isize, w[1].1 as isize - w[0].1 as isize);
            MoveCells::new(dr, dc, view.cell).cells.iter().all(|&(r, c)| {
                ok(view.shape.idx(((w[0].0 as isize + r) as usize, (w[0].1 as isize + c) as usize)))
            })
        })
}

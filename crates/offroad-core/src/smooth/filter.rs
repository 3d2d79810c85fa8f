//! Node filtering (D11, Sec. 5.1): keep only the key nodes of a grid path.
//!
//! The paper extends a segment from an anchor node by node while it passes
//! four tests and keeps the last passing node. We keep the four tests but
//! choose the key nodes together ([`super::keys`], issue #10 item 4): among
//! the key polylines whose segments pass tests 1–3, the one with the fewest
//! corners failing test 4, and among those the cheapest on the exact cost
//! integral. The greedy extension cut corners through costlier cells as far as
//! the allowance let it (the optimal path's J grew by about 30 % in smoothing).
//!
//! - Test 1: every cell of the segment's closed supercover is passable.
//! - Test 2: the segment keeps the vehicle's footprint clearance from the
//!   edges of every impassable cell ([`crate::clearance`]).
//! - Test 3: the segment's total D4 cost (not its cost per metre) is at most
//!   `cost_ratio_max` × that of the grid sub-path it replaces (always the grid
//!   path itself, so allowances do not compound).
//! - Test 4 (D11, "turning capability") is read kinematically, not as a bound
//!   on the polyline's turn angle: the paper's bound is the front-wheel
//!   steering angle (35°), a different quantity. The turn `θ` at a key between
//!   its key segments (lengths `L1`, `L2`) passes when the G2 corner blend of
//!   [`super::g2_blend`] that reaches exactly `κ_max` fits in half of each
//!   leg: `c4·sin(θ/2) / (κ_max·cos²(θ/2)) ≤ min(L1, L2)/2` ([`turn_fits`];
//!   `c4 ≈ 1.12`, about 12 % above the circular-arc bound `R_min·tan(θ/2)`).
//!   `max_turn_deg` is an optional extra hard limit.
//!
//! The grid path's own moves always pass tests 1–3, so a key polyline always
//! exists; corners that still fail test 4 are left to the corner repair
//! ([`super::repair_keys`]) and, failing that, are reported by the re-check.

use super::bezier::TurnTable;
use super::g2::blend_need;
use super::keys::select_keys;
use super::params::SmoothParams;
use crate::clearance::segment_clear;
use crate::cost::polyline_cost;
use crate::error::{bad_param, Result};
use crate::geom::{cell_center, segment_passable, Point};
use crate::grid::Cell;
use crate::params::Vehicle;
use crate::terrain::TerrainView;

/// Parameters of node filtering (D11), with the paper's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterParams {
    /// Deprecated since 0.2.0, without effect: test 2 keeps the vehicle's
    /// footprint, [`Vehicle::required_clearance_m`] from impassable cells'
    /// edges. Still accepted (and validated, `>= 0`) for compatibility; the
    /// Python dataclass warns on a non-default value.
    #[deprecated(
        since = "0.2.0",
        note = "the clearance is the vehicle's footprint, Vehicle::required_clearance_m"
    )]
    pub clearance_cells: f64,
    /// Test 3: a key segment's total D4 cost (the exact integral) may be at
    /// most this many times that of the grid sub-path it replaces (before
    /// 0.2.0: its cost per metre). Among the segments it allows, the keys are
    /// chosen cheapest first; a larger value lets more corners be cut where
    /// the smoother needs it (docs/smoothing.md has the measured trade-off).
    pub cost_ratio_max: f64,
    /// Test 4, optional extra hard limit: largest turn (degrees) of the
    /// polyline at a key node; `None` (default) = only the kinematic test.
    pub max_turn_deg: Option<f64>,
    /// Sampling step of the cost integral, in cells (of `min(dx, dy)`).
    pub cost_step_cells: f64,
}

#[allow(deprecated)] // the deprecated field still has its default
impl Default for FilterParams {
    fn default() -> Self {
        Self { clearance_cells: 1.0, cost_ratio_max: 1.5, max_turn_deg: None, cost_step_cells: 0.25 }
    }
}

impl FilterParams {
    /// Checks every value; the message names the first bad field.
    ///
    /// # Errors
    /// [`crate::OffroadError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        #[allow(deprecated)] // accepted values stay those of 0.1
        let clearance_cells = self.clearance_cells;
        if !(clearance_cells.is_finite() && clearance_cells >= 0.0) {
            return Err(bad_param(format!("clearance_cells must be >= 0, got {clearance_cells}")));
        }
        if !(self.cost_ratio_max.is_finite() && self.cost_ratio_max >= 1.0) {
            return Err(bad_param(format!("cost_ratio_max must be >= 1, got {}", self.cost_ratio_max)));
        }
        if let Some(t) = self.max_turn_deg {
            if !(t.is_finite() && (0.0..=180.0).contains(&t)) {
                return Err(bad_param(format!("max_turn_deg must lie in [0, 180], got {t}")));
            }
        }
        if !(self.cost_step_cells.is_finite() && self.cost_step_cells > 0.0) {
            return Err(bad_param(format!("cost_step_cells must be > 0, got {}", self.cost_step_cells)));
        }
        Ok(())
    }
}

/// Angle in degrees between two direction vectors, in `[0, 180]`.
pub(crate) fn turn_deg(a: Point, b: Point) -> f64 {
    let cross = a.0 * b.1 - a.1 * b.0;
    let dot = a.0 * b.0 + a.1 * b.1;
    cross.atan2(dot).abs().to_degrees()
}

/// The kinematic turn test (D11 test 4, our reading): true when a turn of
/// `theta_rad` between legs of `l1` and `l2` metres can be blended by the G2
/// corner blend peaking at exactly `max_curvature` within half of each leg,
/// `c4·sin(θ/2) / (κ_max·cos²(θ/2)) ≤ min(l1, l2)/2`. A turn of π never fits.
///
/// ```
/// use offroad_core::smooth::turn_fits;
/// // 90° needs c4·sin45°/(0.15·cos²45°) = 10.58 m on each half-leg.
/// assert!(turn_fits(std::f64::consts::FRAC_PI_2, 21.2, 30.0, 0.15));
/// assert!(!turn_fits(std::f64::consts::FRAC_PI_2, 21.1, 30.0, 0.15));
/// ```
pub fn turn_fits(theta_rad: f64, l1: f64, l2: f64, max_curvature: f64) -> bool {
    let psi = theta_rad.abs() / 2.0;
    if psi >= std::f64::consts::FRAC_PI_2 - 1e-12 {
        return false;
    }
    blend_need(psi, max_curvature) <= 0.5 * l1.min(l2) + 1e-9
}

/// Tests 1–3 of D11 against a reference polyline, and test 4 (kinematic turn
/// plus the optional hard limit): shared by filtering and the corner repair.
pub(crate) struct Pass<'v, 'a> {
    view: &'a TerrainView<'v>,
    clearance_m: f64,
    ratio: f64,
    max_turn_deg: Option<f64>,
    max_curvature: f64,
    step_m: f64,
}

impl<'v, 'a> Pass<'v, 'a> {
    /// The tests with `params` and the vehicle's `κ_max`.
    pub(crate) fn new(view: &'a TerrainView<'v>, params: &FilterParams, vehicle: &Vehicle) -> Self {
        Pass {
            view,
            clearance_m: vehicle.required_clearance_m(),
            ratio: params.cost_ratio_max,
            max_turn_deg: params.max_turn_deg,
            max_curvature: vehicle.max_curvature_per_m,
            step_m: params.cost_step_cells * view.cell.dx.min(view.cell.dy),
        }
    }

    /// Prefix sums of the sampled cost and length of the polyline `pts`
    /// (the reference of test 3).
    pub(crate) fn prefix(&self, pts: &[Point]) -> (Vec<f64>, Vec<f64>) {
        let (mut pc, mut pl) = (vec![0.0], vec![0.0]);
        for w in pts.windows(2) {
            let (c, l) = polyline_cost(self.view, w, self.step_m);
            pc.push(pc.last().unwrap_or(&0.0) + c);
            pl.push(pl.last().unwrap_or(&0.0) + l);
        }
        (pc, pl)
    }

    /// The total cost of the key segment `pts[i] → pts[j]` when it may be one
    /// (the grid path's own move always may; otherwise tests 1–3).
    pub(crate) fn segment_cost_if_ok(
        &self,
        pts: &[Point],
        i: usize,
        j: usize,
        pc: &[f64],
        pl: &[f64],
    ) -> Option<f64> {
        if j == i + 1 {
            return Some(pc[j] - pc[i]);
        }
        self.segment_test(pts, i, j, pc, pl)
    }

    /// Test 4 at `b` for the key polyline `a → b → c`.
    pub(crate) fn turn_ok_between(&self, a: Point, b: Point, c: Point) -> bool {
        self.turn_ok((b.0 - a.0, b.1 - a.1), (c.0 - b.0, c.1 - b.1))
    }

    /// Test 4 for the turn from `prev` (a key segment vector) to `next`.
    fn turn_ok(&self, prev: Point, next: Point) -> bool {
        let deg = turn_deg(prev, next);
        if self.max_turn_deg.is_some_and(|t| deg > t + 1e-9) {
            return false;
        }
        turn_fits(deg.to_radians(), prev.0.hypot(prev.1), next.0.hypot(next.1), self.max_curvature)
    }

    /// Tests 1–3 of D11 for the segment `pts[a] → pts[k]` (`a < k`), with
    /// `pc`, `pl` from [`Pass::prefix`] of `pts`.
    pub(crate) fn segment_ok(&self, pts: &[Point], a: usize, k: usize, pc: &[f64], pl: &[f64]) -> bool {
        self.segment_test(pts, a, k, pc, pl).is_some()
    }

    /// Tests 1–3 of D11 for the segment `pts[a] → pts[k]`: its total cost
    /// when it is passable (test 1), keeps the footprint (test 2) and costs at
    /// most `cost_ratio_max` × the grid path `a..=k` it replaces (test 3).
    fn segment_test(&self, pts: &[Point], a: usize, k: usize, pc: &[f64], pl: &[f64]) -> Option<f64> {
        let (p, q) = (pts[a], pts[k]);
        if !segment_passable(self.view, p, q) || !segment_clear(self.view, p, q, self.clearance_m) {
            return None;
        }
        let (cost, len) = polyline_cost(self.view, &[p, q], self.step_m);
        let (ref_cost, ref_len) = (pc[k] - pc[a], pl[k] - pl[a]);
        // Totals, not means per metre: a shortcut may not cost more than the
        // sub-path it replaces, up to the allowance.
        (len > 0.0
            && ref_len > 0.0
            && cost.is_finite()
            && cost <= self.ratio * ref_cost + 1e-9 * (1.0 + ref_cost))
            .then_some(cost)
    }
}

/// Node filtering (D11): the indices into `cells` of the key nodes, first and
/// last included, in order. Cells are taken as given (no validation of moves:
/// see [`super::smooth_path`]); an empty input gives an empty output.
///
/// # Errors
/// [`crate::OffroadError::InvalidParameter`] for bad `params` or vehicle.
pub fn filter_nodes(
    view: &TerrainView<'_>,
    cells: &[Cell],
    vehicle: &Vehicle,
    params: &FilterParams,
) -> Result<Vec<usize>> {
    params.validate()?;
    vehicle.validate()?;
    view.validate()?;
    if cells.len() <= 2 {
        return Ok((0..cells.len()).collect());
    }
    Ok(filter_for(view, cells, vehicle, params, None))
}

/// [`filter_nodes`] for a smoother: with `bezier` (its parameters), test 4
/// is the paper cubic's own kinematic verdict ([`TurnTable`]: some factor of
/// the schedule keeps `κ_max` on the piece after the corner) instead of the
/// G2 blend's. Parameters are taken as validated.
pub(crate) fn filter_for(
    view: &TerrainView<'_>,
    cells: &[Cell],
    vehicle: &Vehicle,
    params: &FilterParams,
    bezier: Option<&SmoothParams>,
) -> Vec<usize> {
    if cells.len() <= 2 {
        return (0..cells.len()).collect();
    }
    let pass = Pass::new(view, params, vehicle);
    let pts: Vec<Point> = cells.iter().map(|&c| cell_center(c, view.cell)).collect();
    let (pc, pl) = pass.prefix(&pts);
    match bezier {
        None => select_keys(&pass, &pts, (&pc, &pl), &|a, b, c| pass.turn_ok_between(a, b, c)),
        Some(sp) => {
            let table = TurnTable::new(sp);
            let turn_ok = |a: Point, b: Point, c: Point| {
                let (u, v) = ((b.0 - a.0, b.1 - a.1), (c.0 - b.0, c.1 - b.1));
                let deg = turn_deg(u, v);
                pass.max_turn_deg.is_none_or(|t| deg <= t + 1e-9)
                    && table.fits(deg, v.0.hypot(v.1), pass.max_curvature)
            };
            select_keys(&pass, &pts, (&pc, &pl), &turn_ok)
        }
    }
}

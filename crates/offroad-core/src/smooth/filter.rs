//! Node filtering (D11, Sec. 5.1): keep only the key nodes of a grid path.
//!
//! From anchor `A`, the segment `A → P_k` is extended node by node while it
//! passes the four tests of D11; the last passing node becomes the next key
//! node and anchor. The node right after the anchor is always accepted, so
//! filtering terminates. One such pass is repeated on its own output until
//! nothing changes, which makes filtering idempotent (filtering the key nodes
//! again returns them all).
//!
//! Note on test 4 (D11): it can only stop an extension, never remove a turn.
//! At a corner sharper than `max_turn_deg` that obstacles or cost force, the
//! node right after the corner is kept (always accepted), which leaves a key
//! segment one move long that no cubic can bend within `κ_max`; the smoothers
//! then report the corner. `max_turn_deg = Some(180.0)` turns the test off.

use super::geom::{cell_center, polyline_cost, segment_clear, segment_passable, Point};
use crate::error::{bad_param, Result};
use crate::grid::Cell;
use crate::params::Vehicle;
use crate::terrain::TerrainView;

/// Parameters of node filtering (D11), with the paper's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterParams {
    /// Clearance of test 2 in cells: no impassable cell centre strictly closer
    /// than `clearance_cells·max(dx, dy)` metres to the segment.
    pub clearance_cells: f64,
    /// Test 3: the segment's mean D4 cost per metre may be at most this many
    /// times that of the path it replaces.
    pub cost_ratio_max: f64,
    /// Test 4: largest turn (degrees) from the previous key segment;
    /// `None` = the vehicle's `max_steering_deg`.
    pub max_turn_deg: Option<f64>,
    /// Sampling step of the cost integral, in cells (of `min(dx, dy)`).
    pub cost_step_cells: f64,
}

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
        if !(self.clearance_cells.is_finite() && self.clearance_cells >= 0.0) {
            return Err(bad_param(format!("clearance_cells must be >= 0, got {}", self.clearance_cells)));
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

struct Pass<'v, 'a> {
    view: &'a TerrainView<'v>,
    clearance_m: f64,
    ratio: f64,
    max_turn_deg: f64,
    step_m: f64,
}

impl Pass<'_, '_> {
    /// One filtering pass over `pts`; returns the kept indices.
    fn run(&self, pts: &[Point]) -> Vec<usize> {
        // Prefix sums of the reference path's sampled cost and length (test 3).
        let (mut pc, mut pl) = (vec![0.0], vec![0.0]);
        for w in pts.windows(2) {
            let (c, l) = polyline_cost(self.view, w, self.step_m);
            pc.push(pc.last().unwrap_or(&0.0) + c);
            pl.push(pl.last().unwrap_or(&0.0) + l);
        }
        let last = pts.len() - 1;
        let mut keys = vec![0];
        let mut prev_dir: Option<Point> = None;
        let mut a = 0;
        while a < last {
            let mut best = a + 1; // always accepted: termination
            for k in a + 2..=last {
                if self.segment_ok(pts, a, k, prev_dir, &pc, &pl) {
                    best = k;
                } else {
                    break; // the paper stops at the first failing node
                }
            }
            prev_dir = Some((pts[best].0 - pts[a].0, pts[best].1 - pts[a].1));
            keys.push(best);
            a = best;
        }
        keys
    }

    /// The four tests of D11 for the segment `pts[a] → pts[k]`.
    fn segment_ok(
        &self,
        pts: &[Point],
        a: usize,
        k: usize,
        prev: Option<Point>,
        pc: &[f64],
        pl: &[f64],
    ) -> bool {
        let (p, q) = (pts[a], pts[k]);
        if let Some(d) = prev {
            if turn_deg(d, (q.0 - p.0, q.1 - p.1)) > self.max_turn_deg + 1e-9 {
                return false;
            }
        }
        if !segment_passable(self.view, p, q) || !segment_clear(self.view, p, q, self.clearance_m) {
            return false;
        }
        let (cost, len) = polyline_cost(self.view, &[p, q], self.step_m);
        let (ref_cost, ref_len) = (pc[k] - pc[a], pl[k] - pl[a]);
        if len <= 0.0 || ref_len <= 0.0 {
            return false;
        }
        let (per_m, ref_per_m) = (cost / len, ref_cost / ref_len);
        per_m <= self.ratio * ref_per_m + 1e-9 * (1.0 + ref_per_m)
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
    if cells.len() <= 2 {
        return Ok((0..cells.len()).collect());
    }
    let pass = Pass {
        view,
        clearance_m: params.clearance_cells * view.cell.dx.max(view.cell.dy),
        ratio: params.cost_ratio_max,
        max_turn_deg: params.max_turn_deg.unwrap_or(vehicle.max_steering_deg),
        step_m: params.cost_step_cells * view.cell.dx.min(view.cell.dy),
    };
    let mut idx: Vec<usize> = (0..cells.len()).collect();
    loop {
        let pts: Vec<Point> = idx.iter().map(|&i| cell_center(cells[i], view.cell)).collect();
        let kept = pass.run(&pts);
        if kept.len() == idx.len() {
            return Ok(idx);
        }
        idx = kept.into_iter().map(|k| idx[k]).collect();
    }
}

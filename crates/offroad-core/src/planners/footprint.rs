//! Hazard inflation by the vehicle's footprint (`PlanOptions::inflate_by_vehicle`,
//! issue #10 item 6): every cell whose centre lies closer than
//! `Vehicle::required_clearance_m` (`width_m/2 + safety_distance_m`) to the
//! square of an impassable cell is treated as impassable by every planner, so
//! a planned path can keep the clearance the smoother and the metrics check
//! ([`crate::clearance`]) instead of only being reported infeasible.
//!
//! The distance from the centre of `(r, c)` to the square of `(r', c')` is
//! `hypot(e(c − c')·dx, e(r − r')·dy)` with `e(k) = max(0, |k| − ½)`, exact in
//! metres on non-square cells. It is computed separably: per row, the
//! horizontal distance to the nearest impassable square of that row (two
//! sweeps); then per cell, the least `hypot` over the rows whose vertical
//! distance alone is below the clearance (a window of about
//! `required/dy + ½` rows each side), so the transform costs
//! `O(cells × window)`.

use crate::clearance::too_close;
use crate::error::{OffroadError, Result};
use crate::grid::Cell;
use crate::params::Vehicle;
use crate::terrain::TerrainView;

/// Per cell, the distance (metres) from its centre to the nearest impassable
/// square, when it is below `limit_m`; `f64::INFINITY` otherwise (and 0 on
/// an impassable cell). `limit_m <= 0` gives no finite distance at all.
fn centre_clearance(view: &TerrainView<'_>, limit_m: f64) -> Vec<f64> {
    let (rows, cols) = (view.shape.rows, view.shape.cols);
    let (dx, dy) = (view.cell.dx, view.cell.dy);
    let e = |k: usize| (k as f64 - 0.5).max(0.0);
    // Horizontal distance to the nearest impassable square in the same row.
    let mut h = vec![f64::INFINITY; rows * cols];
    for r in 0..rows {
        let row = &mut h[r * cols..(r + 1) * cols];
        let mut last: Option<usize> = None;
        for (c, v) in row.iter_mut().enumerate() {
            if view.impassable[r * cols + c] {
                last = Some(c);
            }
            if let Some(b) = last {
                *v = if b == c { 0.0 } else { e(c - b) * dx };
            }
        }
        last = None;
        for c in (0..cols).rev() {
            if view.impassable[r * cols + c] {
                last = Some(c);
            }
            if let Some(b) = last {
                row[c] = row[c].min(if b == c { 0.0 } else { e(b - c) * dx });
            }
        }
    }
    // Rows farther than the window have a vertical gap of at least `limit_m`.
    let window =
        if limit_m.is_finite() { ((limit_m / dy + 0.5).floor() as usize).saturating_add(1) } else { rows };
    let mut out = vec![f64::INFINITY; rows * cols];
    for r in 0..rows {
        let (lo, hi) = (r.saturating_sub(window), (r + window).min(rows - 1));
        for c in 0..cols {
            let mut best = f64::INFINITY;
            for q in lo..=hi {
                let hq = h[q * cols + c];
                if hq.is_finite() {
                    best = best.min((e(r.abs_diff(q)) * dy).hypot(hq));
                }
            }
            if best < limit_m {
                out[r * cols + c] = best;
            }
        }
    }
    out
}

/// The impassable mask the planners use with `inflate_by_vehicle`: every
/// impassable cell, and every cell whose centre lies closer than
/// `required_m` to an impassable cell's square (strict, with the tolerance of
/// [`crate::clearance::too_close`]: a centre at exactly `required_m` stays
/// passable). Row-major, like `view.impassable`.
///
/// ```
/// use offroad_core::planners::inflated_mask;
/// use offroad_core::{CellSize, GridShape, TerrainView};
/// let (zero, one) = (vec![0.0; 15], vec![1.0; 15]);
/// let mut blocked = vec![false; 15];
/// blocked[7] = true; // (1, 2) in a 3×5 map of 1 m cells
/// let view = TerrainView {
///     shape: GridShape::new(3, 5),
///     cell: CellSize::square(1.0).unwrap(),
///     elevation: &zero, theta: &zero, impassable: &blocked,
///     surface_cost: &one, slope_penalty: &zero, potential: &zero,
/// };
/// // 1 m: the 8 neighbours' centres are 0.5 m or 0.71 m from the square.
/// let m = inflated_mask(&view, 1.0);
/// assert_eq!(m.iter().filter(|&&b| b).count(), 9);
/// // 0.5 m: a centre exactly 0.5 m away stays passable; the diagonals too.
/// assert_eq!(inflated_mask(&view, 0.5), blocked);
/// ```
pub fn inflated_mask(view: &TerrainView<'_>, required_m: f64) -> Vec<bool> {
    mask_of(view, &centre_clearance(view, required_m), required_m)
}

fn mask_of(view: &TerrainView<'_>, d: &[f64], required_m: f64) -> Vec<bool> {
    view.impassable.iter().zip(d).map(|(&b, &di)| b || too_close(di, required_m)).collect()
}

/// The inflated mask for `vehicle`, after checking that the start and goal
/// keep the footprint.
///
/// # Errors
/// [`OffroadError::StartInFootprint`] / [`OffroadError::GoalInFootprint`]
/// when a passable start or goal lies within the footprint of an impassable
/// cell.
pub(super) fn inflate_for(
    view: &TerrainView<'_>,
    vehicle: &Vehicle,
    start: Cell,
    goal: Cell,
) -> Result<Vec<bool>> {
    let required_m = vehicle.required_clearance_m();
    let d = centre_clearance(view, required_m);
    let mask = mask_of(view, &d, required_m);
    let (s, g) = (view.shape.idx(start), view.shape.idx(goal));
    if mask[s] && !view.impassable[s] {
        return Err(OffroadError::StartInFootprint { cell: start, clearance_m: d[s], required_m });
    }
    if mask[g] && !view.impassable[g] {
        return Err(OffroadError::GoalInFootprint { cell: goal, clearance_m: d[g], required_m });
    }
    Ok(mask)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CellSize, GridShape};
    use crate::rng::SplitMix64;

    /// Brute force over every impassable cell: the centre-to-square distance.
    fn brute(view: &TerrainView<'_>, r: usize, c: usize) -> f64 {
        let (dx, dy) = (view.cell.dx, view.cell.dy);
        let p = ((c as f64 + 0.5) * dx, (r as f64 + 0.5) * dy);
        (0..view.shape.len())
            .filter(|&i| view.impassable[i])
            .map(|i| {
                let (rr, cc) = view.shape.cell(i);
                let ex = (cc as f64 * dx - p.0).max(p.0 - (cc + 1) as f64 * dx).max(0.0);
                let ey = (rr as f64 * dy - p.1).max(p.1 - (rr + 1) as f64 * dy).max(0.0);
                ex.hypot(ey)
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn the_transform_matches_brute_force_on_non_square_cells() {
        let shape = GridShape::new(13, 11);
        let z = vec![0.0; shape.len()];
        let mut rng = SplitMix64::new(3);
        for case in 0..40 {
            let cell = if case % 2 == 0 {
                CellSize::new(0.7, 1.9).unwrap()
            } else {
                CellSize::new(2.5, 1.0).unwrap()
            };
            let blocked: Vec<bool> = (0..shape.len()).map(|_| rng.next_f64() < 0.06).collect();
            let view = TerrainView {
                shape,
                cell,
                elevation: &z,
                theta: &z,
                impassable: &blocked,
                surface_cost: &z,
                slope_penalty: &z,
                potential: &z,
            };
            let required = 0.3 + 4.0 * rng.next_f64();
            let d = centre_clearance(&view, required);
            let mask = inflated_mask(&view, required);
            for i in 0..shape.len() {
                let (r, c) = shape.cell(i);
                let b = brute(&view, r, c);
                if b < required {
                    assert!((d[i] - b).abs() < 1e-12, "case {case} {r},{c}: {} vs {b}", d[i]);
                } else {
                    assert!(d[i].is_infinite());
                }
                assert_eq!(mask[i], blocked[i] || too_close(b, required), "case {case} {r},{c}");
            }
        }
    }
}

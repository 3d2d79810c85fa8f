//! Step costs and path costs on a [`TerrainView`]: the D4 step cost, the
//! planners' own variants, the D8 obstacle count `r`, and the checks every
//! planner runs before searching.

use crate::error::{invalid, OffroadError, Result};
use crate::grid::{Cell, GridShape};
use crate::terrain::TerrainView;

/// `sec θ` (the 3D stretch of a metre of ground, Eq. 10).
#[inline]
pub fn sec(theta: f64) -> f64 {
    1.0 / theta.cos()
}

/// D4 step cost of the move `a → b` (row-major indices) of length `d_m`:
/// `surface_cost[b]·d·sec θ[b] + slope_penalty[b]·max(0, H[b] − H[a])`.
#[inline]
pub fn d4_step(view: &TerrainView<'_>, a: usize, b: usize, d_m: f64) -> f64 {
    view.surface_cost[b] * d_m * sec(view.theta[b]) + climb_cost(view, a, b)
}

/// The uphill part of D4: `slope_penalty[b]·max(0, H[b] − H[a])` (Eq. 6).
#[inline]
pub fn climb_cost(view: &TerrainView<'_>, a: usize, b: usize) -> f64 {
    let dh = view.elevation[b] - view.elevation[a];
    if dh > 0.0 {
        view.slope_penalty[b] * dh
    } else {
        0.0
    }
}

/// `astar-3d` step cost: `d·sec θ[b] + slope_penalty[b]·max(0, Δh)` (no
/// surface cost, no potential; Table 2's 3D-A*).
#[inline]
pub fn step_3d(view: &TerrainView<'_>, a: usize, b: usize, d_m: f64) -> f64 {
    d_m * sec(view.theta[b]) + climb_cost(view, a, b)
}

/// The costs of a path, re-summed over its moves whatever planner made it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathCosts {
    /// `Σ` D4 step cost.
    pub terrain: f64,
    /// `Σ P(b)·d`.
    pub risk: f64,
    /// `terrain + risk_weight·risk`.
    pub j: f64,
}

/// Re-sums D4 and the risk `Σ P(b)·d` over the moves of `cells`.
pub fn path_costs(view: &TerrainView<'_>, cells: &[Cell], risk_weight: f64) -> PathCosts {
    let mut terrain = 0.0;
    let mut risk = 0.0;
    for w in cells.windows(2) {
        let (a, b) = (view.shape.idx(w[0]), view.shape.idx(w[1]));
        let d = view.cell.dist_m(w[0], w[1]);
        terrain += d4_step(view, a, b, d);
        risk += view.potential[b] * d;
    }
    PathCosts { terrain, risk, j: terrain + risk_weight * risk }
}

/// D8: the number of impassable cells whose centre lies closer than
/// `safety_m` to the segment between the centres of `a` and `b`.
pub fn hazards_near_segment(view: &TerrainView<'_>, a: Cell, b: Cell, safety_m: f64) -> u32 {
    if safety_m <= 0.0 {
        return 0;
    }
    let (dx, dy) = (view.cell.dx, view.cell.dy);
    let reach_r = (safety_m / dy).ceil() as usize;
    let reach_c = (safety_m / dx).ceil() as usize;
    let shape = view.shape;
    let r0 = a.0.min(b.0).saturating_sub(reach_r);
    let r1 = (a.0.max(b.0) + reach_r).min(shape.rows - 1);
    let c0 = a.1.min(b.1).saturating_sub(reach_c);
    let c1 = (a.1.max(b.1) + reach_c).min(shape.cols - 1);
    // Metric coordinates relative to a's centre: x east, y south.
    let (sx, sy) = ((b.1 as f64 - a.1 as f64) * dx, (b.0 as f64 - a.0 as f64) * dy);
    let len2 = sx * sx + sy * sy;
    let limit2 = safety_m * safety_m;
    let mut count = 0;
    for r in r0..=r1 {
        let row = r * shape.cols;
        for c in c0..=c1 {
            if !view.impassable[row + c] {
                continue;
            }
            let (px, py) = ((c as f64 - a.1 as f64) * dx, (r as f64 - a.0 as f64) * dy);
            let t = if len2 > 0.0 { ((px * sx + py * sy) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let (ex, ey) = (px - t * sx, py - t * sy);
            if ex * ex + ey * ey < limit2 {
                count += 1;
            }
        }
    }
    count
}

/// Checks that start and goal are inside and not blocked.
///
/// # Errors
/// `StartOutsideMap`, `GoalOutsideMap`, `StartBlocked`, `GoalBlocked`.
pub fn check_endpoints(shape: GridShape, blocked: &[bool], start: Cell, goal: Cell) -> Result<()> {
    let inside = |c: Cell| c.0 < shape.rows && c.1 < shape.cols;
    if !inside(start) {
        return Err(OffroadError::StartOutsideMap(start, shape.rows, shape.cols));
    }
    if !inside(goal) {
        return Err(OffroadError::GoalOutsideMap(goal, shape.rows, shape.cols));
    }
    if blocked[shape.idx(start)] {
        return Err(OffroadError::StartBlocked(start));
    }
    if blocked[shape.idx(goal)] {
        return Err(OffroadError::GoalBlocked(goal));
    }
    Ok(())
}

/// Checks the layers of every passable cell: finite elevation, `0 ≤ θ < π/2`,
/// finite non-negative surface cost, slope penalty and potential. Returns the
/// least `surface_cost` and the least `potential` over passable cells (the
/// `optimal` heuristic's slopes).
///
/// # Errors
/// [`OffroadError::InvalidInput`] naming the first bad layer and cell.
pub fn check_layers(view: &TerrainView<'_>) -> Result<(f64, f64)> {
    let mut min_surface = f64::INFINITY;
    let mut min_potential = f64::INFINITY;
    for i in 0..view.shape.len() {
        if view.impassable[i] {
            continue;
        }
        let (h, t, s, k, p) = (
            view.elevation[i],
            view.theta[i],
            view.surface_cost[i],
            view.slope_penalty[i],
            view.potential[i],
        );
        let bad = if !h.is_finite() {
            Some(("elevation", h))
        } else if !(0.0..std::f64::consts::FRAC_PI_2).contains(&t) {
            Some(("theta", t))
        } else if !(s.is_finite() && s >= 0.0) {
            Some(("surface_cost", s))
        } else if !(k.is_finite() && k >= 0.0) {
            Some(("slope_penalty", k))
        } else if !(p.is_finite() && p >= 0.0) {
            Some(("potential", p))
        } else {
            None
        };
        if let Some((what, v)) = bad {
            return Err(invalid(format!(
                "{what} of passable cell {:?} is {v}; planners need finite non-negative values \
                 (theta below pi/2)",
                view.shape.cell(i)
            )));
        }
        min_surface = min_surface.min(s);
        min_potential = min_potential.min(p);
    }
    Ok((min_surface, min_potential))
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;
    use crate::grid::CellSize;

    #[test]
    fn d4_pays_climbs_only() {
        let shape = GridShape::new(1, 2);
        let cell = CellSize::new(2.0, 1.0).unwrap();
        let elev = [0.0, 3.0];
        let theta = [0.0, 0.5];
        let imp = [false, false];
        let surf = [4.0, 5.0];
        let k0 = [7.0, 11.0];
        let pot = [0.0, 0.0];
        let v = TerrainView::new(shape, cell, &elev, &theta, &imp, &surf, &k0, &pot).unwrap();
        // Uphill 0 → 1 over 2 m: 5·2·sec(0.5) + 11·3.
        let up = 5.0 * 2.0 / 0.5f64.cos() + 33.0;
        assert!((d4_step(&v, 0, 1, 2.0) - up).abs() < 1e-12);
        // Downhill 1 → 0: only the surface term at θ = 0.
        assert_eq!(d4_step(&v, 1, 0, 2.0), 8.0);
        assert_eq!(step_3d(&v, 1, 0, 2.0), 2.0);
    }

    #[test]
    fn hazards_count_cells_near_the_segment() {
        // 3×5, an obstacle row below the segment (0,0) → (0,4) and one far cell.
        let shape = GridShape::new(3, 5);
        let cell = CellSize::square(1.0).unwrap();
        let n = shape.len();
        let mut imp = vec![false; n];
        imp[shape.idx((1, 2))] = true; // 1 m from the segment
        imp[shape.idx((2, 2))] = true; // 2 m
        let z = vec![0.0; n];
        let v = TerrainView::new(shape, cell, &z, &z, &imp, &z, &z, &z).unwrap();
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 4), 1.0), 0); // strictly closer
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 4), 1.01), 1);
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 4), 2.5), 2);
        // The segment (0,0) → (0,1) ends 1.41 m from (1, 2).
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 1), 1.4), 0);
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 1), 1.5), 1);
    }
}

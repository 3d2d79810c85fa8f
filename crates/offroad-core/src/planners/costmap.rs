//! [`super::plan_on_costmap`]: the exact least-cost path on a user's own
//! cost raster, scikit-image `MCP_Geometric`'s model: the move `a → b` of
//! `d` cells (1 or √2) costs `d·(c_a + c_b)/2`.

use super::moves::{cell_of, compile, is_interior, Move, EIGHT};
use super::{PlanOptions, PlanResult, Searched};
use crate::error::{invalid, OffroadError, Result};
use crate::grid::{Cell, CellSize, GridShape};
use crate::search::{best_first, SearchConfig};

/// Octile distance in cells (1 straight, √2 diagonal) from index `a` to `b`.
#[inline]
pub(super) fn octile(shape: GridShape, a: usize, b: Cell) -> f64 {
    let (r, c) = cell_of(a, shape.cols);
    let (dr, dc) = (r.abs_diff(b.0) as f64, c.abs_diff(b.1) as f64);
    let (lo, hi) = if dr < dc { (dr, dc) } else { (dc, dr) };
    hi - lo + std::f64::consts::SQRT_2 * lo
}

/// Least finite cost of a cost raster (a NaN or infinite cost blocks its
/// cell; the search reads blockage straight from the raster, no mask).
fn min_cost(cost: &[f64]) -> Result<f64> {
    let mut min = f64::INFINITY;
    for (i, &c) in cost.iter().enumerate() {
        if c < 0.0 {
            return Err(invalid(format!("cost raster has a negative cost {c} at index {i}")));
        }
        if c.is_finite() {
            min = min.min(c);
        }
    }
    Ok(min)
}

/// Start and goal inside and on a finite cost.
fn check_ends(cost: &[f64], shape: GridShape, start: Cell, goal: Cell) -> Result<()> {
    let inside = |c: Cell| c.0 < shape.rows && c.1 < shape.cols;
    if !inside(start) {
        return Err(OffroadError::StartOutsideMap(start, shape.rows, shape.cols));
    }
    if !inside(goal) {
        return Err(OffroadError::GoalOutsideMap(goal, shape.rows, shape.cols));
    }
    if !cost[shape.idx(start)].is_finite() {
        return Err(OffroadError::StartBlocked(start));
    }
    if !cost[shape.idx(goal)].is_finite() {
        return Err(OffroadError::GoalBlocked(goal));
    }
    Ok(())
}

/// See [`super::plan_on_costmap`].
pub(super) fn run(
    cost: &[f64],
    shape: GridShape,
    start: Cell,
    goal: Cell,
    corner_cutting: bool,
    opts: &PlanOptions,
) -> Result<PlanResult> {
    super::validate_options(opts)?;
    if shape.is_empty() {
        return Err(invalid("cost raster is empty"));
    }
    shape.check_len("cost", cost)?;
    let min_cost = min_cost(cost)?;
    check_ends(cost, shape, start, goal)?;
    let clock = std::time::Instant::now();
    let unit = CellSize::square(1.0)?;
    let mut moves: Vec<Move> = compile(&EIGHT, shape, unit);
    if corner_cutting {
        for m in &mut moves {
            m.crossed.clear(); // a diagonal only needs its end cell
        }
    }
    let h = if min_cost.is_finite() { min_cost } else { 0.0 };
    let goal_i = shape.idx(goal);
    let out = best_first(
        shape.len(),
        shape.idx(start),
        |i, buf| {
            let (r, c) = cell_of(i, shape.cols);
            let half = 0.5 * cost[i];
            let inside = is_interior(shape, r, c, 1);
            for mv in &moves {
                if !inside && !shape.contains(r as isize + mv.dr, c as isize + mv.dc) {
                    continue;
                }
                let j = (i as isize + mv.offset) as usize;
                let cj = cost[j];
                if !cj.is_finite() || mv.crossed.iter().any(|&o| !cost[(i as isize + o) as usize].is_finite())
                {
                    continue;
                }
                buf.push((j, mv.dist_m * (half + 0.5 * cj)));
            }
        },
        |m, g, _| g + h * octile(shape, m, goal),
        |i| i == goal_i,
        // Consistent heuristic: a monotone search, re-opening against rounding.
        SearchConfig { reopen: true, monotone: true },
        &opts.limits(),
    )?;
    let searched = Searched::from_unidirectional(&out, shape, opts.record_closed);
    let mut res = searched.into_result(shape, start, goal, clock)?;
    let total = res.search_cost;
    res.terrain_cost = total;
    res.cost_j = total;
    res.risk = 0.0;
    Ok(res)
}

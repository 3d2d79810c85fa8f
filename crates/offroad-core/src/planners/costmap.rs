//! [`super::plan_on_costmap`]: the exact least-cost path on a user's own
//! cost raster, scikit-image `MCP_Geometric`'s model: the move `a → b` of
//! `d` cells (1 or √2) costs `d·(c_a + c_b)/2`.

use std::f64::consts::SQRT_2;

use super::bidir;
use super::exact::{MoveTable, Padded, StepModel};
use super::moves::EIGHT;
use super::PlanOptions;
use super::PlanResult;
use crate::error::{invalid, OffroadError, Result};
use crate::grid::{Cell, GridShape};

/// Octile distance in cells (1 straight, √2 diagonal) from `a` to `b`.
#[inline]
pub(super) fn octile(a: Cell, b: Cell) -> f64 {
    let (dr, dc) = (a.0.abs_diff(b.0) as f64, a.1.abs_diff(b.1) as f64);
    let (lo, hi) = if dr < dc { (dr, dc) } else { (dc, dr) };
    hi - lo + SQRT_2 * lo
}

/// `MCP_Geometric`'s step `d·(c_a + c_b)/2`, from the stored halves.
struct HalfSum;

impl StepModel for HalfSum {
    type X = ();
    #[inline]
    fn step(&self, wa: f64, wb: f64, (): (), (): (), d: f64) -> f64 {
        d * (wa + wb)
    }
}

/// Least finite cost of a cost raster (a NaN or infinite cost blocks its
/// cell; the search reads blockage straight from the raster, no mask), on two
/// threads for a large raster (halves; the first negative cost is reported).
fn min_cost(cost: &[f64]) -> Result<f64> {
    if cost.len() < PARALLEL_FROM {
        return min_cost_of(cost, 0);
    }
    let (lo, hi) = cost.split_at(cost.len() / 2);
    let (a, b) = std::thread::scope(|scope| {
        let b = scope.spawn(|| min_cost_of(hi, lo.len()));
        (min_cost_of(lo, 0), b.join().expect("the scan does not panic"))
    });
    Ok(a?.min(b?))
}

/// Rasters from this many cells are scanned on two threads.
const PARALLEL_FROM: usize = 1 << 18;

/// [`min_cost`] of one slice starting at raster index `base`.
fn min_cost_of(cost: &[f64], base: usize) -> Result<f64> {
    let mut min = f64::INFINITY;
    for (i, &c) in cost.iter().enumerate() {
        if c < 0.0 {
            return Err(invalid(format!("cost raster has a negative cost {c} at index {}", base + i)));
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
    // D4's corner rule (a diagonal needs both orthogonals) unless cutting.
    let grid = Padded::new(shape, 1)?;
    let moves = MoveTable::<8>::new(
        &EIGHT,
        grid.width,
        |dr, dc| if dr != 0 && dc != 0 { SQRT_2 } else { 1.0 },
        corner_cutting,
    );
    // Step factor = half the cost: the move costs `d·(c_a/2 + c_b/2)`.
    let build = || grid.nodes((), |i| (if cost[i].is_finite() { 0.5 * cost[i] } else { f64::INFINITY }, ()));
    let h = if min_cost.is_finite() { min_cost } else { 0.0 };
    // A diagonal costs at most √2·2·max_w; h changes by at most √2·h along it.
    let span = |max_w: f64| SQRT_2 * (2.0 * max_w + h);
    // Large rasters search from both ends on two threads (`bidir`).
    let (h_f, h_b) = (|m: Cell| h * octile(m, goal), |m: Cell| h * octile(m, start));
    let searched = bidir::search(
        grid,
        build,
        &moves,
        &HalfSum,
        (start, goal),
        &h_f,
        &h_b,
        span,
        &opts.limits(),
        opts.parallel,
        opts.record_closed,
    )?;
    let mut res = searched.into_result(shape, start, goal, clock)?;
    let total = res.search_cost;
    res.terrain_cost = total;
    res.cost_j = total;
    res.risk = 0.0;
    Ok(res)
}

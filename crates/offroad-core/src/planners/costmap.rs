//! [`super::plan_on_costmap`]: the exact least-cost path on a user's own
//! cost raster, scikit-image `MCP_Geometric`'s model with its `sampling`:
//! the move `a → b` of `d` metres (`dx` along a row, `dy` along a column,
//! `hypot(dx, dy)` diagonally) costs `d·(c_a + c_b)/2`; on the padded engine
//! of `exact` with the heuristic `min finite cost × octile distance`.

use super::checks::check_endpoints;
use super::exact::{self, Link, MoveTable, Node, Padded, Problem, StepModel, STOP_TEST_EVERY};
use super::moves::EIGHT;
use super::types::{validate_options, PlanOptions, PlanResult};
use crate::error::{invalid, Result};
use crate::grid::{Cell, CellSize, GridShape};

/// The shortest 8-connected distance in metres from `a` to `b` ignoring
/// obstacles: `min(|dr|, |dc|)` diagonals and the rest straight along the
/// longer axis (`hypot(dx, dy) ≤ dx + dy`, so diagonals pay; `≥ max(dx, dy)`,
/// so no more of them). A graph distance, hence consistent. On unit cells
/// `hi − lo + √2·lo`.
#[inline]
pub(super) fn octile_m(a: Cell, b: Cell, cell: CellSize, diagonal_m: f64) -> f64 {
    let (dr, dc) = (a.0.abs_diff(b.0) as f64, a.1.abs_diff(b.1) as f64);
    let diag = dr.min(dc);
    (dc - diag) * cell.dx + (dr - diag) * cell.dy + diag * diagonal_m
}

/// `MCP_Geometric`'s step `d·(c_a + c_b)/2`, from the stored halves of the
/// move's start and end cells (8 moves: no other cell has a length).
pub(super) struct HalfSum;

impl StepModel for HalfSum {
    type X = ();
    #[inline]
    fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, ())) -> f64 {
        link.dist * (at(link.cells[0]).0 + at(link.cells[usize::from(link.m)]).0)
    }
    /// Both end cells' half costs, each at least the least factor.
    fn least_step(&self, least_factor: f64, shortest_m: f64) -> f64 {
        2.0 * least_factor * shortest_m
    }
    fn step_span(&self, largest_factor: f64, longest_m: f64) -> f64 {
        2.0 * largest_factor * longest_m
    }
}

/// Least finite cost of a cost raster (a NaN or infinite cost blocks its
/// cell; the search reads blockage straight from the raster, no mask), on two
/// threads for a large raster (halves; the first negative cost is reported).
pub(super) fn min_cost(cost: &[f64]) -> Result<f64> {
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

/// The padded nodes of a cost raster: step factor = half the cost (the
/// move costs `d·(c_a/2 + c_b/2)`), `inf` where the cost is NaN or `inf`.
pub(super) fn half_cost_nodes(grid: Padded, cost: &[f64]) -> (Vec<Node<()>>, f64) {
    grid.nodes((), |i| (if cost[i].is_finite() { 0.5 * cost[i] } else { f64::INFINITY }, ()))
}

/// See [`super::plan_on_costmap`].
pub(super) fn run(
    cost: &[f64],
    shape: GridShape,
    (start, goal): (Cell, Cell),
    cell: CellSize,
    corner_cutting: bool,
    opts: &PlanOptions,
) -> Result<PlanResult> {
    validate_options(opts)?;
    if shape.is_empty() {
        return Err(invalid("cost raster is empty"));
    }
    shape.check_len("cost", cost)?;
    let min_cost = min_cost(cost)?;
    check_endpoints(shape, start, goal, |i| !cost[i].is_finite())?;
    let clock = std::time::Instant::now();
    // D4's corner rule (a diagonal needs both orthogonals) unless cutting.
    let grid = Padded::new(shape, 1)?;
    let moves = MoveTable::<8>::new(&EIGHT, grid.width, cell, corner_cutting);
    let diagonal_m = cell.step_m(1, 1);
    let h = if min_cost.is_finite() { min_cost } else { 0.0 };
    let problem = Problem {
        grid,
        moves,
        model: HalfSum,
        start,
        goal,
        heuristic: |a: Cell, b: Cell| h * octile_m(a, b, cell, diagonal_m),
        // The longest move costs at most d·2·max_w; h changes by at most h·d along it.
        span: |max_w: f64| diagonal_m * (2.0 * max_w + h),
        limits: opts.limits(),
        record_closed: opts.record_closed,
        parallel: opts.parallel,
        stop_test_every: STOP_TEST_EVERY,
    };
    let build = || half_cost_nodes(grid, cost);
    let (searched, _) = exact::search(&problem, build, None)?;
    let mut res = searched.into_result(shape, start, goal, clock)?;
    let total = res.search_cost;
    res.terrain_cost = total;
    res.cost_j = total;
    res.risk = 0.0;
    Ok(res)
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;

    /// The octile distance in metres by hand, and against a brute-force
    /// shortest path over the 8 moves of an open grid.
    #[test]
    fn octile_in_metres() {
        let cell = CellSize::new(2.0, 3.0).unwrap();
        let diag = 13f64.sqrt();
        assert_eq!(octile_m((0, 0), (0, 0), cell, diag), 0.0);
        // 1 row, 4 columns: one diagonal and three column steps of 2 m.
        assert!((octile_m((5, 1), (4, 5), cell, diag) - (diag + 6.0)).abs() < 1e-12);
        // 3 rows, 1 column: one diagonal and two row steps of 3 m.
        assert!((octile_m((0, 0), (3, 1), cell, diag) - (diag + 6.0)).abs() < 1e-12);
        let unit = CellSize::square(1.0).unwrap();
        let sqrt2 = std::f64::consts::SQRT_2;
        assert_eq!(octile_m((0, 0), (2, 5), unit, sqrt2).to_bits(), (5.0 - 2.0 + sqrt2 * 2.0).to_bits());
        // Bellman-Ford from (0, 0) on a 6×7 open grid of these cells.
        let shape = GridShape::new(6, 7);
        let mut dist = vec![f64::INFINITY; shape.len()];
        dist[0] = 0.0;
        for _ in 0..shape.len() {
            for u in 0..shape.len() {
                let (r, c) = shape.cell(u);
                for (dr, dc) in EIGHT {
                    let (rr, cc) = (r as isize + dr, c as isize + dc);
                    if shape.contains(rr, cc) {
                        let v = shape.idx((rr as usize, cc as usize));
                        dist[v] = dist[v].min(dist[u] + cell.step_m(dr, dc));
                    }
                }
            }
        }
        for (v, &d) in dist.iter().enumerate() {
            assert!((octile_m((0, 0), shape.cell(v), cell, diag) - d).abs() < 1e-9, "{v}");
        }
    }
}

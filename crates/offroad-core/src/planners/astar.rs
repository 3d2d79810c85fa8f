//! The exact unidirectional planners: `astar-2d`, `astar-3d` and `optimal`.
//! Each is A* with `f = g + k·Euclid(n, goal)` over a fixed move set, with a
//! step cost for which `k·Euclid` is consistent (every move of length `d`
//! costs at least `k·d`), so the first time the goal is selected its `g` is
//! the minimum.

use super::cost::{climb_cost, sec, step_3d};
use super::moves::{cell_of, compile, is_interior, Move, EIGHT, RING16};
use super::{PlanOptions, Searched};
use crate::error::Result;
use crate::grid::Cell;
use crate::search::{best_first, SearchConfig};
use crate::terrain::TerrainView;

/// A* over `moves` with step cost `step(a, b, d_m)` and heuristic
/// `h_per_m · Euclid(n, goal)`; closed nodes are re-opened when `reopen`.
pub(super) fn grid_astar<F>(
    view: &TerrainView<'_>,
    start: Cell,
    goal: Cell,
    moves: &[Move],
    mut step: F,
    h_per_m: f64,
    reopen: bool,
    opts: &PlanOptions,
) -> Result<Searched>
where
    F: FnMut(usize, usize, f64) -> f64,
{
    let shape = view.shape;
    let cell = view.cell;
    let blocked = view.impassable;
    let goal_i = shape.idx(goal);
    let out = best_first(
        shape.len(),
        shape.idx(start),
        |i, buf| {
            let (r, c) = cell_of(i, shape.cols);
            if is_interior(shape, r, c, 2) {
                for mv in moves {
                    if let Some(j) = mv.apply_inside(i, blocked) {
                        buf.push((j, step(i, j, mv.dist_m)));
                    }
                }
            } else {
                for mv in moves {
                    if let Some(j) = mv.apply(shape, r, c, blocked) {
                        buf.push((j, step(i, j, mv.dist_m)));
                    }
                }
            }
        },
        |m, g, _parent| g + h_per_m * cell.dist_m(cell_of(m, shape.cols), goal),
        |i| i == goal_i,
        // Consistent heuristic: popped priorities never decrease.
        SearchConfig { reopen, monotone: true },
        &opts.limits(),
    )?;
    Ok(Searched::from_unidirectional(&out, shape, opts.record_closed))
}

/// `astar-2d`: 8-connected, cost = metres, obstacles only (Fig. 5).
pub(super) fn astar_2d(
    view: &TerrainView<'_>,
    start: Cell,
    goal: Cell,
    opts: &PlanOptions,
) -> Result<Searched> {
    let moves = compile(&EIGHT, view.shape, view.cell);
    grid_astar(view, start, goal, &moves, |_, _, d| d, 1.0, false, opts)
}

/// `astar-3d`: 8-connected, cost = `d·sec θ[b] + k0[b]·max(0, Δh)` (Table 2).
/// `sec θ ≥ 1` and the climb term is non-negative, so Euclid is consistent.
pub(super) fn astar_3d(
    view: &TerrainView<'_>,
    start: Cell,
    goal: Cell,
    opts: &PlanOptions,
) -> Result<Searched> {
    let moves = compile(&EIGHT, view.shape, view.cell);
    grid_astar(view, start, goal, &moves, |a, b, d| step_3d(view, a, b, d), 1.0, false, opts)
}

/// The move set of `optimal`: the 8 neighbours, plus (for 24) the 16 long
/// moves of the 5×5 ring, a superset of every move any planner can make
/// (D10 only ever adds ring moves), so no planner can beat it on `J`.
pub fn optimal_moves(neighbourhood: u8) -> Vec<(isize, isize)> {
    let mut m = EIGHT.to_vec();
    if neighbourhood == 24 {
        m.extend_from_slice(&RING16);
    }
    m
}

/// `optimal`: exact minimum of `J = Σ D4 + risk_weight·Σ P(b)·d`.
///
/// The per-metre part `surface_cost·sec θ + risk_weight·P` of every cell is
/// computed once (one `cos` per cell instead of one per move). The heuristic
/// `(min surface_cost + risk_weight·min P)·Euclid` is admissible and
/// consistent: every move costs at least that slope times its length.
pub(super) fn optimal(
    view: &TerrainView<'_>,
    start: Cell,
    goal: Cell,
    opts: &PlanOptions,
    min_surface: f64,
    min_potential: f64,
) -> Result<Searched> {
    let rw = opts.risk_weight;
    let per_m: Vec<f64> = (0..view.shape.len())
        .map(|i| {
            if view.impassable[i] {
                f64::INFINITY
            } else {
                view.surface_cost[i] * sec(view.theta[i]) + rw * view.potential[i]
            }
        })
        .collect();
    let moves = compile(&optimal_moves(opts.optimal_neighbourhood), view.shape, view.cell);
    let mut h_per_m = min_surface + rw * min_potential;
    if !h_per_m.is_finite() {
        h_per_m = 0.0;
    }
    // Floating-point rounding can make a consistent heuristic very slightly
    // inconsistent; re-opening keeps the result exact (it never happens in
    // exact arithmetic and is counted in `reopenings`).
    grid_astar(
        view,
        start,
        goal,
        &moves,
        |a, b, d| per_m[b] * d + climb_cost(view, a, b),
        h_per_m,
        true,
        opts,
    )
}

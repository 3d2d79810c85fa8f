//! The exact unidirectional planners: `astar-2d`, `astar-3d` and `optimal`.
//! Each is A* with `f = g + k·Euclid(n, goal)` over a fixed move set, with a
//! step cost for which `k·Euclid` is consistent (every move of length `d`
//! costs at least `k·d`), so the first time the goal is selected its `g` is
//! the minimum. `astar-2d` and `astar-3d` (paper planners) run on the generic
//! [`crate::search::best_first`]; `optimal` on the padded engine of
//! [`super::exact`].

use super::bidir;
use super::cost::{sec, step_3d};
use super::exact::{MoveTable, Padded, StepModel};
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

/// `optimal`'s D4 step with the climb term: `(H, k0)` in every node.
struct Climbing;

impl StepModel for Climbing {
    type X = [f64; 2];
    #[inline]
    fn step(&self, _wa: f64, wb: f64, [ha, _]: [f64; 2], [hb, kb]: [f64; 2], d: f64) -> f64 {
        // The expressions of `cost::climb_cost`, so the sums are bit-identical.
        let dh = hb - ha;
        wb * d + if dh > 0.0 { kb * dh } else { 0.0 }
    }
}

/// `optimal`'s D4 step on a terrain that never climbs (all passable cells at
/// one elevation, or every `k0` zero): the climb term is exactly 0.
struct Level;

impl StepModel for Level {
    type X = ();
    #[inline]
    fn step(&self, _wa: f64, wb: f64, (): (), (): (), d: f64) -> f64 {
        wb * d
    }
}

/// `sec θ`, exactly 1 on level ground without calling `cos`.
#[inline]
fn sec_fast(theta: f64) -> f64 {
    if theta == 0.0 {
        1.0
    } else {
        sec(theta)
    }
}

/// `optimal`: exact minimum of `J = Σ D4 + risk_weight·Σ P(b)·d`.
///
/// The per-metre part `surface_cost·sec θ + risk_weight·P` of every cell is
/// computed once (one `cos` per sloped cell instead of one per move) into the
/// padded nodes of [`exact`]. The heuristic `(min surface_cost + risk_weight·
/// min P)·Euclid` is admissible and consistent: every move costs at least that
/// slope times its length.
pub(super) fn optimal(
    view: &TerrainView<'_>,
    start: Cell,
    goal: Cell,
    opts: &PlanOptions,
    min_surface: f64,
    min_potential: f64,
) -> Result<Searched> {
    let mut h_per_m = min_surface + opts.risk_weight * min_potential;
    if !h_per_m.is_finite() {
        h_per_m = 0.0;
    }
    if opts.optimal_neighbourhood == 24 {
        optimal_n::<24>(view, start, goal, opts, h_per_m)
    } else {
        optimal_n::<8>(view, start, goal, opts, h_per_m)
    }
}

/// [`optimal`] over `N` moves (8, or 24 with a 2-cell border).
fn optimal_n<const N: usize>(
    view: &TerrainView<'_>,
    start: Cell,
    goal: Cell,
    opts: &PlanOptions,
    h_per_m: f64,
) -> Result<Searched> {
    let rw = opts.risk_weight;
    let shape = view.shape;
    let cell = view.cell;
    let steps = optimal_moves(opts.optimal_neighbourhood);
    let grid = Padded::new(shape, if N == 24 { 2 } else { 1 })?;
    let moves = MoveTable::<N>::new(&steps, grid.width, |dr, dc| cell.step_m(dr, dc), false);
    let factor = |i: usize| {
        if view.impassable[i] {
            f64::INFINITY
        } else {
            view.surface_cost[i] * sec_fast(view.theta[i]) + rw * view.potential[i]
        }
    };
    // The heuristic to the goal, and to the start for the backward half of
    // the two-thread search on large rasters (`bidir`).
    let h_f = |m: Cell| h_per_m * cell.dist_m(m, goal);
    let h_b = |m: Cell| h_per_m * cell.dist_m(m, start);
    let limits = opts.limits();
    // The queue's window: the longest move's surface step plus its change of
    // h (climbs, rarer and unbounded here, wrap around the queue).
    let max_d = moves.dist.iter().copied().fold(0.0, f64::max);
    let span = |max_w: f64| max_d * (max_w + h_per_m);
    // Floating-point rounding can make a consistent heuristic very slightly
    // inconsistent; the engine re-opens, so the result stays exact (it never
    // happens in exact arithmetic and is counted in `reopenings`).
    let record = opts.record_closed;
    let ends = (start, goal);
    if climbs(view) {
        let build = || grid.nodes([0.0; 2], |i| (factor(i), [view.elevation[i], view.slope_penalty[i]]));
        bidir::search(grid, build, &moves, &Climbing, ends, &h_f, &h_b, span, &limits, opts.parallel, record)
    } else {
        let build = || grid.nodes((), |i| (factor(i), ()));
        bidir::search(grid, build, &moves, &Level, ends, &h_f, &h_b, span, &limits, opts.parallel, record)
    }
}

/// True unless the D4 climb term is 0 on every move between passable cells:
/// all passable cells at one elevation, or every passable `k0` zero.
// Exact comparisons: only exactly equal heights (or an exactly zero k0) give
// an exactly zero climb term.
#[allow(clippy::float_cmp)]
fn climbs(view: &TerrainView<'_>) -> bool {
    let passable = || (0..view.shape.len()).filter(|&i| !view.impassable[i]);
    let Some(first) = passable().next() else { return false };
    let h0 = view.elevation[first];
    passable().any(|i| view.elevation[i] != h0) && passable().any(|i| view.slope_penalty[i] != 0.0)
}

//! `optimal`: the exact minimum of `J = Σ D4 + risk_weight·Σ P(b)·d` over the
//! moves of [`OptimalNeighbourhood`] (24 by default: every move any planner
//! can make, so no planner beats it on `J`), on the padded engine of
//! `exact`.
//!
//! The per-metre part of every cell, [`crate::cost::cost_per_m`]` +
//! risk_weight·P`, is computed once (one `cos` per sloped cell instead of one
//! per move) into the engine's nodes; the step model charges it along each
//! move's link, every crossed cell for its length and the start cell's share
//! on the end cell, plus the climb over the crossed cells (D4, the rule of
//! [`crate::cost::move_cost`]; a one-cell move is
//! [`crate::cost::charged_step_cost`] to the bit). The heuristic `(min
//! surface_cost + risk_weight·min P)·Euclid` is admissible and consistent:
//! every move costs at least that rate times its length (its charged metres
//! sum to its length, `sec θ ≥ 1`, the climb is non-negative).

use super::exact::{self, Link, MoveTable, Padded, Problem, StepModel, STOP_TEST_EVERY};
use super::types::{OptimalNeighbourhood, PlanOptions, Searched};
use crate::cost::{climb_cost, cost_per_m};
use crate::error::Result;
use crate::grid::Cell;
use crate::heading::Heading;
use crate::terrain::TerrainView;

/// The rate part of a move's D4 cost: `Σ charged_i·w_i` over its link, the
/// end cell first (so a one-cell move is `w_b·d`, as [`charged_step_cost`]).
#[inline]
fn rate_part<X>(link: &Link, at: &impl Fn(u8) -> (f64, X)) -> f64 {
    let m = usize::from(link.m);
    let mut cost = at(link.cells[m]).0 * link.charged[m];
    for i in 1..m {
        cost += at(link.cells[i]).0 * link.charged[i];
    }
    cost
}

/// `optimal`'s D4 step with the climb term: `(H, k0)` in every node; the
/// climb is summed over the consecutive cells of the link (D4).
pub(super) struct Climbing;

impl StepModel for Climbing {
    type X = [f64; 2];
    #[inline]
    fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, [f64; 2])) -> f64 {
        let mut cost = rate_part(link, &at);
        let mut prev_h = at(link.cells[0]).1[0];
        for i in 1..=usize::from(link.m) {
            let [h, k0] = at(link.cells[i]).1;
            cost += climb_cost(k0, h - prev_h);
            prev_h = h;
        }
        cost
    }
}

/// `optimal`'s D4 step on a terrain that never climbs (all passable cells at
/// one elevation, or every `k0` zero): the rate part alone, the climb being
/// exactly 0 there.
pub(super) struct Level;

impl StepModel for Level {
    type X = ();
    #[inline]
    fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, ())) -> f64 {
        rate_part(link, &at)
    }
}

/// Per-cell data of the heading model: elevation, climb penalty, gradient
/// and the mask of the moves (by index) on which the cell breaks a limit.
#[derive(Debug, Clone, Copy)]
pub(super) struct Steer {
    pub h: f64,
    pub k0: f64,
    pub east: f64,
    pub north: f64,
    pub bad: u32,
}

/// `optimal`'s step for a vehicle with heading limits ([`crate::heading`]):
/// infinite when a cell of the link (start and end included) refuses the
/// move's heading (bit `k` of its mask), else [`Climbing`]'s cost with the
/// roll penalty `penalty·(g_e·u_y − g_n·u_x)²` added to each charged rate.
pub(super) struct Steered {
    pub penalty: f64,
}

impl StepModel for Steered {
    type X = Steer;
    #[inline]
    fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, Steer)) -> f64 {
        let (bit, (ux, uy)) = (1u32 << link.k, link.u);
        let m = usize::from(link.m);
        let rate = |(w, x): (f64, Steer)| {
            let cross = x.east * uy - x.north * ux;
            w + self.penalty * cross * cross
        };
        let start = at(link.cells[0]).1;
        if start.bad & bit != 0 {
            return f64::INFINITY;
        }
        let mut cost = rate(at(link.cells[m])) * link.charged[m];
        for i in 1..m {
            cost += rate(at(link.cells[i])) * link.charged[i];
        }
        let mut prev_h = start.h;
        for i in 1..=m {
            let x = at(link.cells[i]).1;
            if x.bad & bit != 0 {
                return f64::INFINITY;
            }
            cost += climb_cost(x.k0, x.h - prev_h);
            prev_h = x.h;
        }
        cost
    }
}

/// `optimal` from `start` to `goal` (with the vehicle's heading limits and
/// roll penalty when `heading` is given); `min_surface` and `min_potential`
/// are the least layer values over passable cells (the heuristic's slopes:
/// the roll penalty only adds, and a refused move only removes an edge, so
/// the heuristic stays consistent).
///
/// # Errors
/// `Timeout` when a limit is hit first; `TooLarge` for a raster beyond `u32` indices.
pub(super) fn optimal(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    (start, goal): (Cell, Cell),
    opts: &PlanOptions,
    min_surface: f64,
    min_potential: f64,
) -> Result<Searched> {
    let mut h_per_m = min_surface + opts.risk_weight * min_potential;
    if !h_per_m.is_finite() {
        h_per_m = 0.0;
    }
    match opts.optimal_neighbourhood {
        OptimalNeighbourhood::TwentyFour => optimal_n::<24>(view, heading, (start, goal), opts, h_per_m),
        OptimalNeighbourhood::Eight => optimal_n::<8>(view, heading, (start, goal), opts, h_per_m),
    }
}

/// [`optimal`] over `N` moves (8, or 24 with a 2-cell border).
fn optimal_n<const N: usize>(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    (start, goal): (Cell, Cell),
    opts: &PlanOptions,
    h_per_m: f64,
) -> Result<Searched> {
    let rw = opts.risk_weight;
    let cell = view.cell;
    let grid = Padded::new(view.shape, if N == 24 { 2 } else { 1 })?;
    let moves = MoveTable::<N>::new(&opts.optimal_neighbourhood.moves(), grid.width, cell, false);
    let factor = |i: usize| {
        if view.impassable[i] {
            f64::INFINITY
        } else {
            cost_per_m(view, i) + rw * view.potential[i]
        }
    };
    // The heuristic to the goal, and to the start for the backward half of
    // the two-thread search.
    let heuristic = |a: Cell, b: Cell| h_per_m * cell.dist_m(a, b);
    // The queue's window: the longest move's surface step plus its change of
    // h (climbs, rarer and unbounded here, wrap around the queue).
    let max_d = moves.max_dist();
    let span = |max_w: f64| max_d * (max_w + h_per_m);
    // Floating-point rounding can make a consistent heuristic very slightly
    // inconsistent; the engine re-opens, so the result stays exact (it never
    // happens in exact arithmetic and is counted in `reopenings`).
    if let Some(h) = heading {
        let headings: [(f64, f64); N] = std::array::from_fn(|k| moves.link[k].u);
        let problem = Problem {
            grid,
            moves,
            model: Steered { penalty: h.limits.roll_penalty },
            start,
            goal,
            heuristic,
            span,
            limits: opts.limits(),
            record_closed: opts.record_closed,
            parallel: opts.parallel,
            stop_test_every: STOP_TEST_EVERY,
        };
        let border = Steer { h: 0.0, k0: 0.0, east: 0.0, north: 0.0, bad: 0 };
        return exact::search(&problem, || {
            grid.nodes(border, |i| {
                let bad = if h.limits.limits_on() {
                    (0..N).fold(0u32, |m, k| m | u32::from(!h.allows(i, headings[k])) << k)
                } else {
                    0
                };
                let (east, north) = (h.gradient.east[i], h.gradient.north[i]);
                let x = Steer { h: view.elevation[i], k0: view.slope_penalty[i], east, north, bad };
                (factor(i), x)
            })
        });
    }
    if climbs(view) {
        let problem = Problem {
            grid,
            moves,
            model: Climbing,
            start,
            goal,
            heuristic,
            span,
            limits: opts.limits(),
            record_closed: opts.record_closed,
            parallel: opts.parallel,
            stop_test_every: STOP_TEST_EVERY,
        };
        exact::search(&problem, || {
            grid.nodes([0.0; 2], |i| (factor(i), [view.elevation[i], view.slope_penalty[i]]))
        })
    } else {
        let problem = Problem {
            grid,
            moves,
            model: Level,
            start,
            goal,
            heuristic,
            span,
            limits: opts.limits(),
            record_closed: opts.record_closed,
            parallel: opts.parallel,
            stop_test_every: STOP_TEST_EVERY,
        };
        exact::search(&problem, || grid.nodes((), |i| (factor(i), ())))
    }
}

/// True unless the D4 climb term is 0 on every move between passable cells:
/// all passable cells at one elevation, or every passable `k0` zero.
// Exact comparisons: only exactly equal heights (or an exactly zero k0) give
// an exactly zero climb term.
#[allow(clippy::float_cmp)]
pub(super) fn climbs(view: &TerrainView<'_>) -> bool {
    let passable = || (0..view.shape.len()).filter(|&i| !view.impassable[i]);
    let Some(first) = passable().next() else { return false };
    let h0 = view.elevation[first];
    passable().any(|i| view.elevation[i] != h0) && passable().any(|i| view.slope_penalty[i] != 0.0)
}

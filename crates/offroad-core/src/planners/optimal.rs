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
//! [`crate::cost::charged_step_cost`] to the bit).
//!
//! **The heuristic** ([`Bound`]) is `h(v) = r·‖t − v‖ + k0_min·max(0, H(t)
//! − H(v))` toward the goal `t`: `r = min surface_cost + risk_weight·min P`
//! over passable cells, `‖·‖` the least length of a path of the move set
//! ([`MoveMetric`]: octile for 8 moves, the 16-gon of the 5×5 ring for 24,
//! with the cells' `dx`, `dy`), `k0_min` the least climb penalty of the
//! passable cells. Admissible: a move's charged metres sum to its length and
//! every rate is at least `r` (`sec θ ≥ 1`, the roll penalty only adds), so
//! the rate part of a path is at least `r` times its length, at least `r·‖t
//! − v‖`; the climb part is `Σ k0(c_i)·max(0, H(c_i) − H(c_{i−1}))` over the
//! consecutive crossed cells (all passable), at least `k0_min` times the sum
//! of the positive rises, at least `k0_min·max(0, H(t) − H(v))` (the rises
//! telescope). Consistent: each part alone satisfies `h(u) ≤ c(u, v) + h(v)`
//! (the triangle inequality of the norm; `max(0, a − b) ≤ max(0, a − c) +
//! max(0, c − b)`), so their sum does. The climb term is directed (downhill
//! is free), so the two-thread search, whose average potentials need `|h_f −
//! h_b| ≤ h_f(start)`, keeps the rate part alone (`k0_min = 0` with
//! `parallel`).

use super::exact::{self, Link, MoveTable, Padded, Problem, StepModel, STOP_TEST_EVERY};
use super::types::{OptimalNeighbourhood, PlanOptions, PlannerKind, Searched};
use crate::cost::{climb_cost, cost_per_m};
use crate::error::Result;
use crate::grid::{Cell, CellSize, GridShape};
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

/// The least length of a path of moves of a symmetric move set (closed under
/// `dr → −dr` and `dc → −dc`) between two cells: the norm whose unit ball is
/// the convex hull `K` of the moves' unit vectors. Kept as the normals `n` of
/// the facets of `K` (`n·p ≤ 1` for every unit move `p`, equality on two):
/// any such `n` has `n·x ≤` the length of every path of displacement `x`
/// (each move `v` has `n·v ≤ |v|`), and the largest over the facets is the
/// norm.
///
/// ```
/// use offroad_core::planners::MoveMetric;
/// use offroad_core::CellSize;
/// let eight = MoveMetric::new(&[(-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1)], CellSize::square(1.0).unwrap());
/// // Octile: one diagonal and one straight step.
/// assert!((eight.dist((0, 0), (2, 1)) - (1.0 + 2f64.sqrt())).abs() < 1e-12);
/// let knight = MoveMetric::new(&[(-1, 0), (0, 1), (1, 0), (0, -1), (2, 1), (-2, 1), (2, -1), (-2, -1), (1, 2), (-1, 2), (1, -2), (-1, -2)], CellSize::square(1.0).unwrap());
/// assert!((knight.dist((0, 0), (2, 1)) - 5f64.sqrt()).abs() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct MoveMetric {
    /// Facet normals with non-negative components (enough for `|x|`).
    normals: Vec<(f64, f64)>,
    cell: CellSize,
}

impl MoveMetric {
    /// The metric of `moves` (closed under sign changes) on cells of `cell` metres.
    #[must_use]
    pub fn new(moves: &[(isize, isize)], cell: CellSize) -> Self {
        let unit: Vec<(f64, f64)> = moves
            .iter()
            .map(|&(dr, dc)| {
                let len = cell.step_m(dr, dc);
                (dc as f64 * cell.dx / len, dr as f64 * cell.dy / len)
            })
            .collect();
        let mut normals: Vec<(f64, f64)> = Vec::new();
        for (i, &(ax, ay)) in unit.iter().enumerate() {
            for &(bx, by) in &unit[i + 1..] {
                let det = ax * by - ay * bx;
                if det.abs() < 1e-12 {
                    continue;
                }
                let n = ((by - ay) / det, (ax - bx) / det);
                let facet = unit.iter().all(|&(px, py)| n.0 * px + n.1 * py <= 1.0 + 1e-12);
                if facet && n.0 >= -1e-12 && n.1 >= -1e-12 && !normals.contains(&n) {
                    normals.push((n.0.max(0.0), n.1.max(0.0)));
                }
            }
        }
        Self { normals, cell }
    }

    /// The least path length between the centres of `a` and `b`, metres.
    #[inline]
    #[must_use]
    pub fn dist(&self, a: Cell, b: Cell) -> f64 {
        let x = a.1.abs_diff(b.1) as f64 * self.cell.dx;
        let y = a.0.abs_diff(b.0) as f64 * self.cell.dy;
        self.normals.iter().fold(0.0, |m, n| f64::max(m, n.0 * x + n.1 * y))
    }
}

/// The admissible, consistent heuristic of `optimal` and `bounded` (module
/// notes): `r·‖b − a‖` plus, toward the goal, `k0_min·max(0, H(goal) −
/// H(a))` (from the start, for the backward search, `k0_min·max(0, H(a) −
/// H(start))`).
#[derive(Debug, Clone)]
pub(super) struct Bound<'v> {
    metric: MoveMetric,
    per_m: f64,
    k0: f64,
    elevation: &'v [f64],
    shape: GridShape,
    ends: (Cell, Cell),
}

impl<'v> Bound<'v> {
    /// The bound of `opts` on the view from `start` to `goal`; `directed`
    /// adds the climb term (not for the two-thread search).
    pub fn new(
        view: &TerrainView<'v>,
        ends: (Cell, Cell),
        opts: &PlanOptions,
        mins: (f64, f64),
        directed: bool,
    ) -> Self {
        let mut per_m = mins.0 + opts.risk_weight * mins.1;
        if !per_m.is_finite() {
            per_m = 0.0;
        }
        let k0 = if directed && climbs(view) { min_climb_penalty(view) } else { 0.0 };
        Self {
            metric: MoveMetric::new(&opts.optimal_neighbourhood.moves(), view.cell),
            per_m,
            k0,
            elevation: view.elevation,
            shape: view.shape,
            ends,
        }
    }

    /// The bound on the cost from `a` to the goal (`b` = goal), or from the
    /// start to `a` (`b` = start).
    #[inline]
    pub fn between(&self, a: Cell, b: Cell) -> f64 {
        let h = self.per_m * self.metric.dist(a, b);
        if self.k0 > 0.0 {
            let rise = |from: Cell, to: Cell| {
                self.elevation[self.shape.idx(to)] - self.elevation[self.shape.idx(from)]
            };
            let up = if b == self.ends.1 { rise(a, b) } else { rise(b, a) };
            h + climb_cost(self.k0, up)
        } else {
            h
        }
    }
}

/// The least climb penalty `k0` over passable cells (0 when none).
fn min_climb_penalty(view: &TerrainView<'_>) -> f64 {
    let k = (0..view.shape.len()).filter(|&i| !view.impassable[i]).map(|i| view.slope_penalty[i]);
    let k0 = k.fold(f64::INFINITY, f64::min);
    if k0.is_finite() {
        k0
    } else {
        0.0
    }
}

/// The admissible `h(start)` of [`Bound`] over the 24 moves: a lower bound
/// on the least `J` any planner can reach (every planner's moves are among
/// them), reported as the `lower_bound` of the paper planners.
pub(super) fn start_bound(
    view: &TerrainView<'_>,
    ends: (Cell, Cell),
    opts: &PlanOptions,
    mins: (f64, f64),
) -> f64 {
    let opts = PlanOptions { optimal_neighbourhood: OptimalNeighbourhood::TwentyFour, ..opts.clone() };
    Bound::new(view, ends, &opts, mins, true).between(ends.0, ends.1)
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

/// `optimal` (or `bounded`, with `opts.suboptimality`, when `opts.planner`
/// is [`PlannerKind::Bounded`]) from `start` to `goal` (with the vehicle's
/// heading limits and roll penalty when `heading` is given); `mins` are the
/// least surface cost and potential over passable cells (the heuristic's
/// slopes: the roll penalty only adds, and a refused move only removes an
/// edge, so the heuristic stays consistent). Returns the search and its
/// proven lower bound on the optimum (the optimum itself for `optimal`).
///
/// # Errors
/// `Timeout` when a limit is hit first; `TooLarge` for a raster beyond `u32` indices.
pub(super) fn optimal(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    ends: (Cell, Cell),
    opts: &PlanOptions,
    mins: (f64, f64),
) -> Result<(Searched, f64)> {
    let eps = (opts.planner == PlannerKind::Bounded).then_some(opts.suboptimality);
    // The two-thread searches (with `parallel` on a large raster) need a
    // symmetric bound; the one-thread searches take the directed one.
    let two = exact::on_two_threads(view.shape, &opts.limits(), opts.parallel);
    let bound = Bound::new(view, ends, opts, mins, !two);
    match opts.optimal_neighbourhood {
        OptimalNeighbourhood::TwentyFour => optimal_n::<24>(view, heading, ends, opts, (&bound, eps)),
        OptimalNeighbourhood::Eight => optimal_n::<8>(view, heading, ends, opts, (&bound, eps)),
    }
}

/// [`optimal`] over `N` moves (8, or 24 with a 2-cell border).
fn optimal_n<const N: usize>(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    (start, goal): (Cell, Cell),
    opts: &PlanOptions,
    (bound, eps): (&Bound<'_>, Option<f64>),
) -> Result<(Searched, f64)> {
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
    let heuristic = |a: Cell, b: Cell| bound.between(a, b);
    // The queue's window: the longest move's surface step plus its change of
    // h (climbs, rarer and unbounded here, wrap around the queue).
    let max_d = moves.max_dist();
    let span = |max_w: f64| max_d * (max_w + bound.per_m);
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
        return exact::search(
            &problem,
            || {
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
            },
            eps,
        );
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
        exact::search(
            &problem,
            || grid.nodes([0.0; 2], |i| (factor(i), [view.elevation[i], view.slope_penalty[i]])),
            eps,
        )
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
        exact::search(&problem, || grid.nodes((), |i| (factor(i), ())), eps)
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

//! The exact search from both ends on two threads, for large rasters: a
//! forward [`Wavefront`] from the start and a backward one from the goal on
//! the reversed directed moves, each with its own bucket queue and parent
//! moves, sharing the read-only step factors of the padded nodes and one
//! array of `g` pairs (16 bytes a cell: each side writes its half; the other
//! half, read by the meeting test, is on the same line). Memory: 16 (nodes)
//! + 16 (`g` pairs) + 2 (parents) bytes a padded cell.
//!
//! Exactness (the standard rule of bidirectional Dijkstra on reduced costs):
//! both sides use the *average* potentials `p = (h_f − h_b)/2` (forward) and
//! `−p` (backward), consistent when `h_f`, `h_b` are, shifted by `D/2` (`D` =
//! `h_f(start)` ≥ `|h_f − h_b|` by the triangle inequality) so that keys stay
//! non-negative. `μ` is the least `g_f(v) + g_b(v)` over cells labelled by
//! both sides. Every path not yet found has a cell open on each side, so
//! `J* ≥ min(μ, top_f + top_b − D)` (the least open keys): the search stops
//! when `top_f + top_b ≥ μ + D` (with a relative margin for rounding: a
//! little later, never earlier), and, bounded with suboptimality `ε`, as soon
//! as `μ ≤ (1 + ε)·(top_f + top_b − D)`, proving that lower bound.
//!
//! **Deterministic phases.** The sides run in lockstep phases of the same
//! number of pops ([`STOP_TEST_EVERY`]); during a phase each side writes only
//! its own half of the `g` pairs and lists the cells it labelled. At a
//! barrier both stop; each then meets its listed cells with the other's
//! (frozen) labels, publishes its best meeting and the key of the cell it
//! pops next, and after a second barrier both apply the stopping rule to the
//! same numbers. A cell labelled by both sides is met in the phase of its
//! later label (and again whenever either label improves), so `μ` at each
//! test is the least sum over the current labels. Nothing depends on thread
//! timing: the counters, the meeting cell, the path and its cost are the
//! same every run.
//!
//! The reported cost is the path's cost re-accumulated from the start with
//! the engine's expressions (the unidirectional `g` of the goal, to the bit,
//! whenever both return the same path; equal to the unidirectional cost to
//! rounding either way, `tests/bidir.rs`). The D14 paper scenarios (≤ 200²,
//! below the size that may use two threads) stay on the one-thread engine,
//! so D15's exact node counts are unchanged.

use std::sync::atomic::{
    AtomicBool, AtomicU64,
    Ordering::{AcqRel, Acquire, Relaxed, Release},
};

use super::relax::{Labels, Wavefront};
use super::{walk_back, Link, MoveTable, Node, Padded, Problem, StepModel, SELF};
use crate::error::{OffroadError, Result};
use crate::grid::Cell;
use crate::planners::types::Searched;
use crate::search::cancel::cancelled;
use crate::search::Counters;

/// Relative margin of the stopping rule over `μ + D` (rounding of the keys).
const MARGIN: f64 = 1e-9;

/// Pops of each side per phase (see the module notes): the barriers are met
/// rarely, and a search stops at most one phase after its rule holds.
pub(in crate::planners) const STOP_TEST_EVERY: u32 = 2048;

/// An atomic on its own cache line pair (no false sharing between sides).
#[repr(align(128))]
struct Line(AtomicU64);

/// What a side publishes at the end of a phase (two slots, by the phase's
/// parity: a side may write the next phase's before the other has read this one's).
struct Published {
    /// Bits of the key of the cell the side pops next (`inf`: it ran dry).
    top: [Line; 2],
    /// Bits of `g_f + g_b` of its best meeting, and the cell.
    best: [Line; 2],
    cell: [Line; 2],
    /// The side saw the work cancelled in this phase.
    cancel: [AtomicBool; 2],
}

/// A barrier for the two sides that a side's panic breaks instead of
/// leaving the other waiting forever (a `std::sync::Barrier` would hang).
#[derive(Default)]
struct Meet {
    arrived: AtomicU64,
    round: AtomicU64,
    broken: AtomicBool,
}

impl Meet {
    /// Waits for the other side; `false` when it will never come (it panicked).
    fn wait(&self) -> bool {
        let round = self.round.load(Acquire);
        if self.arrived.fetch_add(1, AcqRel) == 1 {
            self.arrived.store(0, Relaxed);
            self.round.fetch_add(1, Release);
            return true;
        }
        let mut spins = 0u32;
        while self.round.load(Acquire) == round {
            if self.broken.load(Acquire) {
                return false;
            }
            spins += 1;
            if spins < 64 {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        true
    }
}

/// Breaks the [`Meet`] when its side unwinds from a panic.
struct BreakOnPanic<'s>(&'s Meet);

impl Drop for BreakOnPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.broken.store(true, Release);
        }
    }
}

/// The state both threads share.
struct Shared {
    sides: [Published; 2],
    /// Both sides wait here twice a phase.
    barrier: Meet,
    /// Set by a side that saw the work cancelled ([`crate::search::cancel`]).
    cancelled: AtomicBool,
}

/// One side's labels: its half of the shared `g` pairs, the read-only
/// nodes, and the cells it labelled in the current phase.
struct Pairs<'s, X> {
    nodes: &'s [Node<X>],
    g: &'s [[AtomicU64; 2]],
    /// 0 forward, 1 backward: this side's half of a pair.
    dir: usize,
    fresh: Vec<u32>,
}

impl<X: Copy> Labels<X> for Pairs<'_, X> {
    #[inline]
    fn node(&self, j: usize) -> (f64, X) {
        (self.nodes[j].w, self.nodes[j].x)
    }
    #[inline]
    fn g(&self, j: usize) -> f64 {
        f64::from_bits(self.g[j][self.dir].load(Relaxed))
    }
    #[inline]
    fn improve(&mut self, j: usize, g: f64) {
        self.g[j][self.dir].store(g.to_bits(), Relaxed);
        self.fresh.push(j as u32);
    }
    #[inline]
    fn close(&mut self, j: usize, g: f64) {
        self.g[j][self.dir].store((-g).to_bits(), Relaxed);
    }
}

/// What one side leaves behind.
struct Side {
    parent: Vec<u8>,
    counters: Counters,
    /// The best meeting of both sides: `(g_f + g_b, cell)`.
    best: (f64, usize),
    /// The proven lower bound on the optimum when it stopped.
    lower_bound: f64,
    /// Every cell it labelled (with repeats).
    touched: Vec<u32>,
}

/// The moves of the backward search: move `k` goes from `v` to its
/// predecessor `u = v − step_k`, allowed when the forward move `k` from `u`
/// is (its needed cells `u + step_b`, i.e. `step_b − step_k` from `v`), and
/// charged what the forward move costs: its link lists the same cells, in
/// the same driving order, as slots around `v` (`u` first, `v` itself last).
pub(super) fn reversed<const N: usize>(moves: &MoveTable<N>) -> MoveTable<N> {
    let steps: [(isize, isize); N] = std::array::from_fn(|k| (-moves.steps[k].0, -moves.steps[k].1));
    let slot = |c: (isize, isize)| steps.iter().position(|&s| s == c).expect("a symmetric move set");
    let need = std::array::from_fn(|k| {
        let (sr, sc) = moves.steps[k];
        (0..N).filter(|b| moves.need[k] >> b & 1 != 0).fold(1u32 << k, |m, b| {
            let (br, bc) = moves.steps[b];
            if b == k {
                m
            } else {
                m | 1u32 << slot((br - sr, bc - sc))
            }
        })
    });
    let link = std::array::from_fn(|k| {
        let (sr, sc) = moves.steps[k];
        let fwd = moves.link[k];
        let mut back: Link = fwd;
        for i in 0..=usize::from(fwd.m) {
            let (br, bc) = if fwd.cells[i] == SELF { (0, 0) } else { moves.steps[usize::from(fwd.cells[i])] };
            let rel = (br - sr, bc - sc);
            back.cells[i] = if rel == (0, 0) { SELF } else { slot(rel) as u8 };
        }
        back
    });
    MoveTable { steps, offset: std::array::from_fn(|k| -moves.offset[k]), dist: moves.dist, need, link }
}

/// Everything one side reads: the problem, its moves, the shared state,
/// the potentials' shift `D` and the suboptimality of a bounded search.
struct Context<'s, const N: usize, M: StepModel, H, S> {
    problem: &'s Problem<N, M, H, S>,
    moves: [&'s MoveTable<N>; 2],
    shared: &'s Shared,
    d0: f64,
    nodes: &'s [Node<M::X>],
    max_w: f64,
    g: &'s [[AtomicU64; 2]],
    eps: Option<f64>,
    /// List every labelled cell (for a caller that resets its `g` pairs).
    list_touched: bool,
}

/// The better of two meetings (the lesser sum, then the lesser cell).
fn better(a: (f64, usize), b: (f64, usize)) -> (f64, usize) {
    if b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)).is_lt() {
        b
    } else {
        a
    }
}

/// One side's search in phases until the stopping rule ends both.
fn run_side<const FORWARD: bool, const N: usize, M, H, S>(cx: &Context<'_, N, M, H, S>) -> Side
where
    M: StepModel,
    H: Fn(Cell, Cell) -> f64,
    S: Fn(f64) -> f64,
{
    let p = cx.problem;
    let dir = usize::from(!FORWARD);
    let (start, goal, d0) = (p.start, p.goal, cx.d0);
    let potential = |c: Cell| 0.5 * ((p.heuristic)(c, goal) - (p.heuristic)(c, start) + d0);
    let key = |g: f64, c: Cell| if FORWARD { g + potential(c) } else { g + (d0 - potential(c)) };
    let root = p.grid.idx(if FORWARD { start } else { goal });
    let labels = Pairs { nodes: cx.nodes, g: cx.g, dir, fresh: Vec::new() };
    let span = (p.span)(cx.max_w);
    let mut front = Wavefront::new(p.grid, (cx.moves[dir], &p.model), labels, key, span, root);
    let shared = cx.shared;
    let factor = cx.eps.map(|eps| (1.0 + eps) * (1.0 - MARGIN));
    let _guard = BreakOnPanic(&shared.barrier);
    let mut best = (f64::INFINITY, usize::MAX);
    let mut touched = Vec::new();
    // The cell popped but not yet expanded (the next phase's first).
    let mut next = front.pop();
    for phase in 0usize.. {
        for _ in 0..p.stop_test_every {
            let Some((i, gi)) = next else { break };
            front.close(i, gi);
            front.expand(i, gi);
            next = front.pop();
        }
        // Published with the phase's numbers, so both sides decide on the same
        // flags (a flag read from the shared state could already be the next phase's).
        let cancel_here = cancelled();
        assert!(shared.barrier.wait(), "the other side of the search panicked");
        // Both sides stopped: meet what this one labelled with the other's labels.
        for &j in &front.labels.fresh {
            let j = j as usize;
            let mine = f64::from_bits(cx.g[j][dir].load(Relaxed)).abs();
            let other = f64::from_bits(cx.g[j][1 - dir].load(Relaxed)).abs();
            if other < f64::INFINITY {
                best = better(best, (mine + other, j));
            }
        }
        if cx.list_touched {
            touched.extend_from_slice(&front.labels.fresh);
        }
        front.labels.fresh.clear();
        let top = next.map_or(f64::INFINITY, |(i, gi)| (front.key)(gi, p.grid.cell(i)));
        let (me, slot) = (&shared.sides[dir], phase % 2);
        me.top[slot].0.store(top.to_bits(), Release);
        me.best[slot].0.store(best.0.to_bits(), Release);
        me.cell[slot].0.store(best.1 as u64, Release);
        me.cancel[slot].store(cancel_here, Release);
        assert!(shared.barrier.wait(), "the other side of the search panicked");
        let them = &shared.sides[1 - dir];
        let other_top = f64::from_bits(them.top[slot].0.load(Acquire));
        #[allow(clippy::cast_possible_truncation)] // a padded index, stored from a usize
        let theirs =
            (f64::from_bits(them.best[slot].0.load(Acquire)), them.cell[slot].0.load(Acquire) as usize);
        best = better(best, theirs);
        let cancel = cancel_here || them.cancel[slot].load(Acquire);
        if cancel {
            shared.cancelled.store(true, Relaxed);
        }
        let mu = best.0;
        let (tops, dry) = (top + other_top, top == f64::INFINITY || other_top == f64::INFINITY);
        let exact = dry || cancel || tops >= (mu + d0) * (1.0 + MARGIN);
        let done = if exact {
            Some(mu)
        } else if factor.is_some_and(|f| mu <= f * (tops - d0)) {
            Some((tops - d0).min(mu))
        } else {
            None
        };
        if let Some(lower_bound) = done {
            return Side { parent: front.parent, counters: front.counters, best, lower_bound, touched };
        }
    }
    unreachable!("the phases end by returning")
}

/// Exact A* from `start` to `goal` on two threads (bounded with
/// suboptimality `eps` when given): the calling thread builds the nodes
/// while the other writes both halves of every `g` pair (first touch of 2×8
/// bytes a cell), then [`astar_on`] runs the sides, with `D` = the larger of
/// the problem's heuristic from start to goal and back. Returns the search (a
/// `None` path when the goal is unreachable) and its proven lower bound on
/// the optimum (the cost itself when exact).
///
/// # Errors
/// [`crate::OffroadError::Cancelled`] when the work is cancelled while it runs.
pub(super) fn astar<const N: usize, M, H, S>(
    problem: &Problem<N, M, H, S>,
    build: impl FnOnce() -> (Vec<Node<M::X>>, f64),
    eps: Option<f64>,
) -> Result<(Searched, f64)>
where
    M: StepModel + Sync,
    M::X: Send + Sync,
    H: Fn(Cell, Cell) -> f64 + Sync,
    S: Fn(f64) -> f64 + Sync,
{
    let len = problem.grid.len();
    let back = reversed(&problem.moves);
    let (start, goal) = (problem.start, problem.goal);
    let d0 = (problem.heuristic)(start, goal).max((problem.heuristic)(goal, start));
    let ((nodes, max_w), g) = std::thread::scope(|scope| {
        let g = scope.spawn(|| fresh_pairs(len));
        (build(), g.join().expect("writing the pairs does not panic"))
    });
    let (searched, bound, _) = astar_on(problem, &back, (&nodes, max_w), &g, (d0, eps), false)?;
    Ok((searched, bound))
}

/// One `g` pair a padded cell, both halves `inf` (unreached).
pub(super) fn fresh_pairs(len: usize) -> Vec<[AtomicU64; 2]> {
    let inf = f64::INFINITY.to_bits();
    (0..len).map(|_| [AtomicU64::new(inf), AtomicU64::new(inf)]).collect()
}

/// The two-thread search on given nodes (largest finite factor `max_w`) and
/// `g` pairs (all `inf`), `back` the reversed moves, with the potentials'
/// shift `d0` (at least `|h_f − h_b|` everywhere, so that keys stay
/// non-negative) and an optional suboptimality. With `list_touched` it also
/// returns the padded cells whose pair it wrote (to put them back to `inf`
/// for the next search; empty otherwise).
///
/// # Errors
/// [`crate::OffroadError::Cancelled`] when the work is cancelled while it runs.
pub(super) fn astar_on<const N: usize, M, H, S>(
    problem: &Problem<N, M, H, S>,
    back: &MoveTable<N>,
    (nodes, max_w): (&[Node<M::X>], f64),
    g: &[[AtomicU64; 2]],
    (d0, eps): (f64, Option<f64>),
    list_touched: bool,
) -> Result<(Searched, f64, Vec<u32>)>
where
    M: StepModel + Sync,
    M::X: Send + Sync,
    H: Fn(Cell, Cell) -> f64 + Sync,
    S: Fn(f64) -> f64 + Sync,
{
    let grid: Padded = problem.grid;
    let moves = &problem.moves;
    let published = || Published {
        top: [Line(AtomicU64::new(0)), Line(AtomicU64::new(0))],
        best: [Line(AtomicU64::new(0)), Line(AtomicU64::new(0))],
        cell: [Line(AtomicU64::new(0)), Line(AtomicU64::new(0))],
        cancel: [AtomicBool::new(false), AtomicBool::new(false)],
    };
    let shared = Shared {
        sides: [published(), published()],
        barrier: Meet::default(),
        cancelled: AtomicBool::new(false),
    };
    let cx =
        Context { problem, moves: [moves, back], shared: &shared, d0, nodes, max_w, g, eps, list_touched };
    let (fwd, bwd) = std::thread::scope(|scope| {
        let b = scope.spawn(|| run_side::<false, N, M, H, S>(&cx));
        let f = run_side::<true, N, M, H, S>(&cx);
        (f, b.join().expect("the backward search does not panic"))
    });
    let mut touched = fwd.touched;
    touched.extend_from_slice(&bwd.touched);
    if shared.cancelled.load(Relaxed) {
        return Err(OffroadError::Cancelled);
    }
    // Both sides end on the same test with the same best meeting.
    debug_assert_eq!(fwd.best.1, bwd.best.1, "one decision");
    let best = fwd.best;
    let (path, cost) = if best.0 < f64::INFINITY {
        let m = best.1;
        // Start … m by the forward parents, then m … goal by the backward ones.
        let mut path = walk_back(&fwd.parent, moves, m);
        path.extend(walk_back(&bwd.parent, back, m).into_iter().rev().skip(1));
        // Re-accumulate from the start (the forward move between neighbours).
        let mut cost = 0.0;
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            let k = (0..N).find(|&k| a.wrapping_add_signed(moves.offset[k]) == b).expect("a move");
            let at = |s: u8| {
                let p = if s == SELF { a } else { a.wrapping_add_signed(moves.offset[usize::from(s)]) };
                (nodes[p].w, nodes[p].x)
            };
            cost += problem.model.step(&moves.link[k], at);
        }
        (Some(path.into_iter().map(|p| grid.unpad_index(p)).collect::<Vec<_>>()), cost)
    } else {
        (None, f64::INFINITY)
    };
    let closed = Searched::mask(grid.shape, problem.record_closed, |o| {
        let p = grid.pad_index(o);
        let neg = |d: usize| u8::from(f64::from_bits(g[p][d].load(Relaxed)).is_sign_negative());
        neg(0) | neg(1) << 1
    });
    let searched = Searched {
        meeting: path.as_ref().map(|_| grid.unpad_index(best.1)),
        path,
        forward: fwd.counters,
        backward: bwd.counters,
        closed,
        cost,
    };
    // The re-summed cost is at most μ (labels only decrease); the bound stays proven.
    let lower_bound = if eps.is_some() { fwd.lower_bound.min(cost) } else { cost };
    Ok((searched, lower_bound, touched))
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::super::one_thread;
    use super::*;
    use crate::grid::{CellSize, GridShape};
    use crate::planners::moves::{EIGHT, RING16};
    use crate::search::Limits;
    use proptest::prelude::*;

    const UNIT: CellSize = CellSize { dx: 1.0, dy: 1.0 };

    /// An asymmetric step along the whole link (each crossed cell's factor
    /// times its charged length; climbing between consecutive cells costs
    /// extra, descending does not), so the backward search must really use
    /// the reversed moves and their reversed links.
    struct Uphill;
    impl StepModel for Uphill {
        type X = f64;
        fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, f64)) -> f64 {
            let mut cost = 0.0;
            let mut prev = at(link.cells[0]).1;
            for i in 1..=usize::from(link.m) {
                let (w, x) = at(link.cells[i]);
                cost += link.charged[i] * w + 3.0 * (x - prev).max(0.0);
                prev = x;
            }
            cost
        }
    }

    fn chebyshev(a: Cell, b: Cell) -> f64 {
        a.0.abs_diff(b.0).max(a.1.abs_diff(b.1)) as f64
    }

    /// Unidirectional and bidirectional results of one random raster:
    /// `w` in [1, 5] or blocked, `x` heights in [0, 2]. The stopping rule is
    /// tested after every pop, so it decides on these tiny rasters.
    fn both<const N: usize>(
        shape: GridShape,
        cells: &[(bool, f64, f64)],
        steps: &[(isize, isize)],
        (start, goal): (Cell, Cell),
        cut: bool,
    ) -> (Searched, Searched, MoveTable<N>, Padded) {
        let (uni, bi, moves, grid, _) = all_three::<N>(shape, cells, steps, (start, goal), cut, None);
        (uni, bi, moves, grid)
    }

    /// [`both`], and with `eps` the bounded two-thread search and its lower bound.
    #[allow(clippy::type_complexity)]
    fn all_three<const N: usize>(
        shape: GridShape,
        cells: &[(bool, f64, f64)],
        steps: &[(isize, isize)],
        (start, goal): (Cell, Cell),
        cut: bool,
        eps: Option<f64>,
    ) -> (Searched, Searched, MoveTable<N>, Padded, Option<(Searched, f64)>) {
        let grid = Padded::new(shape, if N == 24 { 2 } else { 1 }).unwrap();
        let moves = MoveTable::<N>::new(steps, grid.width, UNIT, cut);
        let build = || {
            grid.nodes(0.0, |i| {
                let (blocked, w, x) = cells[i];
                (if blocked && i != shape.idx(start) && i != shape.idx(goal) { f64::INFINITY } else { w }, x)
            })
        };
        // Every move of length d costs at least d (w ≥ 1) ≥ the Chebyshev change.
        let problem = Problem {
            grid,
            moves: moves.clone(),
            model: Uphill,
            start,
            goal,
            heuristic: chebyshev,
            span: |w: f64| 3.0 * (w + 7.0),
            limits: Limits::default(),
            record_closed: true,
            parallel: true,
            stop_test_every: 1,
        };
        let (nodes, max_w) = build();
        let uni = one_thread::astar(&problem, nodes, max_w).unwrap();
        let bi = astar(&problem, build, None).unwrap().0;
        let bounded = eps.map(|eps| astar(&problem, build, Some(eps)).unwrap());
        (uni, bi, moves, grid, bounded)
    }

    /// The bidirectional path is a chain of allowed moves from start to goal
    /// through the meeting cell.
    fn check_path<const N: usize>(
        bi: &Searched,
        moves: &MoveTable<N>,
        grid: Padded,
        start: Cell,
        goal: Cell,
    ) {
        let path = bi.path.as_ref().unwrap();
        let shape = grid.shape;
        assert_eq!((path[0], *path.last().unwrap()), (shape.idx(start), shape.idx(goal)));
        for w in path.windows(2) {
            let (a, b) = (shape.cell(w[0]), shape.cell(w[1]));
            let step = (b.0 as isize - a.0 as isize, b.1 as isize - a.1 as isize);
            assert!(moves.steps.contains(&step), "{a:?} -> {b:?} is a move");
        }
        let m = bi.meeting.unwrap();
        assert!(path.contains(&m), "the meeting cell lies on the path");
    }

    fn raster(n: usize) -> impl Strategy<Value = Vec<(bool, f64, f64)>> {
        prop::collection::vec((prop::bool::weighted(0.2), 1.0..5.0f64, 0.0..2.0f64), n)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]

        /// Same optimal cost as the unidirectional engine (1e-12 relative),
        /// a valid path, both found or both not, on 8 and 24 moves.
        #[test]
        fn equals_the_unidirectional_cost(
            cells in raster(13 * 11),
            s in (0usize..13, 0usize..11),
            t in (0usize..13, 0usize..11),
            cut in any::<bool>(),
            ring in any::<bool>(),
        ) {
            let shape = GridShape::new(13, 11);
            let (uni, bi) = if ring {
                let mut all = EIGHT.to_vec();
                all.extend_from_slice(&RING16);
                let (uni, bi, moves, grid) = both::<24>(shape, &cells, &all, (s, t), false);
                if bi.path.is_some() {
                    check_path(&bi, &moves, grid, s, t);
                }
                (uni, bi)
            } else {
                let (uni, bi, moves, grid) = both::<8>(shape, &cells, &EIGHT, (s, t), cut);
                if bi.path.is_some() {
                    check_path(&bi, &moves, grid, s, t);
                }
                (uni, bi)
            };
            prop_assert_eq!(uni.path.is_some(), bi.path.is_some());
            if uni.path.is_some() {
                prop_assert!((uni.cost - bi.cost).abs() <= 1e-12 * uni.cost.max(1.0), "{} vs {}", uni.cost, bi.cost);
            }
            // Closed marks: bit 1 forward, bit 2 backward.
            prop_assert!(bi.closed.iter().all(|&c| c <= 3));
        }

        /// Deterministic: a second run gives the same path, meeting and
        /// counters. Bounded (ε = 0.25): `J ≤ (1 + ε)·J*`, its lower bound
        /// `≤ J*` and within `1 + ε` of `J`; ε = 0 is exact.
        #[test]
        fn deterministic_and_bounded(
            cells in raster(13 * 11),
            s in (0usize..13, 0usize..11),
            t in (0usize..13, 0usize..11),
        ) {
            let shape = GridShape::new(13, 11);
            let (uni, bi, _, _, bounded) = all_three::<8>(shape, &cells, &EIGHT, (s, t), false, Some(0.25));
            let (_, again, _, _, exact) = all_three::<8>(shape, &cells, &EIGHT, (s, t), false, Some(0.0));
            prop_assert_eq!(&bi.path, &again.path);
            prop_assert_eq!(bi.meeting, again.meeting);
            prop_assert_eq!((bi.forward, bi.backward), (again.forward, again.backward));
            prop_assert_eq!(&bi.closed, &again.closed);
            prop_assert_eq!(bi.cost.to_bits(), again.cost.to_bits());
            let ((b, lb), (e, elb)) = (bounded.unwrap(), exact.unwrap());
            prop_assert_eq!(b.path.is_some(), uni.path.is_some());
            if uni.path.is_some() {
                let tol = 1e-12 * uni.cost.max(1.0);
                prop_assert!(b.cost <= 1.25 * uni.cost + tol, "J {} vs J* {}", b.cost, uni.cost);
                prop_assert!(lb <= uni.cost + tol && b.cost <= 1.25 * lb + tol, "bound {} J {} J* {}", lb, b.cost, uni.cost);
                prop_assert!((e.cost - uni.cost).abs() <= tol && (elb - uni.cost).abs() <= tol);
            }
        }
    }

    /// By hand: on a 1×3 corridor of unit factors climbing 0, 1, 0 the path
    /// is the corridor, cost (1 + 3) + 1 = 5; start = goal costs 0.
    #[test]
    fn tiny_corridor_and_same_cell() {
        let shape = GridShape::new(1, 3);
        let cells = [(false, 1.0, 0.0), (false, 1.0, 1.0), (false, 1.0, 0.0)];
        let (uni, bi, ..) = both::<8>(shape, &cells, &EIGHT, ((0, 0), (0, 2)), false);
        assert_eq!((uni.cost, bi.cost), (5.0, 5.0));
        assert_eq!(bi.path, Some(vec![0, 1, 2]));
        // One closed mark per cell (where each side stops depends on the threads).
        assert!(bi.closed.len() == 3 && bi.closed.iter().all(|&c| c <= 3));
        // The way back climbs the same step once: (1 + 3) + 1 again.
        let (_, back, ..) = both::<8>(shape, &cells, &EIGHT, ((0, 2), (0, 0)), false);
        assert_eq!(back.cost, 5.0);
        let (_, same, ..) = both::<8>(shape, &cells, &EIGHT, ((0, 1), (0, 1)), false);
        assert_eq!((same.cost, same.path), (0.0, Some(vec![1])));
        // A blocked middle cell: no path either way.
        let wall = [(false, 1.0, 0.0), (true, 1.0, 0.0), (false, 1.0, 0.0)];
        let (uni, bi, ..) = both::<8>(shape, &wall, &EIGHT, ((0, 0), (0, 2)), false);
        assert_eq!((uni.path, bi.path, bi.cost), (None, None, f64::INFINITY));
    }

    /// The barrier pairs the two sides round after round, and a side's panic
    /// breaks it for the other instead of leaving it waiting.
    #[test]
    fn the_barrier_meets_and_breaks() {
        let meet = Meet::default();
        let counter = AtomicU64::new(0);
        std::thread::scope(|s| {
            s.spawn(|| {
                for _ in 0..100 {
                    counter.fetch_add(1, Relaxed);
                    assert!(meet.wait());
                    assert!(meet.wait());
                }
            });
            for round in 1..=100u64 {
                assert!(meet.wait());
                assert_eq!(counter.load(Relaxed), round, "both passed the first barrier of the round");
                assert!(meet.wait());
            }
        });
        let meet = Meet::default();
        let out = std::thread::scope(|s| {
            let other = s.spawn(|| {
                let _guard = BreakOnPanic(&meet);
                panic!("a side fails");
            });
            let waited = meet.wait();
            (waited, other.join().is_err())
        });
        assert_eq!(out, (false, true));
    }

    /// The reversed masks of the corner rule: the backward diagonal from `v`
    /// to `u = v − (−1, 1)` needs `u` and the two cells beside the diagonal.
    #[test]
    fn reversed_masks() {
        let eight = MoveTable::<8>::new(&EIGHT, 10, UNIT, false);
        let back = reversed(&eight);
        assert_eq!(back.steps[1], (1, -1));
        assert_eq!(back.offset, [10, 9, -1, -11, -10, -9, 1, 11]);
        // Backward move 1 reaches (1, −1), beside the cells (1, 0) and
        // (0, −1): backward slots 0 and 2. The corner rule is symmetric, so
        // the reversed masks equal the forward ones.
        assert_eq!(back.need[1], 0b111);
        assert_eq!(back.need, eight.need);
    }
}

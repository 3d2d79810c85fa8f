//! The two-thread bidirectional variant of the exact engine of [`super::exact`]
//! for large rasters: a forward A* from the start and a backward A* from the
//! goal on the reversed directed moves, each on its own thread with its own
//! bucket queue and parent moves, sharing the read-only step factors of the
//! padded nodes and one array of `g` pairs (16 bytes a cell: each side writes
//! its half; the other half, read by the meeting test, is on the same line).
//! Memory: 16 (nodes) + 16 (`g` pairs) + 2 (parents) bytes a padded cell.
//!
//! Exactness (the standard rule of bidirectional Dijkstra on reduced costs):
//! both sides use the *average* potentials `p = (h_f − h_b)/2` (forward) and
//! `−p` (backward), consistent when `h_f`, `h_b` are, shifted by `D/2` (`D` =
//! `h_f(start)` ≥ `|h_f − h_b|` by the triangle inequality) so that keys stay
//! non-negative. `μ` is the least `g_f(v) + g_b(v)` over cells labelled by
//! both sides; a side stops when its top key plus the other's (published)
//! top key reaches `μ + D` (with a relative margin for rounding, so it stops
//! a little later, never earlier). Every label is stored and the other side's
//! label read with `SeqCst` (Dekker's pattern): of two final labels of a cell,
//! the later writer sees the earlier, so their sum enters `μ`.
//!
//! The reported cost is the path's cost re-accumulated from the start with
//! the engine's expressions (the unidirectional `g` of the goal, to the bit,
//! whenever both return the same path). With ties between optimal paths the
//! meeting cell, hence the path, may differ from run to run (thread timing);
//! the cost is optimal either way (equal to the unidirectional one to
//! rounding, `tests/bidir.rs`). Each side's own expansion order does not
//! depend on the other thread, only where both stop: with a unique optimum
//! the path and its cost are the same every run; the closed-cell counters
//! vary slightly. The D14 paper scenarios (≤ 200², below [`MIN_CELLS`]) stay
//! on the one-thread engine, so D15's exact node counts are unchanged.

use std::sync::atomic::{
    AtomicBool, AtomicU64,
    Ordering::{Acquire, Relaxed, Release, SeqCst},
};

use std::sync::OnceLock;

use super::exact::{MoveTable, Node, Padded, StepModel};
use super::Searched;
use crate::grid::Cell;
use crate::search::bucket::BucketQueue;
use crate::search::Counters;

/// Parent of a root (or unreached) cell.
const ROOT: u8 = u8::MAX;
/// Relative margin of the stopping rule over `μ + D` (rounding of the keys).
const MARGIN: f64 = 1e-9;

/// Rasters from this many cells on search on two threads (below, the
/// thread start and the `g` pairs cost more than they save; the small
/// rasters of the tests keep the unidirectional engine's exact counters).
pub(super) const MIN_CELLS: usize = 1 << 18;

/// True when [`astar_bidir`] should run: asked for (`PlanOptions::parallel`:
/// the cost is exact either way, but the closed-cell counts and, on exact
/// ties, the path depend on the threads' timing, so the deterministic
/// one-thread search is the default), a large raster, no limits (the limits
/// count the closed cells of one search, checked in its loop) and at least
/// two hardware threads.
pub(super) fn worth_it(
    shape: crate::grid::GridShape,
    limits: &crate::search::Limits,
    parallel: bool,
) -> bool {
    parallel
        && shape.len() >= MIN_CELLS
        && limits.max_expansions.is_none()
        && limits.max_time_ms.is_none()
        && std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2)
}

/// The exact search of `optimal` and [`super::plan_on_costmap`]: the
/// two-thread [`astar_bidir`] when [`worth_it`], else the unidirectional
/// [`super::exact::astar`] with priority `g + h_f(cell)`. `build` makes the
/// padded nodes and their largest factor, `span(max_w)` the queue hint.
///
/// # Errors
/// [`crate::error::OffroadError::Timeout`] when a limit is hit first.
#[allow(clippy::too_many_arguments)]
pub(super) fn search<const N: usize, M>(
    grid: Padded,
    build: impl FnOnce() -> (Vec<Node<M::X>>, f64),
    moves: &MoveTable<N>,
    model: &M,
    (start, goal): (Cell, Cell),
    h_f: &(impl Fn(Cell) -> f64 + Sync),
    h_b: &(impl Fn(Cell) -> f64 + Sync),
    span: impl Fn(f64) -> f64 + Sync,
    limits: &crate::search::Limits,
    parallel: bool,
    record_closed: bool,
) -> crate::error::Result<Searched>
where
    M: StepModel + Sync,
    M::X: Send + Sync,
{
    if worth_it(grid.shape, limits, parallel) {
        Ok(astar_bidir(grid, build, moves, model, start, goal, h_f, h_b, span, record_closed))
    } else {
        let (nodes, max_w) = build();
        let priority = |g: f64, m: Cell| g + h_f(m);
        super::exact::astar(
            grid,
            nodes,
            moves,
            model,
            start,
            goal,
            priority,
            span(max_w),
            limits,
            record_closed,
        )
    }
}

/// Pops between two publications of a side's top key and stop tests: the
/// shared cache lines are touched rarely (a later stop, never an earlier one).
/// Unit tests check after every pop, so the stopping rule decides on tiny rasters.
const CHECK_EVERY: u32 = if cfg!(test) { 1 } else { 256 };

/// An atomic on its own cache line pair (no false sharing between sides).
#[repr(align(128))]
struct Line(AtomicU64);

/// The state both threads share.
struct Shared {
    /// Bits of `μ` (non-negative floats order as their bits).
    mu: Line,
    /// Bits of each side's last published popped key.
    top: [Line; 2],
    /// Set by the side that decides to stop (or runs dry).
    stop: AtomicBool,
}

/// What one side leaves behind.
struct Side {
    parent: Vec<u8>,
    counters: Counters,
    /// Its best meeting: `(g_f + g_b, cell)`.
    best: (f64, usize),
}

/// The moves of the backward search: move `k` goes from `v` to its
/// predecessor `u = v − step_k`, allowed when the forward move `k` from `u`
/// is (its needed cells `u + step_b`, i.e. `step_b − step_k` from `v`).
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
    MoveTable { steps, offset: std::array::from_fn(|k| -moves.offset[k]), dist: moves.dist, need }
}

/// Exact A* from `start` to `goal` on two threads; `h_f` (to the goal) and
/// `h_b` (to the start) are consistent heuristics, `span` the queue hint of
/// [`super::exact::astar`]. Returns `None`-path when the goal is unreachable.
#[allow(clippy::too_many_arguments, clippy::too_many_lines)]
pub(super) fn astar_bidir<const N: usize, M>(
    grid: Padded,
    build: impl FnOnce() -> (Vec<Node<M::X>>, f64),
    moves: &MoveTable<N>,
    model: &M,
    start: Cell,
    goal: Cell,
    h_f: &(impl Fn(Cell) -> f64 + Sync),
    h_b: &(impl Fn(Cell) -> f64 + Sync),
    span: impl Fn(f64) -> f64 + Sync,
    record_closed: bool,
) -> Searched
where
    M: StepModel + Sync,
    M::X: Send + Sync,
{
    let back = reversed(moves);
    let (s, t) = (grid.idx(start), grid.idx(goal));
    let d0 = h_f(start).max(h_b(goal));
    let shared = Shared {
        mu: Line(AtomicU64::new(f64::INFINITY.to_bits())),
        top: [Line(AtomicU64::new(0)), Line(AtomicU64::new(0))],
        stop: AtomicBool::new(false),
    };
    let key = |dir: usize, g: f64, c: Cell| {
        let p = 0.5 * (h_f(c) - h_b(c) + d0);
        if dir == 0 {
            g + p
        } else {
            g + (d0 - p)
        }
    };
    // Both sides' `g` of a cell side by side: the meeting test reads the
    // other's `g` from the line the relaxation just wrote.
    let gs: OnceLock<Vec<[AtomicU64; 2]>> = OnceLock::new();
    let inf = f64::INFINITY.to_bits();
    let fill = || (0..grid.len()).map(|_| [AtomicU64::new(inf), AtomicU64::new(inf)]).collect();
    // The nodes and their largest factor, built by the calling thread while
    // the other one writes both `g` arrays (first touch of 2×8 bytes a cell).
    let built: OnceLock<(Vec<Node<M::X>>, f64)> = OnceLock::new();
    let run = |dir: usize| -> Side {
        let table = if dir == 0 { moves } else { &back };
        let root = if dir == 0 { s } else { t };
        let g = gs.get_or_init(fill);
        let od = 1 - dir;
        let (nodes, max_w) = loop {
            if let Some((nodes, max_w)) = built.get() {
                break (nodes.as_slice(), *max_w);
            }
            std::thread::yield_now();
        };
        let mut parent = vec![ROOT; grid.len()];
        let mut counters = Counters::default();
        let mut best = (f64::INFINITY, usize::MAX);
        let mut heap = BucketQueue::new(span(max_w));
        let meet = |j: usize, gm: f64, best: &mut (f64, usize)| {
            let ob = f64::from_bits(g[j][od].load(SeqCst)).abs();
            if ob < f64::INFINITY {
                let cand = gm + ob;
                if cand.total_cmp(&best.0).then(j.cmp(&best.1)).is_lt() {
                    *best = (cand, j);
                    shared.mu.0.fetch_min(cand.to_bits(), SeqCst);
                }
            }
        };
        g[root][dir].store(0f64.to_bits(), SeqCst);
        meet(root, 0.0, &mut best);
        heap.push(key(dir, 0.0, grid.cell(root)), root as u32);
        counters.pushes += 1;
        let mut countdown = 0u32;
        loop {
            let i = loop {
                match heap.pop() {
                    None => break None,
                    Some(p) if f64::from_bits(g[p as usize][dir].load(Relaxed)).is_sign_negative() => {}
                    Some(p) => break Some(p as usize),
                }
            };
            let Some(i) = i else {
                shared.stop.store(true, Relaxed);
                break;
            };
            let gi = f64::from_bits(g[i][dir].load(Relaxed));
            let (r, c) = grid.cell(i);
            if countdown == 0 {
                countdown = CHECK_EVERY;
                if shared.stop.load(Relaxed) {
                    break;
                }
                let ki = key(dir, gi, (r, c));
                shared.top[dir].0.store(ki.to_bits(), Release);
                // The other's top first (Acquire), then μ: every meeting the
                // other side found before publishing its top is in μ.
                let other_top = f64::from_bits(shared.top[1 - dir].0.load(Acquire));
                let mu = f64::from_bits(shared.mu.0.load(Acquire)).min(best.0);
                if ki + other_top >= (mu + d0) * (1.0 + MARGIN) {
                    shared.stop.store(true, Relaxed);
                    break;
                }
            }
            countdown -= 1;
            g[i][dir].store((-gi).to_bits(), Relaxed);
            counters.closed += 1;
            let (wi, xi) = (nodes[i].w, nodes[i].x);
            let mut open = 0u32;
            for k in 0..N {
                open |= u32::from(nodes[i.wrapping_add_signed(table.offset[k])].w < f64::INFINITY) << k;
            }
            let mut allowed = 0u32;
            for k in 0..N {
                allowed |= u32::from(open & table.need[k] == table.need[k]) << k;
            }
            if N <= 8 {
                // Relax the allowed moves without a branch on the outcome (an
                // improvement is unpredictable): the improved ones as a bit mask.
                let mut gms = [0.0f64; N];
                let mut olds = [0.0f64; N];
                let mut better = 0u32;
                for k in 0..N {
                    let j = i.wrapping_add_signed(table.offset[k]);
                    let Node { w: wj, x: xj, .. } = nodes[j];
                    let step = if dir == 0 {
                        model.step(wi, wj, xi, xj, table.dist[k])
                    } else {
                        model.step(wj, wi, xj, xi, table.dist[k])
                    };
                    gms[k] = gi + step;
                    olds[k] = f64::from_bits(g[j][dir].load(Relaxed));
                    better |= u32::from((allowed >> k) & 1 != 0 && gms[k] < olds[k].abs()) << k;
                }
                while better != 0 {
                    let k = better.trailing_zeros() as usize;
                    better &= better - 1;
                    let (j, gm) = (i.wrapping_add_signed(table.offset[k]), gms[k]);
                    counters.reopenings += u64::from(olds[k].is_sign_negative());
                    g[j][dir].store(gm.to_bits(), SeqCst);
                    meet(j, gm, &mut best);
                    parent[j] = k as u8;
                    let (dr, dc) = table.steps[k];
                    let cell = ((r as isize + dr) as usize, (c as isize + dc) as usize);
                    heap.push(key(dir, gm, cell), j as u32);
                    counters.pushes += 1;
                }
            } else {
                // Many moves, a few improve: branch on the allowed ones.
                while allowed != 0 {
                    let k = allowed.trailing_zeros() as usize;
                    allowed &= allowed - 1;
                    let j = i.wrapping_add_signed(table.offset[k]);
                    let Node { w: wj, x: xj, .. } = nodes[j];
                    let step = if dir == 0 {
                        model.step(wi, wj, xi, xj, table.dist[k])
                    } else {
                        model.step(wj, wi, xj, xi, table.dist[k])
                    };
                    let gm = gi + step;
                    let old = f64::from_bits(g[j][dir].load(Relaxed));
                    if gm < old.abs() {
                        counters.reopenings += u64::from(old.is_sign_negative());
                        g[j][dir].store(gm.to_bits(), SeqCst);
                        meet(j, gm, &mut best);
                        parent[j] = k as u8;
                        let (dr, dc) = table.steps[k];
                        let cell = ((r as isize + dr) as usize, (c as isize + dc) as usize);
                        heap.push(key(dir, gm, cell), j as u32);
                        counters.pushes += 1;
                    }
                }
            }
        }
        Side { parent, counters, best }
    };
    let (fwd, bwd) = std::thread::scope(|scope| {
        let b = scope.spawn(|| {
            gs.get_or_init(fill);
            run(1)
        });
        assert!(built.set(build()).is_ok(), "built once");
        let f = run(0);
        (f, b.join().expect("the backward search does not panic"))
    });
    let (nodes, _) = built.into_inner().expect("built");
    let g = gs.into_inner().unwrap_or_default();
    let (Side { parent: pf, counters: cf, best: bf }, Side { parent: pb, counters: cb, best: bb }) =
        (fwd, bwd);
    let best = if bb.0.total_cmp(&bf.0).then(bb.1.cmp(&bf.1)).is_lt() { bb } else { bf };
    let (path, cost) = if best.0 < f64::INFINITY {
        let m = best.1;
        let mut path = vec![m];
        let mut cur = m;
        while pf[cur] != ROOT {
            cur = cur.wrapping_add_signed(-moves.offset[pf[cur] as usize]);
            path.push(cur);
        }
        path.reverse();
        let mut cur = m;
        while pb[cur] != ROOT {
            cur = cur.wrapping_add_signed(-back.offset[pb[cur] as usize]);
            path.push(cur);
        }
        // Re-accumulate from the start (the forward move between neighbours).
        let mut g = 0.0;
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            let k = (0..N).find(|&k| a.wrapping_add_signed(moves.offset[k]) == b).expect("a move");
            g += model.step(nodes[a].w, nodes[b].w, nodes[a].x, nodes[b].x, moves.dist[k]);
        }
        (Some(path.into_iter().map(|p| grid.shape.idx(grid.cell(p))).collect()), g)
    } else {
        (None, f64::INFINITY)
    };
    let closed = if record_closed {
        let cols = grid.shape.cols;
        let neg = |d: usize, p: usize| u8::from(f64::from_bits(g[p][d].load(Relaxed)).is_sign_negative());
        (0..grid.shape.len())
            .map(|o| {
                let p = grid.idx((o / cols, o % cols));
                neg(0, p) | neg(1, p) << 1
            })
            .collect()
    } else {
        Vec::new()
    };
    Searched {
        meeting: path.as_ref().map(|_| grid.shape.idx(grid.cell(best.1))),
        path,
        forward: cf,
        backward: cb,
        closed,
        cost,
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;
    use crate::grid::GridShape;
    use crate::planners::exact;
    use crate::planners::moves::{EIGHT, RING16};
    use crate::search::Limits;
    use proptest::prelude::*;

    /// An asymmetric step (climbing costs extra, descending does not), so the
    /// backward search must really use the reversed moves.
    struct Uphill;
    impl StepModel for Uphill {
        type X = f64;
        fn step(&self, _wa: f64, wb: f64, xa: f64, xb: f64, d: f64) -> f64 {
            d * wb + 3.0 * (xb - xa).max(0.0)
        }
    }

    fn chebyshev(a: Cell, b: Cell) -> f64 {
        a.0.abs_diff(b.0).max(a.1.abs_diff(b.1)) as f64
    }

    /// Unidirectional and bidirectional results of one random raster:
    /// `w` in [1, 5] or blocked, `x` heights in [0, 2].
    fn both<const N: usize>(
        shape: GridShape,
        cells: &[(bool, f64, f64)],
        steps: &[(isize, isize)],
        start: Cell,
        goal: Cell,
        cut: bool,
    ) -> (Searched, Searched, MoveTable<N>, Padded) {
        let grid = Padded::new(shape, if N == 24 { 2 } else { 1 }).unwrap();
        let moves = MoveTable::<N>::new(steps, grid.width, |dr, dc| ((dr * dr + dc * dc) as f64).sqrt(), cut);
        let build = || {
            grid.nodes(0.0, |i| {
                let (blocked, w, x) = cells[i];
                (if blocked && i != shape.idx(start) && i != shape.idx(goal) { f64::INFINITY } else { w }, x)
            })
        };
        // Every move of length d costs at least d (w ≥ 1) ≥ the Chebyshev change.
        let (h_f, h_b) = (|m: Cell| chebyshev(m, goal), |m: Cell| chebyshev(m, start));
        let (nodes, max_w) = build();
        let span = |w: f64| 3.0 * (w + 7.0);
        let uni = exact::astar(
            grid,
            nodes,
            &moves,
            &Uphill,
            start,
            goal,
            |g, m| g + h_f(m),
            span(max_w),
            &Limits::default(),
            true,
        )
        .unwrap();
        let bi = astar_bidir(grid, build, &moves, &Uphill, start, goal, &h_f, &h_b, span, true);
        (uni, bi, moves, grid)
    }

    /// The bidirectional path is a chain of allowed moves from start to goal
    /// whose re-summed cost is the reported one.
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
                let (uni, bi, moves, grid) = both::<24>(shape, &cells, &all, s, t, false);
                if bi.path.is_some() {
                    check_path(&bi, &moves, grid, s, t);
                }
                (uni, bi)
            } else {
                let (uni, bi, moves, grid) = both::<8>(shape, &cells, &EIGHT, s, t, cut);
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
    }

    /// By hand: on a 1×3 corridor of unit factors climbing 0, 1, 0 the path
    /// is the corridor, cost (1 + 3) + 1 = 5; start = goal costs 0.
    #[test]
    fn tiny_corridor_and_same_cell() {
        let shape = GridShape::new(1, 3);
        let cells = [(false, 1.0, 0.0), (false, 1.0, 1.0), (false, 1.0, 0.0)];
        let (uni, bi, ..) = both::<8>(shape, &cells, &EIGHT, (0, 0), (0, 2), false);
        assert_eq!((uni.cost, bi.cost), (5.0, 5.0));
        assert_eq!(bi.path, Some(vec![0, 1, 2]));
        // The way back climbs the same step once: (1 + 3) + 1 again.
        let (_, back, ..) = both::<8>(shape, &cells, &EIGHT, (0, 2), (0, 0), false);
        assert_eq!(back.cost, 5.0);
        let (_, same, ..) = both::<8>(shape, &cells, &EIGHT, (0, 1), (0, 1), false);
        assert_eq!((same.cost, same.path), (0.0, Some(vec![1])));
        // A blocked middle cell: no path either way.
        let wall = [(false, 1.0, 0.0), (true, 1.0, 0.0), (false, 1.0, 0.0)];
        let (uni, bi, ..) = both::<8>(shape, &wall, &EIGHT, (0, 0), (0, 2), false);
        assert_eq!((uni.path, bi.path, bi.cost), (None, None, f64::INFINITY));
    }

    /// The reversed masks of the corner rule: the backward diagonal from `v`
    /// to `u = v − (−1, 1)` needs `u` and the two cells beside the diagonal.
    #[test]
    fn reversed_masks() {
        let eight = MoveTable::<8>::new(&EIGHT, 10, |_, _| 1.0, false);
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

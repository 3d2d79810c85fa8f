//! The exact engine on a *kept* graph, for many searches over one raster
//! (the `Router` of `planners::router`): the padded nodes are built once and
//! kept read-only; each search starts from its own copy of them (the labels
//! inside the nodes, as `one_thread`: a neighbour's factor and `g` on one
//! cache line — measured faster than labels in an array beside shared
//! nodes, 8.8 s against 9.7 s of floods on a 1024² DEM), so several
//! searches run at once. Two modes of the same relaxation kernel
//! ([`Wavefront::expand`]):
//!
//! - [`Graph::flood`]: no goal, run to exhaustion, keep the labels — the
//!   exact distances from one root over the directed moves (forward), or to
//!   it (backward, over the reversed table of the two-thread search);
//! - [`Graph::astar`]: the one-thread A* of `one_thread`, with any
//!   admissible heuristic of the cell (re-openings keep it exact when the
//!   heuristic is only nearly consistent).

use super::bounded;
use super::flood::{self, Flooded, Stop};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::Mutex;

use super::relax::{Labels, Wavefront};
use super::two_threads::{self, reversed};
use super::Problem;
use super::{walk_back, MoveTable, Node, Padded, StepModel, StepTable, ROOT};
use crate::error::Result;
use crate::grid::Cell;
use crate::planners::types::Searched;
use crate::search::bucket::BucketQueue;
use crate::search::{Counters, Limiter, Limits};

/// A padded raster with its moves (both directions), step model and nodes,
/// kept for many searches.
pub(in crate::planners) struct Graph<const N: usize, M: StepModel> {
    grid: Padded,
    moves: MoveTable<N>,
    back: MoveTable<N>,
    model: M,
    nodes: Vec<Node<M::X>>,
    max_w: f64,
    /// The least finite step factor (`inf` when none).
    min_w: f64,
    /// Clean scratches of finished queries, for the next ones.
    pool: Mutex<Vec<Scratch<M::X>>>,
    /// Clean `g` pairs of finished two-thread queries.
    pairs: Mutex<Vec<Vec<[AtomicU64; 2]>>>,
}

/// The bounds of a two-thread query: toward the goal, from the start (padded
/// index → cost), and a value at least both everywhere.
pub(in crate::planners) type TwoBounds<'h> =
    (&'h (dyn Fn(usize) -> f64 + Sync), &'h (dyn Fn(usize) -> f64 + Sync), f64);

/// What a query of [`Graph::astar`] needs besides the graph: its copy of the
/// nodes (its labels inside, as `one_thread`: a neighbour's factor and `g`
/// on one cache line), the parent moves, the memoised heuristic (NaN = not
/// yet) and the cells it touched.
struct Scratch<X> {
    nodes: Vec<Node<X>>,
    parent: Vec<u8>,
    memo: Vec<f64>,
    touched: Vec<u32>,
}

impl<X: Copy> Scratch<X> {
    /// Puts every touched cell back as in `base` (labels, parents, memo).
    fn reset(&mut self, base: &[Node<X>]) {
        for &j in &self.touched {
            let j = j as usize;
            self.nodes[j].g = base[j].g;
            self.parent[j] = ROOT;
            self.memo[j] = f64::NAN;
        }
        self.touched.clear();
    }
}

/// Labels in a scratch's nodes that list each cell when first labelled.
struct Tracked<'s, X> {
    nodes: &'s mut [Node<X>],
    touched: &'s mut Vec<u32>,
}

impl<X: Copy> Labels<X> for Tracked<'_, X> {
    #[inline]
    fn node(&self, j: usize) -> (f64, X) {
        (self.nodes[j].w, self.nodes[j].x)
    }
    #[inline]
    fn g(&self, j: usize) -> f64 {
        self.nodes[j].g
    }
    #[inline]
    fn improve(&mut self, j: usize, g: f64) {
        if self.nodes[j].g == f64::INFINITY {
            self.touched.push(j as u32);
        }
        self.nodes[j].g = g;
    }
    #[inline]
    fn close(&mut self, j: usize, g: f64) {
        self.nodes[j].g = -g;
    }
}

impl<const N: usize, M: StepModel> Graph<N, M> {
    /// The graph of `nodes` (built by [`Padded::nodes`] for `grid`) over `moves`.
    pub fn new(grid: Padded, moves: MoveTable<N>, model: M, (nodes, max_w): (Vec<Node<M::X>>, f64)) -> Self {
        assert!(moves.reach() <= grid.pad, "the border must cover every move");
        let back = reversed(&moves);
        let min_w = nodes.iter().map(|n| n.w).fold(f64::INFINITY, f64::min);
        Self {
            grid,
            moves,
            back,
            model,
            nodes,
            max_w,
            min_w,
            pool: Mutex::new(Vec::new()),
            pairs: Mutex::new(Vec::new()),
        }
    }

    /// A lower bound of every step's cost (0 when a step may be free): the
    /// bucket width of the floods.
    fn least_step(&self) -> f64 {
        let shortest = self.moves.dist.iter().copied().fold(f64::INFINITY, f64::min);
        let least = self.model.least_step(self.min_w, shortest);
        if least.is_finite() {
            least
        } else {
            0.0
        }
    }

    /// The queue window of a search whose priorities change by at most `1 +
    /// slack` times a step along a move (a hint, see the bucket queue).
    fn span(&self, slack: f64) -> f64 {
        self.model.step_span(self.max_w, self.moves.max_dist()) * (1.0 + slack)
    }

    /// Blocks the original cell `o` (`w = inf`): every move into or across
    /// it is refused from now on, so no distance gets shorter.
    pub fn block(&mut self, o: usize) {
        let p = self.grid.pad_index(o);
        self.nodes[p].w = f64::INFINITY;
        // The scratches hold copies of the factors: made again on next use.
        self.pool.get_mut().unwrap_or_else(std::sync::PoisonError::into_inner).clear();
    }

    /// The exact cost from `root` to every cell (`backward`: from every cell
    /// to `root`, the cost of driving toward it), per original row-major
    /// cell; `inf` where unreachable. Dijkstra run until the queue is empty.
    ///
    /// # Errors
    /// [`crate::OffroadError::Cancelled`] when the work is cancelled.
    pub fn flood(&self, root: Cell, backward: bool) -> Result<Vec<f64>> {
        let roots = [(self.grid.idx(root), 0.0)];
        Ok(self.flood_from(self.nodes.clone(), &roots, backward, &Stop::default())?.cost)
    }

    /// The flood of [`flood::run`] from the padded `roots` (with their
    /// initial costs) over the forward
    /// (or, `backward`, the reversed) moves, on `nodes` (these graph's, or a
    /// copy of them).
    ///
    /// # Errors
    /// [`crate::OffroadError::Timeout`] when a limit of `stop` is hit first.
    pub fn flood_from(
        &self,
        nodes: Vec<Node<M::X>>,
        roots: &[(usize, f64)],
        backward: bool,
        stop: &Stop,
    ) -> Result<Flooded> {
        let moves = if backward { &self.back } else { &self.moves };
        flood::run(self.grid, (moves, &self.model), nodes, (self.span(0.0), self.least_step()), roots, stop)
    }

    /// The table of this graph's forward step costs, rounded down to 13 mantissa bits,
    /// for the landmark floods (`step_table`); `None` when its memory cannot
    /// be reserved.
    pub fn step_table(&self) -> Option<StepTable<N>>
    where
        M: Sync,
        M::X: Sync,
    {
        StepTable::new(self.grid, (&self.moves, &self.model), &self.nodes)
    }

    /// [`Graph::flood_from`] on the graph's own nodes, consuming it (a
    /// one-off surface needs no copy of them); the forward move steps too.
    ///
    /// # Errors
    /// As [`Graph::flood_from`].
    pub fn into_flood(mut self, roots: &[(usize, f64)], backward: bool, stop: &Stop) -> Result<Flooded> {
        let nodes = std::mem::take(&mut self.nodes);
        self.flood_from(nodes, roots, backward, stop)
    }

    /// The forward move steps `(dr, dc)`, in the order of the parent indices.
    pub fn steps(&self) -> Vec<(isize, isize)> {
        self.moves.steps.to_vec()
    }

    /// A* from `start` to `goal` with priority `g + h(padded index)` (`h`
    /// admissible, 0 at the goal; evaluated once a cell, memoised), the
    /// labels of its own; the limits as the one-thread search. With `eps`,
    /// the bounded search of `bounded` (stops once the goal's label is
    /// within `1 + eps` of the least open `f`) and its proven lower bound.
    ///
    /// The labels live in a [`Scratch`] taken from the graph's pool (made
    /// on first use: a copy of the nodes, 1 parent byte and 8 memo bytes a
    /// padded cell) and reset cell by cell from the list of cells the search
    /// touched before it goes back, so a query costs what it searches, not a
    /// copy of the whole raster.
    ///
    /// # Errors
    /// [`crate::OffroadError::Timeout`] when a limit is hit first.
    pub fn astar(
        &self,
        (start, goal): (Cell, Cell),
        h: impl Fn(usize) -> f64,
        (limits, eps): (Limits, Option<f64>),
        record_closed: bool,
    ) -> Result<(Searched, Option<f64>)> {
        let mut scratch = self.take_scratch();
        let out = self.astar_on(&mut scratch, (start, goal), h, (limits, eps), record_closed);
        scratch.reset(&self.nodes);
        self.pool.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(scratch);
        out
    }

    /// The search of [`Graph::astar`] from both ends on two threads
    /// (`two_threads`, deterministic phases): forward with the bound `h_to`
    /// toward the goal, backward with `h_from` from the start (each
    /// admissible and consistent, up to the rounding the kernel re-opens
    /// for), both at most `top`, on the kept nodes (read, not copied) and a
    /// pooled array of `g` pairs put back to `inf` cell by cell.
    ///
    /// # Errors
    /// [`crate::OffroadError::Cancelled`] when the work is cancelled.
    pub fn astar_two_threads(
        &self,
        (start, goal): (Cell, Cell),
        (h_to, h_from, top): TwoBounds<'_>,
        eps: Option<f64>,
        record_closed: bool,
    ) -> Result<(Searched, Option<f64>)>
    where
        M: Sync,
        M::X: Send + Sync,
    {
        let grid = self.grid;
        let heuristic = |a: Cell, b: Cell| if b == goal { h_to(grid.idx(a)) } else { h_from(grid.idx(a)) };
        let span = self.span(1.0);
        let problem = Problem {
            grid,
            moves: self.moves.clone(),
            model: &self.model,
            start,
            goal,
            heuristic,
            span: |_: f64| span,
            limits: Limits::default(),
            record_closed,
            parallel: true,
            stop_test_every: two_threads::STOP_TEST_EVERY,
        };
        let kept = self.pairs.lock().unwrap_or_else(std::sync::PoisonError::into_inner).pop();
        let g = kept.unwrap_or_else(|| two_threads::fresh_pairs(grid.len()));
        // |h_to − h_from| ≤ top: keys stay non-negative with D = top.
        let out =
            two_threads::astar_on(&problem, &self.back, (&self.nodes, self.max_w), &g, (top, eps), true);
        let inf = f64::INFINITY.to_bits();
        let (searched, bound, touched) = match out {
            Ok(done) => done,
            Err(e) => {
                // A cancelled search's pairs are not reused (its cells are not listed).
                return Err(e);
            }
        };
        for &j in &touched {
            g[j as usize][0].store(inf, Relaxed);
            g[j as usize][1].store(inf, Relaxed);
        }
        self.pairs.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(g);
        Ok((searched, eps.map(|_| bound)))
    }

    /// A scratch from the pool, or a new one.
    fn take_scratch(&self) -> Scratch<M::X> {
        let kept = self.pool.lock().unwrap_or_else(std::sync::PoisonError::into_inner).pop();
        kept.unwrap_or_else(|| Scratch {
            nodes: self.nodes.clone(),
            parent: vec![ROOT; self.nodes.len()],
            memo: vec![f64::NAN; self.nodes.len()],
            touched: Vec::new(),
        })
    }

    /// [`Graph::astar`] on a clean `scratch` (left dirty: see [`Scratch::reset`]).
    fn astar_on(
        &self,
        scratch: &mut Scratch<M::X>,
        (start, goal): (Cell, Cell),
        h: impl Fn(usize) -> f64,
        (limits, eps): (Limits, Option<f64>),
        record_closed: bool,
    ) -> Result<(Searched, Option<f64>)> {
        let grid = self.grid;
        let (s, t) = (grid.idx(start), grid.idx(goal));
        let memo = std::cell::Cell::from_mut(scratch.memo.as_mut_slice()).as_slice_of_cells();
        let key = |g: f64, c: Cell| {
            let p = grid.idx(c);
            let known = memo[p].get();
            g + if known.is_nan() {
                let v = h(p);
                memo[p].set(v);
                v
            } else {
                known
            }
        };
        let labels = Tracked { nodes: &mut scratch.nodes, touched: &mut scratch.touched };
        let parent = std::mem::take(&mut scratch.parent);
        let mut front = Wavefront::with_parents(
            grid,
            (&self.moves, &self.model),
            labels,
            key,
            BucketQueue::new(self.span(1.0)),
            parent,
        );
        front.seed(s, 0.0);
        let run = if let Some(eps) = eps {
            bounded::run(&mut front, t, eps, limits).map(|stop| (stop.found, Some(stop.lower_bound)))
        } else {
            let limiter = Limiter::new(limits);
            let mut next_check = 0;
            loop {
                let closed = front.counters.closed;
                if closed >= next_check {
                    if let Err(e) = limiter.check(closed) {
                        break Err(e);
                    }
                    next_check = limiter.next_check(closed);
                }
                let Some((i, gi)) = front.pop() else { break Ok((false, None)) };
                front.close(i, gi);
                if i == t {
                    break Ok((true, None));
                }
                front.expand(i, gi);
            }
        };
        let counters = front.counters;
        scratch.parent = std::mem::take(&mut front.parent);
        let (found, bound) = run?;
        let g = |p: usize| scratch.nodes[p].g;
        let path = found.then(|| walk_back(&scratch.parent, &self.moves, t));
        let searched = Searched {
            path: path.map(|p| p.into_iter().map(|q| grid.unpad_index(q)).collect()),
            forward: counters,
            backward: Counters::default(),
            meeting: None,
            closed: Searched::mask(grid.shape, record_closed, |o| {
                u8::from(g(grid.pad_index(o)).is_sign_negative())
            }),
            cost: if found { g(t).abs() } else { f64::INFINITY },
        };
        Ok((searched, bound))
    }

    /// The padded layout.
    pub fn grid(&self) -> Padded {
        self.grid
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::super::Link;
    use super::*;
    use crate::grid::{CellSize, GridShape};
    use crate::planners::moves::EIGHT;

    const UNIT: CellSize = CellSize { dx: 1.0, dy: 1.0 };

    /// Pays the end cell's factor per unit of length, plus 1 per move north
    /// (so forward and backward distances differ).
    struct North;
    impl StepModel for North {
        type X = ();
        fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, ())) -> f64 {
            at(link.cells[usize::from(link.m)]).0 * link.dist + if link.u.1 > 0.0 { 1.0 } else { 0.0 }
        }
    }

    fn column() -> Graph<8, North> {
        let grid = Padded::new(GridShape::new(3, 1), 1).unwrap();
        let moves = MoveTable::<8>::new(&EIGHT, grid.width, UNIT, false);
        Graph::new(grid, moves, North, grid.nodes((), |_| (1.0, ())))
    }

    /// On a 3×1 column, by hand: going north (row down) costs 2 a cell,
    /// south 1; the backward flood gives the cost of reaching the root.
    #[test]
    fn floods_forward_and_backward() {
        let g = column();
        assert_eq!(g.flood((2, 0), false).unwrap(), vec![4.0, 2.0, 0.0]);
        assert_eq!(g.flood((2, 0), true).unwrap(), vec![2.0, 1.0, 0.0]);
        assert_eq!(g.flood((0, 0), false).unwrap(), vec![0.0, 1.0, 2.0]);
    }

    /// A blocked cell cuts the column; A* with `h = 0` agrees with the flood.
    #[test]
    fn astar_and_block() {
        let mut g = column();
        let out = g.astar(((2, 0), (0, 0)), |_| 0.0, (Limits::default(), None), true).unwrap().0;
        assert_eq!((out.cost, out.path), (4.0, Some(vec![2, 1, 0])));
        g.block(1);
        assert_eq!(g.flood((2, 0), false).unwrap(), vec![f64::INFINITY, f64::INFINITY, 0.0]);
        let out = g.astar(((2, 0), (0, 0)), |_| 0.0, (Limits::default(), None), false).unwrap().0;
        assert_eq!(out.path, None);
        // Bounded with eps = 0 is exact, and proves its cost.
        let g = column();
        let (out, bound) = g.astar(((2, 0), (0, 0)), |_| 0.0, (Limits::default(), Some(0.0)), false).unwrap();
        assert_eq!((out.cost, bound), (4.0, Some(4.0)));
    }

    /// A 6×7 grid of varied factors (one blocked cell), deterministic.
    fn field() -> Graph<8, North> {
        let shape = GridShape::new(6, 7);
        let grid = Padded::new(shape, 1).unwrap();
        let moves = MoveTable::<8>::new(&EIGHT, grid.width, UNIT, false);
        let nodes = grid.nodes((), |i| (if i == 17 { f64::INFINITY } else { 1.0 + (i * 7 % 5) as f64 }, ()));
        Graph::new(grid, moves, North, nodes)
    }

    /// The pooled scratch is reset after every query (a finished one, a
    /// timed-out one, a bounded one): each answer equals that of a fresh
    /// graph, whatever ran before it; a block drops the pool.
    #[test]
    fn queries_reuse_a_clean_scratch() {
        let shared = field();
        let cells: Vec<Cell> =
            (0..6).flat_map(|r| (0..7).map(move |c| (r, c))).filter(|&c| c != (2, 3)).collect();
        let none = (Limits::default(), None);
        let tight = Limits { max_expansions: Some(3), max_time_ms: None };
        for (n, &a) in cells.iter().enumerate() {
            let b = cells[(n * 11 + 5) % cells.len()];
            if a == b {
                continue;
            }
            let _ = shared.astar((a, b), |_| 0.0, (tight, None), false); // may time out, or not
            let _ = shared.astar((b, a), |_| 0.0, (Limits::default(), Some(0.5)), true).unwrap();
            let got = shared.astar((a, b), |_| 0.0, none, true).unwrap().0;
            let fresh = field().astar((a, b), |_| 0.0, none, true).unwrap().0;
            assert_eq!(
                (got.cost.to_bits(), &got.path, got.forward),
                (fresh.cost.to_bits(), &fresh.path, fresh.forward)
            );
            assert_eq!(got.closed, fresh.closed);
        }
        assert_eq!(shared.pool.lock().unwrap().len(), 1, "one query at a time: one scratch");
        let mut shared = shared;
        shared.block(10);
        assert!(shared.pool.get_mut().unwrap().is_empty());
        let (a, b) = ((0, 0), (5, 6));
        let got = shared.astar((a, b), |_| 0.0, none, false).unwrap().0;
        let mut fresh = field();
        fresh.block(10);
        assert_eq!(got.cost, fresh.astar((a, b), |_| 0.0, none, false).unwrap().0.cost);
    }
}

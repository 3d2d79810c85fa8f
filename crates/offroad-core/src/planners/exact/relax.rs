//! The one relaxation kernel of the exact engine, shared by the one-thread
//! search and both sides of the two-thread search: a [`Wavefront`] (one
//! search from one root: its labels, parents, bucket queue and counters)
//! pops the next open cell, closes it and relaxes its allowed moves with
//! [`Wavefront::expand`]. The direction is in the move table: each move's
//! [`super::Link`] lists the cells the vehicle drives through, in driving
//! order, as slots around the expanding cell, so a forward move starts at
//! the expanding cell and a move of the backward search (over the reversed
//! table) ends there, and both charge what the vehicle pays driving from
//! start to goal. Where the labels live is
//! the [`Labels`] trait: in the nodes themselves (one thread) or in a shared
//! array of pairs (two threads).

use super::{MoveTable, Padded, StepModel, ROOT, SELF};
use crate::grid::Cell;
use crate::search::bucket::BucketQueue;
use crate::search::dial::DialQueue;
use crate::search::Counters;

/// The open list of a [`Wavefront`]: the exactly ordered bucket queue (the
/// searches) or Dial's unsorted buckets (the floods, `flood`).
pub(super) trait Queue {
    /// Queues `node` with priority `key`.
    fn push(&mut self, key: f64, node: u32);
    /// The next node, `None` when empty.
    fn pop(&mut self) -> Option<u32>;
    /// The node `pop` returns `n + 1` pops from now if nothing is pushed
    /// before, when known cheaply (a prefetch hint).
    fn peek_ahead(&self, n: usize) -> Option<u32>;
}

impl Queue for BucketQueue {
    #[inline]
    fn push(&mut self, key: f64, node: u32) {
        BucketQueue::push(self, key, node);
    }
    #[inline]
    fn pop(&mut self) -> Option<u32> {
        BucketQueue::pop(self)
    }
    #[inline]
    fn peek_ahead(&self, n: usize) -> Option<u32> {
        BucketQueue::peek_ahead(self, n)
    }
}

impl Queue for DialQueue {
    #[inline]
    fn push(&mut self, key: f64, node: u32) {
        DialQueue::push(self, key, node);
    }
    #[inline]
    fn pop(&mut self) -> Option<u32> {
        DialQueue::pop(self)
    }
    #[inline]
    fn peek_ahead(&self, n: usize) -> Option<u32> {
        DialQueue::peek_ahead(self, n)
    }
}

/// The cost of every move of `moves` out of padded cell `i` (whose node and
/// neighbours `node(j)` reads: step factor and extra data), `inf` for a move
/// the passability rule refuses (its end cell, or a cell it crosses,
/// blocked) as well as for one the model refuses: what [`Wavefront::expand`]
/// relaxes, for a table of steps (`step_table`).
pub(super) fn allowed_steps<const N: usize, M: StepModel>(
    moves: &MoveTable<N>,
    model: &M,
    node: impl Fn(usize) -> (f64, M::X),
    i: usize,
) -> [f64; N] {
    let me = node(i);
    let near: [(f64, M::X); N] = std::array::from_fn(|k| node(i.wrapping_add_signed(moves.offset[k])));
    let mut open = 0u32;
    for (k, &(w, _)) in near.iter().enumerate() {
        open |= u32::from(w < f64::INFINITY) << k;
    }
    let at = |s: u8| if s == SELF { me } else { near[usize::from(s)] };
    std::array::from_fn(|k| {
        if open & moves.need[k] == moves.need[k] {
            model.step(&moves.link[k], at)
        } else {
            f64::INFINITY
        }
    })
}

/// Where one search keeps its cost-to-come labels (sign bit set = closed)
/// and reads the cells' step factors and extra data.
pub(super) trait Labels<X> {
    /// Step factor and extra data of padded cell `j`.
    fn node(&self, j: usize) -> (f64, X);
    /// Cost-to-come of `j` (`inf` unreached, negative closed).
    fn g(&self, j: usize) -> f64;
    /// Records a better cost-to-come `g ≥ 0` of `j`.
    fn improve(&mut self, j: usize, g: f64);
    /// Marks `j`, reached with cost `g`, closed.
    fn close(&mut self, j: usize, g: f64);
}

/// One search from one root: its labels, parent moves, queue and counters.
pub(super) struct Wavefront<'p, const N: usize, M, L, K, Q = BucketQueue> {
    /// The padded layout.
    pub grid: Padded,
    /// The moves this search relaxes (the reversed ones for a backward search).
    pub moves: &'p MoveTable<N>,
    /// The step cost of a move, in the driving direction.
    pub model: &'p M,
    /// The labels.
    pub labels: L,
    /// Parent move index of each padded cell ([`ROOT`] for the root and the unreached).
    pub parent: Vec<u8>,
    /// Open cells by priority.
    pub heap: Q,
    /// Closed cells, pushes, re-openings.
    pub counters: Counters,
    /// `key(g, cell)`: the priority of a cell reached with cost `g`.
    pub key: K,
}

impl<'p, const N: usize, M, L, K> Wavefront<'p, N, M, L, K>
where
    M: StepModel,
    L: Labels<M::X>,
    K: Fn(f64, Cell) -> f64,
{
    /// A search from `root` (cost 0, pushed once) with a queue window `span`.
    pub fn new(
        grid: Padded,
        (moves, model): (&'p MoveTable<N>, &'p M),
        labels: L,
        key: K,
        span: f64,
        root: usize,
    ) -> Self {
        let mut front = Self::empty(grid, (moves, model), labels, key, span);
        // The root's own priority anchors the queue's window (it pops first anyway).
        front.seed(root, 0.0);
        front
    }

    /// A search with no root yet (see [`Wavefront::seed`]).
    pub fn empty(
        grid: Padded,
        (moves, model): (&'p MoveTable<N>, &'p M),
        labels: L,
        key: K,
        span: f64,
    ) -> Self {
        Wavefront::with_queue(grid, (moves, model), labels, key, BucketQueue::new(span))
    }
}

impl<'p, const N: usize, M, L, K, Q> Wavefront<'p, N, M, L, K, Q>
where
    M: StepModel,
    L: Labels<M::X>,
    K: Fn(f64, Cell) -> f64,
    Q: Queue,
{
    /// A search with no root yet on the open list `heap`.
    pub fn with_queue(
        grid: Padded,
        (moves, model): (&'p MoveTable<N>, &'p M),
        labels: L,
        key: K,
        heap: Q,
    ) -> Self {
        Self::with_parents(grid, (moves, model), labels, key, heap, vec![ROOT; grid.len()])
    }

    /// [`Wavefront::with_queue`] on a parent array of the caller's (every
    /// entry [`ROOT`], one per padded cell).
    pub fn with_parents(
        grid: Padded,
        (moves, model): (&'p MoveTable<N>, &'p M),
        labels: L,
        key: K,
        heap: Q,
        parent: Vec<u8>,
    ) -> Self {
        debug_assert_eq!(parent.len(), grid.len(), "one parent a padded cell");
        Self { grid, moves, model, labels, parent, heap, counters: Counters::default(), key }
    }

    /// Adds a root with cost-to-come `g ≥ 0` (a flood from several sources,
    /// each with its own initial cost); a cell already seeded as cheaply is
    /// not pushed again.
    pub fn seed(&mut self, root: usize, g: f64) {
        if self.labels.g(root) <= g {
            return;
        }
        self.labels.improve(root, g);
        self.heap.push((self.key)(g, self.grid.cell(root)), root as u32);
        self.counters.pushes += 1;
    }

    /// The next open cell and its cost-to-come (lazy deletion: closed
    /// entries are skipped); `None` when the queue ran dry.
    #[inline]
    pub fn pop(&mut self) -> Option<(usize, f64)> {
        loop {
            let p = self.heap.pop()? as usize;
            let g = self.labels.g(p);
            if !g.is_sign_negative() {
                return Some((p, g));
            }
        }
    }

    /// Closes the popped cell `i` (cost-to-come `gi`).
    #[inline]
    pub fn close(&mut self, i: usize, gi: f64) {
        self.labels.close(i, gi);
        self.counters.closed += 1;
    }

    /// Relaxes every allowed move out of the closed cell `i` (cost-to-come
    /// `gi`), in the order of the move list: the relaxation kernel. A move
    /// improves a neighbour when `gi + step < |g|` (a closed neighbour is
    /// re-opened, and counted, when rounding makes a consistent heuristic
    /// very slightly inconsistent, so the result stays exact).
    #[inline]
    pub fn expand(&mut self, i: usize, gi: f64) {
        let (moves, model) = (self.moves, self.model);
        let me = self.labels.node(i);
        let from = self.grid.cell(i);
        // Read the neighbours once: passable end cells, then the moves whose
        // every needed cell is passable.
        let near: [(f64, M::X); N] =
            std::array::from_fn(|k| self.labels.node(i.wrapping_add_signed(moves.offset[k])));
        let mut open = 0u32;
        for (k, &(w, _)) in near.iter().enumerate() {
            open |= u32::from(w < f64::INFINITY) << k;
        }
        let mut allowed = 0u32;
        for k in 0..N {
            allowed |= u32::from(open & moves.need[k] == moves.need[k]) << k;
        }
        // The cells of a move: the expanding cell, or a neighbour read above
        // (every crossed cell is the end cell of another move).
        let at = |s: u8| if s == SELF { me } else { near[usize::from(s)] };
        let step = |k: usize| model.step(&moves.link[k], at);
        if N <= 8 {
            // Few moves, most of them allowed: relax every move without a
            // branch on the outcome (an improvement is unpredictable; a
            // blocked end cell has `w = inf`, so its `gm` never improves, and
            // `allowed` adds the crossed-cell rule), then update the improved
            // ones in move order.
            let mut gms = [0.0f64; N];
            let mut olds = [0.0f64; N];
            let mut better = 0u32;
            for k in 0..N {
                gms[k] = gi + step(k);
                olds[k] = self.labels.g(i.wrapping_add_signed(moves.offset[k]));
                better |= u32::from((allowed >> k) & 1 != 0 && gms[k] < olds[k].abs()) << k;
            }
            while better != 0 {
                let k = better.trailing_zeros() as usize;
                better &= better - 1;
                self.improve(i, from, k, gms[k], olds[k]);
            }
        } else {
            // Many moves, a few improve: the allowed ones only, branching, in
            // the move list's order (set bits ascending).
            while allowed != 0 {
                let k = allowed.trailing_zeros() as usize;
                allowed &= allowed - 1;
                let gm = gi + step(k);
                let old = self.labels.g(i.wrapping_add_signed(moves.offset[k]));
                if gm < old.abs() {
                    self.improve(i, from, k, gm, old);
                }
            }
        }
    }

    /// The move `k` from `i` (the cell `(r, c)`) found the better cost `gm`
    /// (over `old`) of its end cell.
    #[inline]
    fn improve(&mut self, i: usize, (r, c): Cell, k: usize, gm: f64, old: f64) {
        let j = i.wrapping_add_signed(self.moves.offset[k]);
        self.counters.reopenings += u64::from(old.is_sign_negative());
        self.labels.improve(j, gm);
        self.parent[j] = k as u8;
        let (dr, dc) = self.moves.steps[k];
        let cell = ((r as isize + dr) as usize, (c as isize + dc) as usize);
        self.heap.push((self.key)(gm, cell), j as u32);
        self.counters.pushes += 1;
    }
}

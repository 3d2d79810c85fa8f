//! The landmark floods of a kept graph ([`super::Graph`], the router's) on a
//! table of its step costs: the cost of every allowed forward move out of
//! every padded cell, computed once by the step model and stored *rounded
//! down* to an `f32` whose 10 lowest mantissa bits are cleared (21 bits: 8
//! of exponent, 13 of mantissa; `inf` where the move is refused), three to
//! a `u64`, so that the 16 floods of eight landmarks read one 64-byte line
//! of steps a cell (24 moves) and an 8-byte label per neighbour, instead of
//! recomputing every step from the neighbours' 32-byte nodes.
//!
//! **Why rounded down is exact enough.** A flood over the table computes
//! the exact distances `d'` of the same directed graph with every step cost
//! `c' ≤ c` (at most 2⁻¹³ relative below it). For a landmark `L` the
//! triangle inequality of `d'` gives `d'(L, t) − d'(L, v) ≤ d'(v, t) ≤
//! d(v, t)` (and the backward bound alike), so the landmark bounds stay
//! admissible, and consistent (`h(u) − h(v) ≤ c'(u, v) ≤ c(u, v)`); they are
//! weaker by at most 2⁻¹³ (about 10⁻⁴) of the distance, and the queries
//! they guide stay exact. The cost surfaces, which report costs, never use
//! the table.
//!
//! **Memory and time.** 8 bytes a padded cell per three moves (64 at 24
//! moves), held while the landmarks are built, on memory the kernel may
//! back with huge pages ([`crate::pages`]); and, when twice its size is
//! free, a second table of the steps *into* each cell (as much again), made
//! beside the seed's walk, so that a backward flood reads one row a cell as
//! a forward one does instead of 24 scattered entries of its predecessors'
//! rows; per running flood an 8-byte label and a 4-byte output a cell,
//! reused from flood to flood (a fresh page costs the kernel's zeroing:
//! about 2.4 s a GB on the virtual machines we measure on). On the
//! realistic 4096² DEM of `benchmarks/bench_router.py` (24 moves, two
//! threads, quiet machine; `docs/benchmarks.md` §5): the table 2.6–3.6 s,
//! the seed's walk beside the second table 2.5–2.7 s, a pair of floods (a
//! landmark's forward and backward) 2.4–3.6 s. With the steps stored as
//! `f32` (96 bytes a cell) the floods took as long and the whole
//! preprocessing 3 s more (the tables' first touch). Measured and dropped:
//! one thread running both floods of a landmark in lockstep (9.6 s against
//! 6.4 s for the two).
//!
//! **The seed.** The selection's seed needs only which cells it reaches:
//! [`StepTable::reach`] walks the allowed moves without costs (about 2 s on
//! that DEM beside the second table's build, against a full flood before).

use prefetch_index::prefetch_index;

use super::packed_steps::{code_of, in_word, pack_row, put, unpack, PER_WORD, REFUSED};
use super::relax::{allowed_steps, Queue};
use super::{Node, Padded, StepModel};
use crate::error::Result;
use crate::grid::Cell;
use crate::pages::Pages;
use crate::planners::landmarks::up;
use crate::search::bucket::BucketQueue;
use crate::search::dial::DialQueue;
use crate::search::{Limiter, Limits};
use crate::terrain::par::for_row_bands;

/// How many pops ahead (after the next) a flood prefetches a cell's row of
/// steps: a prefetch instruction (`prefetch_index`), which nothing waits
/// for. Against a load of the row of the cell popped after the next, two
/// landmarks' floods (two forward, two backward) on the 4096² DEM took
/// 9.3–9.5 against 10.9–11.1 s (one thread), 6 pops ahead as 3, 1 ahead
/// 9.7–10.3 s;
/// prefetching the labels of the cell's five rows too gained nothing.
const PREFETCH_AHEAD: usize = 3;

/// The flood directions of [`StepTable::settle`]: forward over the table;
/// backward over the table of steps into each cell; backward reading the
/// forward table (the predecessors' rows) when that second table is missing.
const FORWARD: u8 = 0;
const INTO: u8 = 1;
const BACKWARD: u8 = 2;

/// The steps into every padded cell (`into[j][k] = cost[j − offset[k]][k]`,
/// refused past the raster), in row bands on the threads there are; `None`
/// when the memory is not there to spare (twice the table's size free).
fn steps_into<const N: usize>(width: usize, cost: &[u64], offset: &[isize; N]) -> Option<Pages<u64>> {
    let bytes = std::mem::size_of_val(cost) as u64;
    if crate::pages::available_bytes().is_some_and(|free| free < 2 * bytes) {
        return None;
    }
    let words = StepTable::<N>::WORDS;
    let cells = cost.len() / words;
    let mut into = Pages::<u64>::zeroed(cost.len())?;
    for_row_bands(width * words, &mut into, |first, band| {
        let base = first * width;
        for (o, row) in band.chunks_exact_mut(words).enumerate() {
            let j = base + o;
            for (k, &off) in offset.iter().enumerate() {
                let code = j
                    .checked_add_signed(-off)
                    .filter(|&i| i < cells)
                    .map_or(REFUSED, |i| code_of(cost, words, i, k));
                put(row, k, code);
            }
        }
    });
    Some(into)
}

/// Dijkstra's relaxation of the step of cost `c` to `j` from a cell settled at `gi`.
#[inline]
fn relax(g: &mut [f64], q: &mut impl Queue, gi: f64, j: usize, c: f32) {
    let gm = gi + f64::from(c);
    if gm < g[j] {
        g[j] = gm;
        q.push(gm, j as u32);
    }
}

/// Spent flood buffers kept for reuse: labels, and distances per cell.
type Spare = (Vec<Pages<f64>>, Vec<Pages<f32>>);

/// The step costs of every forward move out of every padded cell, rounded
/// down to 13 mantissa bits and packed three to a word; see the module notes.
pub(in crate::planners) struct StepTable<const N: usize> {
    grid: Padded,
    /// Padded index offset of each forward move.
    offset: [isize; N],
    /// Per padded cell, [`StepTable::WORDS`] words of the stored cost of each
    /// forward move ([`super::packed_steps::pack`]; [`REFUSED`] = refused).
    cost: Pages<u64>,
    /// Per padded cell `j`, the stored cost of each move *into* it:
    /// `into[j][k]` = `cost[j − offset[k]][k]` (the backward floods' rows),
    /// when there was memory for it.
    into: std::sync::OnceLock<Pages<u64>>,
    /// A lower bound of every finite entry (Dial's bucket width).
    least: f64,
    /// About the largest finite entry (the queue window).
    span: f64,
    /// Label and distance buffers of finished floods, for the next ones to
    /// reuse (the kernel zeroes every fresh page, slowly on a virtual
    /// machine: about a fifth of the landmarks' time went there).
    spare: std::sync::Mutex<Spare>,
}

impl<const N: usize> StepTable<N> {
    /// Words a cell's row takes (8 at 24 moves: one 64-byte cache line).
    pub const WORDS: usize = N.div_ceil(PER_WORD);

    /// The table of the moves `moves` and `model` on `nodes`, or `None` when
    /// its memory cannot be mapped or is not free (half as much again as the
    /// table, Linux `MemAvailable`): the caller floods on the nodes then.
    pub fn new<M: StepModel + Sync>(
        grid: Padded,
        (moves, model): (&super::MoveTable<N>, &M),
        nodes: &[Node<M::X>],
    ) -> Option<Self>
    where
        M::X: Sync,
    {
        let words = Self::WORDS;
        // A mapping is granted lazily: leave room beyond the table itself
        // (the floods' labels, the landmark distances being stored).
        let bytes = (grid.len() as u64).saturating_mul((words * std::mem::size_of::<u64>()) as u64);
        if crate::pages::available_bytes().is_some_and(|free| free < bytes.saturating_mul(3) / 2) {
            return None;
        }
        // Zeros, each row written by its band below (the first touch of the pages on the threads).
        let mut cost = Pages::<u64>::zeroed(grid.len().checked_mul(words)?)?;
        let node = |j: usize| (nodes[j].w, nodes[j].x);
        // Row bands on the threads there are: each row's steps from read-only nodes.
        let extremes = std::sync::Mutex::new((f64::INFINITY, 0.0f64));
        for_row_bands(grid.width * words, &mut cost, |first, band| {
            let (mut least, mut span) = (f64::INFINITY, 0.0f64);
            let base = first * grid.width;
            for (o, out) in band.chunks_exact_mut(words).enumerate() {
                let i = base + o;
                let steps = if nodes[i].w == f64::INFINITY {
                    [f64::INFINITY; N]
                } else {
                    allowed_steps(moves, model, node, i)
                };
                pack_row(&steps, out);
                for k in 0..N {
                    let c = unpack(code_of(out, words, 0, k));
                    if c < f32::INFINITY {
                        least = least.min(f64::from(c));
                        span = span.max(f64::from(c));
                    }
                }
            }
            let mut e = extremes.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            *e = (e.0.min(least), e.1.max(span));
        });
        let (least, span) = extremes.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
        Some(Self {
            grid,
            offset: moves.offset,
            cost,
            into: std::sync::OnceLock::new(),
            least,
            span,
            spare: std::sync::Mutex::default(),
        })
    }

    /// The cost of step `k` out of padded cell `i` as the floods see it
    /// (`inf` = refused).
    #[inline]
    fn step(&self, i: usize, k: usize) -> f32 {
        unpack(code_of(&self.cost, Self::WORDS, i, k))
    }

    /// Makes the table of the steps into each cell, which the backward
    /// floods read from then on instead of the predecessors' rows (once;
    /// nothing without the memory for it: twice its size free). Only reads
    /// the table, so it may run beside [`StepTable::reach`].
    pub fn prepare_backward(&self) {
        if self.into.get().is_none() {
            if let Some(into) = steps_into(self.grid.width, &self.cost, &self.offset) {
                // A second call racing this one made the same table: either is kept.
                let _ = self.into.set(into);
            }
        }
    }

    /// The cells reachable from `root` over the moves (forward), per
    /// original row-major cell: a depth-first walk, no costs.
    ///
    /// # Errors
    /// [`crate::OffroadError::Cancelled`] when the work is cancelled.
    pub fn reach(&self, root: Cell) -> Result<Vec<bool>> {
        let mut seen = vec![false; self.grid.len()];
        let root = self.grid.idx(root);
        // Padded indices fit `u32` (the floods' queues hold them so too).
        let mut stack: Vec<u32> = Vec::with_capacity(1 << 16);
        stack.push(root as u32);
        seen[root] = true;
        let limiter = Limiter::new(Limits::default());
        let mut visited = 0u64;
        let words = Self::WORDS;
        while let Some(i) = stack.pop() {
            limiter.check(visited)?;
            visited += 1;
            let i = i as usize;
            for (w, &word) in self.cost[i * words..(i + 1) * words].iter().enumerate() {
                for s in 0..PER_WORD {
                    let k = w * PER_WORD + s;
                    if k < N && in_word(word, s) != REFUSED {
                        let j = i.wrapping_add_signed(self.offset[k]);
                        if !seen[j] {
                            seen[j] = true;
                            stack.push(j as u32);
                        }
                    }
                }
            }
        }
        let shape = self.grid.shape;
        let mut out = Vec::with_capacity(shape.len());
        for r in 0..shape.rows {
            let row = self.grid.idx((r, 0));
            out.extend_from_slice(&seen[row..row + shape.cols]);
        }
        Ok(out)
    }

    /// The distances of [`StepTable::flood_up`] in `f64`, unrounded (the
    /// tests compare them with the exact node floods).
    #[cfg(test)]
    pub fn flood(&self, root: Cell, backward: bool) -> Result<Vec<f64>> {
        Ok(self.unpad(&self.labels(root, backward)?))
    }

    /// The labels of a flood of `d'` from `root` to every cell (`backward`:
    /// from every cell to it), per padded cell: negative when settled at
    /// distance `−g`, `inf` unreached. Dijkstra on Dial's buckets (width:
    /// the least step) run until the queue is empty.
    ///
    /// # Errors
    /// [`crate::OffroadError::Cancelled`] when the work is cancelled;
    /// [`crate::OffroadError::TooLarge`] when the labels' memory cannot be
    /// mapped.
    fn labels(&self, root: Cell, backward: bool) -> Result<Pages<f64>> {
        let kept = self.spares().0.pop();
        let Some(mut g) = kept.map_or_else(
            || Pages::filled(self.grid.len(), f64::INFINITY),
            |mut g| {
                g.fill(f64::INFINITY);
                Some(g)
            },
        ) else {
            return Err(crate::error::OffroadError::TooLarge(
                "no memory for the labels of a landmark flood".into(),
            ));
        };
        let root = self.grid.idx(root);
        let dial = if self.least > 0.0 && self.least.is_finite() {
            DialQueue::new(self.least * (1.0 - 1e-9), self.span)
        } else {
            None
        };
        let way = match (backward, self.into.get().is_some()) {
            (false, _) => FORWARD,
            (true, true) => INTO,
            (true, false) => BACKWARD,
        };
        match (dial, way) {
            (Some(mut q), FORWARD) => self.settle::<FORWARD>(&mut g, root, &mut q)?,
            (Some(mut q), INTO) => self.settle::<INTO>(&mut g, root, &mut q)?,
            (Some(mut q), _) => self.settle::<BACKWARD>(&mut g, root, &mut q)?,
            (None, FORWARD) => self.settle::<FORWARD>(&mut g, root, &mut BucketQueue::new(self.span))?,
            (None, INTO) => self.settle::<INTO>(&mut g, root, &mut BucketQueue::new(self.span))?,
            (None, _) => self.settle::<BACKWARD>(&mut g, root, &mut BucketQueue::new(self.span))?,
        }
        Ok(g)
    }

    /// `d'` from `root` to every cell (`backward`: from every cell to it),
    /// per original row-major cell, rounded up to `f32` (`landmarks::up`;
    /// `inf` where unreachable), straight from the labels (no `f64` copy of
    /// the distances).
    ///
    /// # Errors
    /// As [`StepTable::labels`].
    pub fn flood_up(&self, root: Cell, backward: bool) -> Result<Pages<f32>> {
        let g = self.labels(root, backward)?;
        let shape = self.grid.shape;
        // Every entry is written below: a spent buffer needs no clearing.
        let kept = self.spares().1.pop();
        let Some(mut out) = kept.or_else(|| Pages::<f32>::zeroed(shape.len())) else {
            return Err(crate::error::OffroadError::TooLarge("no memory for a landmark's distances".into()));
        };
        for (r, row_out) in out.chunks_exact_mut(shape.cols.max(1)).enumerate() {
            let row = self.grid.idx((r, 0));
            for (o, &x) in row_out.iter_mut().zip(&g[row..row + shape.cols]) {
                *o = if x.is_sign_negative() { up(-x) } else { f32::INFINITY };
            }
        }
        self.spares().0.push(g);
        Ok(out)
    }

    /// The spare buffers (a poisoned lock still holds whole buffers).
    fn spares(&self) -> std::sync::MutexGuard<'_, Spare> {
        self.spare.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Keeps distances of [`StepTable::flood_up`] once stored, for the next
    /// flood to write into (two: the floods run two at a time at most).
    pub fn recycle(&self, spent: Pages<f32>) {
        let mut spare = self.spares();
        if spent.len() == self.grid.shape.len() && spare.1.len() < 2 {
            spare.1.push(spent);
        }
    }

    /// The flood loop on Dial's buckets (exact: a bucket is narrower than
    /// any step, so no cell of it improves another), or on the sorted bucket
    /// queue when a step may be free. Labels: `inf` unreached, `≥ 0` open,
    /// negative (sign bit) closed.
    fn settle<const WAY: u8>(&self, g: &mut [f64], root: usize, q: &mut impl Queue) -> Result<()> {
        g[root] = 0.0;
        q.push(0.0, root as u32);
        let limiter = Limiter::new(Limits::default());
        let mut closed = 0u64;
        let words = Self::WORDS;
        let rows: &[u64] = match self.into.get() {
            Some(into) if WAY == INTO => into,
            _ => &self.cost,
        };
        while let Some(i) = q.pop() {
            let i = i as usize;
            let gi = g[i];
            if gi.is_sign_negative() {
                continue;
            }
            limiter.check(closed)?;
            closed += 1;
            g[i] = -gi;
            if let Some(next) = q.peek_ahead(PREFETCH_AHEAD) {
                // Start loading the steps of a cell popped soon (a flood
                // waits on memory): a prefetch, which nothing waits for.
                prefetch_index(rows, next as usize * words);
            }
            if WAY == BACKWARD {
                // The predecessors' rows, one step each.
                for k in 0..N {
                    let j = i.wrapping_add_signed(-self.offset[k]);
                    relax(g, q, gi, j, self.step(j, k));
                }
                continue;
            }
            // This cell's row, three steps a word.
            let row = &rows[i * words..(i + 1) * words];
            for (w, &word) in row.iter().enumerate() {
                for s in 0..PER_WORD {
                    let k = w * PER_WORD + s;
                    if k < N {
                        let o = if WAY == FORWARD { self.offset[k] } else { -self.offset[k] };
                        relax(g, q, gi, i.wrapping_add_signed(o), unpack(in_word(word, s)));
                    }
                }
            }
        }
        Ok(())
    }

    /// The settled distances per original row-major cell.
    #[cfg(test)]
    fn unpad(&self, g: &[f64]) -> Vec<f64> {
        let shape = self.grid.shape;
        let mut out = Vec::with_capacity(shape.len());
        for r in 0..shape.rows {
            let row = self.grid.idx((r, 0));
            out.extend(g[row..row + shape.cols].iter().map(|&x| {
                if x.is_sign_negative() {
                    -x
                } else {
                    f64::INFINITY
                }
            }));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Graph, Link, MoveTable};
    use super::*;
    use crate::grid::{CellSize, GridShape};
    use crate::planners::moves::{EIGHT, RING16};
    use crate::rng::SplitMix64;

    /// The D4 rate part with an uphill term from the cells' `x` (so that
    /// forward and backward distances differ), in irrational-looking
    /// numbers that `f32` cannot hold.
    struct Hilly;
    impl StepModel for Hilly {
        type X = f64;
        fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, f64)) -> f64 {
            let m = usize::from(link.m);
            let mut cost = 0.0;
            let mut prev = at(link.cells[0]).1;
            for i in 1..=m {
                let (w, h) = at(link.cells[i]);
                cost += w * link.charged[i] + 0.7 * (h - prev).max(0.0);
                prev = h;
            }
            cost
        }
    }

    /// The roots the tests flood from (kept passable).
    const ROOTS: [Cell; 4] = [(0, 0), (6, 5), (12, 10), (3, 9)];

    /// A 13×11 graph of the 24 moves on 1.3 × 0.9 m cells, random factors
    /// and heights, about a tenth of the cells blocked (never a root); from
    /// seed 3 on a fifth of the cells flat and free (factor 0, height 0), so
    /// some steps cost nothing and the floods run on the sorted queue.
    fn graph(seed: u64) -> Graph<24, Hilly> {
        let shape = GridShape::new(13, 11);
        let grid = Padded::new(shape, 2).unwrap();
        let steps: Vec<(isize, isize)> = EIGHT.iter().chain(RING16.iter()).copied().collect();
        let moves = MoveTable::<24>::new(&steps, grid.width, CellSize { dx: 1.3, dy: 0.9 }, false);
        let mut rng = SplitMix64::new(seed);
        let cells: Vec<(f64, f64)> = (0..shape.len())
            .map(|o| {
                let blocked = rng.next_f64() < 0.1 && !ROOTS.contains(&shape.cell(o));
                let free = seed >= 3 && rng.next_f64() < 0.2;
                let w = if blocked { f64::INFINITY } else { 0.37 + 2.0 * rng.next_f64() };
                if free && !blocked {
                    (0.0, 0.0)
                } else {
                    (w, 5.0 * rng.next_f64())
                }
            })
            .collect();
        let nodes = grid.nodes(0.0, |i| cells[i]);
        Graph::new(grid, moves, Hilly, nodes)
    }

    /// The table's floods are the graph's exact ones with every step rounded
    /// down to 13 mantissa bits: never above them, at most 2⁻¹³ below, and
    /// unreachable exactly where they are; its reach is their finite set.
    #[test]
    fn floods_bracket_the_exact_distances() {
        for seed in 0..6 {
            let g = graph(seed);
            let table = g.step_table().expect("a tiny table fits");
            assert_eq!(table.least == 0.0, seed >= 3, "free steps exactly from seed 3");
            for root in ROOTS {
                for backward in [false, true] {
                    let exact = g.flood(root, backward).unwrap();
                    let got = table.flood(root, backward).unwrap();
                    for (o, (&d, &t)) in exact.iter().zip(&got).enumerate() {
                        assert_eq!(d.is_finite(), t.is_finite(), "seed {seed} root {root:?} cell {o}");
                        if d.is_finite() {
                            assert!(t <= d * (1.0 + 1e-12) && t >= d * (1.0 - 1.221e-4), "{t} vs {d}");
                        }
                    }
                    if !backward {
                        let reach = table.reach(root).unwrap();
                        assert!(reach.iter().zip(&exact).all(|(&r, d)| r == d.is_finite()));
                    }
                }
            }
        }
    }

    /// The table of the steps into each cell holds the forward table's
    /// entries moved to the cell they enter (`inf` past the raster), and
    /// the backward floods over it equal those reading the predecessors'
    /// rows, value for value.
    #[test]
    fn steps_into_transpose_the_table() {
        for seed in [0, 4] {
            let g = graph(seed);
            let table = g.step_table().expect("a tiny table fits");
            let scattered: Vec<Vec<f64>> = ROOTS.iter().map(|&r| table.flood(r, true).unwrap()).collect();
            table.prepare_backward();
            let into = table.into.get().expect("a tiny table fits");
            let words = StepTable::<24>::WORDS;
            assert_eq!(words, 8, "24 steps in one 64-byte line");
            let cells = table.cost.len() / words;
            for j in 0..cells {
                for k in 0..24 {
                    let from = j.checked_add_signed(-table.offset[k]).filter(|&i| i < cells);
                    assert_eq!(
                        code_of(into, words, j, k),
                        from.map_or(REFUSED, |i| code_of(&table.cost, words, i, k)),
                        "cell {j} move {k}"
                    );
                }
            }
            for (&root, before) in ROOTS.iter().zip(&scattered) {
                let got = table.flood(root, true).unwrap();
                assert!(
                    got.iter().zip(before).all(|(a, b)| a.to_bits() == b.to_bits()),
                    "seed {seed} root {root:?}"
                );
            }
        }
    }

    /// Rounding down: the `f32` at or just below a value.
    /// The distances the landmarks store are the table's floods rounded up
    /// to `f32`, bit for bit, both ways.
    #[test]
    fn flood_up_rounds_the_floods_up() {
        let table = graph(1).step_table().expect("a tiny table fits");
        for root in ROOTS {
            for backward in [false, true] {
                let d = table.flood(root, backward).unwrap();
                let u = table.flood_up(root, backward).unwrap();
                assert_eq!(u.len(), d.len());
                assert!(d.iter().zip(u.iter()).all(|(&d, &u)| u.to_bits() == up(d).to_bits()));
            }
        }
    }

    /// Reused buffers change nothing: a table whose floods write into the
    /// spent buffers of earlier ones (labels, recycled distances) gives the
    /// same distances, bit for bit, as a fresh table per flood.
    #[test]
    fn recycled_buffers_give_the_same_floods() {
        let g = graph(2);
        let reused = g.step_table().expect("a tiny table fits");
        for _ in 0..2 {
            for root in ROOTS {
                for backward in [false, true] {
                    let want = g.step_table().expect("a tiny table fits").flood_up(root, backward).unwrap();
                    let got = reused.flood_up(root, backward).unwrap();
                    assert!(got.iter().zip(want.iter()).all(|(a, b)| a.to_bits() == b.to_bits()));
                    reused.recycle(got);
                }
            }
        }
        assert_eq!(reused.spares().1.len(), 1, "a spent buffer waits for the next flood");
    }
}

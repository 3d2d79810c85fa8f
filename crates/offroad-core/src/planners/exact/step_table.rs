//! The landmark floods of a kept graph ([`super::Graph`], the router's) on a
//! table of its step costs: the cost of every allowed forward move out of
//! every padded cell, computed once by the step model and stored as `f32`
//! *rounded down* (`inf` where the move is refused), so that the 17 floods
//! of eight landmarks (a seed, then a forward and a backward flood each)
//! read one cache line of steps a cell and an 8-byte label per neighbour,
//! instead of recomputing every step from the neighbours' 32-byte nodes.
//!
//! **Why rounded down is exact enough.** A flood over the table computes
//! the exact distances `d'` of the same directed graph with every step cost
//! `c' ≤ c` (at most one `f32` ulp, 2⁻²³ relative, below it). For a landmark
//! `L` the triangle inequality of `d'` gives `d'(L, t) − d'(L, v) ≤ d'(v, t)
//! ≤ d(v, t)` (and the backward bound alike), so the landmark bounds stay
//! admissible, and consistent (`h(u) − h(v) ≤ c'(u, v) ≤ c(u, v)`); they are
//! weaker by about 10⁻⁷ of the distance. The distances are stored as `f32`
//! anyway (`landmarks`). The cost surfaces, which report costs, never use
//! the table.
//!
//! **Memory and time.** `4·N` bytes a padded cell (96 at 24 moves), held
//! while the landmarks are built, on memory the kernel may back with huge
//! pages ([`crate::pages`]); and, when twice its size is free, a second
//! table of the steps *into* each cell (another 96 bytes a cell), made
//! beside the seed's walk, so that a backward flood reads one row a cell as
//! a forward one does instead of 24 scattered entries of its predecessors'
//! rows; per running flood an 8-byte label and a 4-byte output a cell. On the realistic 4096²
//! DEM of `benchmarks/bench_router.py` (24 moves, one thread, quiet
//! machine): a forward flood 2.1–2.5 s and a backward one 2.6–3.1 s over
//! the second table (3.4 s reading the predecessors' rows; 2.9–3.4 and
//! 4.0–4.8 s on 4 KiB pages), against 5.4–7 s for either on the nodes; the
//! table 3.2–3.7 s and the second one about 2.5 s, each on two threads;
//! two floods at once run 20–40 % slower each than alone (they share the
//! memory system). Measured and dropped: one thread running both floods of
//! a landmark in lockstep (9.6 s against 6.4 s for the two).
//!
//! **The seed.** The selection's seed needs only which cells it reaches:
//! [`StepTable::reach`] walks the allowed moves without costs (well under
//! a second on that DEM, against a full flood before).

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

/// The greatest `f32` not above the step cost `c ≥ 0` (`inf` stays `inf`):
/// rounding to nearest, then one step down at most (for a positive `f32`
/// the next one down has the previous bit pattern).
#[inline]
fn down(c: f64) -> f32 {
    debug_assert!(c >= 0.0, "a step cost");
    #[allow(clippy::cast_possible_truncation)] // rounding to f32 is the point
    let f = c as f32;
    if f64::from(f) <= c {
        f
    } else {
        // f > c ≥ 0, so f > 0 and finite or the first f32 above f32::MAX.
        f32::from_bits(f.to_bits() - 1)
    }
}

/// The flood directions of [`StepTable::settle`]: forward over the table;
/// backward over the table of steps into each cell; backward reading the
/// forward table (the predecessors' rows) when that second table is missing.
const FORWARD: u8 = 0;
const INTO: u8 = 1;
const BACKWARD: u8 = 2;

/// The steps into every padded cell (`into[j][k] = cost[j − offset[k]][k]`,
/// `inf` past the raster), in row bands on the threads there are; `None`
/// when the memory is not there to spare (twice the table's size free).
fn steps_into<const N: usize>(
    width: usize,
    cost: &[[f32; N]],
    offset: &[isize; N],
) -> Option<Pages<[f32; N]>> {
    let bytes = std::mem::size_of_val(cost) as u64;
    if crate::pages::available_bytes().is_some_and(|free| free < 2 * bytes) {
        return None;
    }
    let mut into = Pages::<[f32; N]>::zeroed(cost.len())?;
    for_row_bands(width, &mut into, |first, band| {
        let base = first * width;
        for (o, row) in band.iter_mut().enumerate() {
            let j = base + o;
            *row = std::array::from_fn(|k| {
                j.checked_add_signed(-offset[k])
                    .and_then(|i| cost.get(i))
                    .map_or(f32::INFINITY, |from| from[k])
            });
        }
    });
    Some(into)
}

/// The step costs of every forward move out of every padded cell, rounded
/// down to `f32`; see the module notes.
pub(in crate::planners) struct StepTable<const N: usize> {
    grid: Padded,
    /// Padded index offset of each forward move.
    offset: [isize; N],
    /// Per padded cell, the cost of each forward move (`inf` = refused).
    cost: Pages<[f32; N]>,
    /// Per padded cell `j`, the cost of each move *into* it: `into[j][k]` =
    /// `cost[j − offset[k]][k]` (the backward floods' rows), when there was
    /// memory for it.
    into: std::sync::OnceLock<Pages<[f32; N]>>,
    /// A lower bound of every finite entry (Dial's bucket width).
    least: f64,
    /// About the largest finite entry (the queue window).
    span: f64,
}

impl<const N: usize> StepTable<N> {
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
        // A mapping is granted lazily: leave room beyond the table itself
        // (the floods' labels, the landmark distances being stored).
        let bytes = (grid.len() as u64).saturating_mul(std::mem::size_of::<[f32; N]>() as u64);
        if crate::pages::available_bytes().is_some_and(|free| free < bytes.saturating_mul(3) / 2) {
            return None;
        }
        // Zeros, each entry written by its band below (the first touch of the pages on the threads).
        let mut cost = Pages::<[f32; N]>::zeroed(grid.len())?;
        let node = |j: usize| (nodes[j].w, nodes[j].x);
        // Row bands on the threads there are: each row's steps from read-only nodes.
        let extremes = std::sync::Mutex::new((f64::INFINITY, 0.0f64));
        for_row_bands(grid.width, &mut cost, |first, band| {
            let (mut least, mut span) = (f64::INFINITY, 0.0f64);
            let base = first * grid.width;
            for (o, out) in band.iter_mut().enumerate() {
                let i = base + o;
                if nodes[i].w == f64::INFINITY {
                    *out = [f32::INFINITY; N];
                    continue;
                }
                let steps = allowed_steps(moves, model, node, i);
                *out = std::array::from_fn(|k| down(steps[k]));
                for &c in out.iter() {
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
        Some(Self { grid, offset: moves.offset, cost, into: std::sync::OnceLock::new(), least, span })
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
        let mut stack = vec![root];
        seen[root] = true;
        let limiter = Limiter::new(Limits::default());
        let mut visited = 0u64;
        while let Some(i) = stack.pop() {
            limiter.check(visited)?;
            visited += 1;
            for k in 0..N {
                let j = i.wrapping_add_signed(self.offset[k]);
                if self.cost[i][k] < f32::INFINITY && !seen[j] {
                    seen[j] = true;
                    stack.push(j);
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
        let Some(mut g) = Pages::filled(self.grid.len(), f64::INFINITY) else {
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
        let Some(mut out) = Pages::<f32>::zeroed(shape.len()) else {
            return Err(crate::error::OffroadError::TooLarge("no memory for a landmark's distances".into()));
        };
        for (r, row_out) in out.chunks_exact_mut(shape.cols.max(1)).enumerate() {
            let row = self.grid.idx((r, 0));
            for (o, &x) in row_out.iter_mut().zip(&g[row..row + shape.cols]) {
                *o = if x.is_sign_negative() { up(-x) } else { f32::INFINITY };
            }
        }
        Ok(out)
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
        let rows: &[[f32; N]] = match self.into.get() {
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
            if let Some(next) = q.peek_ahead(1) {
                // Start loading the steps of the cell popped after the next
                // (a flood waits on memory; the next one's are on their way).
                std::hint::black_box(rows[next as usize][0]);
            }
            #[allow(clippy::needless_range_loop)] // k indexes the offsets and, by way, one of two rows
            for k in 0..N {
                let (j, c) = match WAY {
                    FORWARD => (i.wrapping_add_signed(self.offset[k]), rows[i][k]),
                    INTO => (i.wrapping_add_signed(-self.offset[k]), rows[i][k]),
                    _ => {
                        let j = i.wrapping_add_signed(-self.offset[k]);
                        (j, rows[j][k])
                    }
                };
                let gm = gi + f64::from(c);
                if gm < g[j] {
                    g[j] = gm;
                    q.push(gm, j as u32);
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
    /// down to `f32`: never above them, at most one `f32` ulp below, and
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
                            assert!(t <= d * (1.0 + 1e-12) && t >= d * (1.0 - 1.2e-7), "{t} vs {d}");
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
            for (j, row) in into.iter().enumerate() {
                for k in 0..24 {
                    let from = j.checked_add_signed(-table.offset[k]).and_then(|i| table.cost.get(i));
                    assert_eq!(
                        row[k].to_bits(),
                        from.map_or(f32::INFINITY, |c| c[k]).to_bits(),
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

    #[test]
    fn rounds_down() {
        let x = 0.1f64;
        assert!(f64::from(down(x)) <= x && f64::from(f32::from_bits(down(x).to_bits() + 1)) > x);
        assert_eq!(down(0.5).to_bits(), 0.5f32.to_bits());
        assert_eq!(down(f64::INFINITY).to_bits(), f32::INFINITY.to_bits());
        assert_eq!(down(f64::MAX).to_bits(), f32::MAX.to_bits(), "past f32 goes to the largest f32");
    }
}

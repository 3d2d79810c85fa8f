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
//! while the landmarks are built, and one 8-byte label a cell per running
//! flood (the node floods copied the 32-byte nodes per flood). On the
//! realistic 4096² DEM of `benchmarks/bench_router.py` (24 moves, one
//! thread, quiet machine) a forward flood took 2.9–3.4 s and a backward
//! one 4.0–4.8 s, against 5.4–7 s for either on the nodes; the table
//! itself 3.5–4.4 s on two threads. Also measured and dropped: a second
//! table of the steps *into* each cell (backward floods 3.5–3.8 s, but its
//! gather cost 4.5 s and another 96 bytes a cell) and one thread running
//! both floods of a landmark in lockstep (9.6 s against 6.4 s for the two).
//!
//! **The seed.** The selection's seed needs only which cells it reaches:
//! [`StepTable::reach`] walks the allowed moves without costs (well under
//! a second on that DEM, against a full flood before).

use super::relax::{allowed_steps, Queue};
use super::{Node, Padded, StepModel};
use crate::error::Result;
use crate::grid::Cell;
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

/// The step costs of every forward move out of every padded cell, rounded
/// down to `f32`; see the module notes.
pub(in crate::planners) struct StepTable<const N: usize> {
    grid: Padded,
    /// Padded index offset of each forward move.
    offset: [isize; N],
    /// Per padded cell, the cost of each forward move (`inf` = refused).
    cost: Vec<[f32; N]>,
    /// A lower bound of every finite entry (Dial's bucket width).
    least: f64,
    /// About the largest finite entry (the queue window).
    span: f64,
}

impl<const N: usize> StepTable<N> {
    /// The table of the moves `moves` and `model` on `nodes`, or `None` when
    /// its memory cannot be reserved (the caller floods on the nodes then).
    pub fn new<M: StepModel + Sync>(
        grid: Padded,
        (moves, model): (&super::MoveTable<N>, &M),
        nodes: &[Node<M::X>],
    ) -> Option<Self>
    where
        M::X: Sync,
    {
        let mut cost: Vec<[f32; N]> = Vec::new();
        cost.try_reserve_exact(grid.len()).ok()?;
        cost.resize(grid.len(), [f32::INFINITY; N]);
        let node = |j: usize| (nodes[j].w, nodes[j].x);
        // Row bands on the threads there are: each row's steps from read-only nodes.
        let extremes = std::sync::Mutex::new((f64::INFINITY, 0.0f64));
        for_row_bands(grid.width, &mut cost, |first, band| {
            let (mut least, mut span) = (f64::INFINITY, 0.0f64);
            let base = first * grid.width;
            for (o, out) in band.iter_mut().enumerate() {
                let i = base + o;
                if nodes[i].w == f64::INFINITY {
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
        Some(Self { grid, offset: moves.offset, cost, least, span })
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

    /// `d'` from `root` to every cell (`backward`: from every cell to it),
    /// per original row-major cell, `inf` where unreachable: Dijkstra on
    /// Dial's buckets (width: the least step) run until the queue is empty.
    ///
    /// # Errors
    /// [`crate::OffroadError::Cancelled`] when the work is cancelled.
    pub fn flood(&self, root: Cell, backward: bool) -> Result<Vec<f64>> {
        let mut g = vec![f64::INFINITY; self.grid.len()];
        let root = self.grid.idx(root);
        let dial = if self.least > 0.0 && self.least.is_finite() {
            DialQueue::new(self.least * (1.0 - 1e-9), self.span)
        } else {
            None
        };
        match (dial, backward) {
            (Some(mut q), true) => self.settle::<true>(&mut g, root, &mut q)?,
            (Some(mut q), false) => self.settle::<false>(&mut g, root, &mut q)?,
            (None, true) => self.settle::<true>(&mut g, root, &mut BucketQueue::new(self.span))?,
            (None, false) => self.settle::<false>(&mut g, root, &mut BucketQueue::new(self.span))?,
        }
        Ok(self.unpad(&g))
    }

    /// The flood loop on Dial's buckets (exact: a bucket is narrower than
    /// any step, so no cell of it improves another), or on the sorted bucket
    /// queue when a step may be free. Labels: `inf` unreached, `≥ 0` open,
    /// negative (sign bit) closed.
    fn settle<const BACKWARD: bool>(&self, g: &mut [f64], root: usize, q: &mut impl Queue) -> Result<()> {
        g[root] = 0.0;
        q.push(0.0, root as u32);
        let limiter = Limiter::new(Limits::default());
        let mut closed = 0u64;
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
                std::hint::black_box(self.cost[next as usize][0]);
            }
            for k in 0..N {
                let (j, c) = if BACKWARD {
                    let j = i.wrapping_add_signed(-self.offset[k]);
                    (j, self.cost[j][k])
                } else {
                    (i.wrapping_add_signed(self.offset[k]), self.cost[i][k])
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

    /// Rounding down: the `f32` at or just below a value.
    #[test]
    fn rounds_down() {
        let x = 0.1f64;
        assert!(f64::from(down(x)) <= x && f64::from(f32::from_bits(down(x).to_bits() + 1)) > x);
        assert_eq!(down(0.5).to_bits(), 0.5f32.to_bits());
        assert_eq!(down(f64::INFINITY).to_bits(), f32::INFINITY.to_bits());
        assert_eq!(down(f64::MAX).to_bits(), f32::MAX.to_bits(), "past f32 goes to the largest f32");
    }
}

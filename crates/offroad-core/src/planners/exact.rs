//! The fast engine of the exact planners (`optimal`, [`super::plan_on_costmap`]):
//! A* with a consistent heuristic over a fixed move set on a *padded* raster,
//! with the bucket queue of [`crate::search`] (exact, LIFO among equal priorities).
//!
//! Layout (one cache-friendly pass builds it):
//! - the raster gets a border of `pad` blocked cells (2 for the 24 moves of the
//!   5×5 ring, 1 for 8 moves), so a move is a fixed index offset and needs no
//!   bounds test;
//! - per padded cell one [`Node`]: the cost-to-come `g` (sign bit set = closed,
//!   as in [`crate::search::Frontier`]), the cell's step factor `w`
//!   (`surface_cost·sec θ + risk_weight·P` for `optimal`, half the cost for the
//!   costmap; `inf` = blocked) and, only on a terrain that climbs (D4), its
//!   `(H, k0)`: a neighbour's passability, step and `g` share one cache line;
//! - per padded cell a `u8` parent *move index* (the path walks back by the
//!   move's offset). **17 bytes per cell** (16 + 1; 33 when the terrain
//!   climbs), against 37 for `optimal` on the generic search (g 8, parent 4,
//!   per-metre factor 8, mask 1, and the view's `H`, `k0` read per move),
//!   plus the open list (16 bytes per entry).
//!
//! Expansion reads the (8 or 24) neighbours once, into a bitmask of passable
//! end cells; move `k` is allowed when every bit of `need[k]` (its end cell
//! and every cell its segment crosses, D4 / D10 supercover; the end cell alone
//! with corner cutting) is set. Every crossed cell of a move of the 5×5 ring
//! is itself the end cell of another move of the set, so one mask answers
//! every test. With 8 moves all are relaxed without a branch on the outcome
//! (an improvement is unpredictable); with 24 only the allowed ones. Moves are
//! relaxed and pushed in the order of the move list, and steps and priorities
//! use the same floating-point expressions as the generic search, so on
//! inputs without exact priority ties the path, its cost (to the bit) and the
//! counters are those of the generic search (`tests/planners.rs` checks it).
//!
//! On large rasters without limits the planners call the two-thread variant
//! of `super::bidir` instead (same nodes, moves and step models; same optimal
//! cost, fewer closed cells, counters split into forward and backward).

use super::moves::crossed_cells;
use super::Searched;
use crate::error::{OffroadError, Result};
use crate::grid::{Cell, GridShape};
use crate::search::bucket::BucketQueue;
use crate::search::{Counters, Limiter, Limits};

/// Parent of a root (or unreached) cell.
const ROOT: u8 = u8::MAX;

/// One padded cell: cost-to-come (sign bit = closed), step factor (`inf` =
/// blocked) and the model's extra per-cell data `x` (none, or `(H, k0)`),
/// all on one cache line.
#[derive(Debug, Clone, Copy)]
pub(super) struct Node<X> {
    /// Cost-to-come; `inf` = never reached; negative = closed.
    pub g: f64,
    /// The cell's step factor; `inf` = blocked (or padding).
    pub w: f64,
    /// The step model's extra data of the cell.
    pub x: X,
}

/// The step cost of the move `a → b` of length `d`, from the step factors
/// `wa`, `wb` and the extra data `xa`, `xb` of both cells.
pub(super) trait StepModel {
    /// Extra per-cell data of the model (`()` when the factors suffice).
    type X: Copy;
    /// Cost of the move; `inf` when `wb` is (a blocked end cell).
    fn step(&self, wa: f64, wb: f64, xa: Self::X, xb: Self::X, d: f64) -> f64;
}

/// A move set of `N` moves compiled for a padded raster (fixed-size arrays,
/// so the per-move loops unroll).
#[derive(Debug, Clone)]
pub(super) struct MoveTable<const N: usize> {
    /// `(dr, dc)` of each move, in relaxation order.
    pub steps: [(isize, isize); N],
    /// Padded index offset of each move.
    pub offset: [isize; N],
    /// Length of each move (metres, or cells for the costmap).
    pub dist: [f64; N],
    /// Bits of the move end cells that must be passable for each move.
    pub need: [u32; N],
}

impl<const N: usize> MoveTable<N> {
    /// Compiles `steps` (at most 32, each crossed cell itself a step) for a
    /// padded width; `corner_cutting` drops the crossed-cell tests.
    pub fn new(
        steps: &[(isize, isize)],
        width: usize,
        dist: impl Fn(isize, isize) -> f64,
        corner_cutting: bool,
    ) -> Self {
        assert!(steps.len() == N && N <= 32, "N moves, at most 32 for the passability mask");
        let slot = |cell: (isize, isize)| {
            steps.iter().position(|&s| s == cell).expect("every crossed cell is a move end cell")
        };
        Self {
            steps: std::array::from_fn(|k| steps[k]),
            offset: std::array::from_fn(|k| steps[k].0 * width as isize + steps[k].1),
            dist: std::array::from_fn(|k| dist(steps[k].0, steps[k].1)),
            need: std::array::from_fn(|k| {
                let (dr, dc) = steps[k];
                let crossed = if corner_cutting { Vec::new() } else { crossed_cells(dr, dc) };
                crossed.into_iter().fold(1u32 << k, |m, c| m | (1u32 << slot(c)))
            }),
        }
    }

    /// The largest row or column reach of a move: the padding it needs.
    pub fn reach(&self) -> usize {
        self.steps.iter().map(|&(dr, dc)| dr.unsigned_abs().max(dc.unsigned_abs())).max().unwrap_or(0)
    }
}

/// A raster with a blocked border of `pad` cells.
#[derive(Debug, Clone, Copy)]
pub(super) struct Padded {
    /// The original shape.
    pub shape: GridShape,
    /// Border width.
    pub pad: usize,
    /// Padded row length.
    pub width: usize,
}

impl Padded {
    /// The padded layout of `shape`.
    ///
    /// # Errors
    /// [`OffroadError::TooLarge`] when the padded raster does not fit `u32` indices.
    pub fn new(shape: GridShape, pad: usize) -> Result<Self> {
        let width = shape.cols + 2 * pad;
        let len = (shape.rows + 2 * pad) * width;
        if len >= u32::MAX as usize {
            return Err(OffroadError::TooLarge(format!(
                "an exact search handles at most {} padded cells, got {len}",
                u32::MAX - 1
            )));
        }
        Ok(Self { shape, pad, width })
    }

    /// Number of padded cells.
    pub fn len(&self) -> usize {
        (self.shape.rows + 2 * self.pad) * self.width
    }

    /// Padded index of an original cell.
    #[inline]
    pub fn idx(&self, (r, c): Cell) -> usize {
        (r + self.pad) * self.width + c + self.pad
    }

    /// Original cell of a padded index inside the raster (32-bit division).
    #[inline]
    pub fn cell(&self, p: usize) -> Cell {
        let (p, w) = (p as u32, self.width as u32);
        ((p / w) as usize - self.pad, (p % w) as usize - self.pad)
    }

    /// Padded nodes with `(w, x) = factor(original index)` inside and
    /// `(inf, border)` on the border, and the largest finite `w` (0 when none).
    pub fn nodes<X: Copy>(&self, border: X, factor: impl Fn(usize) -> (f64, X)) -> (Vec<Node<X>>, f64) {
        let blocked = Node { g: f64::INFINITY, w: f64::INFINITY, x: border };
        let mut nodes = vec![blocked; self.len()];
        let cols = self.shape.cols;
        let mut max_w = 0.0f64;
        for r in 0..self.shape.rows {
            let row = self.idx((r, 0));
            for (c, node) in nodes[row..row + cols].iter_mut().enumerate() {
                (node.w, node.x) = factor(r * cols + c);
                if node.w < f64::INFINITY {
                    max_w = max_w.max(node.w);
                }
            }
        }
        (nodes, max_w)
    }
}

/// A* from `start` to `goal` over `moves` on `nodes`, with priority
/// `priority(g, cell)` = `g + h(cell)` for a consistent `h`, so the priorities
/// pushed exceed the last popped by at most a step cost plus the change of
/// `h` along it: about `span` (the bucket queue's tuning hint). Closed cells are re-opened when rounding makes a
/// cheaper `g` reach them (counted), so the result is exact.
///
/// # Errors
/// [`OffroadError::Timeout`] when a limit is hit first.
pub(super) fn astar<const N: usize, M: StepModel>(
    grid: Padded,
    mut nodes: Vec<Node<M::X>>,
    moves: &MoveTable<N>,
    model: &M,
    start: Cell,
    goal: Cell,
    priority: impl Fn(f64, Cell) -> f64,
    span: f64,
    limits: &Limits,
    record_closed: bool,
) -> Result<Searched> {
    assert!(moves.reach() <= grid.pad, "the border must cover every move");
    let limiter = Limiter::new(*limits);
    let mut parent = vec![ROOT; grid.len()];
    let mut heap = BucketQueue::new(span);
    let mut counters = Counters::default();
    let (s, t) = (grid.idx(start), grid.idx(goal));
    nodes[s].g = 0.0;
    // The seed's own priority anchors the queue's window (it pops first anyway).
    heap.push(priority(0.0, start), s as u32);
    counters.pushes += 1;
    // The improved moves of one expansion (initialised once, not per cell).
    let mut improved = [(0usize, 0.0f64, false); N];
    // The limits are checked where they can trigger (every 1024 closed cells
    // with a clock limit), with the same outcome as checking every cell.
    let mut next_check = 0;
    let found = loop {
        if counters.closed >= next_check {
            limiter.check(counters.closed)?;
            next_check = limiter.next_check(counters.closed);
        }
        // Pop the next open cell (lazy deletion: skip closed entries).
        let i = loop {
            match heap.pop() {
                None => break None,
                Some(p) if nodes[p as usize].g.is_sign_negative() => {}
                Some(p) => break Some(p as usize),
            }
        };
        let Some(i) = i else { break false };
        let gi = nodes[i].g;
        nodes[i].g = -gi;
        counters.closed += 1;
        if i == t {
            break true;
        }
        let (wi, xi) = (nodes[i].w, nodes[i].x);
        let (r, c) = grid.cell(i);
        // Read the neighbours once: passable end cells, then the moves whose
        // every needed cell is passable.
        let near: [Node<M::X>; N] = std::array::from_fn(|k| nodes[i.wrapping_add_signed(moves.offset[k])]);
        let mut open = 0u32;
        for (k, nb) in near.iter().enumerate() {
            open |= u32::from(nb.w < f64::INFINITY) << k;
        }
        let mut allowed = 0u32;
        for k in 0..N {
            allowed |= u32::from(open & moves.need[k] == moves.need[k]) << k;
        }
        if N <= 8 {
            // Few moves, most of them allowed: relax every move without a
            // branch on the outcome (a blocked end cell has `w = inf`, so its
            // `gm` never improves; `allowed` adds the crossed-cell rule;
            // writing back an unchanged `g` is a no-op), gather the improved
            // ones in move order, then set their parents and push them.
            let mut n_improved = 0;
            for k in 0..N {
                let Node { g: old, w: wj, x: xj } = near[k];
                let gm = gi + model.step(wi, wj, xi, xj, moves.dist[k]);
                let better = (allowed >> k) & 1 != 0 && gm < old.abs();
                nodes[i.wrapping_add_signed(moves.offset[k])].g = if better { gm } else { old };
                improved[n_improved] = (k, gm, old.is_sign_negative());
                n_improved += usize::from(better);
            }
            for &(k, gm, was_closed) in &improved[..n_improved] {
                let j = i.wrapping_add_signed(moves.offset[k]);
                parent[j] = k as u8;
                counters.reopenings += u64::from(was_closed);
                let (dr, dc) = moves.steps[k];
                let cell = ((r as isize + dr) as usize, (c as isize + dc) as usize);
                heap.push(priority(gm, cell), j as u32);
            }
            counters.pushes += n_improved as u64;
        } else {
            // Many moves, a few improve: the allowed ones only, branching, in
            // the move list's order (set bits ascending).
            while allowed != 0 {
                let k = allowed.trailing_zeros() as usize;
                allowed &= allowed - 1;
                let j = i.wrapping_add_signed(moves.offset[k]);
                let Node { g: old, w: wj, x: xj } = near[k];
                let gm = gi + model.step(wi, wj, xi, xj, moves.dist[k]);
                if gm < old.abs() {
                    counters.reopenings += u64::from(old.is_sign_negative());
                    nodes[j].g = gm;
                    parent[j] = k as u8;
                    let (dr, dc) = moves.steps[k];
                    let cell = ((r as isize + dr) as usize, (c as isize + dc) as usize);
                    heap.push(priority(gm, cell), j as u32);
                    counters.pushes += 1;
                }
            }
        }
    };
    Ok(finish(grid, &nodes, &parent, moves, t, found, counters, record_closed))
}

/// The [`Searched`] of a finished search: the path walked back from the goal
/// `t` by the parent moves, the closed mask in original indices, the counters.
fn finish<const N: usize, X: Copy>(
    grid: Padded,
    nodes: &[Node<X>],
    parent: &[u8],
    moves: &MoveTable<N>,
    t: usize,
    found: bool,
    counters: Counters,
    record_closed: bool,
) -> Searched {
    let path = found.then(|| {
        let mut path = vec![t];
        let mut cur = t;
        while parent[cur] != ROOT {
            cur = cur.wrapping_add_signed(-moves.offset[parent[cur] as usize]);
            path.push(cur);
        }
        path.reverse();
        path.into_iter().map(|p| grid.shape.idx(grid.cell(p))).collect()
    });
    let closed = if record_closed {
        let cols = grid.shape.cols;
        (0..grid.shape.len())
            .map(|o| u8::from(nodes[grid.idx((o / cols, o % cols))].g.is_sign_negative()))
            .collect()
    } else {
        Vec::new()
    };
    Searched {
        path,
        forward: counters,
        backward: Counters::default(),
        meeting: None,
        closed,
        cost: if found { nodes[t].g.abs() } else { f64::INFINITY },
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;
    use crate::planners::moves::{EIGHT, RING16};

    /// The passability masks, by hand: a diagonal needs its two orthogonals
    /// (D4), `(2, 1)` the cells `(1, 0)`, `(1, 1)`, `(2, 2)` five cells (D10).
    #[test]
    fn move_masks_of_the_corner_rule_and_the_ring() {
        let eight = MoveTable::<8>::new(&EIGHT, 10, |_, _| 1.0, false);
        // N, NE, E, SE, S, SW, W, NW: a diagonal = itself + both neighbours in the list.
        let want = [0b1, 0b111, 0b100, 0b1_1100, 0b1_0000, 0b111_0000, 0b100_0000, 0b1100_0001];
        assert_eq!(eight.need, want);
        assert_eq!(eight.offset, [-10, -9, 1, 11, 10, 9, -1, -11]);
        let cut = MoveTable::<8>::new(&EIGHT, 10, |_, _| 1.0, true);
        assert_eq!(cut.need, std::array::from_fn(|k| 1 << k));
        let mut all = EIGHT.to_vec();
        all.extend_from_slice(&RING16);
        let ring = MoveTable::<24>::new(&all, 10, |dr, dc| ((dr * dr + dc * dc) as f64).sqrt(), false);
        let bit = |cell| 1u32 << all.iter().position(|&m| m == cell).unwrap();
        // (2, 1) = move 15: crosses (1, 0) and (1, 1).
        assert_eq!(ring.need[15], bit((2, 1)) | bit((1, 0)) | bit((1, 1)));
        // (2, 2) = move 14: crosses (0, 1), (1, 0), (1, 1), (1, 2), (2, 1).
        let five = [(0, 1), (1, 0), (1, 1), (1, 2), (2, 1)].into_iter().fold(bit((2, 2)), |m, c| m | bit(c));
        assert_eq!(ring.need[14], five);
        assert_eq!((ring.reach(), eight.reach()), (2, 1));
        assert!((ring.dist[14] - 8f64.sqrt()).abs() < 1e-15);
    }

    /// Padded indices round-trip; the border is blocked; `max_w` ignores `inf`.
    #[test]
    fn padded_layout() {
        let shape = GridShape::new(3, 4);
        let grid = Padded::new(shape, 2).unwrap();
        assert_eq!((grid.width, grid.len()), (8, 56));
        assert_eq!(grid.idx((0, 0)), 18);
        for i in 0..shape.len() {
            assert_eq!(grid.cell(grid.idx(shape.cell(i))), shape.cell(i));
        }
        let (nodes, max_w) = grid.nodes((), |i| (if i == 5 { f64::INFINITY } else { i as f64 }, ()));
        assert_eq!(max_w, 11.0);
        let inside: Vec<usize> = (0..shape.len()).map(|i| grid.idx(shape.cell(i))).collect();
        for (p, node) in nodes.iter().enumerate() {
            let want = inside.iter().position(|&q| q == p).map_or(f64::INFINITY, |i| {
                if i == 5 {
                    f64::INFINITY
                } else {
                    i as f64
                }
            });
            assert_eq!(node.w.to_bits(), want.to_bits(), "padded cell {p}");
            assert_eq!(node.g, f64::INFINITY);
        }
        assert!(Padded::new(GridShape::new(70_000, 70_000), 1).is_err());
        // The bytes per cell of the module notes (plus the u8 parent).
        assert_eq!((size_of::<Node<()>>(), size_of::<Node<[f64; 2]>>()), (16, 32));
    }

    /// On a 1×4 corridor with one blocked cell the search reports no path;
    /// on a 2×2 square of unit factors it goes straight along the diagonal.
    #[test]
    fn tiny_searches() {
        struct Dest;
        impl StepModel for Dest {
            type X = ();
            fn step(&self, _wa: f64, wb: f64, (): (), (): (), d: f64) -> f64 {
                wb * d
            }
        }
        let moves = |grid: Padded| {
            MoveTable::<8>::new(&EIGHT, grid.width, |dr, dc| ((dr * dr + dc * dc) as f64).sqrt(), false)
        };
        let line = Padded::new(GridShape::new(1, 4), 1).unwrap();
        let (nodes, _) = line.nodes((), |i| (if i == 2 { f64::INFINITY } else { 1.0 }, ()));
        let out =
            astar(line, nodes, &moves(line), &Dest, (0, 0), (0, 3), |g, _| g, 1.0, &Limits::default(), true)
                .unwrap();
        assert_eq!((out.path, out.closed, out.forward.closed), (None, vec![1, 1, 0, 0], 2));
        let square = Padded::new(GridShape::new(2, 2), 1).unwrap();
        let (nodes, _) = square.nodes((), |_| (1.0, ()));
        let out = astar(
            square,
            nodes,
            &moves(square),
            &Dest,
            (0, 0),
            (1, 1),
            |g, _| g,
            1.0,
            &Limits::default(),
            false,
        )
        .unwrap();
        assert_eq!(out.path, Some(vec![0, 3]));
        assert_eq!(out.cost, 2f64.sqrt());
        // Start closes, then (0, 1) and (1, 0) at 1 pop before the goal at √2.
        assert_eq!((out.forward.closed, out.forward.pushes), (4, 4));
        assert!(out.closed.is_empty());
    }
}

//! The exact engine of `optimal` and [`super::plan_on_costmap`]: A* with a
//! consistent heuristic over a fixed move set on a *padded* raster, with the
//! bucket queue of `crate::search::bucket` (exact, LIFO among equal
//! priorities). Not the paper's alternating search of D9
//! ([`crate::search::bidirectional`], which `ta-bvns` runs): this engine is
//! a yardstick, exact whatever it does.
//!
//! - here: the layout (padded raster, nodes, compiled moves), the
//!   [`Problem`] both searches solve, the dispatcher [`search`] and the one
//!   path walk-back;
//! - `relax`: the one relaxation kernel, generic over the search direction
//!   and over where the labels live;
//! - `one_thread`: the unidirectional search (the default, deterministic);
//! - `two_threads`: forward and backward at once on large rasters.
//!
//! Layout (one cache-friendly pass builds it):
//! - the raster gets a border of `pad` blocked cells (2 for the 24 moves of the
//!   5×5 ring, 1 for 8 moves), so a move is a fixed index offset and needs no
//!   bounds test;
//! - per padded cell one [`Node`]: the cost-to-come `g` (sign bit set = closed,
//!   as in [`crate::search::Frontier`]), the cell's step factor `w`
//!   (`cost_per_m + risk_weight·P` for `optimal`, half the cost for the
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
//! every test. Moves are relaxed and pushed in the order of the move list,
//! and steps and priorities use the same floating-point expressions as the
//! generic search, so on inputs without exact priority ties the path, its
//! cost (to the bit) and the counters are those of the generic search
//! (`tests/planners.rs` checks it).

pub(super) mod bounded;
pub(super) mod flood;
mod graph;
mod one_thread;
mod packed_steps;
mod relax;
mod step_table;
mod two_threads;

pub(super) use graph::{Graph, TwoBounds};
pub(super) use step_table::StepTable;

pub(super) use two_threads::STOP_TEST_EVERY;

use super::moves::crossed_cells;
use super::types::Searched;
use crate::cost::MoveCells;
use crate::error::{OffroadError, Result};
use crate::grid::{Cell, CellSize, GridShape};
use crate::search::Limits;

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

/// The slot of the expanding cell itself in a [`Link`] (the other slots
/// are move indices: the end cells of the move set around it).
pub(super) const SELF: u8 = u8::MAX;

/// The cells a move drives through, as slots around the expanding cell
/// (move indices, or [`SELF`]): `cells[0]` the cell it starts from, `cells[1
/// ..= m]` the cells its segment crosses with a positive length, in driving
/// order, `cells[m]` the cell it ends in; `charged[i]` the metres charged on
/// `cells[i]` (D4: its own length, and on the end cell also the start cell's
/// share; `charged[0]` is 0). For a forward move `cells[0]` is [`SELF`]; for
/// a move of the backward search (which the vehicle drives toward the
/// expanding cell) `cells[m]` is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Link {
    /// Slots of `c_0 … c_m` (unused entries [`SELF`]).
    pub cells: [u8; MAX_LINKS + 1],
    /// Metres charged on each.
    pub charged: [f64; MAX_LINKS + 1],
    /// `m`: the number of cells after the start (1 for a one-cell move).
    pub m: u8,
    /// The move's length, metres.
    pub dist: f64,
    /// The forward move's index in its table (the reversed table keeps the
    /// index), for per-cell masks of the moves a cell refuses.
    pub k: u8,
    /// The forward move's unit heading (local frame, x east, y north).
    pub u: (f64, f64),
}

/// The most cells after the start a move of the 5×5 ring crosses (3, for
/// the knight moves).
pub(super) const MAX_LINKS: usize = 3;

/// The step cost of a move along its [`Link`], reading the step factor and
/// the extra data of each of its cells through `at(slot)`.
pub(super) trait StepModel {
    /// Extra per-cell data of the model (`()` when the factors suffice).
    type X: Copy;
    /// Cost of the move; `inf` when its end cell is blocked (`w = inf`).
    fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, Self::X)) -> f64;
    /// A lower bound of every step's cost when every passable cell's factor
    /// is at least `least_factor` and every move at least `shortest_m` long
    /// (the floods' bucket width, `flood`). The default: the D4 models charge
    /// each metre of a move at one of its cells' factors (the charged
    /// lengths sum to the move's length) and only add to it (climb, roll).
    fn least_step(&self, least_factor: f64, shortest_m: f64) -> f64 {
        least_factor * shortest_m
    }
    /// About the largest step's cost when no factor exceeds
    /// `largest_factor` and no move is longer than `longest_m` (a queue
    /// window hint: climbs add to it, unbounded, and wait in the queue's side list).
    fn step_span(&self, largest_factor: f64, longest_m: f64) -> f64 {
        largest_factor * longest_m
    }
}

/// A borrowed model is the model (a kept graph lends its own to a search).
impl<M: StepModel> StepModel for &M {
    type X = M::X;
    #[inline]
    fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, Self::X)) -> f64 {
        (**self).step(link, at)
    }
    fn least_step(&self, least_factor: f64, shortest_m: f64) -> f64 {
        (**self).least_step(least_factor, shortest_m)
    }
    fn step_span(&self, largest_factor: f64, longest_m: f64) -> f64 {
        (**self).step_span(largest_factor, longest_m)
    }
}

/// A move set of `N` moves compiled for a padded raster (fixed-size arrays,
/// so the per-move loops unroll).
#[derive(Debug, Clone)]
pub(super) struct MoveTable<const N: usize> {
    /// `(dr, dc)` of each move, in relaxation order.
    pub steps: [(isize, isize); N],
    /// Padded index offset of each move.
    pub offset: [isize; N],
    /// Length of each move, metres.
    pub dist: [f64; N],
    /// Bits of the move end cells that must be passable for each move.
    pub need: [u32; N],
    /// The cells each move drives through, with their charged metres (D4).
    pub link: [Link; N],
}

impl<const N: usize> MoveTable<N> {
    /// Compiles `steps` (at most 32, each crossed cell itself a step) for a
    /// padded width and cells of `cell` metres (the lengths and the D4
    /// traversal of each move, [`MoveCells`]); `corner_cutting` drops the
    /// crossed-cell tests.
    pub fn new(steps: &[(isize, isize)], width: usize, cell: CellSize, corner_cutting: bool) -> Self {
        assert!(steps.len() == N && N <= 32, "N moves, at most 32 for the passability mask");
        let slot = |c: (isize, isize)| -> u8 {
            steps.iter().position(|&s| s == c).expect("every crossed cell is a move end cell") as u8
        };
        Self {
            steps: std::array::from_fn(|k| steps[k]),
            offset: std::array::from_fn(|k| steps[k].0 * width as isize + steps[k].1),
            dist: std::array::from_fn(|k| cell.step_m(steps[k].0, steps[k].1)),
            need: std::array::from_fn(|k| {
                let (dr, dc) = steps[k];
                let crossed = if corner_cutting { Vec::new() } else { crossed_cells(dr, dc) };
                crossed.into_iter().fold(1u32 << k, |m, c| m | (1u32 << slot(c)))
            }),
            link: std::array::from_fn(|k| {
                let (dr, dc) = steps[k];
                let mc = MoveCells::new(dr, dc, cell);
                let mut link = Link {
                    cells: [SELF; MAX_LINKS + 1],
                    charged: [0.0; MAX_LINKS + 1],
                    m: 1,
                    dist: mc.dist_m,
                    k: k as u8,
                    u: mc.heading,
                };
                let charged = mc.charged();
                assert!(charged.len() <= MAX_LINKS, "a move of the 5×5 ring");
                link.m = charged.len() as u8;
                for (i, (c, len)) in charged.into_iter().enumerate() {
                    (link.cells[i + 1], link.charged[i + 1]) = (slot(c), len);
                }
                link
            }),
        }
    }

    /// The largest row or column reach of a move: the padding it needs.
    pub fn reach(&self) -> usize {
        self.steps.iter().map(|&(dr, dc)| dr.unsigned_abs().max(dc.unsigned_abs())).max().unwrap_or(0)
    }

    /// The length of the longest move.
    pub fn max_dist(&self) -> f64 {
        self.dist.iter().copied().fold(0.0, f64::max)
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

    /// Padded index of the original row-major index `o`.
    #[inline]
    pub fn pad_index(&self, o: usize) -> usize {
        self.idx(self.shape.cell(o))
    }

    /// Original row-major index of a padded index inside the raster.
    #[inline]
    pub fn unpad_index(&self, p: usize) -> usize {
        self.shape.idx(self.cell(p))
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

/// What both searches solve: the padded raster with its moves and step
/// model, the endpoints, a consistent heuristic, the queue window and the
/// options that choose and bound the search.
pub(super) struct Problem<const N: usize, M, H, S> {
    /// The padded layout (its border covers every move).
    pub grid: Padded,
    /// The move set, compiled for `grid`.
    pub moves: MoveTable<N>,
    /// The step cost of a move.
    pub model: M,
    /// First cell of the path.
    pub start: Cell,
    /// Last cell of the path.
    pub goal: Cell,
    /// `heuristic(a, b)`: a consistent lower bound of the cost between the
    /// cells `a` and `b` in either direction (a metric times the least
    /// per-metre cost); the forward search uses `heuristic(cell, goal)`, the
    /// backward one `heuristic(cell, start)`.
    pub heuristic: H,
    /// The bucket queue's window from the largest finite factor of the
    /// nodes: about the largest step cost plus the change of `h` along it.
    pub span: S,
    /// Expansion and time limits (any limit selects the one-thread search).
    pub limits: Limits,
    /// Keep the mask of closed cells.
    pub record_closed: bool,
    /// Search a large raster from both ends on two threads ([`worth_it`]).
    pub parallel: bool,
    /// Pops of the two-thread search between two tests of its stopping rule
    /// ([`STOP_TEST_EVERY`]; the unit tests use 1 so that the rule decides
    /// on tiny rasters).
    pub stop_test_every: u32,
}

impl<const N: usize, M, H: Fn(Cell, Cell) -> f64, S> Problem<N, M, H, S> {
    /// The forward priority of a cell reached with cost `g`: `g + h(cell, goal)`.
    #[inline]
    fn forward_key(&self, g: f64, cell: Cell) -> f64 {
        g + (self.heuristic)(cell, self.goal)
    }
}

/// Rasters from this many cells may search on two threads (below, the
/// thread start and the `g` pairs cost more than they save; the small
/// rasters of the tests keep the unidirectional engine's exact counters).
const MIN_CELLS_FOR_TWO_THREADS: usize = 1 << 18;

/// True when the two-thread search should run: asked for
/// (`PlanOptions::parallel`: the cost is exact either way, but the
/// closed-cell counts and, on exact ties, the path depend on the threads'
/// timing, so the deterministic one-thread search is the default), a large
/// raster, no limits (the limits count the closed cells of one search,
/// checked in its loop) and at least two hardware threads.
fn worth_it(shape: GridShape, limits: &Limits, parallel: bool) -> bool {
    parallel
        && shape.len() >= MIN_CELLS_FOR_TWO_THREADS
        && limits.max_expansions.is_none()
        && limits.max_time_ms.is_none()
        && std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2)
}

/// The exact search of `optimal` and [`super::plan_on_costmap`], or with
/// `eps` the bounded one of `bounded`: the two-thread search (its exact or
/// bounded stopping rule) when [`worth_it`], else the unidirectional one with
/// priority `g + h(cell, goal)` (`one_thread`, or `bounded` with `eps`: on the
/// same heuristic it pops a prefix of the exact search's pops). `build` makes
/// the padded nodes and their largest finite factor (on a thread of its own
/// while the two-thread search prepares its labels). Returns the search and
/// its proven lower bound on the optimum (the cost itself when exact).
///
/// # Errors
/// [`OffroadError::Timeout`] when a limit is hit first.
pub(super) fn search<const N: usize, M, H, S>(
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
    assert!(problem.moves.reach() <= problem.grid.pad, "the border must cover every move");
    if worth_it(problem.grid.shape, &problem.limits, problem.parallel) {
        return two_threads::astar(problem, build, eps);
    }
    let goal = problem.goal;
    if let Some(eps) = eps {
        return bounded::search(problem, build(), eps, |c| (problem.heuristic)(c, goal));
    }
    let (nodes, max_w) = build();
    let searched = one_thread::astar(problem, nodes, max_w)?;
    let cost = searched.cost;
    Ok((searched, cost))
}

/// True when an exact or bounded search with these options runs on two
/// threads (the caller then gives it a symmetric heuristic).
pub(super) fn on_two_threads(shape: GridShape, limits: &Limits, parallel: bool) -> bool {
    worth_it(shape, limits, parallel)
}

/// The padded cells from the root of a search to `end`, root first, walked
/// back from `end` by the parent moves (each undone by its offset).
fn walk_back<const N: usize>(parent: &[u8], moves: &MoveTable<N>, end: usize) -> Vec<usize> {
    let mut path = vec![end];
    let mut cur = end;
    while parent[cur] != ROOT {
        cur = cur.wrapping_add_signed(-moves.offset[parent[cur] as usize]);
        path.push(cur);
    }
    path.reverse();
    path
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;
    use crate::planners::moves::{EIGHT, RING16};

    const UNIT: CellSize = CellSize { dx: 1.0, dy: 1.0 };

    /// The passability masks, by hand: a diagonal needs its two orthogonals
    /// (D4), `(2, 1)` the cells `(1, 0)`, `(1, 1)`, `(2, 2)` five cells (D10).
    #[test]
    fn move_masks_of_the_corner_rule_and_the_ring() {
        let eight = MoveTable::<8>::new(&EIGHT, 10, UNIT, false);
        // N, NE, E, SE, S, SW, W, NW: a diagonal = itself + both neighbours in the list.
        let want = [0b1, 0b111, 0b100, 0b1_1100, 0b1_0000, 0b111_0000, 0b100_0000, 0b1100_0001];
        assert_eq!(eight.need, want);
        assert_eq!(eight.offset, [-10, -9, 1, 11, 10, 9, -1, -11]);
        let cut = MoveTable::<8>::new(&EIGHT, 10, UNIT, true);
        assert_eq!(cut.need, std::array::from_fn(|k| 1 << k));
        let mut all = EIGHT.to_vec();
        all.extend_from_slice(&RING16);
        let ring = MoveTable::<24>::new(&all, 10, UNIT, false);
        let bit = |cell| 1u32 << all.iter().position(|&m| m == cell).unwrap();
        // (2, 1) = move 15: crosses (1, 0) and (1, 1).
        assert_eq!(ring.need[15], bit((2, 1)) | bit((1, 0)) | bit((1, 1)));
        // (2, 2) = move 14: crosses (0, 1), (1, 0), (1, 1), (1, 2), (2, 1).
        let five = [(0, 1), (1, 0), (1, 1), (1, 2), (2, 1)].into_iter().fold(bit((2, 2)), |m, c| m | bit(c));
        assert_eq!(ring.need[14], five);
        assert_eq!((ring.reach(), eight.reach()), (2, 1));
        assert!((ring.dist[14] - 8f64.sqrt()).abs() < 1e-15);
        assert_eq!(ring.max_dist(), 8f64.sqrt());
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
            assert_eq!(grid.unpad_index(grid.pad_index(i)), i);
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

    /// The walk back undoes each parent move: root, then east, then south-east.
    #[test]
    fn walk_back_by_parent_moves() {
        let moves = MoveTable::<8>::new(&EIGHT, 10, UNIT, false);
        let mut parent = vec![ROOT; 100];
        parent[23] = 2; // 22 → 23 east (+1)
        parent[34] = 3; // 23 → 34 south-east (+11)
        assert_eq!(walk_back(&parent, &moves, 34), vec![22, 23, 34]);
        assert_eq!(walk_back(&parent, &moves, 22), vec![22]);
    }

    /// The two-thread search is chosen only when asked for, on a large raster,
    /// without limits.
    #[test]
    fn two_threads_only_when_worth_it() {
        let big = GridShape::new(512, 512);
        let none = Limits::default();
        let two = std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2);
        assert_eq!(worth_it(big, &none, true), two);
        assert!(!worth_it(big, &none, false));
        assert!(!worth_it(GridShape::new(511, 512), &none, true));
        assert!(!worth_it(big, &Limits { max_expansions: Some(9), max_time_ms: None }, true));
        assert!(!worth_it(big, &Limits { max_expansions: None, max_time_ms: Some(9.0) }, true));
    }
}

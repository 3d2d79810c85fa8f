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
use super::one_thread::InNodes;
use super::relax::Wavefront;
use super::two_threads::reversed;
use super::{walk_back, MoveTable, Node, Padded, StepModel};
use crate::error::Result;
use crate::grid::Cell;
use crate::planners::types::Searched;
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
}

impl<const N: usize, M: StepModel> Graph<N, M> {
    /// The graph of `nodes` (built by [`Padded::nodes`] for `grid`) over `moves`.
    pub fn new(grid: Padded, moves: MoveTable<N>, model: M, (nodes, max_w): (Vec<Node<M::X>>, f64)) -> Self {
        assert!(moves.reach() <= grid.pad, "the border must cover every move");
        let back = reversed(&moves);
        Self { grid, moves, back, model, nodes, max_w }
    }

    /// The queue window of a search whose priorities change by at most `1 +
    /// slack` times a step along a move (a hint, see the bucket queue).
    fn span(&self, slack: f64) -> f64 {
        self.moves.max_dist() * self.max_w * (1.0 + slack)
    }

    /// Blocks the original cell `o` (`w = inf`): every move into or across
    /// it is refused from now on, so no distance gets shorter.
    pub fn block(&mut self, o: usize) {
        let p = self.grid.pad_index(o);
        self.nodes[p].w = f64::INFINITY;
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
        flood::run(self.grid, (moves, &self.model), nodes, self.span(0.0), roots, stop)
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
    /// admissible, 0 at the goal), the labels of its own; the limits as the
    /// one-thread search. With `eps`, the bounded search of `bounded` (stops
    /// once the goal's label is within `1 + eps` of the least open `f`) and
    /// its proven lower bound.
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
        let grid = self.grid;
        let (s, t) = (grid.idx(start), grid.idx(goal));
        let key = |g: f64, c: Cell| g + h(grid.idx(c));
        let labels = InNodes { nodes: self.nodes.clone() };
        let mut front = Wavefront::new(grid, (&self.moves, &self.model), labels, key, self.span(1.0), s);
        let (found, bound) = if let Some(eps) = eps {
            let stop = bounded::run(&mut front, t, eps, limits)?;
            (stop.found, Some(stop.lower_bound))
        } else {
            let limiter = Limiter::new(limits);
            let mut next_check = 0;
            let found = loop {
                let closed = front.counters.closed;
                if closed >= next_check {
                    limiter.check(closed)?;
                    next_check = limiter.next_check(closed);
                }
                let Some((i, gi)) = front.pop() else { break false };
                front.close(i, gi);
                if i == t {
                    break true;
                }
                front.expand(i, gi);
            };
            (found, None)
        };
        let g = |p: usize| front.labels.nodes[p].g;
        let path = found.then(|| walk_back(&front.parent, &self.moves, t));
        let searched = Searched {
            path: path.map(|p| p.into_iter().map(|q| grid.unpad_index(q)).collect()),
            forward: front.counters,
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
}

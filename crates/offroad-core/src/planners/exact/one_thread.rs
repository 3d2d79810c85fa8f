//! The unidirectional exact search: one [`Wavefront`] from the start with
//! priority `g + h(cell, goal)`, labels kept in the padded nodes (a
//! neighbour's passability, step factor and `g` on one cache line), limits
//! checked where they can trigger. The default of `optimal` and
//! `plan_on_costmap`: its counters are the same on every run.

use super::relax::{Labels, Wavefront};
use super::{walk_back, Node, Problem, StepModel};
use crate::error::Result;
use crate::grid::Cell;
use crate::planners::types::Searched;
use crate::search::Limiter;

/// Labels inside the nodes.
pub(super) struct InNodes<X> {
    pub nodes: Vec<Node<X>>,
}

impl<X: Copy> Labels<X> for InNodes<X> {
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
        self.nodes[j].g = g;
    }
    #[inline]
    fn close(&mut self, j: usize, g: f64) {
        self.nodes[j].g = -g;
    }
}

/// A* from `problem.start` to `problem.goal` on `nodes` (largest finite
/// factor `max_w`, for the queue window). The priorities pushed exceed the
/// last popped by at most a step cost plus the change of `h` along it:
/// about `span(max_w)`.
///
/// # Errors
/// [`crate::OffroadError::Timeout`] when a limit is hit first.
pub(super) fn astar<const N: usize, M, H, S>(
    problem: &Problem<N, M, H, S>,
    nodes: Vec<Node<M::X>>,
    max_w: f64,
) -> Result<Searched>
where
    M: StepModel,
    H: Fn(Cell, Cell) -> f64,
    S: Fn(f64) -> f64,
{
    let grid = problem.grid;
    let (s, t) = (grid.idx(problem.start), grid.idx(problem.goal));
    let key = |g: f64, cell: Cell| problem.forward_key(g, cell);
    let labels = InNodes { nodes };
    let span = (problem.span)(max_w);
    let mut front = Wavefront::new(grid, (&problem.moves, &problem.model), labels, key, span, s);
    let limiter = Limiter::new(problem.limits);
    // The limits are checked where they can trigger (every 1024 closed cells
    // with a clock limit), with the same outcome as checking every cell.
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
    let nodes = &front.labels.nodes;
    let path = found.then(|| walk_back(&front.parent, &problem.moves, t));
    Ok(Searched {
        path: path.map(|p| p.into_iter().map(|q| grid.unpad_index(q)).collect()),
        forward: front.counters,
        backward: crate::search::Counters::default(),
        meeting: None,
        closed: Searched::mask(grid.shape, problem.record_closed, |o| {
            u8::from(nodes[grid.pad_index(o)].g.is_sign_negative())
        }),
        cost: if found { nodes[t].g.abs() } else { f64::INFINITY },
    })
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::super::{Link, MoveTable, Padded, STOP_TEST_EVERY};
    use super::*;
    use crate::grid::{CellSize, GridShape};
    use crate::planners::moves::EIGHT;
    use crate::search::Limits;

    const UNIT: CellSize = CellSize { dx: 1.0, dy: 1.0 };

    /// Pays the end cell's factor per unit of length.
    struct Dest;
    impl StepModel for Dest {
        type X = ();
        fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, ())) -> f64 {
            at(link.cells[usize::from(link.m)]).0 * link.dist
        }
    }

    /// Dijkstra (`h = 0`) over the 8 moves with unit cells.
    fn dijkstra(
        grid: Padded,
        start: Cell,
        goal: Cell,
        limits: Limits,
        record_closed: bool,
    ) -> Problem<8, Dest, impl Fn(Cell, Cell) -> f64, impl Fn(f64) -> f64> {
        Problem {
            grid,
            moves: MoveTable::new(&EIGHT, grid.width, UNIT, false),
            model: Dest,
            start,
            goal,
            heuristic: |_, _| 0.0,
            span: |_| 1.0,
            limits,
            record_closed,
            parallel: false,
            stop_test_every: STOP_TEST_EVERY,
        }
    }

    /// On a 1×4 corridor with one blocked cell the search reports no path;
    /// on a 2×2 square of unit factors it goes straight along the diagonal.
    #[test]
    fn tiny_searches() {
        let line = Padded::new(GridShape::new(1, 4), 1).unwrap();
        let (nodes, max_w) = line.nodes((), |i| (if i == 2 { f64::INFINITY } else { 1.0 }, ()));
        let out = astar(&dijkstra(line, (0, 0), (0, 3), Limits::default(), true), nodes, max_w).unwrap();
        assert_eq!((out.path, out.closed, out.forward.closed), (None, vec![1, 1, 0, 0], 2));
        let square = Padded::new(GridShape::new(2, 2), 1).unwrap();
        let (nodes, max_w) = square.nodes((), |_| (1.0, ()));
        let out = astar(&dijkstra(square, (0, 0), (1, 1), Limits::default(), false), nodes, max_w).unwrap();
        assert_eq!(out.path, Some(vec![0, 3]));
        assert_eq!(out.cost, 2f64.sqrt());
        // Start closes, then (0, 1) and (1, 0) at 1 pop before the goal at √2.
        assert_eq!((out.forward.closed, out.forward.pushes), (4, 4));
        assert!(out.closed.is_empty());
    }

    /// A limit is a timeout after exactly that many closed cells.
    #[test]
    fn limits_stop_the_search() {
        let grid = Padded::new(GridShape::new(5, 5), 1).unwrap();
        let (nodes, max_w) = grid.nodes((), |_| (1.0, ()));
        let limits = Limits { max_expansions: Some(3), max_time_ms: None };
        let e = astar(&dijkstra(grid, (0, 0), (4, 4), limits, true), nodes, max_w).unwrap_err();
        assert!(matches!(e, crate::OffroadError::Timeout { expansions: 3, .. }), "{e}");
    }
}

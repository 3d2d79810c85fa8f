//! Goal-free floods of the exact engine: Dijkstra from one or more roots
//! (cost 0 each) over a move table, run until the queue is empty, until
//! every target is settled, or until the next cell would cost more than a
//! budget. The one kernel of [`super::Graph::flood`] (the landmarks of the
//! router) and of the accumulated-cost surfaces of `planners::surface`.
//!
//! What a flood returns is taken out of the padded nodes *in place*: the
//! settled costs are packed into the first half of the node array and the
//! parent moves into the first cells of the parent array, so the peak
//! memory is the search's own (16 bytes of node and 1 of parent per padded
//! cell on a cost raster), not the search's plus the outputs'.

use prefetch_index::prefetch_index;

use super::one_thread::InNodes;
use super::relax::{Labels, Queue, Wavefront};
use super::{MoveTable, Node, Padded, StepModel, ROOT};
use crate::error::Result;
use crate::grid::Cell;
use crate::search::dial::DialQueue;
use crate::search::{Counters, Limiter, Limits};

/// When a flood stops, besides an empty queue.
#[derive(Debug, Clone, Default)]
pub(in crate::planners) struct Stop {
    /// Padded indices of cells that end the flood once all are settled
    /// (sorted, no duplicates; empty = none).
    pub targets: Vec<usize>,
    /// Settle no cell costing more (`None` = no budget).
    pub max_cost: Option<f64>,
    /// Expansion and time limits.
    pub limits: Limits,
    /// Known costs of cells that are not roots (padded index, cost): a cell
    /// starts with that label and is settled (and expanded) only when the
    /// flood finds it cheaper; the continuation of a flood from the cells
    /// whose costs changed.
    pub bounds: Vec<(usize, f64)>,
}

/// The settled part of a flood, per original row-major cell.
#[derive(Debug, Clone)]
pub(in crate::planners) struct Flooded {
    /// Least cost from the nearest root (to it, backward); `inf` where the
    /// flood settled nothing (unreachable, over the budget, or not reached
    /// before every target was settled).
    pub cost: Vec<f64>,
    /// Parent move index of each cell in the flood's own table ([`ROOT`]
    /// for the roots and the unsettled).
    pub parent: Vec<u8>,
    /// Closed cells, pushes, re-openings.
    pub counters: Counters,
}

/// Dijkstra over `moves` from every padded index of `roots` at its initial
/// cost (`(index, g0)`, `g0 ≥ 0`) on `nodes` (consumed), with a queue window
/// `span`, until `stop` says so. `least_step` is a lower bound of every
/// step's cost ([`StepModel::least_step`]): when positive the flood runs on
/// Dial's unsorted buckets of that width (exact, `search::dial`), else
/// (or when the window would need too many buckets) on the sorted bucket
/// queue.
///
/// # Errors
/// [`crate::OffroadError::Timeout`] when a limit is hit first.
pub(super) fn run<const N: usize, M: StepModel>(
    grid: Padded,
    (moves, model): (&MoveTable<N>, &M),
    nodes: Vec<Node<M::X>>,
    (span, least_step): (f64, f64),
    roots: &[(usize, f64)],
    stop: &Stop,
) -> Result<Flooded> {
    let key = |g: f64, _: Cell| g;
    let labels = InNodes { nodes };
    // A hair under the bound: the model's rounding never makes a step cheaper than a bucket.
    let width = least_step * (1.0 - 1e-9);
    let front = if let Some(dial) = DialQueue::new(width, span) {
        let front = Wavefront::with_queue(grid, (moves, model), labels, key, dial);
        let front = settle(front, roots, stop, |f| f.heap.floor())?;
        (front.counters, front.labels.nodes, front.parent)
    } else {
        let front = Wavefront::empty(grid, (moves, model), labels, key, span);
        let front = settle(front, roots, stop, |_| f64::INFINITY)?;
        (front.counters, front.labels.nodes, front.parent)
    };
    let (counters, nodes, parent) = front;
    let (cost, parent) = unpad(grid, nodes, parent);
    Ok(Flooded { cost, parent, counters })
}

/// The flood loop on either queue. `floor(front)` is a lower bound of every
/// key still queued: a popped cell over the budget ends the flood when the
/// floor is over it too (always, on the sorted queue: `inf`), else it is
/// left unsettled and the bucket goes on (Dial's buckets are not sorted).
fn settle<'p, const N: usize, M: StepModel, K, Q>(
    mut front: Wavefront<'p, N, M, InNodes<M::X>, K, Q>,
    roots: &[(usize, f64)],
    stop: &Stop,
    floor: impl Fn(&Wavefront<'p, N, M, InNodes<M::X>, K, Q>) -> f64,
) -> Result<Wavefront<'p, N, M, InNodes<M::X>, K, Q>>
where
    K: Fn(f64, Cell) -> f64,
    Q: Queue,
{
    for &(p, g) in &stop.bounds {
        front.labels.improve(p, g);
    }
    // The least initial cost first: it anchors the queue's window.
    let mut order: Vec<&(usize, f64)> = roots.iter().collect();
    order.sort_by(|a, b| a.1.total_cmp(&b.1));
    for &&(root, g) in &order {
        front.seed(root, g);
    }
    let limiter = Limiter::new(stop.limits);
    let mut next_check = 0;
    let budget = stop.max_cost.unwrap_or(f64::INFINITY);
    let mut unsettled = stop.targets.len();
    loop {
        let closed = front.counters.closed;
        if closed >= next_check {
            limiter.check(closed)?;
            next_check = limiter.next_check(closed);
        }
        let Some((i, gi)) = front.pop() else { break };
        if gi > budget {
            if floor(&front) > budget {
                break;
            }
            continue;
        }
        front.close(i, gi);
        if unsettled > 0 && stop.targets.binary_search(&i).is_ok() {
            unsettled -= 1;
            if unsettled == 0 {
                break;
            }
        }
        prefetch_next(&front);
        front.expand(i, gi);
    }
    Ok(front)
}

/// How many pops ahead (after the next) a flood prefetches a cell's nodes.
const PREFETCH_AHEAD: usize = 4;

/// Starts loading the nodes of a cell the queue pops soon (and of the rows
/// above and below it) while the current one expands: a flood is bound by
/// that cache miss. A prefetch instruction (`prefetch_index`), which
/// nothing waits for, five pops ahead: a 2000² cost surface 0.38–0.43 →
/// 0.37–0.38 s (median of 7) against a load of the next cell's nodes (which
/// gained about 10 % over nothing); 2 or 6 pops ahead within the noise of
/// 4. The A* searches showed no clear gain and do not use it.
#[inline]
fn prefetch_next<const N: usize, M: StepModel, K, Q: Queue>(front: &Wavefront<'_, N, M, InNodes<M::X>, K, Q>)
where
    K: Fn(f64, Cell) -> f64,
{
    if let Some(next) = front.heap.peek_ahead(PREFETCH_AHEAD) {
        let (n, w) = (next as usize, front.grid.width);
        let nodes = &front.labels.nodes;
        for j in [n - w, n, n + w] {
            prefetch_index(nodes, j);
        }
    }
}

/// The settled costs (`|g|` of the closed nodes, `inf` of the others) and
/// the parents of the original cells, in row-major order, packed in place.
/// Cell `o` lives at padded index `p(o) > o` (the border comes first), so
/// writing entry `o` only overwrites what an earlier cell already read:
/// the costs into the two `f64` of node `o / 2`, the parents into byte `o`.
fn unpad<X: Copy>(grid: Padded, mut nodes: Vec<Node<X>>, mut parent: Vec<u8>) -> (Vec<f64>, Vec<u8>) {
    let n = grid.shape.len();
    let cols = grid.shape.cols;
    // Row by row: the padded index of cell `o` without a division per cell.
    for r in 0..grid.shape.rows {
        let row = grid.idx((r, 0));
        for c in 0..cols {
            let (o, p) = (r * cols + c, row + c);
            let g = nodes[p].g;
            let settled = if g.is_sign_negative() { -g } else { f64::INFINITY };
            let node = &mut nodes[o / 2];
            if o % 2 == 0 {
                node.g = settled;
            } else {
                node.w = settled;
            }
            parent[o] = if settled.is_finite() { parent[p] } else { ROOT };
        }
    }
    nodes.truncate(n.div_ceil(2));
    nodes.shrink_to_fit();
    parent.truncate(n);
    parent.shrink_to_fit();
    let mut cost = Vec::with_capacity(n);
    for node in &nodes {
        cost.push(node.g);
        cost.push(node.w);
    }
    drop(nodes);
    cost.truncate(n);
    (cost, parent)
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::super::{Link, MoveTable};
    use super::*;
    use crate::grid::{CellSize, GridShape};
    use crate::planners::moves::EIGHT;

    /// Pays the end cell's factor per metre.
    struct EndCell;
    impl StepModel for EndCell {
        type X = ();
        fn step(&self, link: &Link, at: impl Fn(u8) -> (f64, ())) -> f64 {
            at(link.cells[usize::from(link.m)]).0 * link.dist
        }
    }

    fn row(n: usize) -> (Padded, MoveTable<8>, Vec<Node<()>>) {
        let grid = Padded::new(GridShape::new(1, n), 1).unwrap();
        let moves = MoveTable::<8>::new(&EIGHT, grid.width, CellSize::square(1.0).unwrap(), false);
        let (nodes, _) = grid.nodes((), |_| (1.0, ()));
        (grid, moves, nodes)
    }

    /// Two roots on a 1×7 row: each cell's cost is its distance to the
    /// nearer root; the parents point away from the roots.
    #[test]
    fn two_roots_share_a_row() {
        // Both queues: sorted (no step bound), and Dial's buckets (every step ≥ 1).
        for least in [0.0, 1.0] {
            let (grid, moves, nodes) = row(7);
            let roots = [(grid.idx((0, 1)), 0.0), (grid.idx((0, 5)), 0.0)];
            let out = run(grid, (&moves, &EndCell), nodes, (2.0, least), &roots, &Stop::default()).unwrap();
            assert_eq!(out.cost, vec![1.0, 0.0, 1.0, 2.0, 1.0, 0.0, 1.0]);
            // East is move 2, west move 6: (0, 3) is reached first from the west root (LIFO ties aside, 2 either way).
            assert_eq!(out.parent[0], 6);
            assert_eq!(out.parent[2], 2);
            assert_eq!((out.parent[1], out.parent[5]), (ROOT, ROOT));
            assert_eq!(out.counters.closed, 7);
        }
    }

    /// A budget leaves the far cells unsettled; a target stops the flood
    /// once it is settled.
    #[test]
    fn budget_and_targets() {
        // Both queues: sorted (no step bound), and Dial's buckets (every step ≥ 1).
        for least in [0.0, 1.0] {
            let (grid, moves, nodes) = row(6);
            let stop = Stop { max_cost: Some(2.5), ..Stop::default() };
            let out = run(grid, (&moves, &EndCell), nodes, (2.0, least), &[(grid.idx((0, 0)), 0.0)], &stop)
                .unwrap();
            let inf = f64::INFINITY;
            assert_eq!(out.cost, vec![0.0, 1.0, 2.0, inf, inf, inf]);
            assert_eq!(out.parent[3], ROOT);
            let (grid, moves, nodes) = row(6);
            let stop = Stop { targets: vec![grid.idx((0, 3))], ..Stop::default() };
            let out = run(grid, (&moves, &EndCell), nodes, (2.0, least), &[(grid.idx((0, 0)), 0.0)], &stop)
                .unwrap();
            assert_eq!(out.cost, vec![0.0, 1.0, 2.0, 3.0, inf, inf]);
            assert_eq!(out.counters.closed, 4);
        }
    }

    /// The in-place packing keeps every cell's value, odd and even counts,
    /// several rows, wide borders.
    #[test]
    fn unpad_packs_in_place() {
        for (rows, cols, pad) in [(1, 1, 1), (2, 3, 1), (3, 5, 2), (4, 4, 2)] {
            let shape = GridShape::new(rows, cols);
            let grid = Padded::new(shape, pad).unwrap();
            let (mut nodes, _) = grid.nodes((), |_| (1.0, ()));
            let mut parent = vec![ROOT; grid.len()];
            for o in 0..shape.len() {
                let p = grid.pad_index(o);
                // Every third cell unsettled; the others closed with cost o.
                if o % 3 != 2 {
                    nodes[p].g = -(o as f64);
                    parent[p] = (o % 8) as u8;
                }
            }
            let (cost, par) = unpad(grid, nodes, parent);
            assert_eq!(cost.len(), shape.len());
            for o in 0..shape.len() {
                if o % 3 == 2 {
                    assert_eq!((cost[o], par[o]), (f64::INFINITY, ROOT));
                } else {
                    assert_eq!((cost[o], par[o]), (o as f64, (o % 8) as u8));
                }
            }
        }
    }

    /// Known costs bound the flood: a cell whose label is already as cheap is
    /// neither improved nor expanded again.
    #[test]
    fn bounds_prune_and_stay() {
        // Both queues: sorted (no step bound), and Dial's buckets (every step ≥ 1).
        for least in [0.0, 1.0] {
            let (grid, moves, nodes) = row(6);
            // (0, 3) is known at cost 1 (cheaper than the 3 from the root at (0, 0)).
            let stop = Stop { bounds: vec![(grid.idx((0, 3)), 1.0)], ..Stop::default() };
            let out = run(grid, (&moves, &EndCell), nodes, (2.0, least), &[(grid.idx((0, 0)), 0.0)], &stop)
                .unwrap();
            let inf = f64::INFINITY;
            // The root reaches (0, 1) and (0, 2); (0, 3) keeps its bound, unsettled, so the
            // flood stops there and (0, 4), (0, 5) stay unreached.
            assert_eq!(out.cost, vec![0.0, 1.0, 2.0, inf, inf, inf]);
            assert_eq!(out.counters.closed, 3);
        }
    }

    /// No roots: nothing settles.
    #[test]
    fn no_roots() {
        // Both queues: sorted (no step bound), and Dial's buckets (every step ≥ 1).
        for least in [0.0, 1.0] {
            let (grid, moves, nodes) = row(3);
            let out = run(grid, (&moves, &EndCell), nodes, (2.0, least), &[], &Stop::default()).unwrap();
            assert!(out.cost.iter().all(|c| c.is_infinite()));
        }
    }
}

//! The bounded-suboptimal search of `planner="bounded"`: A* on the exact
//! engine (the padded layout, the one relaxation kernel of `relax`, the
//! exact bucket queue) with priority `f = g + h` for an *admissible*
//! heuristic `h` (a parameter: the key of the [`Wavefront`]; consistent or
//! not, the kernel re-opens a closed cell whose `g` improves), and the
//! stopping rule of an anytime search: the goal's label `U` (the cost of a
//! real path, once a move has reached it) is the incumbent, and the search
//! stops at the first pop whose key `f_min` satisfies `U ≤ (1 + ε)·f_min`
//! (at the latest when it pops the goal itself, `f_min = U`). It returns
//! `J = U` and the lower bound `f_min`.
//!
//! **Why `f_min ≤ J*`** (with re-opening, `h` admissible). Let `π = (s = v_0,
//! …, v_k = t)` be an optimal path and `v_i` its first cell that is not
//! closed with `g = g*(v_i)` (there is one while `t` is not closed with
//! `g*`; `v_0 = s` is labelled 0 = `g*` first). `v_{i−1}` was closed, hence
//! expanded, with `g*(v_{i−1})`, so the move to `v_i` set `g(v_i) ≤ g*(v_i)`,
//! i.e. `= g*`; not closed with it, `v_i` is open (a later improvement would
//! beat `g*`). The queue pops the least `f` over the open cells (lazy
//! deletion skips closed entries; a stale entry of an open cell has a larger
//! key than its live one), so `f_min ≤ g*(v_i) + h(v_i) ≤ g*(v_i) + d(v_i,
//! t) = J*`. Hence `J = U ≤ (1 + ε)·f_min ≤ (1 + ε)·J*`, the proven gap `J /
//! f_min − 1 ≤ ε`, and ε = 0 is exact (it stops only when `U ≤ f_min ≤ J*`).
//!
//! **The path** is walked back from the goal by the parent moves. Each
//! cell's `g` was set as its parent's `g` of that moment plus the move's
//! cost, and a `g` only decreases, so along the walked path the cost to every
//! cell is at most its label: the path costs at most `U` (equal when no cell
//! of it improved after the goal's label was set).
//!
//! With `ε > 0` it pops a prefix of the pops of `optimal` with the same key
//! (the same queue, ties included): never more work, less when an incumbent
//! is found before the last `f` levels below `J*`. How much less depends on
//! how tight `h` is: the cells with `f < J*/(1 + ε)` must be closed by any
//! search that proves the bound with this `h`.

use super::one_thread::InNodes;
use super::relax::{Labels, Wavefront};
use super::{walk_back, Node, Problem, StepModel};
use crate::error::Result;
use crate::grid::Cell;
use crate::planners::types::Searched;
use crate::search::{Counters, Limiter, Limits};

/// Relative margin of the stopping rule (rounding of the keys and of the
/// re-summed costs): it stops a little later, never earlier.
const MARGIN: f64 = 1e-12;

/// How a bounded search ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Stop {
    /// The goal has a label (a path was found).
    pub found: bool,
    /// The least `g + h` over the open cells when it stopped: a lower bound
    /// on the optimum (`inf` when the queue ran dry without a path).
    pub lower_bound: f64,
}

/// Runs `front` (a search from the start, its key `g + h(cell)` with `h`
/// admissible toward the padded goal `t`) until the goal's label `U`
/// satisfies `U ≤ (1 + eps)·f_min` (see the module notes).
///
/// # Errors
/// [`crate::OffroadError::Timeout`] when a limit is hit first.
pub(super) fn run<const N: usize, M, L, K>(
    front: &mut Wavefront<'_, N, M, L, K>,
    t: usize,
    eps: f64,
    limits: Limits,
) -> Result<Stop>
where
    M: StepModel,
    L: Labels<M::X>,
    K: Fn(f64, Cell) -> f64,
{
    let limiter = Limiter::new(limits);
    let factor = (1.0 + eps) * (1.0 - MARGIN);
    let mut next_check = 0;
    loop {
        let closed = front.counters.closed;
        if closed >= next_check {
            limiter.check(closed)?;
            next_check = limiter.next_check(closed);
        }
        let Some((i, gi)) = front.pop() else {
            return Ok(Stop { found: false, lower_bound: f64::INFINITY });
        };
        // The key is recomputed only once the goal has a label (the last
        // few levels of `f`): before, the pops cost what the exact search's do.
        let incumbent = front.labels.g(t).abs();
        if incumbent < f64::INFINITY {
            let f_min = (front.key)(gi, front.grid.cell(i));
            if i == t || incumbent <= factor * f_min {
                if i == t {
                    front.close(i, gi);
                }
                return Ok(Stop { found: true, lower_bound: f_min.min(incumbent) });
            }
        }
        front.close(i, gi);
        front.expand(i, gi);
    }
}

/// `bounded` on a [`Problem`] (one thread, labels in the nodes, priority
/// `g + h(cell)`, `h` admissible toward the goal): the search and its lower
/// bound.
///
/// # Errors
/// [`crate::OffroadError::Timeout`] when a limit is hit first.
pub(in crate::planners) fn search<const N: usize, M, H, S>(
    problem: &Problem<N, M, H, S>,
    (nodes, max_w): (Vec<Node<M::X>>, f64),
    eps: f64,
    h: impl Fn(Cell) -> f64,
) -> Result<(Searched, f64)>
where
    M: StepModel,
    H: Fn(Cell, Cell) -> f64,
    S: Fn(f64) -> f64,
{
    assert!(problem.moves.reach() <= problem.grid.pad, "the border must cover every move");
    let grid = problem.grid;
    let (s, t) = (grid.idx(problem.start), grid.idx(problem.goal));
    let key = |g: f64, cell: Cell| g + h(cell);
    let labels = InNodes { nodes };
    let span = (problem.span)(max_w);
    let mut front = Wavefront::new(grid, (&problem.moves, &problem.model), labels, key, span, s);
    let stop = run(&mut front, t, eps, problem.limits)?;
    let nodes = &front.labels.nodes;
    let path = stop.found.then(|| walk_back(&front.parent, &problem.moves, t));
    let searched = Searched {
        path: path.map(|p| p.into_iter().map(|q| grid.unpad_index(q)).collect()),
        forward: front.counters,
        backward: Counters::default(),
        meeting: None,
        closed: Searched::mask(grid.shape, problem.record_closed, |o| {
            u8::from(nodes[grid.pad_index(o)].g.is_sign_negative())
        }),
        cost: if stop.found { nodes[t].g.abs() } else { f64::INFINITY },
    };
    Ok((searched, stop.lower_bound))
}

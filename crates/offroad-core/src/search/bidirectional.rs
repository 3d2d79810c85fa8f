//! The bidirectional alternating search of D9 (Sec. 4.1, Algorithm 1), generic
//! over nodes like [`super::best_first`].
//!
//! Two [`Frontier`]s alternate, one expansion each, forward first. Each search
//! is guided by a *target*: the forward search's target is the node the
//! backward search selected last (`N_B`, the goal before its first selection),
//! and vice versa. The target is handed to the successors and priority
//! callbacks at push/improve time; open lists are not re-sorted when it moves
//! (Algorithm 1). The searches meet when one selects a node the other has
//! already closed.

use super::{Frontier, Limiter, Limits};
use crate::error::Result;

/// What [`bidirectional`] returns.
#[derive(Debug, Clone)]
pub struct BiOutcome {
    /// The forward search (rooted at the start).
    pub forward: Frontier,
    /// The backward search (rooted at the goal).
    pub backward: Frontier,
    /// The node where the searches met; `None` when an open list ran empty.
    pub meeting: Option<usize>,
}

impl BiOutcome {
    /// The path through the meeting node: the forward chain from the start to
    /// it, then the backward chain from it to the goal.
    pub fn path(&self) -> Option<Vec<usize>> {
        let m = self.meeting?;
        let mut path = self.forward.path_to(m);
        let mut cur = m;
        while let Some(p) = self.backward.parent(cur) {
            path.push(p);
            cur = p;
        }
        Some(path)
    }
}

/// One direction of [`bidirectional`]: its successors and its priority, each
/// told the direction's current target.
#[derive(Debug, Clone, Copy)]
pub struct Side<S, P> {
    /// `successors(node, target, buf)` fills `buf` with `(next, step cost)`.
    pub successors: S,
    /// `priority(node, g, parent, target)`: the open-list priority of `node`
    /// reached from `parent` with cost `g`.
    pub priority: P,
}

/// Alternating bidirectional best-first search (D9) between `start` and
/// `goal` (`start != goal`). The `forward` side's successors are the nodes
/// the vehicle may drive to from a node; the `backward` side's successors of
/// a node are the nodes `p` the vehicle may drive `p → node` from, each with
/// the cost of that directed move. Closed nodes are never re-opened when
/// `reopen` is false (Algorithm 1: "M ∉ Closed").
///
/// # Errors
/// [`crate::OffroadError::Timeout`] when a limit (over both searches
/// together) is hit first; [`crate::OffroadError::TooLarge`] for huge `n`.
pub fn bidirectional<SF, SB, PF, PB>(
    n: usize,
    (start, goal): (usize, usize),
    reopen: bool,
    limits: &Limits,
    forward_side: Side<SF, PF>,
    backward_side: Side<SB, PB>,
) -> Result<BiOutcome>
where
    SF: FnMut(usize, usize, &mut Vec<(usize, f64)>),
    SB: FnMut(usize, usize, &mut Vec<(usize, f64)>),
    PF: FnMut(usize, f64, usize, usize) -> f64,
    PB: FnMut(usize, f64, usize, usize) -> f64,
{
    let Side { successors: mut succ_f, priority: mut prio_f } = forward_side;
    let Side { successors: mut succ_b, priority: mut prio_b } = backward_side;
    let limiter = Limiter::new(*limits);
    let mut forward = Frontier::new(n, reopen)?;
    let mut backward = Frontier::new(n, reopen)?;
    forward.seed(start, 0.0);
    backward.seed(goal, 0.0);
    // The node the backward search selected last (the goal before its first
    // selection); the forward search always selects first, so its last
    // selection is the `x` of the current round.
    let mut n_b = goal;
    let meeting = loop {
        limiter.check(forward.counters.closed + backward.counters.closed)?;
        let Some(x) = forward.pop() else { break None };
        if backward.is_closed(x) {
            break Some(x);
        }
        let target = n_b;
        forward.expand(x, |m, buf| succ_f(m, target, buf), |m, g, p| prio_f(m, g, p, target));

        limiter.check(forward.counters.closed + backward.counters.closed)?;
        let Some(y) = backward.pop() else { break None };
        n_b = y;
        if forward.is_closed(y) {
            break Some(y);
        }
        let target = x;
        backward.expand(y, |m, buf| succ_b(m, target, buf), |m, g, p| prio_b(m, g, p, target));
    };
    Ok(BiOutcome { forward, backward, meeting })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line 0 - 1 - … - 6: the searches alternate and meet in the middle.
    #[test]
    fn meets_on_a_line() {
        let succ = |i: usize, _t: usize, buf: &mut Vec<(usize, f64)>| {
            if i > 0 {
                buf.push((i - 1, 1.0));
            }
            if i < 6 {
                buf.push((i + 1, 1.0));
            }
        };
        // Priority = distance to the target: each search walks toward the other.
        let prio = |m: usize, _g: f64, _p: usize, t: usize| m.abs_diff(t) as f64;
        let side = Side { successors: succ, priority: prio };
        let out = bidirectional(7, (0, 6), false, &Limits::default(), side, side).unwrap();
        // F closes 0, B closes 6, F 1, B 5, F 2, B 4, F 3, B selects 3 (closed by F).
        assert_eq!(out.meeting, Some(3));
        assert_eq!(out.forward.counters.closed, 4);
        assert_eq!(out.backward.counters.closed, 4);
        assert_eq!(out.path().unwrap(), vec![0, 1, 2, 3, 4, 5, 6]);
    }

    #[test]
    fn disconnected_has_no_meeting() {
        // Nodes 0-1 and 2-3 are separate components.
        let succ = |i: usize, _t: usize, buf: &mut Vec<(usize, f64)>| buf.push((i ^ 1, 1.0));
        let prio = |_m: usize, g: f64, _p: usize, _t: usize| g;
        let side = Side { successors: succ, priority: prio };
        let out = bidirectional(4, (0, 3), false, &Limits::default(), side, side).unwrap();
        assert_eq!(out.meeting, None);
        assert!(out.path().is_none());
    }
}

//! Cost-aware key selection (issue #10 item 4): the key nodes of a grid path
//! chosen together, not one extension at a time, so that the key polyline is
//! as cheap as possible on the exact cost integral of [`crate::cost`] among
//! those whose corners the smoother can bend.
//!
//! Candidate key segments `i → j` join nodes of the grid path at most
//! [`WINDOW`] nodes apart; each passes D11 tests 1–2 (the supercover is
//! passable, the footprint clearance is kept; the grid path's own move
//! always passes) and test 3 (its total cost at most `cost_ratio_max` × that
//! of the sub-path `i..=j`). A key sequence from the first node to the last
//! is scored lexicographically by (corners that fail the kinematic turn test
//! of D11 test 4 and the optional `max_turn_deg`, total cost of its
//! segments): a dynamic programme over the states "at key `j`, arrived from
//! `i`" finds the best one exactly, in `O(n·WINDOW²)` transitions. So a
//! corner is cut, or a cluster of keys merged, only where the smoother needs
//! it, and then by the cheapest segments that make it blendable; elsewhere the
//! keys follow the grid path's cheap cells. Keys on a straight line are then
//! merged (the segment is the same).

use super::filter::Pass;
use crate::geom::Point;

/// Largest distance, in grid-path nodes, between two consecutive keys.
pub(crate) const WINDOW: usize = 48;

/// A DP score: (failed corners, total cost).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Score(u32, f64);

impl Score {
    fn better(self, other: Self) -> bool {
        self.0 < other.0 || (self.0 == other.0 && self.1 < other.1)
    }
}

/// The key nodes (indices into `pts`, first and last included) of the grid
/// path `pts` with prefix sums `pc`, `pl` ([`Pass::prefix`]); `turn_ok(a, b,
/// c)` is test 4 at `b` for the key polyline `a → b → c` (the G2 reading, or
/// the Bézier smoother's own kinematic verdict).
pub(crate) fn select_keys(
    pass: &Pass<'_, '_>,
    pts: &[Point],
    (pc, pl): (&[f64], &[f64]),
    turn_ok: &dyn Fn(Point, Point, Point) -> bool,
) -> Vec<usize> {
    let n = pts.len();
    if n <= 2 {
        return (0..n).collect();
    }
    // Candidate segments from each node, with their costs.
    let mut edges: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for (i, out) in edges.iter_mut().enumerate() {
        for j in i + 1..=(i + WINDOW).min(n - 1) {
            if let Some(c) = pass.segment_cost_if_ok(pts, i, j, pc, pl) {
                out.push((j, c));
            }
        }
    }
    // best[j][k]: the best score of a sequence ending with the k-th segment into j.
    let mut into: Vec<Vec<(usize, Score, usize)>> = vec![Vec::new(); n]; // (from i, score, back index)
    for &(j, c) in &edges[0] {
        into[j].push((0, Score(0, c), usize::MAX));
    }
    for j in 1..n - 1 {
        if into[j].is_empty() {
            continue;
        }
        let arrivals = into[j].clone();
        for &(l, c) in &edges[j] {
            let mut best: Option<(Score, usize)> = None;
            for (k, &(i, s, _)) in arrivals.iter().enumerate() {
                let fail = u32::from(!turn_ok(pts[i], pts[j], pts[l]));
                let cand = Score(s.0 + fail, s.1 + c);
                if best.is_none_or(|(b, _)| cand.better(b)) {
                    best = Some((cand, k));
                }
            }
            if let Some((s, k)) = best {
                into[l].push((j, s, k));
            }
        }
    }
    let Some((mut k, _)) =
        into[n - 1].iter().enumerate().fold(None::<(usize, Score)>, |acc, (k, &(_, s, _))| match acc {
            Some((_, b)) if !s.better(b) => acc,
            _ => Some((k, s)),
        })
    else {
        return (0..n).collect(); // unreachable: the grid path's own moves always pass
    };
    let mut keys = vec![n - 1];
    let mut j = n - 1;
    while j != 0 {
        let (i, _, back) = into[j][k];
        keys.push(i);
        j = i;
        k = back;
    }
    keys.reverse();
    merge_collinear(pts, keys)
}

/// Drops keys where the polyline goes straight on (the merged segment is the
/// union of the two).
fn merge_collinear(pts: &[Point], keys: Vec<usize>) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::with_capacity(keys.len());
    for k in keys {
        while out.len() >= 2 {
            let (a, b) = (pts[out[out.len() - 2]], pts[out[out.len() - 1]]);
            let q = pts[k];
            let (u, v) = ((b.0 - a.0, b.1 - a.1), (q.0 - b.0, q.1 - b.1));
            let cross = u.0 * v.1 - u.1 * v.0;
            let dot = u.0 * v.0 + u.1 * v.1;
            if dot > 0.0 && cross.abs() <= 1e-9 * (u.0.hypot(u.1) * v.0.hypot(v.1)) {
                out.pop();
            } else {
                break;
            }
        }
        out.push(k);
    }
    out
}

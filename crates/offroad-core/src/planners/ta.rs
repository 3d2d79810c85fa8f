//! The paper's terrain-adaptive planners: `ta-astar` and `ta-bvns`
//! (TA-BVNS-A*), one search with three switches (all off = `ta-astar`):
//!
//! - `bidirectional` (D9): forward and backward searches alternate, each
//!   guided by the node the other selected last, through
//!   [`crate::search::bidirectional`];
//! - `variable_neighbourhood` (D10): when all 8 neighbours are inside and
//!   passable, add the 3 (axis-parallel) or 5 (quadrant) ring moves toward the
//!   search's current target;
//! - `exponential_weighting` (D7): `h` is multiplied by `e^{h·G}`.
//!
//! `g` is the D4 cost of every crossed cell ([`crate::cost::move_cost`]); the priority is D7,
//! `f = α·g + β·[e^{h·G}]·h + γ·P(n)`, with the D8 heuristic
//! `h = Euclid(n, target) + w·r(parent → n)` ([`hazards_near_segment`]).
//! Closed nodes are never re-opened (Algorithm 1: "M ∉ Closed").

use super::moves::{compile, vn_extra, Move, EIGHT, RING16};
use super::types::{PlanOptions, Searched};
use crate::cost::driven_move_cost;
use crate::error::Result;
use crate::grid::Cell;
use crate::heading::Heading;
use crate::search::{best_first, bidirectional, SearchConfig, Side};
use crate::terrain::TerrainView;

/// D8: the number of impassable cells whose centre lies closer than
/// `safety_m` to the segment between the centres of `a` and `b`.
pub(super) fn hazards_near_segment(view: &TerrainView<'_>, a: Cell, b: Cell, safety_m: f64) -> u32 {
    if safety_m <= 0.0 {
        return 0;
    }
    let (dx, dy) = (view.cell.dx, view.cell.dy);
    let reach_r = (safety_m / dy).ceil() as usize;
    let reach_c = (safety_m / dx).ceil() as usize;
    let shape = view.shape;
    let r0 = a.0.min(b.0).saturating_sub(reach_r);
    let r1 = (a.0.max(b.0) + reach_r).min(shape.rows - 1);
    let c0 = a.1.min(b.1).saturating_sub(reach_c);
    let c1 = (a.1.max(b.1) + reach_c).min(shape.cols - 1);
    // Metric coordinates relative to a's centre: x east, y south.
    let (sx, sy) = ((b.1 as f64 - a.1 as f64) * dx, (b.0 as f64 - a.0 as f64) * dy);
    let len2 = sx * sx + sy * sy;
    let limit2 = safety_m * safety_m;
    let mut count = 0;
    for r in r0..=r1 {
        let row = r * shape.cols;
        for c in c0..=c1 {
            if !view.impassable[row + c] {
                continue;
            }
            let (px, py) = ((c as f64 - a.1 as f64) * dx, (r as f64 - a.0 as f64) * dy);
            let t = if len2 > 0.0 { ((px * sx + py * sy) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let (ex, ey) = (px - t * sx, py - t * sy);
            if ex * ex + ey * ey < limit2 {
                count += 1;
            }
        }
    }
    count
}

/// The switches of the terrain-adaptive search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Mechanisms {
    /// D9 alternating forward/backward search.
    pub bidirectional: bool,
    /// D10 11/13-neighbourhoods.
    pub variable_neighbourhood: bool,
    /// D7 `e^{h·G}` factor on `h`.
    pub exponential_weighting: bool,
}

impl Mechanisms {
    /// All three off: `ta-astar`.
    pub const NONE: Self =
        Self { bidirectional: false, variable_neighbourhood: false, exponential_weighting: false };
}

/// The compiled moves and priority parameters of one run.
struct Ta<'v, 'a> {
    view: &'v TerrainView<'a>,
    eight: Vec<Move>,
    /// The ring moves, for looking up the D10 extras by `(dr, dc)`.
    ring: Vec<Move>,
    vn: bool,
    exp: bool,
    alpha: f64,
    beta: f64,
    gamma: f64,
    w: f64,
    g_balance: f64,
    safety_m: f64,
}

impl Ta<'_, '_> {
    /// The allowed moves from `i` toward `target`: the 8 neighbours, plus the
    /// D10 extras when all 8 are inside and passable. Calls `visit(j, move)`.
    #[inline]
    fn moves_from(&self, i: usize, target: usize, mut visit: impl FnMut(usize, &Move)) {
        let shape = self.view.shape;
        let blocked = self.view.impassable;
        let (r, c) = (i / shape.cols, i % shape.cols);
        let mut all_open = true;
        for mv in &self.eight {
            match mv.apply(shape, r, c, blocked) {
                Some(j) => visit(j, mv),
                None => all_open = false,
            }
        }
        // `all_open` also fails when a diagonal is refused for a blocked
        // orthogonal, which is itself one of the 8: the same condition.
        if !(self.vn && all_open) {
            return;
        }
        let (tr, tc) = shape.cell(target);
        let extras = vn_extra(tr as isize - r as isize, tc as isize - c as isize);
        for &(dr, dc) in extras {
            if let Some(mv) = self.ring.iter().find(|m| m.dr == dr && m.dc == dc) {
                if let Some(j) = mv.apply(shape, r, c, blocked) {
                    visit(j, mv);
                }
            }
        }
    }

    /// D7 priority of `m` reached from `parent` with cost `g`, toward `target`.
    #[inline]
    fn priority(&self, m: usize, g: f64, parent: usize, target: usize) -> f64 {
        let shape = self.view.shape;
        let (mc, pc, tc) = (shape.cell(m), shape.cell(parent), shape.cell(target));
        let r = if parent == m { 0 } else { hazards_near_segment(self.view, pc, mc, self.safety_m) };
        let h = self.view.cell.dist_m(mc, tc) + self.w * f64::from(r);
        let weight = if self.exp { (h * self.g_balance).exp() } else { 1.0 };
        self.alpha * g + self.beta * weight * h + self.gamma * self.view.potential[m]
    }
}

/// Runs `ta-astar` / `ta-bvns` with the given mechanisms (and, with
/// `heading`, the vehicle's heading limits and roll penalty on every move).
pub(super) fn run<'a>(
    view: &TerrainView<'a>,
    heading: Option<&Heading<'a>>,
    (start, goal): (Cell, Cell),
    opts: &PlanOptions,
    mech: Mechanisms,
) -> Result<Searched> {
    let shape = view.shape;
    let map_m = (shape.rows as f64 * view.cell.dy).max(shape.cols as f64 * view.cell.dx);
    let ta = Ta {
        view,
        eight: compile(&EIGHT, shape, view.cell),
        ring: compile(&RING16, shape, view.cell),
        vn: mech.variable_neighbourhood,
        exp: mech.exponential_weighting,
        alpha: opts.alpha,
        beta: opts.beta,
        gamma: opts.gamma,
        w: opts.w,
        g_balance: opts.g_balance.unwrap_or(1.0 / map_m),
        safety_m: opts.safety_distance_m,
    };
    let (s, t) = (shape.idx(start), shape.idx(goal));
    let limits = opts.limits();
    if !mech.bidirectional {
        let out = best_first(
            shape.len(),
            s,
            |i, buf| {
                ta.moves_from(i, t, |j, mv| {
                    if let Some(c) = driven_move_cost(view, heading, i, &mv.links) {
                        buf.push((j, c));
                    }
                });
            },
            |m, g, p| ta.priority(m, g, p, t),
            |i| i == t,
            // D7/D8 priorities are not monotone: the binary heap, no re-opening.
            SearchConfig::default(),
            &limits,
        )?;
        return Ok(Searched::from_unidirectional(&out, shape, opts.record_closed));
    }
    let forward = Side {
        successors: |i, target, buf: &mut Vec<(usize, f64)>| {
            ta.moves_from(i, target, |j, mv| {
                if let Some(c) = driven_move_cost(view, heading, i, &mv.links) {
                    buf.push((j, c));
                }
            });
        },
        priority: |m, g, p, target| ta.priority(m, g, p, target),
    };
    let backward = Side {
        // The vehicle drives j → i, so the edge pays D4 of j → i.
        successors: |i, target, buf: &mut Vec<(usize, f64)>| {
            ta.moves_from(i, target, |j, mv| {
                if let Some(c) = driven_move_cost(view, heading, j, &mv.back_links) {
                    buf.push((j, c));
                }
            });
        },
        priority: |m, g, p, target| ta.priority(m, g, p, target),
    };
    let out = bidirectional(shape.len(), (s, t), false, &limits, forward, backward)?;
    Ok(Searched::from_bidirectional(&out, shape, opts.record_closed))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CellSize, GridShape};

    #[test]
    fn hazards_count_cells_near_the_segment() {
        // 3×5, an obstacle row below the segment (0,0) → (0,4) and one far cell.
        let shape = GridShape::new(3, 5);
        let n = shape.len();
        let mut imp = vec![false; n];
        imp[shape.idx((1, 2))] = true; // 1 m from the segment
        imp[shape.idx((2, 2))] = true; // 2 m
        let z = vec![0.0; n];
        let v = TerrainView {
            shape,
            cell: CellSize::square(1.0).unwrap(),
            elevation: &z,
            theta: &z,
            impassable: &imp,
            surface_cost: &z,
            slope_penalty: &z,
            potential: &z,
        };
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 4), 1.0), 0); // strictly closer
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 4), 1.01), 1);
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 4), 2.5), 2);
        // The segment (0,0) → (0,1) ends 1.41 m from (1, 2).
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 1), 1.4), 0);
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 1), 1.5), 1);
        assert_eq!(hazards_near_segment(&v, (0, 0), (0, 4), 0.0), 0);
    }
}

//! Corner repair, between node filtering (D11) and smoothing (D12).
//!
//! Filtering keeps the key nodes that obstacles, clearance and cost force;
//! where several of them cluster, the legs between them are too short for
//! either smoother to bend the corners within `κ_max`, and a corner is left
//! sharp. The repair works on the key list (indices into the grid path) with
//! the smoother's own verdict on each "unit" — a Bézier piece (a segment
//! entered along the previous one, [`super::bezier`]) or a G2 corner blend
//! plus the straight legs ([`super::g2`]) — and, around each failing unit,
//! tries to replace a run of up to [`MAX_RUN`] consecutive inner key nodes by
//! 0, 1 or 2 other nodes of the grid path between the run's neighbours:
//! (a) dropping nodes, (b) moving them along the grid path. Every new segment
//! must pass D11 tests 1–3 against the grid path (collision on the supercover,
//! clearance, cost ratio), so a key is never moved or dropped through a wall;
//! a single grid move is accepted as in filtering. A change is kept only when
//! it lowers the number of failing units around it (or keeps it with fewer
//! nodes), so the loop is bounded; among the changes that lower the failures
//! most, the one whose new key segments cost least (the exact integral of
//! [`crate::cost`]) wins, so a corner is made blendable as cheaply as the
//! candidates allow; candidates are enumerated in a fixed order
//! and ties go to the first, so it is deterministic. The smoothers and the
//! independent re-check then run on the repaired keys unchanged: the repair
//! can only make corners blendable, never make a path look feasible.

use super::bezier::{factors, fit_piece, paper_cubic};
use super::check::Limits;
use super::filter::{FilterParams, Pass};
use super::g2::{fit_corner, kinematic_corner_ok};
use super::params::{SmoothParams, Smoother};
use crate::clearance::segment_clear;
use crate::cost::polyline_cost;
use crate::error::Result;
use crate::geom::{cell_center, segment_passable, Point};
use crate::grid::Cell;
use crate::params::Vehicle;
use crate::terrain::TerrainView;
use std::collections::HashMap;

/// Longest run of consecutive key nodes replaced at once.
const MAX_RUN: usize = 3;
/// Grid-path nodes considered on either side of a run (bounds the work: at
/// most about `(2·WINDOW)²/2` pairs per run).
const WINDOW: usize = 30;
/// Candidates per failing unit checked in full, best kinematic ones first.
const FULL_CHECKS: usize = 24;
/// Parameter steps of the cheap curvature estimate of a Bézier piece.
const KIN_STEPS: u32 = 48;
/// Marks a missing neighbour in a memo key.
const NONE: usize = usize::MAX;

struct Ctx<'v, 'a> {
    view: &'a TerrainView<'v>,
    pts: Vec<Point>,
    pass: Pass<'v, 'a>,
    pc: Vec<f64>,
    pl: Vec<f64>,
    smoother: Smoother,
    params: &'a SmoothParams,
    lim: Limits,
    clearance_m: f64,
    seg_memo: HashMap<(usize, usize), bool>,
    cost_memo: HashMap<(usize, usize), f64>,
    line_memo: HashMap<(usize, usize), bool>,
    unit_memo: HashMap<[usize; 5], bool>,
}

impl Ctx<'_, '_> {
    /// May `a → b` (grid-path indices, `a < b`) become a key segment?
    fn segment_allowed(&mut self, a: usize, b: usize) -> bool {
        if b == a + 1 {
            return true; // the path's own move, as in filtering
        }
        if let Some(&v) = self.seg_memo.get(&(a, b)) {
            return v;
        }
        let v = self.pass.segment_ok(&self.pts, a, b, &self.pc, &self.pl);
        self.seg_memo.insert((a, b), v);
        v
    }

    /// Total terrain cost of the key segment `a → b` (grid-path indices).
    fn segment_cost(&mut self, a: usize, b: usize) -> f64 {
        if let Some(&c) = self.cost_memo.get(&(a, b)) {
            return c;
        }
        let c = polyline_cost(self.view, &[self.pts[a], self.pts[b]], 0.0).0;
        self.cost_memo.insert((a, b), c);
        c
    }

    /// Total terrain cost of the key polyline through `chain`.
    fn chain_cost(&mut self, chain: &[usize]) -> f64 {
        chain.windows(2).map(|w| self.segment_cost(w[0], w[1])).sum()
    }

    /// Is the straight key segment `a → b` collision-free with clearance?
    fn line_ok(&mut self, a: usize, b: usize) -> bool {
        if let Some(&v) = self.line_memo.get(&(a, b)) {
            return v;
        }
        let (p, q) = (self.pts[a], self.pts[b]);
        let v = segment_passable(self.view, p, q) && segment_clear(self.view, p, q, self.clearance_m);
        self.line_memo.insert((a, b), v);
        v
    }

    /// The grid-path indices unit `j` of `keys` depends on (NONE outside).
    fn deps(&self, keys: &[usize], j: usize) -> [usize; 5] {
        let at = |o: isize| {
            let q = j as isize + o;
            if q >= 0 && (q as usize) < keys.len() {
                keys[q as usize]
            } else {
                NONE
            }
        };
        match self.smoother {
            Smoother::Bezier => [at(-1), at(0), at(1), NONE, NONE],
            Smoother::G2 => [at(-2), at(-1), at(0), at(1), at(2)],
        }
    }

    /// Does unit `j` pass? Bézier: piece `j` (segment `j → j+1`). G2: corner
    /// `j` (if inner) and the straight segment `j → j+1`. With `full`, the
    /// smoother's own fit with every check; otherwise curvature and segment
    /// checks only (never stricter than the full verdict).
    fn unit_ok(&mut self, keys: &[usize], j: usize, full: bool) -> bool {
        let d = self.deps(keys, j);
        if full {
            if let Some(&v) = self.unit_memo.get(&d) {
                return v;
            }
        }
        let local: Vec<Point> = d.iter().filter(|&&i| i != NONE).map(|&i| self.pts[i]).collect();
        let v = match self.smoother {
            Smoother::Bezier => {
                let (prev, p0, p3) = (d[0], self.pts[d[1]], self.pts[d[2]]);
                let prev = (prev != NONE).then(|| self.pts[prev]);
                if full {
                    fit_piece(self.view, prev, p0, p3, self.params, &self.lim).is_some()
                } else {
                    self.bezier_kinematic(prev, p0, p3)
                }
            }
            Smoother::G2 => {
                let li = usize::from(d[0] != NONE) + usize::from(d[1] != NONE);
                let corner = if li == 0 || li + 1 >= local.len() {
                    true
                } else if full {
                    fit_corner(self.view, &local, li, self.params, &self.lim).is_ok()
                } else {
                    kinematic_corner_ok(&local, li, self.lim.max_curvature)
                };
                corner && self.line_ok(d[2], d[3])
            }
        };
        if full {
            self.unit_memo.insert(d, v);
        }
        v
    }

    /// Curvature of the paper's cubic, estimated on a coarse parameter grid,
    /// within `κ_max` for some factor of the schedule.
    fn bezier_kinematic(&self, prev: Option<Point>, p0: Point, p3: Point) -> bool {
        let unit = |a: Point, b: Point| {
            let l = (b.0 - a.0).hypot(b.1 - a.1);
            ((b.0 - a.0) / l, (b.1 - a.1) / l)
        };
        let t3 = unit(p0, p3);
        let t0 = prev.map_or(t3, |q| unit(q, p0));
        let lim = self.lim.max_curvature * (1.0 + 1e-9);
        factors(self.params).into_iter().any(|f| {
            let c = paper_cubic(p0, p3, t0, t3, f, f);
            (0..=KIN_STEPS).all(|s| c.curvature(f64::from(s) / f64::from(KIN_STEPS)).abs() <= lim)
        })
    }

    /// Failing units of `keys` among `lo..=hi` (clipped to the units).
    fn failures(&mut self, keys: &[usize], lo: usize, hi: usize, full: bool) -> usize {
        let last = keys.len().saturating_sub(2);
        (lo..=hi.min(last)).filter(|&j| !self.unit_ok(keys, j, full)).count()
    }
}

/// One candidate: keys `a..=b` replaced by `nodes`.
struct Candidate {
    a: usize,
    b: usize,
    nodes: Vec<usize>,
}

fn splice(keys: &[usize], c: &Candidate) -> Vec<usize> {
    let mut out = keys[..c.a].to_vec();
    out.extend_from_slice(&c.nodes);
    out.extend_from_slice(&keys[c.b + 1..]);
    out
}

/// Tries to lower the failures around the failing unit `p`; true if it did.
fn improve_at(ctx: &mut Ctx<'_, '_>, keys: &mut Vec<usize>, p: usize) -> bool {
    let m = keys.len();
    if m < 3 {
        return false;
    }
    let mut cands: Vec<(usize, usize, Candidate)> = Vec::new(); // (kin failures, nodes, cand)
    for a in p.saturating_sub(MAX_RUN).max(1)..=(p + 1).min(m - 2) {
        for b in a..=(a + MAX_RUN - 1).min(m - 2) {
            if b + 2 < p || a > p + 1 {
                continue; // the run must touch the failing unit's keys
            }
            let (lo_k, hi_k) = (keys[a - 1], keys[b + 1]);
            let lo = (lo_k + 1).max(keys[a].saturating_sub(WINDOW));
            let hi = (hi_k - 1).min(keys[b] + WINDOW);
            let old_len = b - a + 1;
            let mut sets: Vec<Vec<usize>> = vec![Vec::new()];
            sets.extend((lo..=hi).map(|x| vec![x]));
            for x in lo..=hi {
                sets.extend((x + 1..=hi).map(|y| vec![x, y]));
            }
            for nodes in sets {
                if nodes.len() > old_len || (nodes.len() == old_len && nodes[..] == keys[a..=b]) {
                    continue;
                }
                let mut chain = vec![lo_k];
                chain.extend_from_slice(&nodes);
                chain.push(hi_k);
                if !chain.windows(2).all(|w| ctx.segment_allowed(w[0], w[1])) {
                    continue;
                }
                let c = Candidate { a, b, nodes };
                let new = splice(keys, &c);
                let kin = ctx.failures(&new, a.saturating_sub(2), a + c.nodes.len() + 1, false);
                cands.push((kin, c.nodes.len(), c));
            }
        }
    }
    // Stable sort: ties keep the enumeration order (deterministic).
    cands.sort_by_key(|(kin, n, _)| (*kin, *n));
    // ((Δ failures, Δ nodes), Δ cost, cand): a change must lower (failures,
    // nodes) lexicographically (termination); among those that lower the
    // failures most, the cheapest one wins (D11 test 3, cost-aware repair).
    let mut best: Option<((isize, isize), f64, Candidate)> = None;
    for (kin, _, c) in cands.into_iter().take(FULL_CHECKS) {
        let old = ctx.failures(keys, c.a.saturating_sub(2), c.b + 2, true);
        if best.as_ref().is_some_and(|(g, _, _)| kin as isize - old as isize > g.0) {
            break; // sorted by kinematic failures, a lower bound of the full ones
        }
        let new_keys = splice(keys, &c);
        let new = ctx.failures(&new_keys, c.a.saturating_sub(2), c.a + c.nodes.len() + 1, true);
        let gain = (new as isize - old as isize, c.nodes.len() as isize - (c.b - c.a + 1) as isize);
        if gain >= (0, 0) {
            continue;
        }
        let (lo_k, hi_k) = (keys[c.a - 1], keys[c.b + 1]);
        let mut old_chain = vec![lo_k];
        old_chain.extend_from_slice(&keys[c.a..=c.b]);
        old_chain.push(hi_k);
        let mut new_chain = vec![lo_k];
        new_chain.extend_from_slice(&c.nodes);
        new_chain.push(hi_k);
        let d_cost = ctx.chain_cost(&new_chain) - ctx.chain_cost(&old_chain);
        let better = best.as_ref().is_none_or(|(g, dc, _)| gain.0 < g.0 || (gain.0 == g.0 && d_cost < *dc));
        if better {
            best = Some((gain, d_cost, c));
        }
    }
    if let Some((_, _, c)) = best {
        *keys = splice(keys, &c);
        return true;
    }
    false
}

/// Corner repair: the key nodes `keys` (indices into `cells`, as returned by
/// [`super::filter_nodes`]) changed so that more corners can be smoothed by
/// `smoother` within every check; see the module notes. The first and last
/// keys never change; the result is strictly increasing.
///
/// # Errors
/// [`crate::OffroadError::InvalidParameter`] for bad parameters or vehicle.
pub fn repair_keys(
    view: &TerrainView<'_>,
    cells: &[Cell],
    keys: &[usize],
    vehicle: &Vehicle,
    smoother: Smoother,
    filter: &FilterParams,
    params: &SmoothParams,
) -> Result<Vec<usize>> {
    filter.validate()?;
    params.validate()?;
    vehicle.validate()?;
    view.validate()?;
    if keys.len() < 3 {
        return Ok(keys.to_vec());
    }
    let pts: Vec<Point> = cells.iter().map(|&c| cell_center(c, view.cell)).collect();
    let pass = Pass::new(view, filter, vehicle);
    let (pc, pl) = pass.prefix(&pts);
    let clearance_m = vehicle.required_clearance_m();
    let mut ctx = Ctx {
        view,
        pts,
        pass,
        pc,
        pl,
        smoother,
        params,
        lim: Limits {
            max_curvature: vehicle.max_curvature_per_m,
            clearance_m,
            cost_ratio_max: params.cost_ratio_max,
        },
        clearance_m,
        seg_memo: HashMap::new(),
        cost_memo: HashMap::new(),
        line_memo: HashMap::new(),
        unit_memo: HashMap::new(),
    };
    let mut keys = keys.to_vec();
    // Every accepted change lowers (failures, key count) lexicographically
    // and between changes the scan only moves forward, so the loop ends; the
    // budget is a guard on top.
    let mut budget = 2 * cells.len() + 16;
    let mut j = 0;
    while j + 1 < keys.len() {
        if ctx.unit_ok(&keys, j, true) {
            j += 1;
        } else if budget > 0 && improve_at(&mut ctx, &mut keys, j) {
            budget -= 1;
            j = j.saturating_sub(MAX_RUN + 1);
        } else {
            j += 1;
        }
    }
    Ok(keys)
}

//! Feasibility checks of smoothed samples (D12, task item 3): curvature, cell
//! passability, clearance to impassable cell centres, and terrain cost per
//! metre against the polyline a piece replaces. The same predicates decide
//! whether a candidate curve is accepted and re-check the final path.

use super::cubic::{Sample, Track};
use crate::cost::samples_cost_per_m;
use crate::geom::{nearest_blocked_centre, point_passable};
use crate::terrain::TerrainView;

/// What a violation is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViolationKind {
    /// `|κ|` above the vehicle's `max_curvature_per_m` (`±∞` at a sharp corner).
    Curvature,
    /// An impassable cell centre closer than the clearance.
    Clearance,
    /// The piece's terrain cost per metre exceeds `cost_ratio_max` × the
    /// polyline's it replaces.
    Cost,
    /// The sample lies on an impassable cell or off the map.
    Collision,
}

/// One failed check at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    /// Index of the sample (for [`ViolationKind::Cost`], the first sample of
    /// the offending piece).
    pub sample: usize,
    /// Which check failed.
    pub kind: ViolationKind,
    /// The measured value: `|κ|` (1/m), distance to the nearest impassable
    /// centre (m), cost per metre, or 1 for a collision.
    pub value: f64,
    /// The limit it was held against (for a collision, 0).
    pub limit: f64,
}

/// The limits every sample is held to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Limits {
    /// `κ_max`, 1/m.
    pub max_curvature: f64,
    /// Clearance, metres (strict: a centre at exactly this distance passes).
    pub clearance_m: f64,
    /// Allowed ratio of a piece's cost per metre to its polyline's.
    pub cost_ratio_max: f64,
}

/// Relative slack on the curvature limit against rounding.
const KAPPA_SLACK: f64 = 1e-9;

/// The violation of sample `i`, by the first failing check in the order
/// collision, clearance, curvature (a sample can carry up to two: a geometric
/// one and a curvature one).
fn sample_violations(view: &TerrainView<'_>, s: &Sample, i: usize, lim: &Limits, out: &mut Vec<Violation>) {
    if !point_passable(view, s.p) {
        out.push(Violation { sample: i, kind: ViolationKind::Collision, value: 1.0, limit: 0.0 });
    } else if lim.clearance_m > 0.0 {
        if let Some(d) = nearest_blocked_centre(view, s.p, lim.clearance_m) {
            if d < lim.clearance_m - 1e-9 {
                out.push(Violation {
                    sample: i,
                    kind: ViolationKind::Clearance,
                    value: d,
                    limit: lim.clearance_m,
                });
            }
        }
    }
    if s.kappa.is_nan() || s.kappa.abs() > lim.max_curvature * (1.0 + KAPPA_SLACK) {
        out.push(Violation {
            sample: i,
            kind: ViolationKind::Curvature,
            value: s.kappa.abs(),
            limit: lim.max_curvature,
        });
    }
}

/// True when a candidate piece passes every check (used while fitting).
pub(crate) fn piece_ok(view: &TerrainView<'_>, piece: &[Sample], ref_cost_per_m: f64, lim: &Limits) -> bool {
    let mut v = Vec::new();
    for (i, s) in piece.iter().enumerate() {
        sample_violations(view, s, i, lim, &mut v);
        if !v.is_empty() {
            return false;
        }
    }
    let pts: Vec<_> = piece.iter().map(|s| s.p).collect();
    cost_ok(samples_cost_per_m(view, &pts), ref_cost_per_m, lim)
}

fn cost_ok(cost: f64, reference: f64, lim: &Limits) -> bool {
    cost <= lim.cost_ratio_max * reference + 1e-9 * (1.0 + reference.abs())
}

/// Re-checks every sample of the final track independently, and every piece's
/// cost, listing all violations in sample order (task item 3).
pub(crate) fn recheck(view: &TerrainView<'_>, track: &Track, lim: &Limits) -> Vec<Violation> {
    let mut out = Vec::new();
    for (i, s) in track.samples.iter().enumerate() {
        sample_violations(view, s, i, lim, &mut out);
    }
    for span in &track.spans {
        let cost = samples_cost_per_m(view, &track.points(span.first, span.last));
        if !cost_ok(cost, span.ref_cost_per_m, lim) {
            out.push(Violation {
                sample: span.first,
                kind: ViolationKind::Cost,
                value: cost,
                limit: lim.cost_ratio_max * span.ref_cost_per_m,
            });
        }
    }
    out.sort_by_key(|v| v.sample);
    out
}

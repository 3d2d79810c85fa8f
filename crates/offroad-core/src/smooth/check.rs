//! Feasibility checks of smoothed samples (D12, task item 3): curvature, cell
//! passability, the vehicle's footprint clearance (`width_m/2 +
//! safety_distance_m` from the edges of every impassable cell, measured on
//! the segment from the previous sample, [`crate::clearance`]), and the
//! piece's total terrain cost (the exact integral of [`crate::cost`]) against
//! that of the polyline it replaces. The same predicates decide
//! whether a candidate curve is accepted and re-check the final path.

use super::cubic::{Sample, Track};
use crate::clearance::{segment_clearance_within, too_close};
use crate::cost::polyline_cost;
use crate::geom::{point_passable, Point};
use crate::terrain::TerrainView;

/// What a violation is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViolationKind {
    /// `|κ|` above the vehicle's `max_curvature_per_m` (`±∞` at a sharp corner).
    Curvature,
    /// An impassable cell's square closer than the vehicle's footprint
    /// clearance (`width_m/2 + safety_distance_m`).
    Clearance,
    /// The piece's total terrain cost exceeds `cost_ratio_max` × that of
    /// the polyline it replaces.
    Cost,
    /// The sample lies on an impassable cell or off the map.
    Collision,
    /// The segment ending at the sample climbs more steeply along its heading
    /// than the vehicle's `max_pitch_up_percent` on a cell it crosses.
    PitchUp,
    /// The segment descends more steeply than `max_pitch_down_percent`.
    PitchDown,
    /// The slope across the segment's heading exceeds `max_roll_percent`.
    Roll,
}

/// One failed check at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    /// Index of the sample (for [`ViolationKind::Cost`], the first sample of
    /// the offending piece).
    pub sample: usize,
    /// Which check failed.
    pub kind: ViolationKind,
    /// The measured value: `|κ|` (1/m), distance from the sample (the segment
    /// from the previous sample) to the nearest impassable cell's square (m),
    /// the piece's total terrain cost, or 1 for a collision.
    pub value: f64,
    /// The limit it was held against (for a collision, 0).
    pub limit: f64,
}

/// The limits every sample is held to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Limits {
    /// `κ_max`, 1/m.
    pub max_curvature: f64,
    /// Footprint clearance, metres, from impassable cells' edges (strict: a
    /// path at exactly this distance passes).
    pub clearance_m: f64,
    /// Allowed ratio of a piece's total terrain cost to its polyline's.
    pub cost_ratio_max: f64,
}

/// Relative slack on the curvature limit against rounding.
const KAPPA_SLACK: f64 = 1e-9;

/// The violation of sample `i` (reached from the sample `prev`, `None` for
/// the first), by the first failing check in the order collision, clearance,
/// curvature (a sample can carry up to two: a geometric one and a curvature
/// one). The clearance is that of the segment `prev → s`, so the whole sampled
/// polyline is checked, not only its points.
fn sample_violations(
    view: &TerrainView<'_>,
    prev: Option<Point>,
    s: &Sample,
    i: usize,
    lim: &Limits,
    out: &mut Vec<Violation>,
) {
    if !point_passable(view, s.p) {
        out.push(Violation { sample: i, kind: ViolationKind::Collision, value: 1.0, limit: 0.0 });
    } else if lim.clearance_m > 0.0 {
        if let Some(d) = segment_clearance_within(view, prev.unwrap_or(s.p), s.p, lim.clearance_m) {
            if too_close(d, lim.clearance_m) {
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

/// The total terrain cost of the polyline through the samples.
pub(crate) fn samples_cost(view: &TerrainView<'_>, samples: &[Sample]) -> f64 {
    let pts: Vec<Point> = samples.iter().map(|s| s.p).collect();
    polyline_cost(view, &pts, 0.0).0
}

/// The total cost of a candidate piece when it passes every check (used
/// while fitting); `reference` is the total cost of the polyline it replaces.
pub(crate) fn piece_cost(
    view: &TerrainView<'_>,
    piece: &[Sample],
    reference: f64,
    lim: &Limits,
) -> Option<f64> {
    let mut v = Vec::new();
    for (i, s) in piece.iter().enumerate() {
        let prev = i.checked_sub(1).map(|j| piece[j].p);
        sample_violations(view, prev, s, i, lim, &mut v);
        if !v.is_empty() {
            return None;
        }
    }
    let cost = samples_cost(view, piece);
    cost_ok(cost, reference, lim).then_some(cost)
}

fn cost_ok(cost: f64, reference: f64, lim: &Limits) -> bool {
    cost <= lim.cost_ratio_max * reference + 1e-9 * (1.0 + reference.abs())
}

/// Re-checks every sample of the final track independently, and every piece's
/// cost, listing all violations in sample order (task item 3).
pub(crate) fn recheck(view: &TerrainView<'_>, track: &Track, lim: &Limits) -> Vec<Violation> {
    let mut out = Vec::new();
    for (i, s) in track.samples.iter().enumerate() {
        let prev = i.checked_sub(1).map(|j| track.samples[j].p);
        sample_violations(view, prev, s, i, lim, &mut out);
    }
    for span in &track.spans {
        let cost = polyline_cost(view, &track.points(span.first, span.last), 0.0).0;
        if !cost_ok(cost, span.ref_cost, lim) {
            out.push(Violation {
                sample: span.first,
                kind: ViolationKind::Cost,
                value: cost,
                limit: lim.cost_ratio_max * span.ref_cost,
            });
        }
    }
    out.sort_by_key(|v| v.sample);
    out
}

//! Feasibility checks of smoothed samples (D12, task item 3): curvature, cell
//! passability, the vehicle's footprint clearance (`width_m/2 +
//! safety_distance_m` from the edges of every impassable cell, [`crate::clearance`]),
//! and the piece's total terrain cost (the exact integral of [`crate::cost`])
//! against that of the polyline it replaces. The same predicates decide
//! whether a candidate curve is accepted and re-check the final path.
//!
//! Each check holds between samples too, whatever the spacing: the curvature
//! is the exact maximum of the curve since the previous sample
//! ([`super::cubic::Sample::seg_kappa`]); the clearance is that of the chord
//! from the previous sample (every point of it, not its ends) less a bound on
//! the curve's distance to that chord ([`super::cubic::Sample::dev`]), so it
//! bounds the curve's own clearance from below; the cost is integrated
//! exactly over every cell each chord crosses (the output polyline, which
//! the curve follows within `dev`).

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
    /// The sample lies on an impassable cell or off the map (or the curve
    /// from the previous sample may leave the map).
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
    /// The measured value: the largest `|κ|` of the curve from the previous
    /// sample to this one (1/m), a lower bound on the distance from that
    /// stretch of the curve to the nearest impassable cell's square (m), the
    /// piece's total terrain cost, or 1 for a collision.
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

/// Does `|κ| = kappa` keep the curvature limit? (NaN does not.)
pub(crate) fn curvature_ok(kappa: f64, lim: &Limits) -> bool {
    kappa.abs() <= lim.max_curvature * (1.0 + KAPPA_SLACK)
}

/// Could the curve between `prev` and `s`, within `s.dev` of their chord,
/// leave the map? (The chord itself cannot: both ends are on it.)
fn strays_off_map(view: &TerrainView<'_>, prev: Point, s: &Sample) -> bool {
    if s.dev <= 0.0 {
        return false;
    }
    let (w, h) = (view.shape.cols as f64 * view.cell.dx, view.shape.rows as f64 * view.cell.dy);
    let (x0, x1) = (prev.0.min(s.p.0) - s.dev, prev.0.max(s.p.0) + s.dev);
    let (y0, y1) = (prev.1.min(s.p.1) - s.dev, prev.1.max(s.p.1) + s.dev);
    x0 < 0.0 || x1 > w || y0 < -h || y1 > 0.0
}

/// The violation of sample `i` (reached from the sample `prev`, `None` for
/// the first), by the first failing check in the order collision, clearance,
/// curvature (a sample can carry up to two: a geometric one and a curvature
/// one). Every check covers the curve from `prev` to the sample, not only
/// the sample: the clearance is that of the segment `prev → s` less `s.dev`
/// (the curve lies within `s.dev` of that chord, so this bounds the curve's
/// own clearance from below), a collision includes the curve possibly
/// leaving the map by `s.dev`, and the curvature is the exact largest `|κ|`
/// of the curve between the two samples (`s.seg_kappa`).
fn sample_violations(
    view: &TerrainView<'_>,
    prev: Option<Point>,
    s: &Sample,
    i: usize,
    lim: &Limits,
    out: &mut Vec<Violation>,
) {
    let from = prev.unwrap_or(s.p);
    if !point_passable(view, s.p) || strays_off_map(view, from, s) {
        out.push(Violation { sample: i, kind: ViolationKind::Collision, value: 1.0, limit: 0.0 });
    } else if lim.clearance_m > 0.0 {
        if let Some(d) = segment_clearance_within(view, from, s.p, lim.clearance_m + s.dev) {
            let curve = (d - s.dev).max(0.0);
            if too_close(curve, lim.clearance_m) {
                out.push(Violation {
                    sample: i,
                    kind: ViolationKind::Clearance,
                    value: curve,
                    limit: lim.clearance_m,
                });
            }
        }
    }
    let kappa = s.kappa.abs().max(s.seg_kappa);
    if s.kappa.is_nan() || s.seg_kappa.is_nan() || !curvature_ok(kappa, lim) {
        out.push(Violation {
            sample: i,
            kind: ViolationKind::Curvature,
            value: kappa,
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

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values are the point
mod tests {
    use super::*;
    use crate::grid::{CellSize, GridShape};

    fn sample(p: Point, kappa: f64, seg_kappa: f64, dev: f64) -> Sample {
        Sample { p, heading: 0.0, kappa, seg_kappa, dev }
    }

    #[test]
    fn the_checks_cover_the_curve_between_samples() {
        // 10 x 10 cells of 1 m, cell (5, 5) impassable: x ∈ [5, 6], y ∈ [−6, −5].
        let shape = GridShape::new(10, 10);
        let (zero, one) = (vec![0.0; 100], vec![1.0; 100]);
        let mut blocked = vec![false; 100];
        blocked[shape.idx((5, 5))] = true;
        let view = TerrainView {
            shape,
            cell: CellSize::square(1.0).unwrap(),
            elevation: &zero,
            theta: &zero,
            impassable: &blocked,
            surface_cost: &one,
            slope_penalty: &zero,
            potential: &zero,
        };
        let lim = Limits { max_curvature: 0.15, clearance_m: 1.0, cost_ratio_max: 1.5 };
        // A chord along y = −3.8: 1.2 m from the square's top edge (y = −5).
        let (a, b) = ((3.0, -3.8), (8.0, -3.8));
        let check = |s: &Sample| {
            let mut v = Vec::new();
            sample_violations(&view, Some(a), s, 1, &lim, &mut v);
            v
        };
        assert!(check(&sample(b, 0.0, 0.0, 0.0)).is_empty());
        // The curve may stray 0.3 m from that chord: it may come 0.9 m close.
        let v = check(&sample(b, 0.0, 0.0, 0.3));
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].kind, ViolationKind::Clearance);
        assert!((v[0].value - 0.9).abs() < 1e-12 && v[0].limit == 1.0);
        // Both ends within κ_max but the curve between them above it.
        let v = check(&sample(b, 0.1, 0.2, 0.0));
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].kind, ViolationKind::Curvature);
        assert!((v[0].value - 0.2).abs() < 1e-15);
        // A chord along the map's top edge region whose curve may leave the map.
        let (top_a, top_b) = ((1.0, -0.2), (4.0, -0.2));
        let mut v = Vec::new();
        sample_violations(
            &view,
            Some(top_a),
            &sample(top_b, 0.0, 0.0, 0.3),
            1,
            &Limits { clearance_m: 0.0, ..lim },
            &mut v,
        );
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].kind, ViolationKind::Collision);
    }
}

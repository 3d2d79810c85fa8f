//! The paper's Bézier smoother (D12, Sec. 5.2, Eq. 15–18).
//!
//! One cubic per filtered segment `K_{i+1} → K_{i+2}`: `P0 = K_{i+1}`,
//! `P3 = K_{i+2}`, `P1 = P0 + α0·L·T0`, `P2 = P3 − β0·L·T3`, with `T0` the
//! direction of the previous segment (the driving direction on entering) and
//! `T3` the segment's own direction (on leaving); the first segment uses its
//! own direction for both, so it is straight. Each curve therefore leaves along
//! the previous chord and arrives along its own chord: consecutive curves share
//! the tangent at every joint (G1), but not the curvature, which jumps there.
//! `α0 = β0` starts at 0.4 and is lowered by 0.05 down to 0.1 while a check
//! fails; when no factor passes, the segment stays straight, which leaves a
//! sharp corner at its start that the re-check reports.

use super::check::{curvature_ok, piece_cost, samples_cost, Limits};
use super::cubic::{CubicBezier, Sample, Track};
use super::params::SmoothParams;
use crate::cost::polyline_cost;
use crate::geom::Point;
use crate::terrain::TerrainView;

fn unit(a: Point, b: Point) -> Point {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l = dx.hypot(dy);
    (dx / l, dy / l)
}

/// The cubic of Eq. (15)–(18) for `p0 → p3` with tangents `t0`, `t3` and
/// factors `alpha` (= α0) and `beta` (= β0).
pub fn paper_cubic(p0: Point, p3: Point, t0: Point, t3: Point, alpha: f64, beta: f64) -> CubicBezier {
    let l = (p3.0 - p0.0).hypot(p3.1 - p0.1);
    let p1 = (p0.0 + alpha * l * t0.0, p0.1 + alpha * l * t0.1);
    let p2 = (p3.0 - beta * l * t3.0, p3.1 - beta * l * t3.1);
    CubicBezier { p: [p0, p1, p2, p3] }
}

/// The factors tried, in order: `alpha_start, alpha_start − alpha_step, …`
/// down to `alpha_min` (inclusive, up to rounding).
pub(crate) fn factors(params: &SmoothParams) -> Vec<f64> {
    let mut out = Vec::new();
    let mut k = 0usize;
    loop {
        let f = params.alpha_start - k as f64 * params.alpha_step;
        if f < params.alpha_min - 1e-9 {
            break;
        }
        out.push(f);
        k += 1;
    }
    out
}

/// A curve whose cost exceeds the cheapest passing one's by at most this
/// fraction of the reference counts as just as cheap, and the roundest such
/// (largest factor, largest G2 blend) is kept: a tighter curve that saves
/// less than 1 % of the cost is not worth its curvature.
pub(crate) const NEAR_CHEAPEST: f64 = 0.01;

/// Turn-angle step of [`TurnTable`], degrees.
const TABLE_STEP_DEG: f64 = 0.5;
/// Parameter steps of [`TurnTable`]'s curvature estimate.
const TABLE_T_STEPS: u32 = 96;

/// The kinematic verdict of the paper's cubic on a corner, as a table: for a
/// piece entered at a turn `θ`, the least over the factor schedule of the
/// largest `|κ|·L` (`L` the chord; `κ` scales as `1/L`), so the piece fits
/// `κ_max` when that value is at most `κ_max·L`. Used by the key choice of
/// D11 when the smoother is Bézier (its corners need far longer legs than a
/// G2 blend: about 57 m for 90°).
pub(crate) struct TurnTable(Vec<f64>);

impl TurnTable {
    pub(crate) fn new(params: &SmoothParams) -> Self {
        let n = (180.0 / TABLE_STEP_DEG).round() as usize;
        let schedule = factors(params);
        let table = (0..=n)
            .map(|k| {
                let theta = (k as f64 * TABLE_STEP_DEG).to_radians();
                let t0 = (theta.cos(), -theta.sin());
                schedule
                    .iter()
                    .map(|&f| {
                        let c = paper_cubic((0.0, 0.0), (1.0, 0.0), t0, (1.0, 0.0), f, f);
                        (0..=TABLE_T_STEPS)
                            .map(|s| c.curvature(f64::from(s) / f64::from(TABLE_T_STEPS)).abs())
                            .fold(0.0, f64::max)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        Self(table)
    }

    /// Does a piece of chord `chord_m` entered at a turn of `theta_deg` keep
    /// `|κ| ≤ max_curvature` for some factor? (The larger of the two table
    /// entries around the angle: the curvature grows with the turn.)
    pub(crate) fn fits(&self, theta_deg: f64, chord_m: f64, max_curvature: f64) -> bool {
        let x = (theta_deg.abs() / TABLE_STEP_DEG).clamp(0.0, (self.0.len() - 1) as f64);
        let need = self.0[x.floor() as usize].max(self.0[x.ceil() as usize]);
        need <= max_curvature * chord_m * (1.0 + 1e-9)
    }
}

/// The piece of segment `p0 → p3` entered along the direction from `prev`
/// (`None` on the first segment, which is straight): the samples of the
/// roundest cubic of the factor schedule among those that pass every check
/// and cost at most [`NEAR_CHEAPEST`] of the reference more than the cheapest
/// of them, with the reference cost (the chord's
/// total terrain cost), or `None` when no factor passes. Used by the smoother
/// and, as its verdict on a corner, by the corner repair.
pub(crate) fn fit_piece(
    view: &TerrainView<'_>,
    prev: Option<Point>,
    p0: Point,
    p3: Point,
    params: &SmoothParams,
    lim: &Limits,
) -> Option<(Vec<Sample>, f64)> {
    let t3 = unit(p0, p3);
    let t0 = prev.map_or(t3, |q| unit(q, p0));
    let reference = polyline_cost(view, &[p0, p3], 0.0).0;
    let passing: Vec<(Vec<Sample>, f64)> = factors(params)
        .into_iter()
        .filter_map(|f| {
            let cubic = paper_cubic(p0, p3, t0, t3, f, f);
            // The exact curvature maximum first: a curve that bends too much
            // anywhere is refused before it is sampled.
            let ext = cubic.extrema();
            if !curvature_ok(ext.max(), lim) {
                return None;
            }
            let samples = cubic.sample_with(params.spacing_for(view.cell), &ext);
            piece_cost(view, &samples, reference, lim).map(|c| (samples, c))
        })
        .collect();
    // The roundest factor within NEAR_CHEAPEST of the cheapest one.
    let least = passing.iter().map(|(_, c)| *c).fold(f64::INFINITY, f64::min);
    passing
        .into_iter()
        .find(|(_, c)| *c <= least + NEAR_CHEAPEST * reference.abs())
        .map(|(samples, _)| (samples, reference))
}

/// Smooths the key points with one cubic per segment (D12).
pub(crate) fn smooth_bezier(
    view: &TerrainView<'_>,
    keys: &[Point],
    params: &SmoothParams,
    lim: &Limits,
) -> Track {
    let start_heading =
        if keys.len() > 1 { (keys[1].1 - keys[0].1).atan2(keys[1].0 - keys[0].0) } else { 0.0 };
    let mut track = Track::start(keys[0], start_heading);
    for i in 0..keys.len().saturating_sub(1) {
        let prev = i.checked_sub(1).map(|j| keys[j]);
        if let Some((samples, reference)) = fit_piece(view, prev, keys[i], keys[i + 1], params, lim) {
            track.push(&samples, reference);
        } else {
            let samples = CubicBezier::line(keys[i], keys[i + 1]).sample(params.spacing_for(view.cell));
            track.push(&samples, samples_cost(view, &samples));
        }
    }
    track
}

//! The curvature-continuous (G2) smoother: straight lines along the filtered
//! polyline, and at each corner a symmetric pair of cubic Béziers whose
//! curvature is 0 at both ends (Yang & Sukkarieh, "An analytical
//! continuous-curvature path-smoothing algorithm", IEEE T-RO 26(3), 2010).
//!
//! Corner `W`, incoming unit `u1`, outgoing unit `u2`, half turn `ψ = |φ|/2`,
//! blend size `d`: the first cubic is `B0 = W − d·u1`, `B1 = B0 + g·u1`,
//! `B2 = B1 + h·u1`, `B3 = B2 + e·cos ψ·m` (`m` the mean heading, `e = d − g − h`);
//! the second mirrors it through the corner's bisector. `B0, B1, B2` are
//! collinear, so `κ = 0` where the blend meets the lines; the two cubics share
//! tangent and curvature at `B3`, so κ is continuous along the whole path. With
//! the constants below κ grows monotonically to its maximum
//! `c4·sin ψ / (d·cos² ψ)` at `B3`. The first blend is sized for a peak of
//! `g2_start_kappa_fraction·κ_max` (or as large as the legs allow) and shrinks
//! while a check fails, never below the size `κ_max` needs; when no size
//! passes, the corner stays sharp and is reported. An inner leg is shared by
//! its two corners in proportion to the sizes they need at `κ_max`.

use super::bezier::NEAR_CHEAPEST;
use super::check::{curvature_ok, piece_cost, samples_cost, Limits};
use super::cubic::{CubicBezier, Sample, Track};
use super::params::SmoothParams;
use crate::cost::polyline_cost;
use crate::geom::Point;
use crate::terrain::TerrainView;

/// `c1` of Yang & Sukkarieh (2010).
const C1: f64 = 7.2364;
/// Factor by which a failing blend is shrunk.
const SHRINK: f64 = 0.8;
/// Turns below this (radians) are straight: no blend.
const STRAIGHT_RAD: f64 = 1e-9;

fn c2() -> f64 {
    0.4 * (6f64.sqrt() - 1.0)
}
fn c3() -> f64 {
    (c2() + 4.0) / (C1 + 6.0)
}

/// `c4` with `κ_max = c4·sin ψ / (d·cos² ψ)`, from the control points
/// (`κ(1) = 2h·sin ψ / (3e²·cos² ψ)`), ≈ 1.1228.
pub fn g2_c4() -> f64 {
    let e = 1.0 - c3() * (1.0 + c2());
    2.0 * c3() / (3.0 * e * e)
}

/// Size `d` of the G2 blend of half turn `psi` whose peak curvature is
/// `max_curvature`: `c4·sin ψ / (κ_max·cos² ψ)` (the peak `κ` of the module
/// notes solved for `d`).
pub(crate) fn blend_need(psi: f64, max_curvature: f64) -> f64 {
    g2_c4() * psi.sin() / (max_curvature * psi.cos().powi(2))
}

/// The two cubics blending the corner `w` (incoming unit `u1`, outgoing unit
/// `u2`) with size `d` metres: the blend runs from `w − d·u1` to `w + d·u2`.
pub fn g2_blend(w: Point, u1: Point, u2: Point, d: f64) -> [CubicBezier; 2] {
    let (g, h) = (c2() * c3() * d, c3() * d);
    let e = d - g - h;
    let (mx, my) = (u1.0 + u2.0, u1.1 + u2.1);
    let ml = mx.hypot(my);
    let m = (mx / ml, my / ml);
    let cos_psi = u1.0 * m.0 + u1.1 * m.1;
    let at = |u: Point, s: f64| (w.0 + s * u.0, w.1 + s * u.1);
    let (b0, b1, b2) = (at(u1, -d), at(u1, -(d - g)), at(u1, -e));
    let b3 = (b2.0 + e * cos_psi * m.0, b2.1 + e * cos_psi * m.1);
    let (e0, e1, e2) = (at(u2, d), at(u2, d - g), at(u2, e));
    [CubicBezier { p: [b0, b1, b2, b3] }, CubicBezier { p: [b3, e2, e1, e0] }]
}

fn unit(a: Point, b: Point) -> Point {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l = dx.hypot(dy);
    (dx / l, dy / l)
}

fn dist(a: Point, b: Point) -> f64 {
    (b.0 - a.0).hypot(b.1 - a.1)
}

fn line_samples(a: Point, b: Point, spacing: f64) -> Vec<Sample> {
    CubicBezier::line(a, b).sample(spacing)
}

fn push_line(view: &TerrainView<'_>, track: &mut Track, a: Point, b: Point, spacing: f64) {
    if dist(a, b) > 1e-9 {
        let s = line_samples(a, b, spacing);
        track.push(&s, samples_cost(view, &s));
    }
}

/// Signed turn (radians) at key `i` of `keys`, 0 at either end.
fn turn_at(keys: &[Point], i: usize) -> f64 {
    if i == 0 || i + 1 >= keys.len() {
        return 0.0;
    }
    let (u1, u2) = (unit(keys[i - 1], keys[i]), unit(keys[i], keys[i + 1]));
    (u1.0 * u2.1 - u1.1 * u2.0).atan2(u1.0 * u2.0 + u1.1 * u2.1)
}

/// Blend size that reaches exactly `κ_max` at key `i` (0 where straight).
fn need_at(keys: &[Point], i: usize, max_curvature: f64) -> f64 {
    let phi = turn_at(keys, i);
    if phi.abs() < STRAIGHT_RAD {
        0.0
    } else {
        blend_need(phi.abs() / 2.0, max_curvature)
    }
}

/// The largest blend size at key `i`: each inner leg is shared between its
/// two corners in proportion to what they need (so when both fit, both get
/// their share, and a corner is never starved by a greedy neighbour); the
/// first and last legs belong to their only corner.
fn cap_at(keys: &[Point], i: usize, max_curvature: f64) -> f64 {
    let m = keys.len();
    let own = need_at(keys, i, max_curvature);
    let share = |other: usize, len: f64, end_leg: bool| {
        if end_leg {
            return len;
        }
        let sum = own + need_at(keys, other, max_curvature);
        if sum > 0.0 {
            len * own / sum
        } else {
            len / 2.0
        }
    };
    let cap_in = share(i - 1, dist(keys[i - 1], keys[i]), i == 1);
    let cap_out = share(i + 1, dist(keys[i], keys[i + 1]), i + 2 == m);
    cap_in.min(cap_out)
}

/// The kinematic part of [`fit_corner`]: does the blend reaching `κ_max`
/// fit within the corner's share of its legs?
pub(crate) fn kinematic_corner_ok(keys: &[Point], i: usize, max_curvature: f64) -> bool {
    turn_at(keys, i).abs() < STRAIGHT_RAD || need_at(keys, i, max_curvature) <= cap_at(keys, i, max_curvature)
}

/// A corner's blend: `Ok(None)` where the keys are collinear (no blend
/// needed), `Ok(Some((samples, reference)))` for the largest passing size
/// whose blend's cost above the legs it replaces is within [`NEAR_CHEAPEST`]
/// of those legs' cost of the cheapest passing one's, and
/// `Err(())` when no size passes every check (the corner stays sharp). Used by
/// the smoother and, as its verdict on a corner, by the corner repair.
#[allow(clippy::type_complexity)] // a local verdict, not worth a named type
pub(crate) fn fit_corner(
    view: &TerrainView<'_>,
    keys: &[Point],
    i: usize,
    params: &SmoothParams,
    lim: &Limits,
) -> Result<Option<(Vec<Sample>, f64)>, ()> {
    let phi = turn_at(keys, i);
    if phi.abs() < STRAIGHT_RAD {
        return Ok(None);
    }
    let spacing = params.spacing_for(view.cell);
    let w = keys[i];
    let (u1, u2) = (unit(keys[i - 1], w), unit(w, keys[i + 1]));
    let d_need = need_at(keys, i, lim.max_curvature);
    let d_max = cap_at(keys, i, lim.max_curvature);
    let mut sizes = Vec::new();
    let mut d = d_max.min(d_need / params.g2_start_kappa_fraction);
    while d > d_need && d > 1e-6 {
        sizes.push(d);
        d *= SHRINK;
    }
    if d_need <= d_max {
        sizes.push(d_need);
    }
    // Every size leaves the rest of the legs straight, so blends compare by
    // their cost above the polyline they replace; the largest within
    // NEAR_CHEAPEST of the cheapest wins.
    let passing: Vec<(Vec<Sample>, f64, f64)> = sizes
        .iter()
        .filter_map(|&d| {
            let [a, b] = g2_blend(w, u1, u2, d);
            let (ea, eb) = (a.extrema(), b.extrema());
            if !curvature_ok(ea.max(), lim) || !curvature_ok(eb.max(), lim) {
                return None;
            }
            let mut samples = a.sample_with(spacing, &ea);
            samples.extend_from_slice(&b.sample_with(spacing, &eb)[1..]);
            let reference = polyline_cost(view, &[a.p[0], w, b.p[3]], spacing).0;
            piece_cost(view, &samples, reference, lim).map(|c| (samples, reference, c - reference))
        })
        .collect();
    let least = passing.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
    passing
        .into_iter()
        .find(|(_, reference, excess)| *excess <= least + NEAR_CHEAPEST * reference.abs())
        .map(|(samples, reference, _)| Some((samples, reference)))
        .ok_or(())
}

/// Smooths the key points with G2 corner blends (sharp where none passes).
pub(crate) fn smooth_g2(
    view: &TerrainView<'_>,
    keys: &[Point],
    params: &SmoothParams,
    lim: &Limits,
) -> Track {
    let spacing = params.spacing_for(view.cell);
    let start_heading =
        if keys.len() > 1 { (keys[1].1 - keys[0].1).atan2(keys[1].0 - keys[0].0) } else { 0.0 };
    let mut track = Track::start(keys[0], start_heading);
    let mut cur = keys[0];
    let m = keys.len();
    for i in 1..m.saturating_sub(1) {
        match fit_corner(view, keys, i, params, lim) {
            Ok(None) => {}
            Ok(Some((samples, reference))) => {
                push_line(view, &mut track, cur, samples[0].p, spacing);
                cur = samples[samples.len() - 1].p;
                track.push(&samples, reference);
            }
            Err(()) => {
                push_line(view, &mut track, cur, keys[i], spacing);
                cur = keys[i];
            }
        }
    }
    if m > 1 {
        push_line(view, &mut track, cur, keys[m - 1], spacing);
    }
    track
}

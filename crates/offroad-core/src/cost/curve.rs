//! The curve integral of D4 (the look-ahead reading, see [`crate::cost`]):
//! polylines and smoothed curves integrated exactly cell by cell, the heading
//! extremes and breaches along them, and the wrappers the smoothers' cost
//! checks call.

use super::traverse::{first_cell, pieces, Line, Piece, TOL};
use super::{climb_between, cost_per_m};
use crate::geom::Point;
use crate::heading::{Gradient, Heading};
use crate::terrain::TerrainView;

/// The costs and planar length of a curve (a polyline).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveCosts {
    /// The D4 terrain integral; infinite when a rate cell is impassable or
    /// its cost is not a finite number.
    pub terrain: f64,
    /// The risk integral `∫ P ds` (same rate cells).
    pub risk: f64,
    /// Planar length, metres.
    pub length_m: f64,
}

/// The climb along the sequence of rate cells: the previous position is one
/// cell, or the two sides of a run along a grid line (each side followed
/// along the run, the two averaged).
enum Prev {
    One(usize),
    Two(usize, usize, Line),
}

/// The climb of the position `next` after `prev` (half/half on runs).
fn climb_step(view: &TerrainView<'_>, prev: &Prev, next: &Prev) -> f64 {
    let c = |a: usize, b: usize| climb_between(view, a, b);
    match (prev, next) {
        (Prev::One(p), Prev::One(b)) => c(*p, *b),
        (Prev::Two(a, b, _), Prev::One(n)) => 0.5 * (c(*a, *n) + c(*b, *n)),
        (Prev::One(p), Prev::Two(a, b, _)) => 0.5 * (c(*p, *a) + c(*p, *b)),
        (Prev::Two(pa, pb, pl), Prev::Two(a, b, l)) if pl == l => 0.5 * (c(*pa, *a) + c(*pb, *b)),
        (Prev::Two(pa, pb, _), Prev::Two(a, b, _)) => {
            0.25 * (c(*pa, *a) + c(*pa, *b) + c(*pb, *a) + c(*pb, *b))
        }
    }
}

/// The parameter interval `[t0, t1]` of `a + t·(b − a)`, `t ∈ [0, 1]`, inside
/// the closed rectangle `[0, cols] × [0, rows]` (cell units), if it has a
/// positive length.
fn clip(a: (f64, f64), b: (f64, f64), rows: f64, cols: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for (x0, x1, top) in [(a.0, b.0, cols), (a.1, b.1, rows)] {
        let d = x1 - x0;
        if d == 0.0 {
            if !(0.0..=top).contains(&x0) {
                return None;
            }
            continue;
        }
        let (ta, tb) = (-x0 / d, (top - x0) / d);
        lo = lo.max(ta.min(tb));
        hi = hi.min(ta.max(tb));
    }
    (hi - lo > TOL).then_some((lo, hi))
}

/// [`curve_costs`] with the rate of a cell for a heading given by `rate(i,
/// (u_x, u_y))` (`inf` = not drivable).
pub(crate) fn curve_costs_with(
    view: &TerrainView<'_>,
    pts: &[Point],
    rate: impl Fn(usize, (f64, f64)) -> f64,
) -> Option<CurveCosts> {
    let (dx, dy) = (view.cell.dx, view.cell.dy);
    let shape = view.shape;
    let inside = |r: isize, c: isize| shape.contains(r, c);
    let units = |p: Point| (p.0 / dx, -p.1 / dy);
    let &p0 = pts.first()?;
    // Every point on the closed map (so a segment crosses at most rows + cols lines).
    let on_map = |(u, v): (f64, f64)| {
        let tol = TOL * (shape.rows.max(shape.cols) as f64).max(1.0);
        (-tol..=shape.cols as f64 + tol).contains(&u) && (-tol..=shape.rows as f64 + tol).contains(&v)
    };
    if !pts.iter().all(|&p| on_map(units(p))) {
        return None;
    }
    let (u0, v0) = units(p0);
    let mut prev = Prev::One(shape.idx(first_cell(u0, v0, inside)?));
    let (mut terrain, mut risk, mut length_m) = (0.0, 0.0, 0.0);
    let idx = |r: isize, c: isize| r as usize * shape.cols + c as usize;
    for w in pts.windows(2) {
        let (ex, ey) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
        let len = (ex * ex + ey * ey).sqrt();
        if len == 0.0 {
            continue;
        }
        if !len.is_finite() {
            return None;
        }
        let heading = (ex / len, ey / len);
        let h = 0.5 / (heading.0.abs() / dx).max(heading.1.abs() / dy);
        let (a, b) = (units(w[0]), units(w[1]));
        let shift = (h * heading.0 / dx, -h * heading.1 / dy);
        let (sa, sb) = ((a.0 + shift.0, a.1 + shift.1), (b.0 + shift.0, b.1 + shift.1));
        // Parameter spans: look-ahead on the map (the shifted segment), else
        // the point's own cell (the segment itself).
        let mut spans = [(0.0, 1.0, false); 3];
        let n = match clip(sa, sb, shape.rows as f64, shape.cols as f64) {
            None => 1,
            Some((t0, t1)) => {
                let mut n = 0;
                for span in [(0.0, t0, false), (t0, t1, true), (t1, 1.0, false)] {
                    if span.1 - span.0 > TOL {
                        spans[n] = span;
                        n += 1;
                    }
                }
                n
            }
        };
        for &(ta, tb, shifted) in &spans[..n] {
            let (p, q) = if shifted { (sa, sb) } else { (a, b) };
            let at = |t: f64| (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
            let ok = pieces(at(ta), at(tb), (tb - ta) * len, inside, |piece| {
                let next = match piece {
                    Piece::One(r, c, l) => {
                        let i = idx(r, c);
                        terrain += l * rate(i, heading);
                        risk += l * view.potential[i];
                        Prev::One(i)
                    }
                    Piece::Two((r0, c0), (r1, c1), l, line) => {
                        let (i, j) = (idx(r0, c0), idx(r1, c1));
                        terrain += 0.5 * l * (rate(i, heading) + rate(j, heading));
                        risk += 0.5 * l * (view.potential[i] + view.potential[j]);
                        Prev::Two(i, j, line)
                    }
                };
                terrain += climb_step(view, &prev, &next);
                prev = next;
            });
            if !ok {
                return None;
            }
        }
        length_m += len;
    }
    Some(CurveCosts { terrain, risk, length_m })
}

/// The rate of a cell the vehicle drives on: [`cost_per_m`], infinite on an
/// impassable cell or when it is not a finite number.
#[inline]
fn driven_rate(view: &TerrainView<'_>, i: usize) -> f64 {
    let w = cost_per_m(view, i);
    if view.passable(i) && w.is_finite() {
        w
    } else {
        f64::INFINITY
    }
}

/// The D4 integral of the polyline through `pts` (local metric frame, D1)
/// under the look-ahead reading (module docs); `None` when a point is off
/// the map. The terrain cost is infinite when the path drives on an
/// impassable cell.
pub fn curve_costs(view: &TerrainView<'_>, pts: &[Point]) -> Option<CurveCosts> {
    curve_costs_with(view, pts, |i, _| driven_rate(view, i))
}

/// [`curve_costs`] for a vehicle with heading limits: the roll penalty is
/// added to the rate of each rate cell for the segment's heading.
pub fn curve_costs_heading(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    pts: &[Point],
) -> Option<CurveCosts> {
    match heading {
        None => curve_costs(view, pts),
        Some(h) => curve_costs_with(view, pts, |i, u| driven_rate(view, i) + h.roll_rate(i, u)),
    }
}

/// The largest pitch up, pitch down and roll (percent, each ≥ 0) that the
/// polyline through `pts` meets: over the cells each segment crosses with a
/// positive length (both sides of a run along a grid line), for that
/// segment's heading ([`crate::heading`]); `None` when it leaves the map.
pub fn heading_extremes(view: &TerrainView<'_>, gradient: &Gradient<'_>, pts: &[Point]) -> Option<[f64; 3]> {
    let (dx, dy) = (view.cell.dx, view.cell.dy);
    let shape = view.shape;
    let mut out = [0.0f64; 3];
    for w in pts.windows(2) {
        let (ex, ey) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
        let len = (ex * ex + ey * ey).sqrt();
        if len == 0.0 {
            continue;
        }
        let u = (ex / len, ey / len);
        let mut visit = |r: isize, c: isize| {
            let i = r as usize * shape.cols + c as usize;
            let (pitch, roll) = crate::heading::pitch_roll(gradient.east[i], gradient.north[i], u);
            out = [out[0].max(pitch), out[1].max(-pitch), out[2].max(roll)];
        };
        let (a, b) = ((w[0].0 / dx, -w[0].1 / dy), (w[1].0 / dx, -w[1].1 / dy));
        let ok = pieces(
            a,
            b,
            len,
            |r, c| shape.contains(r, c),
            |piece| match piece {
                Piece::One(r, c, _) => visit(r, c),
                Piece::Two((r0, c0), (r1, c1), ..) => {
                    visit(r0, c0);
                    visit(r1, c1);
                }
            },
        );
        if !ok {
            return None;
        }
    }
    Some(out)
}

/// A heading limit a curve breaks ([`heading_violations`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeadingLimitKind {
    /// The pitch uphill exceeds `max_pitch_up_percent`.
    PitchUp,
    /// The pitch downhill exceeds `max_pitch_down_percent`.
    PitchDown,
    /// The roll exceeds `max_roll_percent`.
    Roll,
}

/// Every breach of the vehicle's heading limits along the polyline through
/// `pts`: for each segment `pts[i] → pts[i+1]` whose crossed cells
/// ([`heading_extremes`]) exceed a limit, `(i + 1, kind, value, limit)`
/// (percent). Empty when no limit is on; a segment off the map is skipped
/// (the caller reports it as a collision).
pub fn heading_violations(
    view: &TerrainView<'_>,
    heading: &Heading<'_>,
    pts: &[Point],
) -> Vec<(usize, HeadingLimitKind, f64, f64)> {
    let lim = heading.limits;
    let mut out = Vec::new();
    if !lim.limits_on() {
        return out;
    }
    for (i, w) in pts.windows(2).enumerate() {
        let Some([up, down, roll]) = heading_extremes(view, &heading.gradient, w) else { continue };
        let checks = [
            (HeadingLimitKind::PitchUp, up, lim.max_pitch_up_percent),
            (HeadingLimitKind::PitchDown, down, lim.max_pitch_down_percent),
            (HeadingLimitKind::Roll, roll, lim.max_roll_percent),
        ];
        for (kind, value, limit) in checks {
            if let Some(limit) = limit.filter(|&m| value > m) {
                out.push((i + 1, kind, value, limit));
            }
        }
    }
    out
}

/// D4 terrain cost and planar length of the polyline through `pts`
/// ([`curve_costs`]; infinite cost off the map), for the smoothers' cost
/// checks (D11 test 3, D12). `_step_m` is the former sampling step: the
/// integral is exact, so it is not used.
pub(crate) fn polyline_cost(view: &TerrainView<'_>, pts: &[Point], _step_m: f64) -> (f64, f64) {
    match curve_costs(view, pts) {
        Some(c) => (c.terrain, c.length_m),
        None => (f64::INFINITY, pts.windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).sum()),
    }
}

//! The terrain cost model of D4, in one place. Every caller prices driving
//! with these functions and none writes the formula out again: the planners
//! (their `g`, the exact engine's per-move links), the re-sum of a planned
//! path, the smoothers' cost checks (D11 test 3, D12) and the metrics (D13).
//!
//! Driving one metre on cell `c` costs its *rate* `w(c) = surface_cost·sec θ`
//! (the surface resistance `C·f_r`, stretched by the slope into metres over
//! the ground) and carries the risk `P(c)` (D6); entering cell `b` from cell
//! `a` adds the *climb* `k0(b)·max(0, H(b) − H(a))` (Eq. 10 and 6).
//!
//! - A grid move `a → b` (any offset) crosses the cells `c_0 = a, …, c_m = b`
//!   with lengths `L_0 … L_m` ([`MoveCells`], an exact traversal in
//!   `traverse`). It costs `(L_0 + L_m)·w(b) + Σ_{0<i<m} L_i·w(c_i) +
//!   Σ_{i≥1} climb(c_{i−1} → c_i)` ([`move_cost`]): a unit move costs the
//!   paper's D4 to the bit, a straight two-cell move exactly its two unit
//!   moves, a knight move what it crosses.
//! - A polyline or a curve ([`curve_costs`]) pays the same rule as one path
//!   integral: at a point `p` driven with heading `u` the rate is that of the
//!   cell containing the look-ahead point `p + h(u)·u`, `h(u) = 0.5 /
//!   max(|u_x|/dx, |u_y|/dy)` (the distance from a cell's centre to its
//!   boundary along `u`), or of the cell containing `p` where the look-ahead
//!   point is off the map; each segment's shifted copy is integrated exactly
//!   cell by cell, and the climb is summed over the sequence of rate cells
//!   from the cell of the first point. On cell centres this is the grid rule,
//!   and cutting a segment into collinear pieces does not change it.
//!
//! The risk term of `J = terrain + risk_weight·risk` is charged with the same
//! lengths, at `P` instead of `w`.

mod traverse;

pub use traverse::MoveCells;

use crate::geom::Point;
use crate::grid::Cell;
use crate::heading::{Gradient, Heading};
use crate::terrain::TerrainView;
use traverse::{first_cell, pieces, Line, Piece, TOL};

/// `sec θ` (the 3D stretch of a metre of ground, Eq. 10); exactly 1 on level
/// ground without calling `cos` (equal to `1 / cos θ` to the bit either way:
/// the planners call it once per move or per cell).
#[inline]
pub fn sec(theta: f64) -> f64 {
    if theta == 0.0 {
        1.0
    } else {
        1.0 / theta.cos()
    }
}

/// The per-metre cost (rate) of driving on cell `i` (row-major): `surface_cost·sec θ`.
#[inline]
pub fn cost_per_m(view: &TerrainView<'_>, i: usize) -> f64 {
    view.surface_cost[i] * sec(view.theta[i])
}

/// The climb term of Eq. (6): `k0·rise_m` uphill, 0 on the level, downhill
/// and for an unknown rise (NaN, from a nodata elevation).
#[inline]
pub fn climb_cost(k0: f64, rise_m: f64) -> f64 {
    if rise_m > 0.0 {
        k0 * rise_m
    } else {
        0.0
    }
}

/// D4 cost of a one-cell step of `d_m` metres charged on a cell of rate
/// `per_m` and climb penalty `k0`, on ground rising by `rise_m`:
/// `per_m·d + k0·max(0, rise)` (the unit-move form of [`move_cost`]; the
/// baselines pass their own rate).
#[inline]
pub fn charged_step_cost(per_m: f64, d_m: f64, k0: f64, rise_m: f64) -> f64 {
    per_m * d_m + climb_cost(k0, rise_m)
}

/// The climb entering cell `b` from cell `a` (row-major): `k0(b)·max(0, H(b) − H(a))`.
#[inline]
fn climb_between(view: &TerrainView<'_>, a: usize, b: usize) -> f64 {
    climb_cost(view.slope_penalty[b], view.elevation[b] - view.elevation[a])
}

/// A grid move compiled for one raster: its links `c_1 … c_m` as row-major
/// index offsets from the start cell, each with the metres charged on it
/// ([`MoveCells::charged`]: the end cell also pays the start cell's share).
#[derive(Debug, Clone, PartialEq)]
pub struct Links {
    /// `(index offset, charged metres)` of `c_1 … c_m`; the last is the end cell.
    pub links: Vec<(isize, f64)>,
    /// The move's length, metres.
    pub dist_m: f64,
    /// Its unit heading (local frame), for the heading limits.
    pub heading: (f64, f64),
}

impl Links {
    /// The links of the move `(dr, dc)` on a raster of `cols` columns.
    pub fn new(cells: &MoveCells, cols: usize) -> Self {
        let cols = cols as isize;
        Self {
            links: cells.charged().into_iter().map(|((r, c), len)| (r * cols + c, len)).collect(),
            dist_m: cells.dist_m,
            heading: cells.heading,
        }
    }
}

/// Rate metres and climb of a move from cell `a` along `links`, with the
/// rate of each cell given by `rate`: `Σ charged·rate(c_i)` (the end cell
/// first, so a unit move is `rate(b)·d + climb` to the bit) `+ Σ climb`.
#[inline]
fn links_cost(view: &TerrainView<'_>, a: usize, links: &[(isize, f64)], rate: impl Fn(usize) -> f64) -> f64 {
    let at = |o: isize| a.wrapping_add_signed(o);
    let Some((&(end, end_len), inner)) = links.split_last() else { return 0.0 };
    let mut cost = rate(at(end)) * end_len;
    for &(o, len) in inner {
        cost += rate(at(o)) * len;
    }
    let mut prev = a;
    for &(o, _) in links {
        cost += climb_between(view, prev, at(o));
        prev = at(o);
    }
    cost
}

/// D4 terrain cost of the grid move from cell `a` (row-major) along its
/// compiled `links` (D4: every crossed cell paid for the length inside it,
/// the start cell's share at the end cell's rate, the climb over the
/// crossed cells). The caller checks that the move is allowed.
#[inline]
pub fn move_cost(view: &TerrainView<'_>, a: usize, links: &Links) -> f64 {
    links_cost(view, a, &links.links, |i| cost_per_m(view, i))
}

/// What driving a grid move costs a vehicle with heading limits: `None` when
/// a cell it crosses (start and end included) breaks a limit for the move's
/// heading, else [`move_cost`] with the roll penalty added to the rate of
/// each charged cell ([`crate::heading`]). Without `heading`, [`move_cost`].
#[inline]
pub fn driven_move_cost(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    a: usize,
    links: &Links,
) -> Option<f64> {
    let Some(h) = heading else { return Some(move_cost(view, a, links)) };
    let u = links.heading;
    if h.limits.limits_on()
        && !(h.allows(a, u) && links.links.iter().all(|&(o, _)| h.allows(a.wrapping_add_signed(o), u)))
    {
        return None;
    }
    Some(links_cost(view, a, &links.links, |i| cost_per_m(view, i) + h.roll_rate(i, u)))
}

/// The risk of the same move: `Σ charged·P(c_i)` (D6).
#[inline]
pub fn move_risk(view: &TerrainView<'_>, a: usize, links: &Links) -> f64 {
    let Some((&(end, end_len), inner)) = links.links.split_last() else { return 0.0 };
    let mut risk = view.potential[a.wrapping_add_signed(end)] * end_len;
    for &(o, len) in inner {
        risk += view.potential[a.wrapping_add_signed(o)] * len;
    }
    risk
}

/// The costs of a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathCosts {
    /// `Σ` D4 terrain cost.
    pub terrain: f64,
    /// `∫ P ds` with the same lengths.
    pub risk: f64,
    /// `terrain + risk_weight·risk`.
    pub j: f64,
}

/// [`move_cost`] and [`move_risk`] summed over the moves of the grid path
/// `cells` (any offsets, every cell on the map), whatever planner made it.
pub fn path_costs(view: &TerrainView<'_>, cells: &[Cell], risk_weight: f64) -> PathCosts {
    path_costs_heading(view, None, cells, risk_weight)
}

/// [`path_costs`] for a vehicle with heading limits: each move's terrain
/// cost includes the roll penalty ([`driven_move_cost`]; a move that breaks a
/// limit is priced without the check, its cost is still defined).
pub fn path_costs_heading(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    cells: &[Cell],
    risk_weight: f64,
) -> PathCosts {
    let mut terrain = 0.0;
    let mut risk = 0.0;
    for w in cells.windows(2) {
        let (dr, dc) = (w[1].0 as isize - w[0].0 as isize, w[1].1 as isize - w[0].1 as isize);
        let links = Links::new(&MoveCells::new(dr, dc, view.cell), view.shape.cols);
        let a = view.shape.idx(w[0]);
        terrain += match heading {
            None => move_cost(view, a, &links),
            Some(h) => {
                links_cost(view, a, &links.links, |i| cost_per_m(view, i) + h.roll_rate(i, links.heading))
            }
        };
        risk += move_risk(view, a, &links);
    }
    PathCosts { terrain, risk, j: terrain + risk_weight * risk }
}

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

/// Cost per metre of [`polyline_cost`] (0 for a zero-length polyline).
pub(crate) fn polyline_cost_per_m(view: &TerrainView<'_>, pts: &[Point], step_m: f64) -> f64 {
    let (c, l) = polyline_cost(view, pts, step_m);
    if l > 0.0 {
        c / l
    } else {
        0.0
    }
}

/// Cost per metre of the polyline through consecutive dense samples (the
/// same integral as [`polyline_cost_per_m`]).
pub(crate) fn samples_cost_per_m(view: &TerrainView<'_>, pts: &[Point]) -> f64 {
    polyline_cost_per_m(view, pts, 0.0)
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;
    use crate::geom::cell_center;
    use crate::grid::{CellSize, GridShape};
    use crate::rng::SplitMix64;

    /// Owned random layers of a small map.
    struct Map {
        shape: GridShape,
        cell: CellSize,
        elev: Vec<f64>,
        theta: Vec<f64>,
        imp: Vec<bool>,
        surf: Vec<f64>,
        k0: Vec<f64>,
        pot: Vec<f64>,
    }

    impl Map {
        fn random(rows: usize, cols: usize, cell: CellSize, seed: u64) -> Self {
            let mut rng = SplitMix64::new(seed);
            let n = rows * cols;
            let mut draw =
                |lo: f64, hi: f64| -> Vec<f64> { (0..n).map(|_| lo + (hi - lo) * rng.next_f64()).collect() };
            Self {
                shape: GridShape::new(rows, cols),
                cell,
                elev: draw(0.0, 5.0),
                theta: draw(0.0, 0.4),
                imp: vec![false; n],
                surf: draw(1.0, 9.0),
                k0: draw(0.0, 4.0),
                pot: draw(0.0, 2.0),
            }
        }
        fn view(&self) -> TerrainView<'_> {
            TerrainView {
                shape: self.shape,
                cell: self.cell,
                elevation: &self.elev,
                theta: &self.theta,
                impassable: &self.imp,
                surface_cost: &self.surf,
                slope_penalty: &self.k0,
                potential: &self.pot,
            }
        }
    }

    fn cost_of(v: &TerrainView<'_>, a: Cell, b: Cell) -> f64 {
        path_costs(v, &[a, b], 0.0).terrain
    }

    fn w(v: &TerrainView<'_>, c: Cell) -> f64 {
        cost_per_m(v, v.shape.idx(c))
    }

    fn climb(v: &TerrainView<'_>, a: Cell, b: Cell) -> f64 {
        climb_between(v, v.shape.idx(a), v.shape.idx(b))
    }

    #[test]
    fn a_unit_move_costs_the_papers_d4_to_the_bit() {
        let map = Map::random(4, 5, CellSize::new(2.0, 1.5).unwrap(), 1);
        let v = map.view();
        for (a, b) in [((1, 1), (1, 2)), ((1, 1), (2, 2)), ((2, 3), (1, 2)), ((0, 0), (1, 0))] {
            let (ia, ib) = (v.shape.idx(a), v.shape.idx(b));
            let d = v.cell.dist_m(a, b);
            let d4 = charged_step_cost(
                cost_per_m(&v, ib),
                d,
                v.slope_penalty[ib],
                v.elevation[ib] - v.elevation[ia],
            );
            assert_eq!(cost_of(&v, a, b).to_bits(), d4.to_bits(), "{a:?} -> {b:?}");
            assert_eq!(path_costs(&v, &[a, b], 0.0).risk.to_bits(), (v.potential[ib] * d).to_bits());
        }
        assert_eq!((sec(0.0), sec(-0.0)), (1.0, 1.0));
        assert_eq!(sec(0.5).to_bits(), (1.0 / 0.5f64.cos()).to_bits());
        assert_eq!(
            (climb_cost(7.0, 2.0), climb_cost(7.0, -2.0), climb_cost(7.0, f64::NAN)),
            (14.0, 0.0, 0.0)
        );
    }

    #[test]
    fn a_straight_two_cell_move_costs_its_two_unit_moves() {
        let map = Map::random(5, 5, CellSize::new(2.0, 1.5).unwrap(), 2);
        let v = map.view();
        for (a, m, b) in [((2, 0), (2, 1), (2, 2)), ((4, 3), (3, 3), (2, 3)), ((0, 0), (1, 1), (2, 2))] {
            let two = cost_of(&v, a, b);
            let units = cost_of(&v, a, m) + cost_of(&v, m, b);
            assert!((two - units).abs() < 1e-12 * units, "{a:?} -> {b:?}: {two} vs {units}");
        }
    }

    /// The knight move (2, 1) on unit cells: a quarter of its length in each
    /// of (0,0), (1,0), (1,1), (2,1); the start's quarter at the end's rate.
    #[test]
    fn a_knight_move_pays_what_it_crosses() {
        let map = Map::random(4, 4, CellSize::square(1.0).unwrap(), 3);
        let v = map.view();
        let (a, b) = ((0, 1), (2, 2));
        let q = 5f64.sqrt() / 4.0;
        let want = 2.0 * q * w(&v, b)
            + q * w(&v, (1, 1))
            + q * w(&v, (1, 2))
            + climb(&v, a, (1, 1))
            + climb(&v, (1, 1), (1, 2))
            + climb(&v, (1, 2), b);
        assert!((cost_of(&v, a, b) - want).abs() < 1e-12, "{} vs {want}", cost_of(&v, a, b));
        // (2, 2) on 2 m × 1 m cells: half its length in (1, 1), half on the end.
        let map = Map::random(3, 3, CellSize::new(2.0, 1.0).unwrap(), 4);
        let v = map.view();
        let d = 20f64.sqrt();
        let want = 0.5 * d * w(&v, (2, 2))
            + 0.5 * d * w(&v, (1, 1))
            + climb(&v, (0, 0), (1, 1))
            + climb(&v, (1, 1), (2, 2));
        assert!((cost_of(&v, (0, 0), (2, 2)) - want).abs() < 1e-12);
    }

    /// On cell centres the curve integral is the grid rule, for any moves.
    #[test]
    fn the_curve_integral_on_centres_is_the_grid_rule() {
        for seed in 0..20 {
            let map = Map::random(7, 6, CellSize::new(1.5, 2.5).unwrap(), 10 + seed);
            let v = map.view();
            let mut rng = SplitMix64::new(seed);
            let mut cells = vec![(3, 3)];
            for _ in 0..12 {
                let &(r, c) = cells.last().unwrap();
                let (dr, dc) = ((rng.next_f64() * 5.0) as isize - 2, (rng.next_f64() * 5.0) as isize - 2);
                if v.shape.contains(r as isize + dr, c as isize + dc) {
                    cells.push(((r as isize + dr) as usize, (c as isize + dc) as usize));
                }
            }
            let grid = path_costs(&v, &cells, 0.0);
            let pts: Vec<Point> = cells.iter().map(|&c| cell_center(c, v.cell)).collect();
            let curve = curve_costs(&v, &pts).unwrap();
            assert!((grid.terrain - curve.terrain).abs() < 1e-9 * grid.terrain.max(1.0), "{cells:?}");
            assert!((grid.risk - curve.risk).abs() < 1e-9 * grid.risk.max(1.0));
        }
    }

    /// Cutting segments into collinear pieces changes nothing.
    #[test]
    fn the_curve_integral_is_subdivision_invariant() {
        let map = Map::random(8, 9, CellSize::new(1.0, 1.7).unwrap(), 7);
        let v = map.view();
        let mut rng = SplitMix64::new(9);
        for _ in 0..50 {
            let mut pick = || (0.01 + rng.next_f64() * 8.98, -(0.01 + rng.next_f64() * 13.58));
            let pts = [pick(), pick(), pick()];
            let whole = curve_costs(&v, &pts).unwrap();
            let mut cut = vec![pts[0]];
            for w in pts.windows(2) {
                for k in 1..=7 {
                    let t = f64::from(k) / 7.0;
                    cut.push((w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1)));
                }
            }
            let pieces = curve_costs(&v, &cut).unwrap();
            assert!((whole.terrain - pieces.terrain).abs() < 1e-9 * whole.terrain, "{pts:?}");
            assert!((whole.risk - pieces.risk).abs() < 1e-9 * whole.risk.max(1.0));
            assert!((whole.length_m - pieces.length_m).abs() < 1e-9 * whole.length_m);
        }
    }

    /// A segment along a grid line pays half of each side, climbs half from
    /// each side, and a point off the map has no cost.
    #[test]
    fn a_boundary_run_is_charged_half_and_half() {
        let map = Map::random(3, 3, CellSize::new(2.0, 1.0).unwrap(), 5);
        let v = map.view();
        // Along x = 2 m (the line between columns 0 and 1) from y = −0.5 to
        // −1.5, heading south: look-ahead h = 0.5 m, so the rate cells are the
        // two sides of row 1 (the shifted segment runs y ∈ [−1, −2]).
        let c = curve_costs(&v, &[(2.0, -0.5), (2.0, -1.5)]).unwrap();
        let want = 0.5 * (w(&v, (1, 0)) + w(&v, (1, 1)))
            + 0.5 * (climb(&v, (0, 0), (1, 0)) + climb(&v, (0, 0), (1, 1)));
        assert!((c.terrain - want).abs() < 1e-12, "{} vs {want}", c.terrain);
        let p = 0.5 * (v.potential[3] + v.potential[4]);
        assert!((c.risk - p).abs() < 1e-12);
        assert!(curve_costs(&v, &[(7.0, -0.5), (1.0, -0.5)]).is_none());
        assert!(curve_costs(&v, &[(1.0, -0.5), (1e300, -0.5)]).is_none());
        assert_eq!(polyline_cost(&v, &[(1.0, -0.5), (7.0, -0.5)], 0.25), (f64::INFINITY, 6.0));
    }

    /// The look-ahead leaves the map at the last cell of a path heading out:
    /// that part is charged on the point's own cell.
    #[test]
    fn off_map_look_ahead_uses_the_points_cell() {
        let map = Map::random(1, 3, CellSize::square(1.0).unwrap(), 6);
        let v = map.view();
        // From the centre of (0, 1) to the east edge: 0.5 m, look-ahead off
        // the map after the first 0 m … the shifted segment starts at x = 2.
        let c = curve_costs(&v, &[(1.5, -0.5), (3.0, -0.5)]).unwrap();
        let want = 1.0 * w(&v, (0, 2)) + 0.5 * w(&v, (0, 2)) + climb(&v, (0, 1), (0, 2));
        assert!((c.terrain - want).abs() < 1e-12, "{} vs {want}", c.terrain);
    }

    #[test]
    fn impassable_rate_cells_are_infinite() {
        let mut map = Map::random(1, 3, CellSize::square(1.0).unwrap(), 8);
        map.imp[2] = true;
        let v = map.view();
        let pts = [cell_center((0, 0), v.cell), cell_center((0, 1), v.cell)];
        assert!(curve_costs(&v, &pts).unwrap().terrain.is_finite());
        let pts = [cell_center((0, 1), v.cell), cell_center((0, 2), v.cell)];
        assert_eq!(curve_costs(&v, &pts).unwrap().terrain, f64::INFINITY);
        assert_eq!(samples_cost_per_m(&v, &pts), f64::INFINITY);
        assert_eq!(polyline_cost_per_m(&v, &pts[..1], 1.0), 0.0);
    }
}

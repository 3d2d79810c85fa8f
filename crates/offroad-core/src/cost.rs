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

mod curve;
mod traverse;

pub(crate) use curve::polyline_cost;
pub use curve::{
    curve_costs, curve_costs_heading, heading_extremes, heading_violations, CurveCosts, HeadingLimitKind,
};
pub use traverse::MoveCells;

use crate::grid::Cell;
use crate::heading::Heading;
use crate::terrain::TerrainView;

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
pub(crate) fn climb_between(view: &TerrainView<'_>, a: usize, b: usize) -> f64 {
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

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;
    use crate::geom::{cell_center, Point};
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
        assert_eq!(polyline_cost(&v, &pts, 0.0).0, f64::INFINITY);
        assert_eq!(polyline_cost(&v, &pts[..1], 1.0), (0.0, 0.0));
    }
}

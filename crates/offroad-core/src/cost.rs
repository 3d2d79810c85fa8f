//! The terrain cost model of D4, in one place. Every caller prices driving
//! with these functions and none writes the formula out again: the planners
//! (their `g`, the exact engine's per-cell factors), the re-sum of a planned
//! path, the smoothers' cost checks (D11 test 3, D12) and the metrics (D13).
//!
//! The move `a → b` of `d` metres costs
//! `surface_cost(b)·sec θ(b)·d + k0(b)·max(0, H(b) − H(a))` (Eq. 10 and 6):
//! the *per-metre cost* of the cell the move is charged on (its surface
//! resistance `C·f_r`, stretched by the slope into metres over the ground)
//! times the length, plus the *climb term* (`k0` of that cell per metre of
//! rise). A grid move is charged on its end cell; a sampled curve step by
//! step on the cell under each step's end, with bilinear elevations. The
//! risk term `P(b)·d` of `J = D4 + risk_weight·risk` (D6) is charged the same
//! way.
//!
//! The API is "the cost of a move `a → b`" ([`move_cost`], [`step_cost`],
//! [`point_step_cost`], all of the form [`charged_step_cost`]) and "the
//! per-metre cost of a cell" ([`cost_per_m`]), so a change of the model
//! (e.g. charging every cell a long move crosses) is made here.

use crate::geom::{elevation_at, index_at, Point};
use crate::grid::Cell;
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

/// The per-metre cost of driving on cell `i` (row-major): `surface_cost·sec θ`.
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

/// D4 cost of a step of `d_m` metres charged on a cell of per-metre cost
/// `per_m` and climb penalty `k0`, on ground rising by `rise_m`:
/// `per_m·d + k0·max(0, rise)`. Every step cost of the crate has this form
/// (the exact engine passes its cached per-metre factors).
#[inline]
pub fn charged_step_cost(per_m: f64, d_m: f64, k0: f64, rise_m: f64) -> f64 {
    per_m * d_m + climb_cost(k0, rise_m)
}

/// D4 cost of a step of `d_m` metres charged on cell `b` (row-major) whose
/// ground rises by `rise_m`: `surface_cost[b]·sec θ[b]·d + k0[b]·max(0, rise)`.
#[inline]
pub fn step_cost(view: &TerrainView<'_>, b: usize, d_m: f64, rise_m: f64) -> f64 {
    charged_step_cost(cost_per_m(view, b), d_m, view.slope_penalty[b], rise_m)
}

/// D4 cost of the grid move `a → b` (row-major indices) of `d_m` metres
/// between the cell centres: [`step_cost`] with the rise `H[b] − H[a]`.
#[inline]
pub fn move_cost(view: &TerrainView<'_>, a: usize, b: usize, d_m: f64) -> f64 {
    step_cost(view, b, d_m, view.elevation[b] - view.elevation[a])
}

/// The risk term of a step of `d_m` metres charged on cell `b`: `P(b)·d` (D6).
#[inline]
pub fn risk_cost(view: &TerrainView<'_>, b: usize, d_m: f64) -> f64 {
    view.potential[b] * d_m
}

/// [`step_cost`] of a step the vehicle drives: infinite when `b` is
/// impassable or the cost is not a finite number (e.g. θ at π/2).
#[inline]
pub fn driven_step_cost(view: &TerrainView<'_>, b: usize, d_m: f64, rise_m: f64) -> f64 {
    let cost = step_cost(view, b, d_m, rise_m);
    if view.passable(b) && cost.is_finite() {
        cost
    } else {
        f64::INFINITY
    }
}

/// D4 cost of the straight step `p → q` of a curve (local metric frame, D1)
/// with elevations `zp`, `zq`, charged on the cell under `q`
/// ([`driven_step_cost`]; infinite off the map).
pub fn point_step_cost(view: &TerrainView<'_>, p: Point, q: Point, zp: f64, zq: f64) -> f64 {
    let Some(b) = index_at(view, q) else { return f64::INFINITY };
    let d = ((q.0 - p.0).powi(2) + (q.1 - p.1).powi(2)).sqrt();
    driven_step_cost(view, b, d, zq - zp)
}

/// The costs of a grid path, re-summed over its moves whatever planner made it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathCosts {
    /// `Σ` D4 move cost.
    pub terrain: f64,
    /// `Σ P(b)·d`.
    pub risk: f64,
    /// `terrain + risk_weight·risk`.
    pub j: f64,
}

/// [`move_cost`] and [`risk_cost`] summed over the moves of `cells`, from the start.
pub fn path_costs(view: &TerrainView<'_>, cells: &[Cell], risk_weight: f64) -> PathCosts {
    let mut terrain = 0.0;
    let mut risk = 0.0;
    for w in cells.windows(2) {
        let (a, b) = (view.shape.idx(w[0]), view.shape.idx(w[1]));
        let d = view.cell.dist_m(w[0], w[1]);
        terrain += move_cost(view, a, b, d);
        risk += risk_cost(view, b, d);
    }
    PathCosts { terrain, risk, j: terrain + risk_weight * risk }
}

/// Most cost samples per cell an edge crosses in [`polyline_cost`].
const MAX_STEPS_PER_CELL: f64 = 64.0;

/// Sampled D4 cost and 2D length of the polyline through `pts`, each edge cut
/// into equal steps of at most `step_m`, elevations bilinear (D11 test 3, D12
/// cost check).
pub(crate) fn polyline_cost(view: &TerrainView<'_>, pts: &[Point], step_m: f64) -> (f64, f64) {
    let (mut cost, mut len) = (0.0, 0.0);
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        // At most MAX_STEPS_PER_CELL steps per cell crossed: a metre step on very
        // large or anisotropic cells (the fuzzer's 1e53 m cell) must not run forever.
        let cells_crossed = ((b.0 - a.0).abs() / view.cell.dx).max((b.1 - a.1).abs() / view.cell.dy);
        let cap = (cells_crossed * MAX_STEPS_PER_CELL).ceil().max(1.0);
        let n = ((d / step_m).ceil().min(cap) as usize).max(1);
        let mut prev = a;
        let mut zp = elevation_at(view, a);
        for j in 1..=n {
            let t = j as f64 / n as f64;
            let q = if j == n { b } else { (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)) };
            let zq = elevation_at(view, q);
            cost += point_step_cost(view, prev, q, zp, zq);
            prev = q;
            zp = zq;
        }
        len += d;
    }
    (cost, len)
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

/// Cost per metre along consecutive dense samples (no further subdivision).
pub(crate) fn samples_cost_per_m(view: &TerrainView<'_>, pts: &[Point]) -> f64 {
    let (mut cost, mut len) = (0.0, 0.0);
    let mut zp = pts.first().map_or(0.0, |&p| elevation_at(view, p));
    for w in pts.windows(2) {
        let zq = elevation_at(view, w[1]);
        cost += point_step_cost(view, w[0], w[1], zp, zq);
        len += ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt();
        zp = zq;
    }
    if len > 0.0 {
        cost / len
    } else {
        0.0
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;
    use crate::geom::cell_center;
    use crate::grid::{CellSize, GridShape};

    /// A 1×2 map with 2 m × 1 m cells: heights 0 and 3, θ 0 and 0.5, surface
    /// costs 4 and 5, `k0` 7 and 11, potentials 0.25 and 2.
    struct Two {
        elev: [f64; 2],
        theta: [f64; 2],
        imp: [bool; 2],
        surf: [f64; 2],
        k0: [f64; 2],
        pot: [f64; 2],
    }

    impl Two {
        fn new() -> Self {
            Self {
                elev: [0.0, 3.0],
                theta: [0.0, 0.5],
                imp: [false; 2],
                surf: [4.0, 5.0],
                k0: [7.0, 11.0],
                pot: [0.25, 2.0],
            }
        }
        fn view(&self) -> TerrainView<'_> {
            TerrainView {
                shape: GridShape::new(1, 2),
                cell: CellSize::new(2.0, 1.0).unwrap(),
                elevation: &self.elev,
                theta: &self.theta,
                impassable: &self.imp,
                surface_cost: &self.surf,
                slope_penalty: &self.k0,
                potential: &self.pot,
            }
        }
    }

    #[test]
    fn d4_pays_the_end_cell_and_climbs_only() {
        let two = Two::new();
        let v = two.view();
        // Uphill 0 → 1 over 2 m: 5·2·sec(0.5) + 11·3.
        let up = 5.0 * 2.0 / 0.5f64.cos() + 33.0;
        assert!((move_cost(&v, 0, 1, 2.0) - up).abs() < 1e-12);
        // Downhill 1 → 0: only the surface term at θ = 0.
        assert_eq!(move_cost(&v, 1, 0, 2.0), 8.0);
        assert_eq!((cost_per_m(&v, 0), sec(0.0), sec(-0.0)), (4.0, 1.0, 1.0));
        assert_eq!(sec(0.5).to_bits(), (1.0 / 0.5f64.cos()).to_bits());
        assert_eq!(
            (climb_cost(7.0, 2.0), climb_cost(7.0, -2.0), climb_cost(7.0, f64::NAN)),
            (14.0, 0.0, 0.0)
        );
        assert_eq!(risk_cost(&v, 1, 2.0), 4.0);
        // The path 0 → 1 → 0: D4 up and down, risk 2·2 + 0.25·2, J with weight 2.
        let c = path_costs(&v, &[(0, 0), (0, 1), (0, 0)], 2.0);
        assert_eq!((c.terrain, c.risk), (move_cost(&v, 0, 1, 2.0) + 8.0, 4.5));
        assert_eq!(c.j, c.terrain + 9.0);
    }

    #[test]
    fn driven_steps_are_infinite_on_impassable_cells_and_off_the_map() {
        let mut two = Two::new();
        two.imp[1] = true;
        let v = two.view();
        assert_eq!(driven_step_cost(&v, 0, 2.0, 1.0), 8.0 + 7.0);
        assert_eq!(driven_step_cost(&v, 1, 2.0, 0.0), f64::INFINITY);
        let (a, b) = (cell_center((0, 0), v.cell), cell_center((0, 1), v.cell));
        assert_eq!(point_step_cost(&v, b, a, 3.0, 0.0), 8.0);
        assert_eq!(point_step_cost(&v, a, b, 0.0, 3.0), f64::INFINITY);
        assert_eq!(point_step_cost(&v, a, (-1.0, -0.5), 0.0, 0.0), f64::INFINITY);
    }

    /// On cell centres the sampled cost of a straight edge is the grid move's
    /// D4 when the elevation is linear along it: the climb telescopes, and
    /// every sample after the start lies on the cell it is charged on.
    #[test]
    fn a_sampled_edge_costs_what_the_move_costs() {
        let mut two = Two::new();
        two.surf = [5.0, 5.0];
        two.theta = [0.5, 0.5];
        two.k0 = [11.0, 11.0];
        let v = two.view();
        let (a, b) = (cell_center((0, 0), v.cell), cell_center((0, 1), v.cell));
        // The steps ending before x = 2 m are charged on cell 0, which has the
        // same factors here, so the sum is the move's own cost.
        let (cost, len) = polyline_cost(&v, &[a, b], 0.25);
        assert_eq!(len, 2.0);
        assert!((cost - move_cost(&v, 0, 1, 2.0)).abs() < 1e-12, "{cost}");
        assert!((polyline_cost_per_m(&v, &[a, b], 0.25) - cost / 2.0).abs() < 1e-15);
        let dense: Vec<Point> = (0..=8).map(|k| (1.0 + 0.25 * f64::from(k), -0.5)).collect();
        assert!((samples_cost_per_m(&v, &dense) - cost / 2.0).abs() < 1e-12);
        assert_eq!((polyline_cost_per_m(&v, &[a], 0.25), samples_cost_per_m(&v, &[a])), (0.0, 0.0));
    }
}

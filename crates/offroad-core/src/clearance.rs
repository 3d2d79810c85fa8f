//! The vehicle's footprint against the impassable cells (issue #10 item 6):
//! distances in metres from a point or a segment to the nearest impassable
//! cell's *square* (its edges and corners), not to its centre, so the rule
//! means the same on every cell size and on non-square cells.
//!
//! A feasible path keeps [`crate::params::Vehicle::required_clearance_m`]
//! (`width_m/2 + safety_distance_m`) from every impassable square: a distance
//! at exactly the clearance passes ([`too_close`] is strict, with a 1e-9 m
//! tolerance against rounding). The smoother's filter test 2, its fitting and
//! its re-check ([`segment_clear`], [`segment_clearance_within`]), the
//! metrics' `min_clearance_m` ([`path_clearance`]) and the planners' hazard
//! inflation (`planners/footprint.rs`) all measure with these functions.
//! Cells off the map are not obstacles.

use crate::geom::{point_segment_distance, v_range, Point};
use crate::grid::Cell;
use crate::terrain::TerrainView;

/// Tolerance, metres, of [`too_close`].
const TOLERANCE_M: f64 = 1e-9;

/// True when a distance `d_m` violates the clearance `required_m`:
/// `d < required − 1e-9` (at exactly the clearance a path passes).
#[inline]
pub fn too_close(d_m: f64, required_m: f64) -> bool {
    d_m < required_m - TOLERANCE_M
}

/// The closed square of cell `(r, c)` in the local metric frame of D1:
/// `x ∈ [c·dx, (c+1)·dx]`, `y ∈ [−(r+1)·dy, −r·dy]`.
#[derive(Debug, Clone, Copy)]
struct Square {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Square {
    fn of(view: &TerrainView<'_>, (r, c): Cell) -> Self {
        let (dx, dy) = (view.cell.dx, view.cell.dy);
        Self { x0: c as f64 * dx, x1: (c + 1) as f64 * dx, y0: -((r + 1) as f64) * dy, y1: -(r as f64) * dy }
    }

    /// Distance from `p` to the square (0 inside it).
    fn point_distance(&self, p: Point) -> f64 {
        let ex = (self.x0 - p.0).max(p.0 - self.x1).max(0.0);
        let ey = (self.y0 - p.1).max(p.1 - self.y1).max(0.0);
        ex.hypot(ey)
    }

    /// Does the segment `a → b` meet the closed square? (Liang–Barsky clip.)
    fn meets(&self, a: Point, b: Point) -> bool {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [(-dx, a.0 - self.x0), (dx, self.x1 - a.0), (-dy, a.1 - self.y0), (dy, self.y1 - a.1)] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }

    /// Distance from the segment `a → b` to the square: 0 when they meet,
    /// else the least of the endpoints' distances to the square and the
    /// corners' distances to the segment (two disjoint convex sets are
    /// closest at a vertex of one of them).
    fn segment_distance(&self, a: Point, b: Point) -> f64 {
        if self.meets(a, b) {
            return 0.0;
        }
        let corners = [(self.x0, self.y0), (self.x0, self.y1), (self.x1, self.y0), (self.x1, self.y1)];
        corners
            .iter()
            .map(|&q| point_segment_distance(q, a, b))
            .fold(self.point_distance(a).min(self.point_distance(b)), f64::min)
    }
}

/// The least distance from the segment `a → b` to an impassable square
/// among the cells of the map whose squares can lie within `radius_m` of it
/// (a band around the segment, column by column); `f64::INFINITY` when there
/// is none. Every square within `radius_m` is visited, so a result `≤ radius_m`
/// is the exact distance to the nearest impassable square. With `stop_below`,
/// returns as soon as a distance below it is found.
fn band_min(view: &TerrainView<'_>, a: Point, b: Point, radius_m: f64, stop_below: f64) -> f64 {
    let (dx, dy) = (view.cell.dx, view.cell.dy);
    let (rows, cols) = (view.shape.rows as f64, view.shape.cols as f64);
    let (xmin, xmax) = (a.0.min(b.0), a.0.max(b.0));
    let c_first = ((xmin - radius_m) / dx).floor().max(0.0);
    let c_last = ((xmax + radius_m) / dx).floor().min(cols - 1.0);
    let mut best = f64::INFINITY;
    if c_first > c_last {
        return best;
    }
    for c in c_first as usize..=c_last as usize {
        let (x0, x1) = (c as f64 * dx, (c + 1) as f64 * dx);
        let Some((ylo, yhi)) = v_range(a, b, x0 - radius_m, x1 + radius_m) else { continue };
        // Cell row r spans y ∈ [−(r+1)·dy, −r·dy].
        let r_first = (-(yhi + radius_m) / dy).floor().max(0.0);
        let r_last = (-(ylo - radius_m) / dy).floor().min(rows - 1.0);
        if r_first > r_last {
            continue;
        }
        for r in r_first as usize..=r_last as usize {
            if view.impassable[view.shape.idx((r, c))] {
                best = best.min(Square::of(view, (r, c)).segment_distance(a, b));
                if best < stop_below {
                    return best;
                }
            }
        }
    }
    best
}

/// The distance from the segment `a → b` (a point when `a == b`) to the
/// nearest impassable square, when it is at most `radius_m`; `None` when no
/// impassable square lies that close.
pub fn segment_clearance_within(view: &TerrainView<'_>, a: Point, b: Point, radius_m: f64) -> Option<f64> {
    let d = band_min(view, a, b, radius_m, f64::NEG_INFINITY);
    (d <= radius_m).then_some(d)
}

/// True when no impassable square lies closer than `required_m` to the
/// segment `a → b` ([`too_close`]); always true for `required_m ≤ 0`.
pub fn segment_clear(view: &TerrainView<'_>, a: Point, b: Point, required_m: f64) -> bool {
    required_m <= 0.0 || !too_close(band_min(view, a, b, required_m, required_m - TOLERANCE_M), required_m)
}

/// `min(cap, distance from a → b to the nearest impassable square)`, by a
/// search whose radius doubles from one cell side up to `cap`.
fn piece_clearance(view: &TerrainView<'_>, a: Point, b: Point, cap: f64) -> f64 {
    let mut radius = view.cell.dx.min(view.cell.dy);
    loop {
        let lim = radius.min(cap);
        let d = band_min(view, a, b, lim, f64::NEG_INFINITY);
        if d <= lim {
            return d;
        }
        if lim >= cap {
            return cap;
        }
        radius *= 2.0;
    }
}

/// The exact least distance from the polyline through `pts` (every point of
/// every segment, not only its vertices) to the square of an impassable cell,
/// metres: 0 when it touches one, `∞` when the map has none (D13's
/// `min_clearance_m`). Segments are cut into pieces of at most one cell side;
/// a piece is searched only when the distance is 1-Lipschitz-compatible with
/// beating the best so far.
pub fn path_clearance(view: &TerrainView<'_>, pts: &[Point]) -> f64 {
    if pts.is_empty() || !view.impassable.iter().any(|&b| b) {
        return f64::INFINITY;
    }
    let (rows, cols) = (view.shape.rows as f64, view.shape.cols as f64);
    let diagonal = (cols * view.cell.dx).hypot(rows * view.cell.dy);
    let step = view.cell.dx.min(view.cell.dy);
    let mut best = piece_clearance(view, pts[0], pts[0], 2.0 * diagonal);
    let mut lower = best; // a lower bound of the distance at the current point
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let n = (len / step).ceil().max(1.0);
        if !n.is_finite() {
            return best.min(0.0); // a segment no search can cover
        }
        let n = n as usize;
        let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
        for k in 0..n {
            let (p, q) =
                (at(k as f64 / n as f64), if k + 1 == n { b } else { at((k + 1) as f64 / n as f64) });
            lower -= len / n as f64;
            if lower >= best {
                continue;
            }
            let d = piece_clearance(view, p, q, best);
            best = best.min(d);
            lower = d;
            if best == 0.0 {
                return 0.0;
            }
        }
    }
    best
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact distances on hand-checkable inputs
mod tests {
    use super::*;
    use crate::geom::cell_center;
    use crate::grid::{CellSize, GridShape};
    use crate::rng::SplitMix64;

    fn view<'a>(shape: GridShape, cs: CellSize, z: &'a [f64], blocked: &'a [bool]) -> TerrainView<'a> {
        TerrainView {
            shape,
            cell: cs,
            elevation: z,
            theta: z,
            impassable: blocked,
            surface_cost: z,
            slope_penalty: z,
            potential: z,
        }
    }

    /// Brute force: the distance from a densely sampled segment to the
    /// nearest impassable square.
    fn brute(v: &TerrainView<'_>, a: Point, b: Point) -> f64 {
        let n = 4000;
        let mut best = f64::INFINITY;
        for i in 0..v.shape.len() {
            if v.impassable[i] {
                let sq = Square::of(v, v.shape.cell(i));
                for j in 0..=n {
                    let t = f64::from(j) / f64::from(n);
                    best = best.min(sq.point_distance((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))));
                }
            }
        }
        best
    }

    #[test]
    fn distances_are_to_the_edges_on_non_square_cells() {
        // One impassable cell (1, 1) of 2 m × 0.5 m: x ∈ [2, 4], y ∈ [−1, −0.5].
        let shape = GridShape::new(3, 3);
        let cs = CellSize::new(2.0, 0.5).unwrap();
        let z = vec![0.0; 9];
        let mut blocked = vec![false; 9];
        blocked[4] = true;
        let v = view(shape, cs, &z, &blocked);
        // The centre of (1, 0) is 1 m left of the left edge, (0, 1) 0.25 m above the top.
        assert_eq!(segment_clearance_within(&v, (1.0, -0.75), (1.0, -0.75), 5.0), Some(1.0));
        assert_eq!(
            segment_clearance_within(&v, cell_center((0, 1), cs), cell_center((0, 1), cs), 5.0),
            Some(0.25)
        );
        // Diagonally off the corner (4, −0.5): a 3-4-5 triangle.
        let d = segment_clearance_within(&v, (4.3, -0.1), (4.3, -0.1), 5.0).unwrap();
        assert!((d - 0.5).abs() < 1e-12, "{d}");
        assert_eq!(segment_clearance_within(&v, (4.3, -0.1), (4.3, -0.1), 0.4), None);
        // A segment passing over the cell: the closest point is in its middle.
        assert!((segment_clearance_within(&v, (1.0, -0.2), (5.0, -0.2), 5.0).unwrap() - 0.3).abs() < 1e-12);
        assert_eq!(segment_clearance_within(&v, (1.0, -0.7), (5.0, -0.8), 5.0), Some(0.0));
        // Strict: at exactly the clearance a segment passes.
        assert!(segment_clear(&v, (1.0, -0.2), (5.0, -0.2), 0.3));
        assert!(!segment_clear(&v, (1.0, -0.2), (5.0, -0.2), 0.300_001));
        assert!(segment_clear(&v, (1.0, -0.7), (5.0, -0.8), 0.0));
    }

    #[test]
    fn segments_and_paths_match_brute_force() {
        let shape = GridShape::new(8, 9);
        let z = vec![0.0; 72];
        let mut rng = SplitMix64::new(11);
        for case in 0..60 {
            let cs =
                if case % 2 == 0 { CellSize::square(1.0).unwrap() } else { CellSize::new(1.5, 0.7).unwrap() };
            let blocked: Vec<bool> = (0..72).map(|_| rng.next_f64() < 0.08).collect();
            let v = view(shape, cs, &z, &blocked);
            let pick = |rng: &mut SplitMix64| (rng.next_f64() * 9.0 * cs.dx, -rng.next_f64() * 8.0 * cs.dy);
            let pts: Vec<Point> = (0..4).map(|_| pick(&mut rng)).collect();
            let mut whole = f64::INFINITY;
            for w in pts.windows(2) {
                let exact = brute(&v, w[0], w[1]);
                whole = whole.min(exact);
                let r = 0.5 + 2.0 * rng.next_f64();
                let within = segment_clearance_within(&v, w[0], w[1], r);
                match within {
                    Some(d) => assert!(d <= r && (d - exact).abs() < 2e-3, "{d} vs {exact}"),
                    None => assert!(exact > r - 2e-3, "{exact} within {r}"),
                }
                assert_eq!(segment_clear(&v, w[0], w[1], r), within.is_none_or(|d| !too_close(d, r)));
            }
            let d = path_clearance(&v, &pts);
            if whole.is_finite() {
                assert!((d - whole).abs() < 2e-3, "case {case}: {d} vs {whole}");
            } else {
                assert_eq!(d, f64::INFINITY);
            }
        }
    }
}

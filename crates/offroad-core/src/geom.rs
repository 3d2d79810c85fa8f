//! Geometry of the raster in the local metric frame of D1 (origin 0), beside
//! [`crate::grid`]: cell centres, the cell under a point, bilinear elevation,
//! and the collision geometry of a segment (the supercover of the cells it
//! crosses; the clearance to impassable cells' edges is [`crate::clearance`]). Smoothing, the corner
//! repair, the cost model and the metrics all read the map through these.
//!
//! Frame: the centre of cell `(r, c)` is `x = (c + 0.5)·dx`, `y = −(r + 0.5)·dy`
//! (x east, y north). Internally we also use "cell units" `u = x / dx`,
//! `v = −y / dy`, in which cell `(r, c)` is the closed square `[c, c+1] × [r, r+1]`.

use crate::grid::{Cell, CellSize};
use crate::terrain::TerrainView;

/// Tolerance (in cell units) that makes the supercover closed: a segment that
/// touches a cell's edge or corner counts as crossing it (D11 test 1).
const TOUCH_EPS: f64 = 1e-9;

/// A point of the local metric frame, metres.
pub type Point = (f64, f64);

/// Centre of `cell` in the local metric frame of D1 with origin 0:
/// `x = (c + 0.5)·dx`, `y = −(r + 0.5)·dy`.
///
/// ```
/// use offroad_core::{geom::cell_center, grid::CellSize};
/// let cs = CellSize::new(2.0, 1.0).unwrap();
/// assert_eq!(cell_center((3, 1), cs), (3.0, -3.5));
/// ```
pub fn cell_center(cell: Cell, cell_size: CellSize) -> Point {
    ((cell.1 as f64 + 0.5) * cell_size.dx, -(cell.0 as f64 + 0.5) * cell_size.dy)
}

/// The cell under the point `(x, y)` of the local metric frame, or `None`
/// outside the map (or for a non-finite coordinate). Cell `(r, c)` owns
/// `c·dx ≤ x < (c+1)·dx` and `r·dy ≤ −y < (r+1)·dy`.
pub fn point_to_cell(x: f64, y: f64, view: &TerrainView<'_>) -> Option<Cell> {
    let u = x / view.cell.dx;
    let v = -y / view.cell.dy;
    if !(u.is_finite() && v.is_finite()) || u < 0.0 || v < 0.0 {
        return None;
    }
    let (r, c) = (v.floor() as usize, u.floor() as usize);
    (r < view.shape.rows && c < view.shape.cols).then_some((r, c))
}

/// Row-major index of the cell under a point, if inside the map.
pub(crate) fn index_at(view: &TerrainView<'_>, p: Point) -> Option<usize> {
    point_to_cell(p.0, p.1, view).map(|c| view.shape.idx(c))
}

/// Elevation at a point, bilinear between the four surrounding cell centres
/// (clamped at the map border). Nodata (NaN) corners are skipped; a point
/// whose four corners are all nodata gets NaN.
pub(crate) fn elevation_at(view: &TerrainView<'_>, p: Point) -> f64 {
    let (rows, cols) = (view.shape.rows, view.shape.cols);
    let fr = (-p.1 / view.cell.dy - 0.5).clamp(0.0, (rows - 1) as f64);
    let fc = (p.0 / view.cell.dx - 0.5).clamp(0.0, (cols - 1) as f64);
    let r0 = (fr.floor() as usize).min(rows.saturating_sub(2));
    let c0 = (fc.floor() as usize).min(cols.saturating_sub(2));
    let (tr, tc) = (fr - r0 as f64, fc - c0 as f64);
    let (r1, c1) = ((r0 + 1).min(rows - 1), (c0 + 1).min(cols - 1));
    let corners = [
        (r0, c0, (1.0 - tr) * (1.0 - tc)),
        (r0, c1, (1.0 - tr) * tc),
        (r1, c0, tr * (1.0 - tc)),
        (r1, c1, tr * tc),
    ];
    let (mut sum, mut wsum) = (0.0, 0.0);
    for (r, c, w) in corners {
        let h = view.elevation[view.shape.idx((r, c))];
        if h.is_finite() && w > 0.0 {
            sum += w * h;
            wsum += w;
        }
    }
    if wsum > 0.0 {
        sum / wsum
    } else {
        index_at(view, p).map_or(f64::NAN, |i| view.elevation[i])
    }
}

fn to_units(view: &TerrainView<'_>, p: Point) -> (f64, f64) {
    (p.0 / view.cell.dx, -p.1 / view.cell.dy)
}

/// The `v` range of the segment `a → b` restricted to `u ∈ [lo, hi]` (any
/// axis pair: cell units here, metres in [`crate::clearance`]), if it has one.
pub(crate) fn v_range(a: (f64, f64), b: (f64, f64), lo: f64, hi: f64) -> Option<(f64, f64)> {
    let (umin, umax) = (a.0.min(b.0), a.0.max(b.0));
    let (lo, hi) = (lo.max(umin), hi.min(umax));
    if lo > hi {
        return None;
    }
    let du = b.0 - a.0;
    if du.abs() < 1e-12 {
        return Some((a.1.min(b.1), a.1.max(b.1)));
    }
    let v_at = |u: f64| a.1 + (u - a.0) / du * (b.1 - a.1);
    let (v1, v2) = (v_at(lo), v_at(hi));
    Some((v1.min(v2), v1.max(v2)))
}

/// Calls `f(r, c)` for every cell (possibly outside the map, hence signed)
/// whose closed square the segment `a → b` touches: the supercover, with edge
/// and corner touches counting on both sides (D4, D11 test 1). Stops early and
/// returns false as soon as `f` does.
fn for_supercover(
    view: &TerrainView<'_>,
    a: Point,
    b: Point,
    mut f: impl FnMut(isize, isize) -> bool,
) -> bool {
    let (a, b) = (to_units(view, a), to_units(view, b));
    let (umin, umax) = (a.0.min(b.0), a.0.max(b.0));
    let c_first = (umin - TOUCH_EPS).ceil() as isize - 1;
    let c_last = (umax + TOUCH_EPS).floor() as isize;
    for c in c_first..=c_last {
        let Some((vlo, vhi)) = v_range(a, b, c as f64 - TOUCH_EPS, c as f64 + 1.0 + TOUCH_EPS) else {
            continue;
        };
        let r_first = (vlo - TOUCH_EPS).ceil() as isize - 1;
        let r_last = (vhi + TOUCH_EPS).floor() as isize;
        for r in r_first..=r_last {
            if !f(r, c) {
                return false;
            }
        }
    }
    true
}

/// True when every cell the segment crosses (supercover) is inside the map
/// and passable (D11 test 1).
pub(crate) fn segment_passable(view: &TerrainView<'_>, a: Point, b: Point) -> bool {
    for_supercover(view, a, b, |r, c| {
        view.shape.contains(r, c) && view.passable(view.shape.idx((r as usize, c as usize)))
    })
}

/// Distance in metres from point `p` to the segment `a → b`.
pub(crate) fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let (ux, uy) = (b.0 - a.0, b.1 - a.1);
    let len2 = ux * ux + uy * uy;
    let t = if len2 > 0.0 { (((p.0 - a.0) * ux + (p.1 - a.1) * uy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let (qx, qy) = (a.0 + t * ux, a.1 + t * uy);
    ((p.0 - qx).powi(2) + (p.1 - qy).powi(2)).sqrt()
}

/// True when the point lies on a passable cell of the map (no collision).
pub(crate) fn point_passable(view: &TerrainView<'_>, p: Point) -> bool {
    index_at(view, p).is_some_and(|i| view.passable(i))
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values at cell centres are the point
mod tests {
    use super::*;
    use crate::grid::GridShape;
    use crate::rng::SplitMix64;

    /// A view of elevation `z` (also used for every other float layer) and
    /// the mask `blocked`: the geometry reads only these two.
    fn flat_view<'a>(shape: GridShape, cs: CellSize, z: &'a [f64], blocked: &'a [bool]) -> TerrainView<'a> {
        let view = TerrainView {
            shape,
            cell: cs,
            elevation: z,
            theta: z,
            impassable: blocked,
            surface_cost: z,
            slope_penalty: z,
            potential: z,
        };
        view.validate().unwrap();
        view
    }

    /// Brute force: does the segment touch the closed square of `(r, c)`?
    /// Dense sampling plus an exact test of the square's corners and edges.
    fn touches(a: Point, b: Point, r: usize, c: usize) -> bool {
        let (x0, x1) = (c as f64, c as f64 + 1.0);
        let (y0, y1) = (-(r as f64) - 1.0, -(r as f64));
        let n = 20_000;
        (0..=n).any(|j| {
            let t = f64::from(j) / f64::from(n);
            let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            x >= x0 - 1e-9 && x <= x1 + 1e-9 && y >= y0 - 1e-9 && y <= y1 + 1e-9
        }) || [(x0, y0), (x0, y1), (x1, y0), (x1, y1)].iter().any(|&q| point_segment_distance(q, a, b) < 1e-9)
    }

    #[test]
    fn supercover_matches_brute_force() {
        let shape = GridShape::new(9, 9);
        let cs = CellSize::square(1.0).unwrap();
        let z = vec![0.0; 81];
        let mut rng = SplitMix64::new(5);
        for _ in 0..200 {
            let blocked: Vec<bool> = (0..81).map(|_| rng.next_f64() < 0.1).collect();
            let view = flat_view(shape, cs, &z, &blocked);
            let pick =
                |rng: &mut SplitMix64| ((rng.next_f64() * 9.0) as usize, (rng.next_f64() * 9.0) as usize);
            let (a, b) = (cell_center(pick(&mut rng), cs), cell_center(pick(&mut rng), cs));
            let hit = (0..81).any(|i| blocked[i] && touches(a, b, i / 9, i % 9));
            assert_eq!(segment_passable(&view, a, b), !hit, "{a:?} -> {b:?}");
        }
    }

    #[test]
    fn a_diagonal_move_needs_both_orthogonal_cells() {
        let shape = GridShape::new(2, 2);
        let cs = CellSize::square(1.0).unwrap();
        let z = vec![0.0; 4];
        let blocked = vec![false, true, false, false];
        let view = flat_view(shape, cs, &z, &blocked);
        assert!(!segment_passable(&view, cell_center((1, 0), cs), cell_center((0, 1), cs)));
        assert!(!segment_passable(&view, cell_center((0, 0), cs), cell_center((1, 1), cs)));
        assert!(segment_passable(&view, cell_center((0, 0), cs), cell_center((1, 0), cs)));
    }

    #[test]
    fn bilinear_elevation_is_exact_at_centres_and_between() {
        let shape = GridShape::new(2, 2);
        let cs = CellSize::new(2.0, 1.0).unwrap();
        let z = vec![0.0, 2.0, 4.0, f64::NAN];
        let f = vec![false; 4];
        let view = flat_view(shape, cs, &z, &f);
        assert_eq!(elevation_at(&view, cell_center((0, 1), cs)), 2.0);
        assert_eq!(elevation_at(&view, (2.0, -0.5)), 1.0);
        assert_eq!(elevation_at(&view, (1.0, -1.0)), 2.0);
        // The NaN corner is skipped: the other three are averaged by weight.
        assert_eq!(elevation_at(&view, (2.0, -1.0)), 2.0);
    }
}

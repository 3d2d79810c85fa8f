//! Slope from the DEM (D2, Eq. 2–5): the paper's 3×3 window or Horn's method.
//!
//! The window is `Z1 Z2 Z3 / Z4 Z5 Z6 / Z7 Z8 Z9`, `Z1` at `(r−1, c−1)`.
//! Outside the map the border cell is replicated (the index is clamped); a
//! NaN neighbour is replaced by the centre value; a NaN centre gives NaN.

use super::par::for_row_bands2;
use crate::grid::{CellSize, GridShape};
use crate::params::SlopeMethod;

/// The 3×3 window of `(r, c)` with the D2 edge and NaN rules, `None` when
/// the centre is NaN. `z[0]` is `Z1`, `z[8]` is `Z9`.
#[inline]
pub fn slope_window(shape: GridShape, elevation: &[f64], r: usize, c: usize) -> Option<[f64; 9]> {
    let z5 = elevation[shape.idx((r, c))];
    if z5.is_nan() {
        return None;
    }
    let rows = [r.saturating_sub(1), r, (r + 1).min(shape.rows - 1)];
    let cols = [c.saturating_sub(1), c, (c + 1).min(shape.cols - 1)];
    let mut z = [0.0; 9];
    for (i, &rr) in rows.iter().enumerate() {
        let row = &elevation[rr * shape.cols..(rr + 1) * shape.cols];
        for (j, &cc) in cols.iter().enumerate() {
            let v = row[cc];
            z[3 * i + j] = if v.is_nan() { z5 } else { v };
        }
    }
    Some(z)
}

/// The rates of change `(fx, fy)` of a window: `fx` is the row difference
/// over `dy` (north–south), `fy` the column difference over `dx` (east–west).
/// Paper (Eq. 2–3): `/(6·dy)` and `/(6·dx)`; Horn: 1-2-1 weights, `/(8·…)`.
#[inline]
pub fn gradient(z: &[f64; 9], cell: CellSize, method: SlopeMethod) -> (f64, f64) {
    match method {
        SlopeMethod::Paper => (
            ((z[0] + z[1] + z[2]) - (z[6] + z[7] + z[8])) / (6.0 * cell.dy),
            ((z[2] + z[5] + z[8]) - (z[0] + z[3] + z[6])) / (6.0 * cell.dx),
        ),
        SlopeMethod::Horn => (
            ((z[0] + 2.0 * z[1] + z[2]) - (z[6] + 2.0 * z[7] + z[8])) / (8.0 * cell.dy),
            ((z[2] + 2.0 * z[5] + z[8]) - (z[0] + 2.0 * z[3] + z[6])) / (8.0 * cell.dx),
        ),
    }
}

/// Fills `slope_percent` (`100·sqrt(fx² + fy²)`, Eq. 5) and `theta`
/// (`atan(sqrt(fx² + fy²))`, Eq. 4), both NaN where the elevation is NaN.
/// Runs over row bands in parallel.
///
/// # Panics
/// When a slice does not hold `shape.len()` cells.
pub fn compute_slope(
    shape: GridShape,
    cell: CellSize,
    elevation: &[f64],
    method: SlopeMethod,
    slope_percent: &mut [f64],
    theta: &mut [f64],
) {
    assert_eq!(elevation.len(), shape.len());
    assert_eq!(slope_percent.len(), shape.len());
    assert_eq!(theta.len(), shape.len());
    let cols = shape.cols;
    for_row_bands2(cols, slope_percent, theta, |r0, s_band, t_band| {
        let band_rows = s_band.len() / cols;
        for i in 0..band_rows {
            let r = r0 + i;
            // Rows r−1, r, r+1, clamped: the border row is replicated (D2).
            let row = |rr: usize| &elevation[rr * cols..(rr + 1) * cols];
            let (north, mid, south) = (row(r.saturating_sub(1)), row(r), row((r + 1).min(shape.rows - 1)));
            let s_row = &mut s_band[i * cols..(i + 1) * cols];
            let t_row = &mut t_band[i * cols..(i + 1) * cols];
            for c in 0..cols {
                let z5 = mid[c];
                if z5.is_nan() {
                    s_row[c] = f64::NAN;
                    t_row[c] = f64::NAN;
                    continue;
                }
                let (w, e) = (c.saturating_sub(1), (c + 1).min(cols - 1));
                let pick = |v: f64| if v.is_nan() { z5 } else { v };
                let z = [
                    pick(north[w]),
                    pick(north[c]),
                    pick(north[e]),
                    pick(mid[w]),
                    z5,
                    pick(mid[e]),
                    pick(south[w]),
                    pick(south[c]),
                    pick(south[e]),
                ];
                let (fx, fy) = gradient(&z, cell, method);
                let g = (fx * fx + fy * fy).sqrt();
                s_row[c] = 100.0 * g;
                t_row[c] = g.atan();
            }
        }
    });
}

/// The DEM gradient of every cell for the heading limits
/// ([`crate::heading`]): `(east, north)`, the rise per metre eastwards and
/// northwards, from the same window, rules and `method` as the slope (so
/// `100·hypot(east, north)` is the slope percent); NaN where the elevation is.
///
/// # Panics
/// When `elevation` does not hold `shape.len()` cells.
pub fn compute_gradient(
    shape: GridShape,
    cell: CellSize,
    elevation: &[f64],
    method: SlopeMethod,
) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(elevation.len(), shape.len());
    let (mut east, mut north) = (vec![f64::NAN; shape.len()], vec![f64::NAN; shape.len()]);
    for i in 0..shape.len() {
        let (r, c) = shape.cell(i);
        if let Some(z) = slope_window(shape, elevation, r, c) {
            // `fx` is the north row minus the south row (rise northwards),
            // `fy` the east column minus the west column (rise eastwards).
            let (fx, fy) = gradient(&z, cell, method);
            (east[i], north[i]) = (fy, fx);
        }
    }
    (east, north)
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values are the point of these tests
mod tests {
    use super::*;

    /// The gradient's length is the slope, and its direction is uphill: a
    /// plane rising 0.3 m per metre northwards and 0.1 eastwards.
    #[test]
    fn the_gradient_points_uphill_and_has_the_slopes_length() {
        let shape = GridShape::new(4, 5);
        let cell = CellSize::new(2.0, 1.5).unwrap();
        let e: Vec<f64> =
            (0..20).map(|i| 0.1 * 2.0 * f64::from(i % 5) - 0.3 * 1.5 * f64::from(i / 5)).collect();
        for method in [SlopeMethod::Paper, SlopeMethod::Horn] {
            let (east, north) = compute_gradient(shape, cell, &e, method);
            let (mut s, mut t) = (vec![0.0; 20], vec![0.0; 20]);
            compute_slope(shape, cell, &e, method, &mut s, &mut t);
            // An interior cell sees the whole plane.
            let i = shape.idx((1, 2));
            assert!((east[i] - 0.1).abs() < 1e-12 && (north[i] - 0.3).abs() < 1e-12);
            for i in 0..20 {
                assert!((100.0 * east[i].hypot(north[i]) - s[i]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn row_pass_matches_window() {
        let shape = GridShape::new(5, 4);
        let mut e: Vec<f64> = (0..20).map(|i| f64::from((i * 37 % 11) as u8)).collect();
        e[6] = f64::NAN;
        let cell = CellSize::new(1.5, 0.5).unwrap();
        let (mut s, mut t) = (vec![0.0; 20], vec![0.0; 20]);
        compute_slope(shape, cell, &e, SlopeMethod::Horn, &mut s, &mut t);
        for i in 0..20 {
            let (r, c) = shape.cell(i);
            match slope_window(shape, &e, r, c) {
                None => assert!(s[i].is_nan() && t[i].is_nan()),
                Some(z) => {
                    let (fx, fy) = gradient(&z, cell, SlopeMethod::Horn);
                    assert_eq!(s[i], 100.0 * (fx * fx + fy * fy).sqrt());
                }
            }
        }
    }

    #[test]
    fn edges_replicate_and_nan_takes_centre() {
        // 2×2 map: every window is built from replicated border cells.
        let shape = GridShape::new(2, 2);
        let e = [1.0, 2.0, 3.0, f64::NAN];
        let z = slope_window(shape, &e, 0, 0).unwrap();
        // Rows (0, 0, 1), cols (0, 0, 1); the NaN at (1, 1) becomes Z5 = 1.
        assert_eq!(z, [1.0, 1.0, 2.0, 1.0, 1.0, 2.0, 3.0, 3.0, 1.0]);
        assert!(slope_window(shape, &e, 1, 1).is_none());
    }
}

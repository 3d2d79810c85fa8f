//! Undulation measures over the 3×3 window (D5): `σ`, the population
//! standard deviation of the paper (Sec. 2.2.3), and `roughness`, the
//! residual standard deviation of a least-squares plane, which is zero on any
//! uniform slope. Both use only the window's in-map, non-NaN cells (no edge
//! replication); a NaN centre gives NaN.

use super::par::for_row_bands2;
use crate::grid::{CellSize, GridShape};

/// `(σ, roughness)` of the points `(x, y, z)` (metres) of one window.
///
/// `σ = sqrt(mean((z − z̄)²))`. Roughness is `sqrt(mean(residual²))` of the
/// least-squares plane `z = a + b·x + c·y`; when the points are collinear the
/// best line along them is used, and fewer than 3 points give 0.
/// Residuals are formed explicitly (not as a difference of sums), so a plane
/// gives 0 to rounding of the residuals themselves.
pub fn window_stats(pts: &[(f64, f64, f64)]) -> (f64, f64) {
    let n = pts.len() as f64;
    if pts.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let (mut mx, mut my, mut mz) = (0.0, 0.0, 0.0);
    for &(x, y, z) in pts {
        mx += x;
        my += y;
        mz += z;
    }
    mx /= n;
    my /= n;
    mz /= n;
    let (mut szz, mut sxx, mut syy, mut sxy, mut sxz, mut syz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y, z) in pts {
        let (u, v, w) = (x - mx, y - my, z - mz);
        szz += w * w;
        sxx += u * u;
        syy += v * v;
        sxy += u * v;
        sxz += u * w;
        syz += v * w;
    }
    let sigma = (szz / n).sqrt();
    if pts.len() < 3 {
        return (sigma, 0.0);
    }
    let det = sxx * syy - sxy * sxy;
    let (b, c) = if sxx > 0.0 && syy > 0.0 && det > 1e-12 * sxx * syy {
        ((syy * sxz - sxy * syz) / det, (sxx * syz - sxy * sxz) / det)
    } else if sxx > 0.0 {
        // Collinear points: x parametrises the line.
        (sxz / sxx, 0.0)
    } else if syy > 0.0 {
        (0.0, syz / syy)
    } else {
        (0.0, 0.0)
    };
    let mut ss = 0.0;
    for &(x, y, z) in pts {
        let res = (z - mz) - b * (x - mx) - c * (y - my);
        ss += res * res;
    }
    (sigma, (ss / n).sqrt())
}

/// Fills `sigma` and `roughness` for every cell (NaN where the elevation is
/// NaN), over row bands in parallel. Elevations enter relative to the centre
/// cell, so a constant offset of the DEM changes nothing but rounding.
///
/// # Panics
/// When a slice does not hold `shape.len()` cells.
pub fn compute_undulation(
    shape: GridShape,
    cell: CellSize,
    elevation: &[f64],
    sigma: &mut [f64],
    roughness: &mut [f64],
) {
    assert_eq!(elevation.len(), shape.len());
    assert_eq!(sigma.len(), shape.len());
    assert_eq!(roughness.len(), shape.len());
    let cols = shape.cols;
    for_row_bands2(cols, sigma, roughness, |r0, s_band, q_band| {
        let mut pts = Vec::with_capacity(9);
        let cells = s_band.iter_mut().zip(q_band.iter_mut());
        // (r, c) advance with the cells: no division per cell.
        let (mut r, mut c) = (r0, 0);
        for (s, q) in cells {
            let (rc, cc) = (r, c);
            c += 1;
            if c == cols {
                c = 0;
                r += 1;
            }
            let (r, c) = (rc, cc);
            let z5 = elevation[r * cols + c];
            if z5.is_nan() {
                *s = f64::NAN;
                *q = f64::NAN;
                continue;
            }
            if r > 0 && c > 0 && r + 1 < shape.rows && c + 1 < cols {
                let at = |rr: usize, cc: usize| elevation[rr * cols + cc] - z5;
                let d = [
                    at(r - 1, c - 1),
                    at(r - 1, c),
                    at(r - 1, c + 1),
                    at(r, c - 1),
                    0.0,
                    at(r, c + 1),
                    at(r + 1, c - 1),
                    at(r + 1, c),
                    at(r + 1, c + 1),
                ];
                if d.iter().all(|v| !v.is_nan()) {
                    (*s, *q) = full_window_stats(&d);
                    continue;
                }
            }
            pts.clear();
            for dr in -1isize..=1 {
                for dc in -1isize..=1 {
                    let (rr, cc) = (r as isize + dr, c as isize + dc);
                    if !shape.contains(rr, cc) {
                        continue;
                    }
                    let z = elevation[rr as usize * cols + cc as usize];
                    if !z.is_nan() {
                        pts.push((dc as f64 * cell.dx, dr as f64 * cell.dy, z - z5));
                    }
                }
            }
            (*s, *q) = window_stats(&pts);
        }
    });
}

/// [`window_stats`] of a complete 3×3 window `d` (row-major, `Z1..Z9`) in
/// closed form. On the full grid of offsets `Σx = Σy = Σxy = 0`,
/// `Σx² = 6dx²`, `Σy² = 6dy²`, so the plane's slopes are
/// `b·dx = (east − west)/6` and `c·dy = (south − north)/6` (column and row
/// sums of `d`) and the cell size drops out of the residuals.
#[inline]
pub fn full_window_stats(d: &[f64; 9]) -> (f64, f64) {
    let mz = d.iter().sum::<f64>() / 9.0;
    let ew = ((d[2] + d[5] + d[8]) - (d[0] + d[3] + d[6])) / 6.0;
    let sn = ((d[6] + d[7] + d[8]) - (d[0] + d[1] + d[2])) / 6.0;
    let (mut szz, mut ss) = (0.0, 0.0);
    for (k, &v) in d.iter().enumerate() {
        let w = v - mz;
        let (dr, dc) = ((k / 3) as f64 - 1.0, (k % 3) as f64 - 1.0);
        let res = w - dc * ew - dr * sn;
        szz += w * w;
        ss += res * res;
    }
    ((szz / 9.0).sqrt(), (ss / 9.0).sqrt())
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values are the point of these tests
mod tests {
    use super::*;

    #[test]
    fn closed_form_matches_general_fit() {
        let mut rng = crate::rng::SplitMix64::new(3);
        for _ in 0..200 {
            let (dx, dy) = (0.2 + 3.0 * rng.next_f64(), 0.2 + 3.0 * rng.next_f64());
            let d: [f64; 9] = std::array::from_fn(|_| 5.0 * rng.next_f64() - 2.5);
            let pts: Vec<_> =
                (0..9).map(|k| (((k % 3) as f64 - 1.0) * dx, ((k / 3) as f64 - 1.0) * dy, d[k])).collect();
            let (s1, q1) = full_window_stats(&d);
            let (s2, q2) = window_stats(&pts);
            assert!((s1 - s2).abs() < 1e-12 && (q1 - q2).abs() < 1e-12);
        }
    }

    #[test]
    fn hand_checked_stats() {
        // z = 0,0,3 on three non-collinear points: mean 1, σ² = (1+1+4)/3 = 2;
        // three points fit a plane exactly.
        let pts = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 3.0)];
        let (s, q) = window_stats(&pts);
        assert!((s - 2f64.sqrt()).abs() < 1e-15);
        assert!(q.abs() < 1e-15);
        // Collinear along a diagonal: z = 0, 1, 0 → best line is z = 1/3,
        // residuals (−1/3, 2/3, −1/3), mean square 6/27 = 2/9.
        let pts = [(0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (2.0, 2.0, 0.0)];
        let (_, q) = window_stats(&pts);
        assert!((q - (2.0f64 / 9.0).sqrt()).abs() < 1e-15);
        // Two points: σ = 0.5, roughness 0.
        assert_eq!(window_stats(&[(0.0, 0.0, 0.0), (1.0, 0.0, 1.0)]), (0.5, 0.0));
    }
}

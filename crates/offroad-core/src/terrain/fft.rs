//! A small 2-D complex FFT on `rows × cols` tiles built from `rustfft`
//! 1-D plans: row transforms, a blocked transpose, row transforms again.
//! The spectrum is left transposed (`cols × rows`); [`Fft2d::inverse`] takes
//! that layout back. Kernels transformed with the same plan share the layout,
//! so pointwise products need no index juggling.

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Forward and inverse plans for one tile shape.
pub(crate) struct Fft2d {
    /// Rows of a tile (the length of a column transform).
    pub rows: usize,
    /// Columns of a tile (the length of a row transform).
    pub cols: usize,
    row_fwd: Arc<dyn Fft<f64>>,
    row_inv: Arc<dyn Fft<f64>>,
    col_fwd: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
}

/// Side of the square blocks of the cache-friendly transpose.
const BLOCK: usize = 32;

/// `dst[c·rows + r] = src[r·cols + c]`.
fn transpose(src: &[Complex64], rows: usize, cols: usize, dst: &mut [Complex64]) {
    for r0 in (0..rows).step_by(BLOCK) {
        for c0 in (0..cols).step_by(BLOCK) {
            for r in r0..(r0 + BLOCK).min(rows) {
                for c in c0..(c0 + BLOCK).min(cols) {
                    dst[c * rows + r] = src[r * cols + c];
                }
            }
        }
    }
}

impl Fft2d {
    /// Plans for `rows × cols` tiles.
    pub fn new(rows: usize, cols: usize) -> Self {
        let mut planner = FftPlanner::new();
        Self {
            rows,
            cols,
            row_fwd: planner.plan_fft_forward(cols),
            row_inv: planner.plan_fft_inverse(cols),
            col_fwd: planner.plan_fft_forward(rows),
            col_inv: planner.plan_fft_inverse(rows),
        }
    }

    /// Scratch length that both directions need.
    pub fn scratch_len(&self) -> usize {
        [&self.row_fwd, &self.row_inv, &self.col_fwd, &self.col_inv]
            .iter()
            .map(|p| p.get_inplace_scratch_len())
            .max()
            .unwrap_or(0)
    }

    /// Unnormalised forward transform of the row-major `tile` (clobbered)
    /// into `spec`, transposed: `spec[kc·rows + kr]`.
    pub fn forward(&self, tile: &mut [Complex64], spec: &mut [Complex64], scratch: &mut [Complex64]) {
        self.row_fwd.process_with_scratch(tile, scratch);
        transpose(tile, self.rows, self.cols, spec);
        self.col_fwd.process_with_scratch(spec, scratch);
    }

    /// Unnormalised inverse of a transposed spectrum `spec` (clobbered) into
    /// the row-major `tile`; divide by `rows·cols` for the true inverse.
    pub fn inverse(&self, spec: &mut [Complex64], tile: &mut [Complex64], scratch: &mut [Complex64]) {
        self.col_inv.process_with_scratch(spec, scratch);
        transpose(spec, self.cols, self.rows, tile);
        self.row_inv.process_with_scratch(tile, scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_naive_dft_and_round_trips() {
        let (rows, cols) = (4, 8);
        let plan = Fft2d::new(rows, cols);
        let x: Vec<Complex64> =
            (0..rows * cols).map(|i| Complex64::new((i * 7 % 5) as f64, (i % 3) as f64 - 1.0)).collect();
        let mut tile = x.clone();
        let mut spec = vec![Complex64::default(); rows * cols];
        let mut scratch = vec![Complex64::default(); plan.scratch_len()];
        plan.forward(&mut tile, &mut spec, &mut scratch);
        for kr in 0..rows {
            for kc in 0..cols {
                let mut s = Complex64::default();
                for r in 0..rows {
                    for c in 0..cols {
                        let ang = -2.0
                            * std::f64::consts::PI
                            * ((kr * r) as f64 / rows as f64 + (kc * c) as f64 / cols as f64);
                        s += x[r * cols + c] * Complex64::from_polar(1.0, ang);
                    }
                }
                assert!((s - spec[kc * rows + kr]).norm() < 1e-9);
            }
        }
        plan.inverse(&mut spec, &mut tile, &mut scratch);
        for (a, b) in tile.iter().zip(&x) {
            assert!((a / (rows * cols) as f64 - b).norm() < 1e-12);
        }
    }
}

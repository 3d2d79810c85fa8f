//! The repulsive potential field of Eq. (8) (D6).
//!
//! `P(n) = Σ_j ½k(1/(d + ε) − 1/ρ_j)²` over hazard cells `j` with `d ≤ ρ_j`:
//! impassable cells with `ρ_obs`, undulating cells with `ρ_und`, `d` the
//! metric distance between cell centres. That is the convolution of each
//! hazard mask with a radial kernel. Small kernels are summed directly; larger
//! ones by FFT overlap-save on tiles: both masks are packed as the real and
//! imaginary part of one complex tile, one forward FFT, the two kernel spectra
//! applied to the separated mask spectra, one inverse FFT. Tiles of one band
//! of rows are processed by one thread, bands are shared out across threads.
//!
//! The kernels' centre term `½k(1/ε − 1/ρ)² ≈ 5·10⁵` is added exactly, outside
//! the FFT, so the transformed kernel stays small and rounding stays ~1e-12.
//! A cell with no hazard inside the bounding box of a radius (summed-area
//! table of the tile) gets exactly 0 from that class, and FFT noise is clamped
//! so `P ≥ 0`.

pub use super::kernel::{kernels, repulsion, RadialKernel};

use super::fft::Fft2d;
use super::par::{for_row_bands, threads_for};
use crate::grid::{CellSize, GridShape};
use crate::params::CostParams;
use crate::search::cancel::cancelled;
use rustfft::num_complex::Complex64;
use std::sync::Mutex;

/// Default FFT tile side (cells); grown when a kernel needs more.
pub const DEFAULT_FFT_TILE: usize = 256;

/// Kernels whose bounding boxes hold at most this many cells together are
/// summed directly (radius below ~3 cells).
const DIRECT_MAX_BOX_CELLS: usize = 2 * 49;

/// How the sum of Eq. (8) is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PotentialMethod {
    /// Direct for tiny kernels, FFT with [`DEFAULT_FFT_TILE`] otherwise.
    #[default]
    Auto,
    /// A direct sum over each cell's kernel offsets (O(cells · kernel)).
    Direct,
    /// FFT overlap-save with tiles of at least `tile` cells a side (rounded
    /// up to a power of two, grown until the kernel fits twice).
    Fft {
        /// Requested tile side in cells.
        tile: usize,
    },
}

/// Fills `out` with `P(n)` of Eq. (8) for the hazard masks `impassable`
/// (radius `ρ_obs`) and `undulating` (radius `ρ_und`).
///
/// # Panics
/// When a slice does not hold `shape.len()` cells.
pub fn compute_potential(
    shape: GridShape,
    cell: CellSize,
    impassable: &[bool],
    undulating: &[bool],
    params: &CostParams,
    method: PotentialMethod,
    out: &mut [f64],
) {
    assert_eq!(impassable.len(), shape.len());
    assert_eq!(undulating.len(), shape.len());
    assert_eq!(out.len(), shape.len());
    let (ko, ku) = kernels(cell, params);
    match method {
        PotentialMethod::Direct => direct(shape, impassable, undulating, &ko, &ku, out),
        PotentialMethod::Fft { tile } => fft(shape, impassable, undulating, &ko, &ku, tile, out),
        PotentialMethod::Auto if ko.box_cells() + ku.box_cells() <= DIRECT_MAX_BOX_CELLS => {
            direct(shape, impassable, undulating, &ko, &ku, out);
        }
        PotentialMethod::Auto => fft(shape, impassable, undulating, &ko, &ku, DEFAULT_FFT_TILE, out),
    }
}

/// Direct sum over the kernel offsets, row bands in parallel.
fn direct(
    shape: GridShape,
    imp: &[bool],
    und: &[bool],
    ko: &RadialKernel,
    ku: &RadialKernel,
    out: &mut [f64],
) {
    let (oo, ou) = (ko.offsets(), ku.offsets());
    let (co, cu) = (ko.centre(), ku.centre());
    let cols = shape.cols;
    for_row_bands(cols, out, |r0, band| {
        for (k, p) in band.iter_mut().enumerate() {
            let (r, c) = ((r0 + k / cols) as isize, (k % cols) as isize);
            let i = shape.idx((r as usize, c as usize));
            let mut s = if imp[i] { co } else { 0.0 } + if und[i] { cu } else { 0.0 };
            for (mask, offs) in [(imp, &oo), (und, &ou)] {
                for &(dr, dc, w) in offs {
                    let (rr, cc) = (r + dr, c + dc);
                    if shape.contains(rr, cc) && mask[rr as usize * cols + cc as usize] {
                        s += w;
                    }
                }
            }
            *p = s;
        }
    });
}

/// Tile side for a halo of `h` cells over an axis of `len` cells.
fn tile_len(tile: usize, h: usize, len: usize) -> usize {
    let mut n = tile.max(8).next_power_of_two();
    while n < 2 * (2 * h + 1) {
        n *= 2;
    }
    n.min((len + 2 * h).next_power_of_two())
}

/// The real spectrum of a kernel (centre excluded) in the plan's layout.
/// The kernel is even in both axes, so its spectrum is real.
fn kernel_spectrum(plan: &Fft2d, kern: &RadialKernel) -> Vec<f64> {
    let (nr, nc) = (plan.rows, plan.cols);
    let mut tile = vec![Complex64::default(); nr * nc];
    let (hr, hc) = (kern.half_rows as isize, kern.half_cols as isize);
    for dr in -hr..=hr {
        for dc in -hc..=hc {
            if (dr, dc) != (0, 0) {
                let (i, j) = (dr.rem_euclid(nr as isize) as usize, dc.rem_euclid(nc as isize) as usize);
                tile[i * nc + j] = Complex64::new(kern.at(dr, dc), 0.0);
            }
        }
    }
    let mut spec = vec![Complex64::default(); nr * nc];
    let mut scratch = vec![Complex64::default(); plan.scratch_len()];
    plan.forward(&mut tile, &mut spec, &mut scratch);
    spec.iter().map(|z| z.re).collect()
}

/// Per-thread buffers of the FFT path.
struct Workspace {
    tile: Vec<Complex64>,
    spec: Vec<Complex64>,
    scratch: Vec<Complex64>,
    sat_o: Vec<u32>,
    sat_u: Vec<u32>,
}

/// Everything shared by the tiles of one FFT evaluation.
struct FftJob<'a> {
    shape: GridShape,
    imp: &'a [bool],
    und: &'a [bool],
    ko: &'a RadialKernel,
    ku: &'a RadialKernel,
    plan: Fft2d,
    spec_o: Vec<f64>,
    spec_u: Vec<f64>,
    halo_r: usize,
    halo_c: usize,
}

/// Sum of a summed-area table (`w` = tile cols + 1) over rows `r0..=r1`, cols `c0..=c1`.
#[inline]
fn box_sum(sat: &[u32], w: usize, r0: usize, r1: usize, c0: usize, c1: usize) -> u32 {
    sat[(r1 + 1) * w + c1 + 1] + sat[r0 * w + c0] - sat[r0 * w + c1 + 1] - sat[(r1 + 1) * w + c0]
}

impl FftJob<'_> {
    fn out_rows(&self) -> usize {
        self.plan.rows - 2 * self.halo_r
    }
    fn out_cols(&self) -> usize {
        self.plan.cols - 2 * self.halo_c
    }

    fn workspace(&self) -> Workspace {
        let (nr, nc) = (self.plan.rows, self.plan.cols);
        Workspace {
            tile: vec![Complex64::default(); nr * nc],
            spec: vec![Complex64::default(); nr * nc],
            scratch: vec![Complex64::default(); self.plan.scratch_len()],
            sat_o: vec![0; (nr + 1) * (nc + 1)],
            sat_u: vec![0; (nr + 1) * (nc + 1)],
        }
    }

    /// Loads the tile whose block starts at map cell `(br, bc)` (may be
    /// negative) and its summed-area tables; returns the hazard count.
    fn load(&self, ws: &mut Workspace, br: isize, bc: isize) -> u32 {
        let (nr, nc, w) = (self.plan.rows, self.plan.cols, self.plan.cols + 1);
        let cols = self.shape.cols;
        for i in 0..nr {
            let rr = br + i as isize;
            let row_in = rr >= 0 && (rr as usize) < self.shape.rows;
            let (mut run_o, mut run_u) = (0u32, 0u32);
            for j in 0..nc {
                let cc = bc + j as isize;
                let (a, b) = if row_in && cc >= 0 && (cc as usize) < cols {
                    let k = rr as usize * cols + cc as usize;
                    (self.imp[k], self.und[k])
                } else {
                    (false, false)
                };
                ws.tile[i * nc + j] = Complex64::new(f64::from(u8::from(a)), f64::from(u8::from(b)));
                run_o += u32::from(a);
                run_u += u32::from(b);
                ws.sat_o[(i + 1) * w + j + 1] = ws.sat_o[i * w + j + 1] + run_o;
                ws.sat_u[(i + 1) * w + j + 1] = ws.sat_u[i * w + j + 1] + run_u;
            }
        }
        ws.sat_o[nr * w + nc] + ws.sat_u[nr * w + nc]
    }

    /// `y = imp ⊛ k_obs + und ⊛ k_und` on the loaded tile, into `ws.spec`
    /// (row-major, unnormalised).
    fn convolve(&self, ws: &mut Workspace) {
        let (nr, nc) = (self.plan.rows, self.plan.cols);
        self.plan.forward(&mut ws.tile, &mut ws.spec, &mut ws.scratch);
        // Separate the packed spectra: A = (X(k) + X*(−k))/2 (impassable),
        // B = (X(k) − X*(−k))/(2i) (undulating); Y = A·K_obs + B·K_und.
        let half = Complex64::new(0.5, 0.0);
        let minus_half_i = Complex64::new(0.0, -0.5);
        for kc in 0..nc {
            // −k modulo the tile, without a division per element.
            let nkc = if kc == 0 { 0 } else { nc - kc };
            for kr in 0..nr {
                let idx = kc * nr + kr;
                let x = ws.spec[idx];
                let nkr = if kr == 0 { 0 } else { nr - kr };
                let xn = ws.spec[nkc * nr + nkr].conj();
                let a = (x + xn) * half;
                let b = (x - xn) * minus_half_i;
                ws.tile[idx] = a * self.spec_o[idx] + b * self.spec_u[idx];
            }
        }
        self.plan.inverse(&mut ws.tile, &mut ws.spec, &mut ws.scratch);
    }

    /// Computes the rows `r_first..` of one band (`band` holds whole rows).
    fn band(&self, ws: &mut Workspace, r_first: usize, band: &mut [f64]) {
        let cols = self.shape.cols;
        let band_rows = band.len() / cols;
        let (nr, nc, w) = (self.plan.rows, self.plan.cols, self.plan.cols + 1);
        let scale = 1.0 / (nr * nc) as f64;
        let (co, cu) = (self.ko.centre(), self.ku.centre());
        let (out_c, hr, hc) = (self.out_cols(), self.halo_r, self.halo_c);
        band.fill(0.0);
        for c_first in (0..cols).step_by(out_c) {
            if cancelled() {
                return; // the build reports the cancellation after this stage
            }
            let br = r_first as isize - hr as isize;
            let bc = c_first as isize - hc as isize;
            if self.load(ws, br, bc) == 0 {
                continue;
            }
            self.convolve(ws);
            for i in 0..band_rows {
                let ti = i + hr;
                for j in 0..out_c.min(cols - c_first) {
                    let tj = j + hc;
                    let (o, u) = (self.ko, self.ku);
                    let near_o = box_sum(
                        &ws.sat_o,
                        w,
                        ti - o.half_rows,
                        ti + o.half_rows,
                        tj - o.half_cols,
                        tj + o.half_cols,
                    );
                    let near_u = box_sum(
                        &ws.sat_u,
                        w,
                        ti - u.half_rows,
                        ti + u.half_rows,
                        tj - u.half_cols,
                        tj + u.half_cols,
                    );
                    if near_o == 0 && near_u == 0 {
                        continue;
                    }
                    let k = (r_first + i) * cols + c_first + j;
                    let far = (ws.spec[ti * nc + tj].re * scale).max(0.0);
                    let own = if self.imp[k] { co } else { 0.0 } + if self.und[k] { cu } else { 0.0 };
                    band[i * cols + c_first + j] = far + own;
                }
            }
        }
    }
}

/// FFT overlap-save over bands of `plan.rows − 2·halo_r` rows.
fn fft(
    shape: GridShape,
    imp: &[bool],
    und: &[bool],
    ko: &RadialKernel,
    ku: &RadialKernel,
    tile: usize,
    out: &mut [f64],
) {
    let halo_r = ko.half_rows.max(ku.half_rows);
    let halo_c = ko.half_cols.max(ku.half_cols);
    let plan = Fft2d::new(tile_len(tile, halo_r, shape.rows), tile_len(tile, halo_c, shape.cols));
    let spec_o = kernel_spectrum(&plan, ko);
    let spec_u = kernel_spectrum(&plan, ku);
    let job = FftJob { shape, imp, und, ko, ku, plan, spec_o, spec_u, halo_r, halo_c };
    let band_cells = job.out_rows() * shape.cols;
    let bands: Vec<(usize, &mut [f64])> = out.chunks_mut(band_cells).enumerate().collect();
    let threads = threads_for(shape.len()).min(bands.len());
    let queue = Mutex::new(bands);
    let work = || {
        let mut ws = job.workspace();
        loop {
            let next = queue.lock().map_or(None, |mut q| q.pop());
            let Some((b, band)) = next else { break };
            job.band(&mut ws, b * job.out_rows(), band);
        }
    };
    if threads <= 1 {
        work();
    } else {
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(work);
            }
        });
    }
}

/// Peak bytes of the FFT path's work buffers for `threads` threads and the
/// default tile (kernel spectra + per-thread tiles and tables).
pub(crate) fn fft_workspace_bytes(threads: usize) -> u64 {
    let n = DEFAULT_FFT_TILE as u64;
    let spectra = 2 * n * n * 8 + n * n * 16;
    let per_thread = 2 * n * n * 16 + 2 * (n + 1) * (n + 1) * 4 + 4 * n * 16;
    spectra + threads as u64 * per_thread
}

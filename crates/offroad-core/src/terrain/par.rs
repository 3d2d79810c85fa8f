//! Row-band parallelism for the per-cell passes of the terrain layers.
//!
//! Every 3×3 pass (slope, σ, roughness) and the direct potential sum write
//! each output cell from read-only inputs, so a row-major output is cut into
//! contiguous bands of rows, one per thread, with `std::thread::scope`.

use std::thread;

/// Below this many cells a pass runs on the calling thread: spawning costs
/// more than it saves.
const MIN_PARALLEL_CELLS: usize = 1 << 16;

/// Number of worker threads for a pass over `cells` cells.
pub(crate) fn threads_for(cells: usize) -> usize {
    if cells < MIN_PARALLEL_CELLS {
        1
    } else {
        thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    }
}

/// Rows per band when `rows` rows are split over `threads` threads.
fn band_rows(rows: usize, threads: usize) -> usize {
    rows.div_ceil(threads.max(1)).max(1)
}

/// Runs `f(first_row, band)` over row bands of the row-major `out`
/// (`cols` columns), in parallel. `band` holds whole rows.
pub(crate) fn for_row_bands<T, F>(cols: usize, out: &mut [T], f: F)
where
    T: Send,
    F: Fn(usize, &mut [T]) + Sync,
{
    let rows = out.len() / cols.max(1);
    let threads = threads_for(out.len()).min(rows);
    if threads <= 1 {
        f(0, out);
        return;
    }
    let band = band_rows(rows, threads);
    thread::scope(|s| {
        for (i, chunk) in out.chunks_mut(band * cols).enumerate() {
            let f = &f;
            s.spawn(move || f(i * band, chunk));
        }
    });
}

/// As [`for_row_bands`] with two outputs of the same shape, cut alike:
/// `f(first_row, band_a, band_b)`.
pub(crate) fn for_row_bands2<A, B, F>(cols: usize, out_a: &mut [A], out_b: &mut [B], f: F)
where
    A: Send,
    B: Send,
    F: Fn(usize, &mut [A], &mut [B]) + Sync,
{
    debug_assert_eq!(out_a.len(), out_b.len());
    let rows = out_a.len() / cols.max(1);
    let threads = threads_for(out_a.len()).min(rows);
    if threads <= 1 {
        f(0, out_a, out_b);
        return;
    }
    let band = band_rows(rows, threads);
    thread::scope(|s| {
        let chunks = out_a.chunks_mut(band * cols).zip(out_b.chunks_mut(band * cols));
        for (i, (a, b)) in chunks.enumerate() {
            let f = &f;
            s.spawn(move || f(i * band, a, b));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cover_every_row_once() {
        let cols = 7;
        for rows in [1usize, 2, 3, 100, 10_000] {
            let mut a = vec![0usize; rows * cols];
            let mut b = vec![0usize; rows * cols];
            for_row_bands2(cols, &mut a, &mut b, |r0, ba, bb| {
                for (k, (x, y)) in ba.iter_mut().zip(bb.iter_mut()).enumerate() {
                    *x += r0 * cols + k;
                    *y += 1;
                }
            });
            assert!(a.iter().enumerate().all(|(i, &v)| v == i));
            assert!(b.iter().all(|&v| v == 1));
            let mut c = vec![0usize; rows * cols];
            for_row_bands(cols, &mut c, |r0, band| {
                for (k, x) in band.iter_mut().enumerate() {
                    *x = r0 * cols + k;
                }
            });
            assert!(c.iter().enumerate().all(|(i, &v)| v == i));
        }
    }
}

//! Surface layers (D3, Eq. 6–7, Table 1): class codes, rolling resistance
//! `f_r` (given or sampled from a seed), `P_surface = C·f_r` and the uphill
//! penalty `k0`.

use super::par::{for_row_bands, for_row_bands2};
use crate::params::{CostParams, OBSTACLE_CODE, WATER_CODE};
use crate::rng::SplitMix64;

/// `(fr_min, fr_max, k0)` of a table class, indexed by surface code.
pub(crate) type ClassTable = [Option<(f64, f64, f64)>; 256];

/// The surface table of `params` indexed by code (water and obstacle codes
/// stay `None`).
pub(crate) fn class_table(params: &CostParams) -> ClassTable {
    let mut t: ClassTable = [None; 256];
    for s in &params.surfaces {
        t[usize::from(s.code)] = Some((s.fr_min, s.fr_max, s.k0));
    }
    t
}

/// True for the impassable surface codes (water 6, obstacle 7).
#[inline]
pub fn is_blocking_code(code: u8) -> bool {
    code == WATER_CODE || code == OBSTACLE_CODE
}

/// The four surface layers of a [`super::Terrain`], filled in place.
pub(crate) struct SurfaceLayers<'a> {
    /// Class code per cell.
    pub surface: &'a mut Vec<u8>,
    /// `f_r` per cell.
    pub rolling_resistance: &'a mut Vec<f64>,
    /// `C·f_r`.
    pub surface_cost: &'a mut Vec<f64>,
    /// `k0` of the class.
    pub slope_penalty: &'a mut Vec<f64>,
}

/// Fills the surface layers (inputs already validated).
///
/// `surface` is the given raster or `params.default_surface` everywhere.
/// Without a given `f_r`, one `SplitMix64::new(seed)` stream is drawn in
/// row-major order, one number per cell even on water and obstacle cells (so
/// the values do not depend on the mask): `f_r = fr_min + u·(fr_max − fr_min)`.
/// Codes 6 and 7 get `f_r = NaN` (hence `P_surface = NaN`) and `k0 = 0`.
pub(crate) fn fill_surface(
    n: usize,
    surface_in: Option<&[u8]>,
    fr_in: Option<&[f64]>,
    params: &CostParams,
    table: &ClassTable,
    seed: u64,
    out: &mut SurfaceLayers<'_>,
) {
    match surface_in {
        Some(s) => out.surface.extend_from_slice(s),
        None => out.surface.resize(n, params.default_surface),
    }
    out.rolling_resistance.reserve_exact(n);
    if let Some(fr) = fr_in {
        for (&code, &f) in out.surface.iter().zip(fr) {
            out.rolling_resistance.push(if is_blocking_code(code) { f64::NAN } else { f });
        }
    } else {
        out.rolling_resistance.resize(n, 0.0);
        let surface = &out.surface[..];
        // One stream in row-major order, cut into bands of cells (a "row" of
        // one cell); each band skips the stream to its first cell.
        for_row_bands(1, &mut out.rolling_resistance[..], |first, band| {
            let mut rng = SplitMix64::new(seed);
            rng.skip(first as u64);
            let codes = &surface[first..first + band.len()];
            for (fr, &code) in band.iter_mut().zip(codes) {
                let u = rng.next_f64();
                *fr = match table[usize::from(code)] {
                    Some((lo, hi, _)) => lo + u * (hi - lo),
                    None => f64::NAN,
                };
            }
        });
    }
    // C·f_r and k0, in parallel bands (first touch of two full layers).
    let (fr, codes) = (&out.rolling_resistance[..], &out.surface[..]);
    out.surface_cost.resize(n, 0.0);
    out.slope_penalty.resize(n, 0.0);
    for_row_bands2(1, &mut out.surface_cost[..], &mut out.slope_penalty[..], |first, cost, k0| {
        for (k, (pc, pk)) in cost.iter_mut().zip(k0.iter_mut()).enumerate() {
            *pc = params.c * fr[first + k];
            *pk = table[usize::from(codes[first + k])].map_or(0.0, |(_, _, k0)| k0);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn banded_sampling_equals_one_sequential_stream() {
        // Large enough to be cut into bands across threads.
        let n = 100_003;
        let params = CostParams::default();
        let table = class_table(&params);
        let codes: Vec<u8> = (0..n).map(|i| (i % 8) as u8).collect();
        let (mut s, mut fr, mut cost, mut k0) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut out = SurfaceLayers {
            surface: &mut s,
            rolling_resistance: &mut fr,
            surface_cost: &mut cost,
            slope_penalty: &mut k0,
        };
        fill_surface(n, Some(&codes), None, &params, &table, 99, &mut out);
        let mut rng = SplitMix64::new(99);
        for (i, &code) in codes.iter().enumerate() {
            let u = rng.next_f64();
            match table[usize::from(code)] {
                Some((lo, hi, _)) => assert_eq!(fr[i].to_bits(), (lo + u * (hi - lo)).to_bits()),
                None => assert!(fr[i].is_nan()),
            }
        }
    }
}

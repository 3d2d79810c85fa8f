//! Surface layers (D3, Eq. 6–7, Table 1): class codes, rolling resistance
//! `f_r` (given or sampled from a seed), `P_surface = C·f_r` and the uphill
//! penalty `k0`.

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
        let mut rng = SplitMix64::new(seed);
        for &code in out.surface.iter() {
            let u = rng.next_f64();
            let fr = match table[usize::from(code)] {
                Some((lo, hi, _)) => lo + u * (hi - lo),
                None => f64::NAN,
            };
            out.rolling_resistance.push(fr);
        }
    }
    out.surface_cost.extend(out.rolling_resistance.iter().map(|&f| params.c * f));
    out.slope_penalty
        .extend(out.surface.iter().map(|&code| table[usize::from(code)].map_or(0.0, |(_, _, k0)| k0)));
}

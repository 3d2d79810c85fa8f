//! Input checks of [`super::build_terrain`]: every problem is reported as a
//! typed error naming the array, the value and a cell, before any layer is
//! allocated.

use super::surface::{is_blocking_code, ClassTable};
use super::TerrainInput;
use crate::error::{invalid, Result};

/// The largest elevation magnitude accepted, metres (Earth's relief is within ±1.1·10⁴ m).
pub(crate) const MAX_ABS_ELEVATION_M: f64 = 1e9;

/// Checks shape, lengths, elevations, surface codes and given `f_r`.
///
/// # Errors
/// [`crate::OffroadError::InvalidInput`] for the first problem found.
pub(crate) fn validate_input(input: &TerrainInput<'_>, table: &ClassTable) -> Result<()> {
    let shape = input.shape;
    if shape.rows < 2 || shape.cols < 2 {
        return Err(invalid(format!(
            "the DEM has shape {} x {}; it needs at least 2 rows and 2 columns",
            shape.rows, shape.cols
        )));
    }
    shape.check_len("elevation", input.elevation)?;
    if let Some(s) = input.surface {
        shape.check_len("surface", s)?;
    }
    if let Some(f) = input.rolling_resistance {
        shape.check_len("rolling_resistance", f)?;
    }
    if let Some(o) = input.obstacles {
        shape.check_len("obstacles", o)?;
    }
    let mut any_finite = false;
    for (i, &z) in input.elevation.iter().enumerate() {
        if z.is_infinite() {
            return Err(invalid(format!("elevation is {z} at cell {:?}; use NaN for nodata", shape.cell(i))));
        }
        if z.abs() > MAX_ABS_ELEVATION_M {
            // Differences of such heights overflow to ±inf and the slope to NaN on a
            // passable cell (found by the `terrain_build` fuzz target).
            return Err(invalid(format!(
                "elevation is {z:e} at cell {:?}; heights beyond ±{MAX_ABS_ELEVATION_M:e} m are not plausible",
                shape.cell(i)
            )));
        }
        any_finite |= z.is_finite();
    }
    if !any_finite {
        return Err(invalid("the DEM has no finite elevation"));
    }
    if let Some(s) = input.surface {
        for (i, &code) in s.iter().enumerate() {
            if table[usize::from(code)].is_none() && !is_blocking_code(code) {
                let mut codes: Vec<String> =
                    (0..=255u8).filter(|&c| table[usize::from(c)].is_some()).map(|c| c.to_string()).collect();
                codes.push("6 (water)".into());
                codes.push("7 (obstacle)".into());
                return Err(invalid(format!(
                    "surface code {code} at cell {:?} is not a known code; known: {}",
                    shape.cell(i),
                    codes.join(", ")
                )));
            }
        }
    }
    if let Some(fr) = input.rolling_resistance {
        for (i, &f) in fr.iter().enumerate() {
            let code = input.surface.map(|s| s[i]);
            if code.is_some_and(is_blocking_code) {
                continue;
            }
            if f.is_nan() && input.elevation[i].is_nan() {
                continue;
            }
            if !(f > 0.0 && f < 1.0) {
                return Err(invalid(format!(
                    "rolling_resistance is {f} at cell {:?}; it must lie in (0, 1) (NaN only on water, obstacle or nodata cells)",
                    shape.cell(i)
                )));
            }
        }
    }
    Ok(())
}

/// The largest potential-kernel half extent accepted, in cells: `ρ / min(dx, dy)`.
/// Beyond it the kernel (and its FFT tiles) would need gigabytes, or for a
/// subnormal cell size loop practically forever (found by the `terrain_build`
/// fuzz target, see docs/robustness.md).
pub(crate) const MAX_KERNEL_HALF_CELLS: f64 = 1024.0;

/// Refuses cell sizes so small against `ρ_obs`/`ρ_und` (D6) that the
/// potential's kernel would not fit in memory, before anything is allocated.
///
/// # Errors
/// [`crate::OffroadError::TooLarge`] naming the radius, the cell size and the limit.
pub(crate) fn validate_kernel_extent(
    cell: crate::grid::CellSize,
    params: &crate::params::CostParams,
) -> Result<()> {
    let rho = params.rho_obs_m.max(params.rho_und_m);
    let side = cell.dx.min(cell.dy);
    let cells = rho / side;
    if cells > MAX_KERNEL_HALF_CELLS {
        return Err(crate::OffroadError::TooLarge(format!(
            "the potential radius of {rho} m spans {cells:.3e} cells of {} x {} m; at most {MAX_KERNEL_HALF_CELLS} \
             cells are supported: use a coarser DEM or smaller rho_obs_m / rho_und_m (D6)",
            cell.dx, cell.dy
        )));
    }
    Ok(())
}

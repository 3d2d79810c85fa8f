//! The radial kernel of Eq. (8) (D6): one hazard class's term
//! `½k(1/(d + ε) − 1/ρ)²` for every offset within its radius `ρ`, with `d`
//! the metric distance between cell centres (`dx` and `dy` may differ).

use crate::grid::CellSize;
use crate::params::CostParams;

/// One term of Eq. (8): `½k(1/(d + ε) − 1/ρ)²`.
#[inline]
pub fn repulsion(k: f64, epsilon: f64, rho: f64, d: f64) -> f64 {
    let t = 1.0 / (d + epsilon) - 1.0 / rho;
    0.5 * k * t * t
}

/// The radial kernel of one hazard class.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadialKernel {
    /// Cell size the offsets are measured with.
    pub cell: CellSize,
    /// `k` of Eq. (8).
    pub k: f64,
    /// `ε` of Eq. (8), metres.
    pub epsilon: f64,
    /// Influence radius `ρ`, metres.
    pub rho: f64,
    /// Largest row offset within `ρ`: `half_rows·dy ≤ ρ`.
    pub half_rows: usize,
    /// Largest column offset within `ρ`: `half_cols·dx ≤ ρ`.
    pub half_cols: usize,
}

/// Largest `h` with `h·side ≤ rho`, computed with the same `step_m`
/// arithmetic as the kernel itself.
fn half_extent(rho: f64, side: f64, step: impl Fn(isize) -> f64) -> usize {
    let mut h = (rho / side).floor().max(0.0) as isize;
    while h > 0 && step(h) > rho {
        h -= 1;
    }
    while step(h + 1) <= rho {
        h += 1;
    }
    h as usize
}

impl RadialKernel {
    /// The kernel of radius `rho` for cells of `cell`.
    pub fn new(cell: CellSize, k: f64, epsilon: f64, rho: f64) -> Self {
        let half_rows = half_extent(rho, cell.dy, |h| cell.step_m(h, 0));
        let half_cols = half_extent(rho, cell.dx, |h| cell.step_m(0, h));
        Self { cell, k, epsilon, rho, half_rows, half_cols }
    }

    /// The kernel's value at offset `(dr, dc)` cells: Eq. (8) when `d ≤ ρ`, else 0.
    #[inline]
    pub fn at(&self, dr: isize, dc: isize) -> f64 {
        let d = self.cell.step_m(dr, dc);
        if d <= self.rho {
            repulsion(self.k, self.epsilon, self.rho, d)
        } else {
            0.0
        }
    }

    /// The term of a hazard on the cell itself (`d = 0`).
    pub fn centre(&self) -> f64 {
        repulsion(self.k, self.epsilon, self.rho, 0.0)
    }

    /// Cells of the bounding box `(2·half_rows + 1)·(2·half_cols + 1)`.
    pub fn box_cells(&self) -> usize {
        (2 * self.half_rows + 1) * (2 * self.half_cols + 1)
    }

    /// Every non-centre offset within `ρ` with its weight.
    pub(crate) fn offsets(&self) -> Vec<(isize, isize, f64)> {
        let (hr, hc) = (self.half_rows as isize, self.half_cols as isize);
        let mut v = Vec::new();
        for dr in -hr..=hr {
            for dc in -hc..=hc {
                let w = self.at(dr, dc);
                if (dr, dc) != (0, 0) && self.cell.step_m(dr, dc) <= self.rho {
                    v.push((dr, dc, w));
                }
            }
        }
        v
    }
}

/// The two kernels of `params` (impassable, undulating).
pub fn kernels(cell: CellSize, params: &CostParams) -> (RadialKernel, RadialKernel) {
    (
        RadialKernel::new(cell, params.k, params.epsilon, params.rho_obs_m),
        RadialKernel::new(cell, params.k, params.epsilon, params.rho_und_m),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extents_and_values() {
        let k = RadialKernel::new(CellSize::new(1.3, 0.7).unwrap(), 1.0, 0.001, 20.0);
        // 15·1.3 = 19.5 ≤ 20 < 16·1.3 = 20.8; 28·0.7 = 19.6 ≤ 20 < 29·0.7 = 20.3.
        assert_eq!((k.half_rows, k.half_cols), (28, 15));
        // A radius landing exactly on a cell centre includes it.
        let k3 = RadialKernel::new(CellSize::square(1.0).unwrap(), 1.0, 0.001, 3.0);
        assert_eq!((k3.half_rows, k3.half_cols), (3, 3));
        assert!(k3.at(0, 3) > 0.0 && k3.at(1, 3) == 0.0);
        // ½(1/1.001 − 1/3)² one cell away; centre ½(1000 − 1/3)².
        assert!((k3.at(1, 0) - 0.5 * (1.0 / 1.001 - 1.0 / 3.0f64).powi(2)).abs() < 1e-15);
        assert!((k3.centre() - 0.5 * (1000.0 - 1.0 / 3.0f64).powi(2)).abs() < 1e-9);
        // 4 axis cells at d = 1, 2, 3 each, 4 at √2, 8 at √5, 4 at √8: 28 offsets.
        assert_eq!(k3.offsets().len(), 28);
    }
}

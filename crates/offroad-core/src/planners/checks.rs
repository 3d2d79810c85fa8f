//! The checks every planner runs before searching: endpoints inside and not
//! blocked, and usable layers under every passable cell.

use crate::error::{invalid, OffroadError, Result};
use crate::grid::{Cell, GridShape};
use crate::terrain::TerrainView;

/// Checks that start and goal are inside `shape` and not `blocked` (a
/// predicate over row-major indices: the impassable layer, or a cost
/// raster's non-finite costs).
///
/// # Errors
/// `StartOutsideMap`, `GoalOutsideMap`, `StartBlocked`, `GoalBlocked`.
pub(super) fn check_endpoints(
    shape: GridShape,
    start: Cell,
    goal: Cell,
    blocked: impl Fn(usize) -> bool,
) -> Result<()> {
    let inside = |c: Cell| c.0 < shape.rows && c.1 < shape.cols;
    if !inside(start) {
        return Err(OffroadError::StartOutsideMap(start, shape.rows, shape.cols));
    }
    if !inside(goal) {
        return Err(OffroadError::GoalOutsideMap(goal, shape.rows, shape.cols));
    }
    if blocked(shape.idx(start)) {
        return Err(OffroadError::StartBlocked(start));
    }
    if blocked(shape.idx(goal)) {
        return Err(OffroadError::GoalBlocked(goal));
    }
    Ok(())
}

/// Checks the layers of every passable cell: finite elevation, `0 ≤ θ < π/2`,
/// finite non-negative surface cost, slope penalty and potential. Returns the
/// least `surface_cost` and the least `potential` over passable cells (the
/// `optimal` heuristic's slopes).
///
/// # Errors
/// [`OffroadError::InvalidInput`] naming the first bad layer and cell.
pub(super) fn check_layers(view: &TerrainView<'_>) -> Result<(f64, f64)> {
    let mut min_surface = f64::INFINITY;
    let mut min_potential = f64::INFINITY;
    for i in 0..view.shape.len() {
        if view.impassable[i] {
            continue;
        }
        let (h, t, s, k, p) = (
            view.elevation[i],
            view.theta[i],
            view.surface_cost[i],
            view.slope_penalty[i],
            view.potential[i],
        );
        let bad = if !h.is_finite() {
            Some(("elevation", h))
        } else if !(0.0..std::f64::consts::FRAC_PI_2).contains(&t) {
            Some(("theta", t))
        } else if !(s.is_finite() && s >= 0.0) {
            Some(("surface_cost", s))
        } else if !(k.is_finite() && k >= 0.0) {
            Some(("slope_penalty", k))
        } else if !(p.is_finite() && p >= 0.0) {
            Some(("potential", p))
        } else {
            None
        };
        if let Some((what, v)) = bad {
            return Err(invalid(format!(
                "{what} of passable cell {:?} is {v}; planners need finite non-negative values \
                 (theta below pi/2)",
                view.shape.cell(i)
            )));
        }
        min_surface = min_surface.min(s);
        min_potential = min_potential.min(p);
    }
    Ok((min_surface, min_potential))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::CellSize;

    #[test]
    fn endpoints_in_order_of_the_checks() {
        let shape = GridShape::new(2, 3);
        let blocked = |i: usize| i == 4;
        assert_eq!(check_endpoints(shape, (0, 0), (1, 2), blocked), Ok(()));
        assert_eq!(
            check_endpoints(shape, (2, 0), (9, 9), blocked),
            Err(OffroadError::StartOutsideMap((2, 0), 2, 3))
        );
        assert_eq!(
            check_endpoints(shape, (0, 0), (0, 3), blocked),
            Err(OffroadError::GoalOutsideMap((0, 3), 2, 3))
        );
        assert_eq!(check_endpoints(shape, (1, 1), (1, 1), blocked), Err(OffroadError::StartBlocked((1, 1))));
        assert_eq!(check_endpoints(shape, (0, 0), (1, 1), blocked), Err(OffroadError::GoalBlocked((1, 1))));
    }

    #[test]
    fn layers_of_passable_cells_only() {
        let (mut theta, z) = (vec![0.0; 4], vec![0.0; 4]);
        let (surf, pot) = (vec![3.0, 2.0, 0.5, 1.0], vec![0.0, 4.0, 1.0, 2.0]);
        let mut imp = vec![false, false, true, false];
        theta[2] = 2.0; // impassable: not checked
        let view = |imp: &[bool], theta: &[f64]| -> Result<(f64, f64)> {
            check_layers(&TerrainView {
                shape: GridShape::new(2, 2),
                cell: CellSize::square(1.0).unwrap(),
                elevation: &z,
                theta,
                impassable: imp,
                surface_cost: &surf,
                slope_penalty: &z,
                potential: &pot,
            })
        };
        // The least surface cost and potential of the three passable cells.
        assert_eq!(view(&imp, &theta), Ok((1.0, 0.0)));
        imp[2] = false;
        let e = view(&imp, &theta).unwrap_err().to_string();
        assert!(e.contains("theta of passable cell (1, 0) is 2"), "{e}");
    }
}

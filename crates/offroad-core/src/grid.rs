//! Grid geometry (D1): row 0 is north, column 0 is west, cell sizes in metres.

use crate::error::{invalid, Result};

/// A cell as `(row, col)`.
pub type Cell = (usize, usize);

/// Rows and columns of a raster; data is stored row-major (`idx = r·cols + c`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GridShape {
    /// Number of rows (north → south).
    pub rows: usize,
    /// Number of columns (west → east).
    pub cols: usize,
}

impl GridShape {
    /// A shape of `rows × cols`.
    pub fn new(rows: usize, cols: usize) -> Self {
        Self { rows, cols }
    }
    /// Number of cells.
    pub fn len(&self) -> usize {
        self.rows * self.cols
    }
    /// True when the grid has no cell.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Row-major index of a cell.
    #[inline]
    pub fn idx(&self, cell: Cell) -> usize {
        cell.0 * self.cols + cell.1
    }
    /// Cell of a row-major index.
    #[inline]
    pub fn cell(&self, idx: usize) -> Cell {
        (idx / self.cols, idx % self.cols)
    }
    /// True when `(r, c)` (signed) lies inside the grid.
    #[inline]
    pub fn contains(&self, r: isize, c: isize) -> bool {
        r >= 0 && c >= 0 && (r as usize) < self.rows && (c as usize) < self.cols
    }
    /// Checks that a slice has exactly `len()` elements.
    ///
    /// # Errors
    /// [`crate::OffroadError::InvalidInput`] naming `what` when the length differs.
    pub fn check_len<T>(&self, what: &str, data: &[T]) -> Result<()> {
        if data.len() == self.len() {
            Ok(())
        } else {
            Err(invalid(format!(
                "{what} has {} cells but the DEM has {} x {} = {}",
                data.len(),
                self.rows,
                self.cols,
                self.len()
            )))
        }
    }
}

/// Cell size in metres: `dx` along columns (east), `dy` along rows (south).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellSize {
    /// Width of a cell in metres (column spacing).
    pub dx: f64,
    /// Height of a cell in metres (row spacing).
    pub dy: f64,
}

impl CellSize {
    /// A cell size, validated: both sides finite and positive.
    ///
    /// # Errors
    /// [`crate::OffroadError::InvalidInput`] for a non-finite or non-positive side.
    pub fn new(dx: f64, dy: f64) -> Result<Self> {
        for (name, v) in [("dx", dx), ("dy", dy)] {
            if !v.is_finite() || v <= 0.0 {
                return Err(invalid(format!(
                    "cell size {name} must be a finite positive number of metres, got {v}"
                )));
            }
        }
        Ok(Self { dx, dy })
    }
    /// Square cells of `side` metres.
    ///
    /// # Errors
    /// As [`CellSize::new`].
    pub fn square(side: f64) -> Result<Self> {
        Self::new(side, side)
    }
    /// Euclidean length in metres of a move of `(dr, dc)` cells.
    #[inline]
    pub fn step_m(&self, dr: isize, dc: isize) -> f64 {
        let y = dr as f64 * self.dy;
        let x = dc as f64 * self.dx;
        (x * x + y * y).sqrt()
    }
    /// Metric distance between two cell centres.
    #[inline]
    pub fn dist_m(&self, a: Cell, b: Cell) -> f64 {
        self.step_m(b.0 as isize - a.0 as isize, b.1 as isize - a.1 as isize)
    }
}

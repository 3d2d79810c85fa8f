//! Hand-built maps shared by the integration tests: flat, open, surface cost 1,
//! no slope, no slope penalty, no potential, 1 m cells, until a test changes a
//! layer.

#![allow(dead_code)] // each test file uses a different part

use offroad_core::grid::{Cell, CellSize, GridShape};
use offroad_core::TerrainView;

/// Owned layers of a [`TerrainView`], public so a test can edit any of them.
pub struct Map {
    pub shape: GridShape,
    pub cell: CellSize,
    pub z: Vec<f64>,
    pub theta: Vec<f64>,
    pub blocked: Vec<bool>,
    pub cost: Vec<f64>,
    pub k0: Vec<f64>,
    pub pot: Vec<f64>,
}

impl Map {
    /// A flat open map of `rows × cols` one-metre cells.
    pub fn open(rows: usize, cols: usize) -> Self {
        let n = rows * cols;
        Self {
            shape: GridShape::new(rows, cols),
            cell: CellSize::square(1.0).unwrap(),
            z: vec![0.0; n],
            theta: vec![0.0; n],
            blocked: vec![false; n],
            cost: vec![1.0; n],
            k0: vec![0.0; n],
            pot: vec![0.0; n],
        }
    }

    /// Marks `(r, c)` impassable.
    pub fn block(&mut self, r: usize, c: usize) {
        let i = self.shape.idx((r, c));
        self.blocked[i] = true;
    }

    /// Sets every layer of one cell.
    pub fn set(&mut self, c: Cell, z: f64, theta: f64, cost: f64, k0: f64, pot: f64) {
        let i = self.shape.idx(c);
        (self.z[i], self.theta[i], self.cost[i], self.k0[i], self.pot[i]) = (z, theta, cost, k0, pot);
    }

    /// The borrowed view planners, smoothers and metrics read.
    pub fn view(&self) -> TerrainView<'_> {
        let view = TerrainView {
            shape: self.shape,
            cell: self.cell,
            elevation: &self.z,
            theta: &self.theta,
            impassable: &self.blocked,
            surface_cost: &self.cost,
            slope_penalty: &self.k0,
            potential: &self.pot,
        };
        view.validate().unwrap();
        view
    }
}

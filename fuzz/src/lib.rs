//! Shared decoding of fuzz inputs: a byte reader that never fails (missing
//! bytes read as zero) and a small map built from it, so every target sees
//! structured inputs while libFuzzer mutates plain bytes.

use offroad_core::grid::{Cell, CellSize, GridShape};
use offroad_core::planners::moves::crossed_cells;
use offroad_core::{build_terrain, CostParams, Terrain, TerrainInput};

/// Reads structured values from the fuzzer's bytes; past the end, zeros.
pub struct Reader<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// A reader over `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Self { data, at: 0 }
    }
    /// The next byte (0 past the end).
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    /// A value in `lo..=hi`.
    pub fn range(&mut self, lo: usize, hi: usize) -> usize {
        lo + usize::from(self.u8()) % (hi - lo + 1)
    }
    /// Eight bytes as an `f64` bit pattern: any value, NaN and ±inf included.
    pub fn any_f64(&mut self) -> f64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        f64::from_le_bytes(b)
    }
    /// A cell size: mostly sane (0.25..16 m), sometimes any bit pattern.
    pub fn cell_size(&mut self) -> f64 {
        let k = self.u8();
        if k < 16 {
            self.any_f64()
        } else {
            0.25 * f64::from(1 + k % 64)
        }
    }
}

/// A small random terrain from the reader: `rows × cols` in 2..=10, heights
/// in 0.25 m steps up to 8 m (some cells NaN), surface codes 0..=7, an
/// obstacle mask; `None` when the core rejects the input (a typed error).
pub fn small_terrain(rd: &mut Reader<'_>) -> Option<Terrain> {
    let (rows, cols) = (rd.range(2, 10), rd.range(2, 10));
    let (dx, dy) = (rd.cell_size(), rd.cell_size());
    let n = rows * cols;
    let elevation: Vec<f64> =
        (0..n).map(|_| match rd.u8() { 255 => f64::NAN, b => 0.25 * f64::from(b % 32) }).collect();
    let surface: Vec<u8> = (0..n).map(|_| rd.u8() % 8).collect();
    let obstacles: Vec<bool> = (0..n).map(|_| rd.u8() < 40).collect();
    let cell = CellSize::new(dx, dy).ok()?;
    let input = TerrainInput {
        shape: GridShape::new(rows, cols),
        cell,
        elevation: &elevation,
        surface: Some(&surface),
        rolling_resistance: None,
        obstacles: Some(&obstacles),
    };
    build_terrain(&input, &CostParams::default(), u64::from(rd.u8())).ok()
}

/// Panics unless `cells` is a valid grid path from `start` to `goal` on
/// `impassable`: moves of at most `max_step` cells per axis, every end and
/// every crossed cell (supercover, D4/D10) inside and passable.
pub fn assert_valid_path(shape: GridShape, impassable: &[bool], cells: &[Cell], start: Cell, goal: Cell, max_step: usize) {
    assert_eq!(cells.first(), Some(&start), "path does not start at the start");
    assert_eq!(cells.last(), Some(&goal), "path does not end at the goal");
    for &c in cells {
        assert!(c.0 < shape.rows && c.1 < shape.cols, "cell {c:?} outside the map");
        assert!(!impassable[shape.idx(c)], "cell {c:?} impassable");
    }
    for w in cells.windows(2) {
        let (dr, dc) = (w[1].0 as isize - w[0].0 as isize, w[1].1 as isize - w[0].1 as isize);
        let step = dr.unsigned_abs().max(dc.unsigned_abs());
        assert!((1..=max_step).contains(&step), "bad move {:?} -> {:?}", w[0], w[1]);
        for (r, c) in crossed_cells(dr, dc) {
            let cell = ((w[0].0 as isize + r) as usize, (w[0].1 as isize + c) as usize);
            assert!(!impassable[shape.idx(cell)], "move {:?} -> {:?} crosses {cell:?}", w[0], w[1]);
        }
    }
}

//! The terrain builder on arbitrary small grids: any elevation bit pattern
//! (NaN, ±inf, huge), any cell size, any surface code and obstacle mask.
//! Only typed errors, or layers of the right length with the documented
//! invariants; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use offroad_core::grid::{CellSize, GridShape};
use offroad_core::{build_terrain, CostParams, TerrainInput};
use offroad_fuzz::Reader;

fuzz_target!(|data: &[u8]| {
    let mut rd = Reader::new(data);
    let (rows, cols) = (rd.range(0, 9), rd.range(0, 9));
    let (dx, dy) = (rd.cell_size(), rd.cell_size());
    let n = rows * cols;
    let elevation: Vec<f64> = (0..n).map(|_| if rd.u8() < 64 { rd.any_f64() } else { f64::from(rd.u8()) * 0.1 }).collect();
    let surface: Vec<u8> = (0..n).map(|_| rd.u8() % 10).collect();
    let obstacles: Vec<bool> = (0..n).map(|_| rd.u8() < 50).collect();
    let fr: Vec<f64> = (0..n).map(|_| f64::from(rd.u8()) / 256.0).collect();
    let Ok(cell) = CellSize::new(dx, dy) else { return };
    let use_fr = rd.u8() & 1 == 1;
    let input = TerrainInput {
        shape: GridShape::new(rows, cols),
        cell,
        elevation: &elevation,
        surface: Some(&surface),
        rolling_resistance: if use_fr { Some(&fr) } else { None },
        obstacles: Some(&obstacles),
    };
    if let Ok(t) = build_terrain(&input, &CostParams::default(), u64::from(rd.u8())) {
        assert_eq!(t.potential.len(), n);
        for i in 0..n {
            assert!(t.slope_percent[i] >= 0.0 || t.slope_percent[i].is_nan());
            if !t.impassable[i] {
                assert!(t.potential[i].is_finite() && t.potential[i] >= 0.0, "potential {i}");
                assert!(t.surface_cost[i].is_finite() && t.surface_cost[i] > 0.0, "surface cost {i}");
                assert!(t.theta[i].is_finite(), "theta {i}");
            }
            assert!(!(t.undulating[i] && t.impassable[i]), "undulating impassable cell {i}");
        }
    }
});

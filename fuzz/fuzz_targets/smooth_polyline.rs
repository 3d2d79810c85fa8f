//! Both smoothers on arbitrary polylines (any cells, any jumps, repeated
//! cells, outside the map) over arbitrary small terrains: a typed error or
//! a result whose verdict is honest (feasible ⇔ no violation) and whose
//! samples start and end at the first and last key; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use offroad_core::params::Vehicle;
use offroad_core::geom::cell_center;
use offroad_core::smooth::{smooth_path, FilterParams, SmoothParams, Smoother};
use offroad_fuzz::{small_terrain, Reader};

fuzz_target!(|data: &[u8]| {
    let mut rd = Reader::new(data);
    let Some(t) = small_terrain(&mut rd) else { return };
    let view = t.view();
    let n = rd.range(1, 12);
    let cells: Vec<(usize, usize)> =
        (0..n).map(|_| (rd.range(0, view.shape.rows), rd.range(0, view.shape.cols))).collect();
    for smoother in [Smoother::Bezier, Smoother::G2] {
        let Ok(r) = smooth_path(&view, &cells, &Vehicle::default(), smoother, &FilterParams::default(), &SmoothParams::default())
        else {
            continue;
        };
        assert_eq!(r.feasible, r.violations.is_empty());
        assert_eq!(r.key_cells.first(), cells.first());
        assert_eq!(r.key_cells.last(), cells.last());
        let (a, b) = (cell_center(cells[0], view.cell), cell_center(cells[n - 1], view.cell));
        assert!((r.x[0] - a.0).abs() < 1e-9 && (r.y[0] - a.1).abs() < 1e-9);
        let last = r.x.len() - 1;
        assert!((r.x[last] - b.0).abs() < 1e-9 && (r.y[last] - b.1).abs() < 1e-9);
        assert!(r.s.windows(2).all(|w| w[1] >= w[0]));
    }
});

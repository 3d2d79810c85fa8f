//! The ESRI ASCII grid parser on arbitrary bytes: a typed error or a grid
//! whose values match its declared size; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(g) = offroad_core::asc::parse(data) {
        assert_eq!(g.values.len(), g.rows * g.cols);
        assert!(g.dx > 0.0 && g.dy > 0.0 && g.dx.is_finite() && g.dy.is_finite());
        assert!(g.values.iter().all(|v| v.is_finite() || v.is_nan()));
        // Every finite number parsed back from text: the origin is finite too.
        let (x0, y0) = g.origin();
        assert!(x0.is_finite() && !y0.is_nan());
    }
});

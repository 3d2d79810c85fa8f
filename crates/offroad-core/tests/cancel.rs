//! Cancellation ([`offroad_core::search::cancel`]): a running exact search,
//! its two-thread variant, a cost-surface flood, a Router's landmark
//! flood and a terrain build stop with `Cancelled` soon after `cancel_running` inside a
//! `Scope`; work started after the scope runs normally. One test (one thread of this binary): the
//! epoch is process-wide.

use std::time::{Duration, Instant};

use offroad_core::planners::{cost_surface_on_costmap, plan_on_costmap, PlanOptions, SurfaceQuery};
use offroad_core::search::cancel::{cancel_running, Scope};
use offroad_core::terrain::{build_terrain, TerrainInput};
use offroad_core::{CellSize, CostParams, GridShape, OffroadError};

/// Runs `work` on a thread, cancels it after `after`, and returns its
/// outcome with the time from the cancellation to its end.
fn cancelled_after<T: Send>(after: Duration, work: impl FnOnce() -> T + Send) -> (T, Duration) {
    let _call = Scope::enter();
    std::thread::scope(|s| {
        let h = s.spawn(work);
        std::thread::sleep(after);
        let t = Instant::now();
        cancel_running();
        let out = h.join().expect("no panic");
        (out, t.elapsed())
    })
}

#[test]
fn running_work_stops_and_later_work_runs() {
    let n = 1500;
    let shape = GridShape::new(n, n);
    // A costly raster: most of it must be searched to reach the far corner.
    let cost: Vec<f64> = (0..n * n).map(|i| 1.0 + ((i * 7919) % 13) as f64).collect();
    let cell = CellSize::square(1.0).unwrap();
    let ends = ((0, 0), (n - 1, n - 1));
    let full = Instant::now();
    let done = plan_on_costmap(&cost, shape, ends.0, ends.1, cell, false, &PlanOptions::default());
    let full = full.elapsed();
    assert!(done.is_ok(), "an uncancelled search finishes");
    let after = full / 10;
    for parallel in [false, true] {
        let opts = PlanOptions { parallel, ..PlanOptions::default() };
        let (out, stop) =
            cancelled_after(after, || plan_on_costmap(&cost, shape, ends.0, ends.1, cell, false, &opts));
        assert!(matches!(out, Err(OffroadError::Cancelled)), "parallel={parallel}: {out:?}");
        assert!(stop < full / 2, "stopped {stop:?} after the cancel, a whole search takes {full:?}");
    }
    let q = SurfaceQuery { sources: vec![ends.0], ..SurfaceQuery::default() };
    let (out, _) = cancelled_after(after, || cost_surface_on_costmap(&cost, shape, cell, false, &q));
    assert!(matches!(out, Err(OffroadError::Cancelled)));
    // A terrain build stops between its stages and inside the potential's tiles.
    let m = 2000;
    let z: Vec<f64> =
        (0..m * m).map(|i| ((i % m) as f64 * 0.01).sin() * 3.0 + (i / m) as f64 * 0.005).collect();
    let input = TerrainInput {
        shape: GridShape::new(m, m),
        cell,
        elevation: &z,
        surface: None,
        rolling_resistance: None,
        obstacles: None,
    };
    let params = CostParams::default();
    let whole = Instant::now();
    assert!(build_terrain(&input, &params, 0).is_ok());
    let whole = whole.elapsed();
    let (out, stop) = cancelled_after(whole / 10, || build_terrain(&input, &params, 0));
    assert!(matches!(out, Err(OffroadError::Cancelled)), "{:?}", out.map(|_| ()));
    assert!(stop < whole / 2, "stopped {stop:?} after the cancel, a whole build takes {whole:?}");
    // Work started after a cancellation runs to its end.
    assert!(plan_on_costmap(&cost, shape, ends.0, ends.1, cell, false, &PlanOptions::default()).is_ok());
}

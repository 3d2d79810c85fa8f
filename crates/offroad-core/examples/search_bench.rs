//! Times one exact search on a random raster (costs in [1, 10], ~10 %
//! blocked, corner to corner), the case of `benchmarks/bench_planners.py`:
//!
//! ```text
//! cargo run --release --example search_bench -- costmap|costmap-cc|optimal8|optimal24 [side] [repeats] [hilly|flat] [serial]
//! ```
//!
//! `optimal*` runs on a flat terrain (the benchmark's), or with `hilly` on
//! random elevations, slopes and `k0` (the D4 climb term, as `full_map_timing`). Prints the wall time of each run, the closed cells, pushes and the cost.

use offroad_core::planners::{plan, plan_on_costmap, OptimalNeighbourhood, PlanOptions, PlannerKind};
use offroad_core::{CellSize, GridShape, TerrainView};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).map_or("costmap", String::as_str);
    let side: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let repeats: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let shape = GridShape::new(side, side);
    let n = shape.len();
    // xorshift: costs in [1, 10], ~10 % blocked, the corners open.
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut cost: Vec<f64> =
        (0..n).map(|_| if next() < 0.1 { f64::INFINITY } else { 1.0 + 9.0 * next() }).collect();
    cost[0] = 1.0;
    cost[n - 1] = 1.0;
    let blocked: Vec<bool> = cost.iter().map(|c| !c.is_finite()).collect();
    let surface: Vec<f64> = cost.iter().map(|&c| if c.is_finite() { c } else { 0.0 }).collect();
    let zero = vec![0.0; n];
    let hilly = args.get(4).is_some_and(|a| a == "hilly");
    let mut layer =
        |scale: f64| -> Vec<f64> { (0..n).map(|_| if hilly { scale * next() } else { 0.0 }).collect() };
    let (elevation, theta, k0) = (layer(3.0), layer(0.5), layer(20.0));
    let cell = CellSize::square(1.0).expect("unit cells");
    let view = TerrainView {
        shape,
        cell,
        elevation: &elevation,
        theta: &theta,
        impassable: &blocked,
        surface_cost: &surface,
        slope_penalty: &k0,
        potential: &zero,
    };
    // `parallel` (two threads) unless the fifth argument is `serial`.
    let parallel = args.get(5).is_none_or(|a| a != "serial");
    let base = PlanOptions { record_closed: false, parallel, ..PlanOptions::default() };
    let (start, goal) = ((0, 0), (side - 1, side - 1));
    for _ in 0..repeats {
        let t = std::time::Instant::now();
        let res = match case {
            "costmap" => plan_on_costmap(&cost, shape, start, goal, cell, false, &base),
            "costmap-cc" => plan_on_costmap(&cost, shape, start, goal, cell, true, &base),
            "optimal8" | "optimal24" => {
                let neigh = if case == "optimal8" {
                    OptimalNeighbourhood::Eight
                } else {
                    OptimalNeighbourhood::TwentyFour
                };
                let o = PlanOptions {
                    planner: PlannerKind::Optimal,
                    optimal_neighbourhood: neigh,
                    ..base.clone()
                };
                plan(&view, start, goal, &o)
            }
            other => panic!("unknown case {other}: costmap, costmap-cc, optimal8, optimal24"),
        }
        .expect("a path");
        println!(
            "{case} {side}x{side}: {:.3} s, closed {}, pushes {}, reopenings {}, cost {:.9}",
            t.elapsed().as_secs_f64(),
            res.search_nodes,
            res.pushes,
            res.reopenings,
            res.cost_j
        );
    }
}

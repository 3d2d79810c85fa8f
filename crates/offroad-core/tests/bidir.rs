//! `plan_on_costmap` and `optimal` on rasters large enough for the exact
//! search from both ends on two threads (`planners/exact/two_threads.rs`,
//! with `parallel`) against the one-thread search: the same optimal cost, a
//! valid path.

use offroad_core::planners::{plan_on_costmap, PlanOptions};
use offroad_core::{CellSize, GridShape};

fn unit() -> CellSize {
    CellSize::square(1.0).unwrap()
}

/// Costs in [1, 10], ~10 % blocked, corners open (the benchmark's raster).
fn raster(side: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut cost: Vec<f64> =
        (0..side * side).map(|_| if next() < 0.1 { f64::INFINITY } else { 1.0 + 9.0 * next() }).collect();
    cost[0] = 1.0;
    let n = cost.len();
    cost[n - 1] = 1.0;
    cost
}

#[test]
fn two_threads_find_the_unidirectional_cost() {
    let side = 512;
    let shape = GridShape::new(side, side);
    for (seed, corner) in [(0x9E37_79B9_7F4A_7C15, false), (12345, true)] {
        let cost = raster(side, seed);
        let opts = PlanOptions { record_closed: true, parallel: true, ..PlanOptions::default() };
        let (start, goal) = ((3, 5), (side - 1, side - 1));
        let bi = plan_on_costmap(&cost, shape, start, goal, unit(), corner, &opts).unwrap();
        let uni_opts = PlanOptions { parallel: false, ..opts.clone() };
        let uni = plan_on_costmap(&cost, shape, start, goal, unit(), corner, &uni_opts).unwrap();
        assert_eq!(uni.backward_nodes, 0);
        assert!(bi.backward_nodes > 0 && bi.forward_nodes > 0, "both threads searched");
        assert!(bi.search_nodes < uni.search_nodes, "{} vs {}", bi.search_nodes, uni.search_nodes);
        let rel = (bi.search_cost - uni.search_cost).abs() / uni.search_cost;
        assert!(rel <= 1e-12, "{} vs {}", bi.search_cost, uni.search_cost);
        assert_eq!(bi.cost_j.to_bits(), bi.search_cost.to_bits());
        // Random real costs: a unique optimum, so the very same path, its
        // cost re-summed from the start to the bit, on every run.
        assert_eq!(bi.cells, uni.cells);
        assert_eq!(bi.search_cost.to_bits(), uni.search_cost.to_bits());
        let again = plan_on_costmap(&cost, shape, start, goal, unit(), corner, &opts).unwrap();
        assert_eq!((again.cells, again.search_cost.to_bits()), (bi.cells.clone(), bi.search_cost.to_bits()));
        // A chain of 8-moves from start to goal through the meeting cell,
        // whose MCP_Geometric cost re-sums to the reported one.
        assert_eq!((bi.cells[0], *bi.cells.last().unwrap()), (start, goal));
        assert!(bi.cells.contains(&bi.meeting_cell.unwrap()));
        let mut sum = 0.0;
        for w in bi.cells.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (dr, dc) = (a.0.abs_diff(b.0), a.1.abs_diff(b.1));
            assert!(dr <= 1 && dc <= 1 && dr + dc > 0);
            let d = if dr + dc == 2 { std::f64::consts::SQRT_2 } else { 1.0 };
            sum += d * (0.5 * cost[shape.idx(a)] + 0.5 * cost[shape.idx(b)]);
        }
        assert!((sum - bi.search_cost).abs() <= 1e-9 * sum);
        // Closed marks of both sides; the meeting cell is labelled by both.
        assert_eq!(bi.closed.len(), shape.len());
        assert!(bi.closed.contains(&1) && bi.closed.contains(&2));
    }
}

/// The two-thread validation of a large raster reports the first negative
/// cost, in either half, with its raster index.
#[test]
fn large_raster_validation_reports_the_first_negative() {
    let side = 512;
    let shape = GridShape::new(side, side);
    let n = side * side;
    let opts = PlanOptions { parallel: true, ..PlanOptions::default() };
    let mut cost = vec![1.0; n];
    cost[n - 5] = -2.0;
    let e = plan_on_costmap(&cost, shape, (0, 0), (1, 1), unit(), false, &opts).unwrap_err().to_string();
    assert!(e.contains(&format!("negative cost -2 at index {}", n - 5)), "{e}");
    cost[7] = -1.0;
    let e = plan_on_costmap(&cost, shape, (0, 0), (1, 1), unit(), false, &opts).unwrap_err().to_string();
    assert!(e.contains("negative cost -1 at index 7"), "{e}");
}

/// `optimal` (8 and 24 moves) on a hilly raster (the D4 climb term: an
/// asymmetric step, so the backward half runs on really reversed moves):
/// the two-thread search finds the unidirectional cost and a valid path.
#[test]
fn optimal_on_two_threads_finds_the_unidirectional_cost() {
    use offroad_core::planners::{plan, OptimalNeighbourhood, PlannerKind};
    use offroad_core::TerrainView;
    let (rows, cols) = (512, 520);
    let shape = GridShape::new(rows, cols);
    let n = shape.len();
    let mut s: u64 = 77;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let (start, goal) = ((rows - 1, 2), (0, cols - 1));
    let ends = [shape.idx(start), shape.idx(goal)];
    let blocked: Vec<bool> = (0..n).map(|i| next() < 0.1 && !ends.contains(&i)).collect();
    let surface: Vec<f64> = (0..n).map(|_| 1.0 + 9.0 * next()).collect();
    let elevation: Vec<f64> = (0..n).map(|_| 3.0 * next()).collect();
    let theta: Vec<f64> = (0..n).map(|_| 0.5 * next()).collect();
    let k0: Vec<f64> = (0..n).map(|_| 20.0 * next()).collect();
    let potential: Vec<f64> = (0..n).map(|_| next()).collect();
    let view = TerrainView {
        shape,
        cell: unit(),
        elevation: &elevation,
        theta: &theta,
        impassable: &blocked,
        surface_cost: &surface,
        slope_penalty: &k0,
        potential: &potential,
    };
    let (start, goal) = ((rows - 1, 2), (0, cols - 1));
    for neigh in [OptimalNeighbourhood::Eight, OptimalNeighbourhood::TwentyFour] {
        let opts = PlanOptions {
            planner: PlannerKind::Optimal,
            optimal_neighbourhood: neigh,
            record_closed: false,
            parallel: true,
            ..PlanOptions::default()
        };
        let bi = plan(&view, start, goal, &opts).unwrap();
        let uni = plan(&view, start, goal, &PlanOptions { parallel: false, ..opts.clone() }).unwrap();
        assert!(bi.backward_nodes > 0 && uni.backward_nodes == 0, "{neigh:?}");
        let rel = (bi.search_cost - uni.search_cost).abs() / uni.search_cost;
        assert!(rel <= 1e-12, "{neigh:?}: {} vs {}", bi.search_cost, uni.search_cost);
        if neigh == OptimalNeighbourhood::Eight {
            // A unique optimum: the same path, its cost to the bit.
            assert_eq!(
                (&bi.cells, bi.search_cost.to_bits()),
                (&uni.cells, uni.search_cost.to_bits()),
                "{neigh:?}"
            );
        }
        // With 24 moves the optimum is not unique: a straight two-cell move
        // costs what its two unit moves cost (D4), up to rounding, so the two
        // searches may return different optimal paths (checked above: same cost).
        // J re-evaluated on the path by the planner equals the search's own sum.
        assert!((bi.cost_j - bi.search_cost).abs() <= 1e-9 * bi.search_cost, "{neigh:?}");
        assert_eq!((bi.cells[0], *bi.cells.last().unwrap()), (start, goal));
        for w in bi.cells.windows(2) {
            let (dr, dc) = (w[0].0.abs_diff(w[1].0), w[0].1.abs_diff(w[1].1));
            assert!(dr.max(dc) <= if neigh == OptimalNeighbourhood::Eight { 1 } else { 2 } && dr + dc > 0);
            assert!(!blocked[shape.idx(w[1])]);
        }
    }
}

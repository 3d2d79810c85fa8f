//! `MovingAI` grid benchmarks (Sturtevant 2012): `astar-2d` on a unit-cost flat
//! view and `plan_on_costmap` on a unit-cost raster must find the published
//! `optimal_length` (8-connected, √2 diagonals, no corner cutting) within 1e-4.
//! The maps live in `shared/benchmarks/movingai/` next to the repository; the
//! test prints a note and passes when they are absent.

use std::path::{Path, PathBuf};

use offroad_core::planners::{plan, plan_on_costmap, PlanOptions, PlannerKind};
use offroad_core::{CellSize, GridShape, TerrainView};

/// A parsed `.map`: row-major blocked mask.
struct GridMap {
    shape: GridShape,
    blocked: Vec<bool>,
}

/// One scenario line.
struct Scenario {
    bucket: usize,
    start: (usize, usize),
    goal: (usize, usize),
    optimal: f64,
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/benchmarks/movingai")
}

fn read_map(path: &Path) -> GridMap {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().map(|l| l.trim_end_matches('\r'));
    let mut height = 0;
    let mut width = 0;
    for line in lines.by_ref() {
        let mut parts = line.split_whitespace();
        match (parts.next(), parts.next()) {
            (Some("height"), Some(h)) => height = h.parse().unwrap(),
            (Some("width"), Some(w)) => width = w.parse().unwrap(),
            (Some("map"), None) => break,
            _ => {}
        }
    }
    let mut blocked = Vec::with_capacity(height * width);
    for line in lines.take(height) {
        assert_eq!(line.len(), width, "{}", path.display());
        blocked.extend(line.bytes().map(|b| !matches!(b, b'.' | b'G' | b'S')));
    }
    assert_eq!(blocked.len(), height * width);
    GridMap { shape: GridShape::new(height, width), blocked }
}

fn read_scenarios(path: &Path) -> Vec<Scenario> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.trim_end_matches('\r'))
        .filter(|l| !l.is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            let n = |i: usize| f[i].parse::<usize>().unwrap();
            // x is the column, y the row.
            Scenario { bucket: n(0), start: (n(5), n(4)), goal: (n(7), n(6)), optimal: f[8].parse().unwrap() }
        })
        .collect()
}

/// About `per_map` scenarios spread evenly over the buckets: one per bucket
/// of a regular stride of buckets.
fn spread(scen: &[Scenario], per_map: usize) -> Vec<&Scenario> {
    let buckets = scen.iter().map(|s| s.bucket).max().unwrap_or(0) + 1;
    let stride = buckets.div_ceil(per_map).max(1);
    let mut picked = Vec::new();
    for b in (0..buckets).step_by(stride) {
        // The first and the middle scenario of the bucket.
        let of_b: Vec<&Scenario> = scen.iter().filter(|s| s.bucket == b).collect();
        if let Some(s) = of_b.first() {
            picked.push(*s);
        }
        if of_b.len() > 2 && stride > 1 {
            picked.push(of_b[of_b.len() / 2]);
        }
    }
    picked
}

#[test]
fn movingai_optimal_lengths() {
    let dir = root();
    if !dir.is_dir() {
        println!("note: {} not found; MovingAI check skipped", dir.display());
        return;
    }
    let maps = ["dao/arena2", "maze/maze512-1-0", "random/random512-10-0", "room/8room_000"];
    let opts = PlanOptions { planner: PlannerKind::Astar2d, record_closed: false, ..PlanOptions::default() };
    let mut checked = 0;
    for name in maps {
        let map = read_map(&dir.join(format!("{name}.map")));
        let scen = read_scenarios(&dir.join(format!("{name}.map.scen")));
        let n = map.shape.len();
        let (zero, one) = (vec![0.0; n], vec![1.0; n]);
        let cell = CellSize::square(1.0).unwrap();
        let view = TerrainView::new(map.shape, cell, &zero, &zero, &map.blocked, &one, &zero, &zero).unwrap();
        let cost: Vec<f64> = map.blocked.iter().map(|&b| if b { f64::INFINITY } else { 1.0 }).collect();
        // Long maze and room paths close most of the map: fewer of them, so the
        // debug-mode test stays within seconds.
        let per_map = if name.starts_with("maze") || name.starts_with("room") { 16 } else { 36 };
        for s in spread(&scen, per_map) {
            let a = plan(&view, s.start, s.goal, &opts).unwrap();
            let len: f64 = a.cells.windows(2).map(|w| cell.dist_m(w[0], w[1])).sum();
            assert!(
                (len - s.optimal).abs() < 1e-4,
                "{name} {:?}->{:?}: astar-2d {len} vs {}",
                s.start,
                s.goal,
                s.optimal
            );
            assert!((a.terrain_cost - s.optimal).abs() < 1e-4);
            let c = plan_on_costmap(&cost, map.shape, s.start, s.goal, false, &opts).unwrap();
            assert!((c.cost_j - s.optimal).abs() < 1e-4, "{name}: costmap {} vs {}", c.cost_j, s.optimal);
            checked += 1;
        }
    }
    println!("MovingAI: {checked} scenarios matched their optimal length");
    assert!(checked >= 100);
}

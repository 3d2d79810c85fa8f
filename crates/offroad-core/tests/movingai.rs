//! `MovingAI` grid benchmarks (Sturtevant 2012): `astar-2d` on a unit-cost flat
//! view and `plan_on_costmap` on a unit-cost raster must find the published
//! `optimal_length` (8-connected, √2 diagonals, no corner cutting) within 1e-4.
//!
//! The map `arena2` is vendored in `tests/data/movingai/` of the repository and
//! always checked: missing files fail the test. The three 512 × 512 maps of
//! `../shared/benchmarks/movingai/` beside the repository are an extra; their
//! test prints why it checked nothing when that folder is absent.

mod common;

use std::path::{Path, PathBuf};

use common::Map;
use offroad_core::planners::{plan, plan_on_costmap, PlanOptions, PlannerKind};
use offroad_core::GridShape;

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

/// The vendored data, inside the repository.
fn vendored() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/movingai")
}

/// The larger shared set, beside the repository.
fn shared() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/benchmarks/movingai")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("MovingAI data missing or unreadable: {}: {e}", path.display()))
}

fn read_map(path: &Path) -> GridMap {
    let text = read(path);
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
    assert_eq!(blocked.len(), height * width, "{}", path.display());
    GridMap { shape: GridShape::new(height, width), blocked }
}

fn read_scenarios(path: &Path) -> Vec<Scenario> {
    read(path)
        .lines()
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

/// Checks about `per_map` scenarios of the map `dir/name.map` with both
/// searches; returns how many.
fn check_map(dir: &Path, name: &str, per_map: usize) -> usize {
    let map = read_map(&dir.join(format!("{name}.map")));
    let scen = read_scenarios(&dir.join(format!("{name}.map.scen")));
    let mut open = Map::open(map.shape.rows, map.shape.cols);
    open.blocked.clone_from(&map.blocked);
    let view = open.view();
    let cost: Vec<f64> = map.blocked.iter().map(|&b| if b { f64::INFINITY } else { 1.0 }).collect();
    let opts = PlanOptions { planner: PlannerKind::Astar2d, record_closed: false, ..PlanOptions::default() };
    let mut checked = 0;
    for s in spread(&scen, per_map) {
        let a = plan(&view, s.start, s.goal, &opts).unwrap();
        let len: f64 = a.cells.windows(2).map(|w| view.cell.dist_m(w[0], w[1])).sum();
        assert!(
            (len - s.optimal).abs() < 1e-4,
            "{name} {:?}->{:?}: astar-2d {len} vs {}",
            s.start,
            s.goal,
            s.optimal
        );
        assert!((a.terrain_cost - s.optimal).abs() < 1e-4);
        let c = plan_on_costmap(&cost, map.shape, s.start, s.goal, view.cell, false, &opts).unwrap();
        assert!((c.cost_j - s.optimal).abs() < 1e-4, "{name}: costmap {} vs {}", c.cost_j, s.optimal);
        checked += 1;
    }
    checked
}

#[test]
fn vendored_arena2_optimal_lengths() {
    let checked = check_map(&vendored(), "arena2", 36);
    println!("MovingAI arena2 (vendored): {checked} scenarios matched their optimal length");
    assert!(checked >= 50, "only {checked} scenarios checked");
}

#[test]
#[should_panic(expected = "MovingAI data missing")]
fn missing_data_fail_the_check() {
    check_map(&vendored(), "no-such-map", 1);
}

#[test]
fn shared_maps_optimal_lengths() {
    let dir = shared();
    if !dir.is_dir() {
        println!("note: {} not found: the extra MovingAI maps are not checked", dir.display());
        return;
    }
    // Long maze and room paths close most of the map: fewer of them, so the
    // debug-mode test stays within seconds.
    let checked: usize = ["maze/maze512-1-0", "random/random512-10-0", "room/8room_000"]
        .into_iter()
        .map(|name| check_map(&dir, name, if name.starts_with("random") { 36 } else { 16 }))
        .sum();
    println!("MovingAI shared maps: {checked} scenarios matched their optimal length");
    assert!(checked >= 100, "only {checked} scenarios checked");
}

//! Node filtering (D11), the Bézier (D12) and G2 smoothers, and the re-check.

// Pinning exact numbers (45°, 90°, start/goal coordinates) is the point here.
#![allow(clippy::float_cmp)]

use offroad_core::geom::{cell_center, point_to_cell};
use offroad_core::grid::{Cell, CellSize};
use offroad_core::params::Vehicle;
use offroad_core::rng::SplitMix64;
use offroad_core::smooth::{
    filter_nodes, g2_blend, g2_c4, paper_cubic, smooth_keys, smooth_path, CubicBezier, FilterParams,
    SmoothParams, SmoothResult, Smoother, ViolationKind, MAX_TURN_PER_SAMPLE_RAD,
};
mod common;

use common::Map;
use offroad_core::OffroadError;

/// Cells from `a` to `b` one step at a time (straight or diagonal runs).
fn run(path: &mut Vec<Cell>, to: Cell) {
    let mut cur = *path.last().unwrap();
    while cur != to {
        cur.0 = (cur.0 as isize + (to.0 as isize - cur.0 as isize).signum()) as usize;
        cur.1 = (cur.1 as isize + (to.1 as isize - cur.1 as isize).signum()) as usize;
        path.push(cur);
    }
}

fn polyline(points: &[Cell]) -> Vec<Cell> {
    let mut p = vec![points[0]];
    for &q in &points[1..] {
        run(&mut p, q);
    }
    p
}

/// A vehicle 1 m wide: its footprint clearance, 0.5 m from impassable
/// cells' edges, lets a path run along the centres of the cells beside a wall
/// of 1 m cells (exactly 0.5 m away).
fn narrow() -> Vehicle {
    Vehicle { width_m: 1.0, ..Vehicle::default() }
}

fn no_turn_limit() -> FilterParams {
    FilterParams { max_turn_deg: Some(180.0), ..FilterParams::default() }
}

fn max_abs_kappa(r: &SmoothResult) -> f64 {
    r.curvature.iter().fold(0.0f64, |m, k| m.max(k.abs()))
}

/// Start and goal centres, spacing, arc length: what every result must obey.
fn assert_well_formed(map: &Map, r: &SmoothResult, start: Cell, goal: Cell, spacing: f64) {
    let (s, g) = (cell_center(start, map.cell), cell_center(goal, map.cell));
    let n = r.x.len();
    assert_eq!((r.x[0], r.y[0]), s);
    assert_eq!((r.x[n - 1], r.y[n - 1]), g);
    assert_eq!(r.key_cells[0], start);
    assert_eq!(*r.key_cells.last().unwrap(), goal);
    for v in [&r.y, &r.z, &r.heading, &r.curvature, &r.s] {
        assert_eq!(v.len(), n);
    }
    for i in 1..n {
        let d = (r.x[i] - r.x[i - 1]).hypot(r.y[i] - r.y[i - 1]);
        assert!(d <= spacing + 1e-12, "samples {i} are {d} m apart");
        assert!((r.s[i] - r.s[i - 1] - d).abs() < 1e-12);
    }
    assert_eq!(r.feasible, r.violations.is_empty());
}

#[test]
fn bezier_curvature_matches_the_analytic_formula() {
    // S-curve: κ(0) = 2/3·(P1−P0)×(P2−P1)/|P1−P0|³ = 2/3, κ(1) = −2/3, inflection at t = 1/2.
    let c = CubicBezier { p: [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (2.0, 1.0)] };
    assert!((c.curvature(0.0) - 2.0 / 3.0).abs() < 1e-15);
    assert!((c.curvature(1.0) + 2.0 / 3.0).abs() < 1e-15);
    assert!(c.curvature(0.5).abs() < 1e-15);
    assert_eq!(c.point(0.5), (1.0, 0.5));
    // Quarter-circle approximation of radius R: κ(0) = 2(1−k)/(3k²R).
    let (r, k) = (5.0, 4.0 / 3.0 * (2f64.sqrt() - 1.0));
    let q = CubicBezier { p: [(r, 0.0), (r, k * r), (k * r, r), (0.0, r)] };
    assert!((q.curvature(0.0) - 2.0 * (1.0 - k) / (3.0 * k * k * r)).abs() < 1e-14);
    for j in 0..=10 {
        assert!((q.curvature(f64::from(j) / 10.0) - 1.0 / r).abs() < 0.03 / r);
    }
    // Random cubics: the formula against the circle through three nearby points.
    let mut rng = SplitMix64::new(3);
    for _ in 0..50 {
        let mut p = [(0.0, 0.0); 4];
        for q in &mut p {
            *q = (10.0 * rng.next_f64(), 10.0 * rng.next_f64());
        }
        let c = CubicBezier { p };
        let t = 0.1 + 0.8 * rng.next_f64();
        let h = 1e-4;
        let (a, b, d) = (c.point(t - h), c.point(t), c.point(t + h));
        let cross = (b.0 - a.0) * (d.1 - a.1) - (b.1 - a.1) * (d.0 - a.0);
        let lens = (b.0 - a.0).hypot(b.1 - a.1) * (d.0 - b.0).hypot(d.1 - b.1) * (d.0 - a.0).hypot(d.1 - a.1);
        let menger = 2.0 * cross / lens;
        let k = c.curvature(t);
        assert!((k - menger).abs() < 1e-4 * (1.0 + k.abs()), "t={t}: {k} vs {menger}");
    }
}

#[test]
fn paper_control_points_follow_eq_15_to_18() {
    let c = paper_cubic((0.0, 0.0), (10.0, 0.0), (0.0, 1.0), (1.0, 0.0), 0.4, 0.3);
    assert_eq!(c.p, [(0.0, 0.0), (0.0, 4.0), (7.0, 0.0), (10.0, 0.0)]);
}

#[test]
fn g2_blend_has_zero_end_curvature_and_the_analytic_maximum() {
    let (u1, u2) = ((1.0, 0.0), (0.0, 1.0)); // left turn of 90°
    let [a, b] = g2_blend((0.0, 0.0), u1, u2, 10.0);
    assert!(a.curvature(0.0).abs() < 1e-12 && b.curvature(1.0).abs() < 1e-12);
    assert!((a.curvature(1.0) - b.curvature(0.0)).abs() < 1e-12);
    let psi = std::f64::consts::FRAC_PI_4;
    let kmax = g2_c4() * psi.sin() / (10.0 * psi.cos().powi(2));
    assert!((a.curvature(1.0) - kmax).abs() < 1e-12);
    assert!((g2_c4() - 1.1228).abs() < 1e-3);
    let peak = (0..=1000).map(|j| a.curvature(f64::from(j) / 1000.0)).fold(0.0f64, f64::max);
    assert!(peak <= kmax * (1.0 + 1e-9), "curvature must grow monotonically to the joint");
    assert_eq!(a.p[0], (-10.0, 0.0));
    assert!((b.p[3].0).abs() < 1e-12 && (b.p[3].1 - 10.0).abs() < 1e-12);
}

#[test]
fn smoother_names_parse() {
    assert_eq!(Smoother::parse("bezier").unwrap(), Smoother::Bezier);
    assert_eq!("g2".parse::<Smoother>().unwrap(), Smoother::G2);
    assert_eq!(Smoother::G2.name(), "g2");
    assert!(matches!(Smoother::parse("spline"), Err(OffroadError::UnknownName { kind: "smoother", .. })));
}

#[test]
fn cell_centre_and_point_to_cell_agree() {
    let mut map = Map::open(4, 6);
    map.cell = CellSize::new(2.0, 0.5).unwrap();
    let view = map.view();
    assert_eq!(cell_center((1, 2), map.cell), (5.0, -0.75));
    for r in 0..4 {
        for c in 0..6 {
            let (x, y) = cell_center((r, c), map.cell);
            assert_eq!(point_to_cell(x, y, &view), Some((r, c)));
        }
    }
    assert_eq!(point_to_cell(0.0, 0.0, &view), Some((0, 0)));
    assert_eq!(point_to_cell(12.0, -1.0, &view), None);
    assert_eq!(point_to_cell(1.0, -2.0, &view), None);
    assert_eq!(point_to_cell(1.0, 0.1, &view), None);
    assert_eq!(point_to_cell(f64::NAN, -1.0, &view), None);
}

#[test]
fn filtering_straightens_open_paths_and_keeps_forced_corners() {
    let map = Map::open(20, 20);
    let v = narrow();
    let line: Vec<Cell> = (2..15).map(|c| (3, c)).collect();
    assert_eq!(filter_nodes(&map.view(), &line, &v, &FilterParams::default()).unwrap(), vec![0, 12]);
    // A staircase (2, 2) → (8, 14) in open space is one straight key segment.
    let stairs = polyline(&[(2, 2), (8, 8), (8, 14)]);
    let keys = filter_nodes(&map.view(), &stairs, &v, &FilterParams::default()).unwrap();
    assert_eq!(keys, vec![0, stairs.len() - 1]);
    // A wall along row 4 up to column 12 forces the corner at (3, 13).
    let mut walled = Map::open(20, 20);
    for c in 0..13 {
        walled.block(4, c);
    }
    let corner = polyline(&[(3, 2), (3, 13), (12, 13)]);
    let keys = filter_nodes(&walled.view(), &corner, &v, &no_turn_limit()).unwrap();
    let kc: Vec<Cell> = keys.iter().map(|&i| corner[i]).collect();
    assert_eq!(kc, vec![(3, 2), (3, 13), (12, 13)]);
    // Test 4 only selects among the nodes tests 1-3 reach: neither the
    // kinematic test (the 90° blend needs 10.6 m of each 11 m / 9 m leg's
    // half) nor a hard 35° limit can remove a forced corner, and the node
    // after it is no longer kept (it left a 1 m leg no curve can bend).
    for fp in [FilterParams::default(), FilterParams { max_turn_deg: Some(35.0), ..FilterParams::default() }]
    {
        let keys = filter_nodes(&walled.view(), &corner, &v, &fp).unwrap();
        let kc: Vec<Cell> = keys.iter().map(|&i| corner[i]).collect();
        assert_eq!(kc, vec![(3, 2), (3, 13), (12, 13)]);
    }
}

#[test]
fn filtering_respects_cost_and_clearance() {
    // Row 3 costs 1, everything else 4: a shortcut off the row costs more than 1.5×.
    let mut map = Map::open(10, 20);
    for (i, c) in map.cost.iter_mut().enumerate() {
        if i / 20 != 3 {
            *c = 4.0;
        }
    }
    let v = Vehicle::default();
    let path = polyline(&[(3, 1), (3, 10), (5, 12), (5, 18)]);
    let keys = filter_nodes(&map.view(), &path, &v, &no_turn_limit()).unwrap();
    assert_eq!(path[keys[1]], (3, 10), "the cheap row is kept");
    // The footprint: an impassable cell's edge exactly width/2 + safety
    // distance from the segment passes; closer fails.
    let mut map = Map::open(10, 20);
    map.block(4, 8);
    let line: Vec<Cell> = (1..15).map(|c| (3, c)).collect();
    let fp = FilterParams::default();
    assert_eq!(filter_nodes(&map.view(), &line, &narrow(), &fp).unwrap(), vec![0, 13]);
    // A detour over row 2 at column 8: the straight shortcut along row 3 is
    // exactly 0.5 m from the obstacle's edge, the detour 1.4 m or more.
    let detour = polyline(&[(3, 1), (3, 7), (2, 8), (3, 9), (3, 14)]);
    let keys = |v: &Vehicle, fp: &FilterParams| -> Vec<Cell> {
        filter_nodes(&map.view(), &detour, v, fp).unwrap().iter().map(|&i| detour[i]).collect()
    };
    assert_eq!(keys(&narrow(), &fp), vec![(3, 1), (3, 14)]);
    let wide = Vehicle { width_m: 1.2, ..Vehicle::default() };
    assert_eq!(keys(&wide, &fp), vec![(3, 1), (2, 8), (3, 14)]);
    let margin = Vehicle { safety_distance_m: 0.1, ..narrow() };
    assert_eq!(keys(&margin, &fp), vec![(3, 1), (2, 8), (3, 14)]);
    // The deprecated clearance_cells has no effect: the footprint is the rule.
    #[allow(deprecated)]
    let cells = FilterParams { clearance_cells: 3.0, ..FilterParams::default() };
    assert_eq!(keys(&narrow(), &cells), vec![(3, 1), (3, 14)]);
}

/// A random map and an 8-connected shortest path (no corner cutting).
fn random_case(seed: u64) -> Option<(Map, Vec<Cell>)> {
    let (rows, cols) = (24, 24);
    let mut rng = SplitMix64::new(seed);
    let mut map = Map::open(rows, cols);
    for i in 0..rows * cols {
        if rng.next_f64() < 0.12 {
            map.blocked[i] = true;
        }
        map.cost[i] = 1.0 + rng.next_f64();
    }
    let (s, g) = ((1, 1), (rows - 2, cols - 2));
    map.blocked[map.shape.idx(s)] = false;
    map.blocked[map.shape.idx(g)] = false;
    let path = dijkstra(&map, s, g)?;
    Some((map, path))
}

fn dijkstra(map: &Map, s: Cell, g: Cell) -> Option<Vec<Cell>> {
    let n = map.shape.len();
    let (mut dist, mut prev, mut done) = (vec![f64::INFINITY; n], vec![usize::MAX; n], vec![false; n]);
    dist[map.shape.idx(s)] = 0.0;
    loop {
        let u = (0..n)
            .filter(|&i| !done[i] && dist[i].is_finite())
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))?;
        if u == map.shape.idx(g) {
            break;
        }
        done[u] = true;
        let (r, c) = map.shape.cell(u);
        for (dr, dc) in [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)] {
            let (nr, nc) = (r as isize + dr, c as isize + dc);
            let free = |r: isize, c: isize| {
                map.shape.contains(r, c) && !map.blocked[map.shape.idx((r as usize, c as usize))]
            };
            if !free(nr, nc) || !free(r as isize + dr, c as isize) || !free(r as isize, c as isize + dc) {
                continue;
            }
            let v = map.shape.idx((nr as usize, nc as usize));
            let d = dist[u] + f64::from(i32::from(dr != 0) + i32::from(dc != 0)).sqrt() * map.cost[v];
            if d < dist[v] {
                dist[v] = d;
                prev[v] = u;
            }
        }
    }
    let mut out = vec![g];
    let mut cur = map.shape.idx(g);
    while cur != map.shape.idx(s) {
        cur = prev[cur];
        out.push(map.shape.cell(cur));
    }
    out.reverse();
    Some(out)
}

#[test]
fn filtering_keeps_the_ends_and_refiltering_never_adds_keys() {
    let v = Vehicle::default();
    let mut checked = 0;
    for seed in 0..40 {
        let Some((map, path)) = random_case(seed) else { continue };
        for fp in [FilterParams::default(), no_turn_limit()] {
            let keys = filter_nodes(&map.view(), &path, &v, &fp).unwrap();
            assert_eq!(keys[0], 0);
            assert_eq!(*keys.last().unwrap(), path.len() - 1);
            assert!(keys.windows(2).all(|w| w[0] < w[1]));
            let key_cells: Vec<Cell> = keys.iter().map(|&i| path[i]).collect();
            let again = filter_nodes(&map.view(), &key_cells, &v, &fp).unwrap();
            assert!(again.len() <= key_cells.len() && again[0] == 0, "seed {seed}");
            assert_eq!(*again.last().unwrap(), key_cells.len() - 1);
        }
        checked += 1;
    }
    assert!(checked > 20);
}

#[test]
fn a_right_angle_in_open_space_is_smoothed_within_kappa_max() {
    // The paper's cubic turns 90° within the segment after the corner, with
    // max κ ≈ 8.5/L at α0 = 0.4 (lower α0 is worse): it needs L ≥ 57 m here.
    let map = Map::open(70, 85);
    let v = Vehicle::default();
    let keys = [(5, 5), (5, 60), (65, 60)];
    for sm in [Smoother::Bezier, Smoother::G2] {
        let r = smooth_keys(&map.view(), &keys, &v, sm, &SmoothParams::default()).unwrap();
        assert_well_formed(&map, &r, (5, 5), (65, 60), r.sample_spacing_m);
        assert_eq!(r.sample_spacing_m, 0.25, "the automatic spacing on 1 m cells");
        assert!(r.feasible, "{sm:?}: {:?}", &r.violations[..r.violations.len().min(3)]);
        assert!(max_abs_kappa(&r) <= v.max_curvature_per_m * (1.0 + 1e-9));
        assert!(max_abs_kappa(&r) > 0.05, "{sm:?} really turns");
        // Right turn (east → south): curvature is negative where it matters.
        let (mut lo, hi) = (0.0f64, r.curvature.iter().fold(0.0f64, |m, &k| m.max(k)));
        for &k in &r.curvature {
            lo = lo.min(k);
        }
        assert!(-lo > hi, "{sm:?} turns right");
        assert_eq!(r.filter_time_ms, 0.0);
    }
}

#[test]
fn bezier_is_g1_with_curvature_jumps_and_g2_is_curvature_continuous() {
    let map = Map::open(90, 90);
    let v = Vehicle::default();
    let keys = [(5, 5), (5, 40), (35, 70), (80, 70)];
    // A fixed 0.1 m spacing: the curvature jumps between samples below scale with it.
    let sp = SmoothParams { sample_spacing_m: Some(0.1), ..SmoothParams::default() };
    let bez = smooth_keys(&map.view(), &keys, &v, Smoother::Bezier, &sp).unwrap();
    let g2 = smooth_keys(&map.view(), &keys, &v, Smoother::G2, &sp).unwrap();
    assert!(bez.feasible && g2.feasible);
    for r in [&bez, &g2] {
        // G1: the heading never jumps more than κ_max × spacing between
        // samples, nor more than the 2° a curve is sampled at.
        for i in 1..r.heading.len() {
            let mut dh = (r.heading[i] - r.heading[i - 1]).abs();
            dh = dh.min(std::f64::consts::TAU - dh);
            assert!(
                dh <= v.max_curvature_per_m * r.sample_spacing_m * 1.01 + 1e-9,
                "heading jump {dh} at {i}"
            );
            assert!(dh <= MAX_TURN_PER_SAMPLE_RAD * (1.0 + 1e-9), "heading jump {dh} at {i}");
        }
    }
    let jump = |r: &SmoothResult| r.curvature.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0f64, f64::max);
    assert!(jump(&g2) < 0.01, "G2 curvature jump {}", jump(&g2));
    assert!(jump(&bez) > 0.04, "the paper's cubics jump in curvature at joints: {}", jump(&bez));
    // The G2 path starts and ends straight (κ = 0 where blends meet lines).
    assert!(g2.curvature[0].abs() < 1e-12 && g2.curvature.last().unwrap().abs() < 1e-12);
}

#[test]
fn a_corner_in_a_one_cell_corridor_is_reported_not_driven_through_walls() {
    let mut map = Map::open(30, 30);
    map.blocked.iter_mut().for_each(|b| *b = true);
    let path = polyline(&[(5, 5), (5, 20), (20, 20)]);
    for &c in &path {
        let i = map.shape.idx(c);
        map.blocked[i] = false;
    }
    let v = Vehicle::default();
    for sm in [Smoother::Bezier, Smoother::G2] {
        let r = smooth_path(&map.view(), &path, &v, sm, &FilterParams::default(), &SmoothParams::default())
            .unwrap();
        assert_well_formed(&map, &r, (5, 5), (20, 20), r.sample_spacing_m);
        assert!(!r.feasible);
        assert!(r.violations.iter().any(|x| x.kind == ViolationKind::Curvature && x.value.is_infinite()));
        assert!(r.violations.iter().all(|x| x.kind != ViolationKind::Collision), "{sm:?}");
        for (x, y) in r.x.iter().zip(&r.y) {
            let c = point_to_cell(*x, *y, &map.view()).unwrap();
            assert!(!map.blocked[map.shape.idx(c)], "{sm:?} drove into a wall at {c:?}");
        }
    }
}

#[test]
fn a_wall_forced_corner_through_the_whole_pipeline() {
    let mut map = Map::open(70, 85);
    for c in 0..60 {
        map.block(6, c);
    }
    let path = polyline(&[(5, 5), (5, 60), (65, 60)]);
    let (v, sp) = (narrow(), SmoothParams::default());
    // Paper cubic bulges outward, away from the wall: feasible.
    let r = smooth_path(&map.view(), &path, &v, Smoother::Bezier, &no_turn_limit(), &sp).unwrap();
    assert_eq!(r.key_cells, vec![(5, 5), (5, 60), (65, 60)]);
    assert!(r.feasible, "{:?}", &r.violations[..r.violations.len().min(3)]);
    // The G2 blend would cut the inner corner through the wall: sharp and reported.
    let r = smooth_path(&map.view(), &path, &v, Smoother::G2, &no_turn_limit(), &sp).unwrap();
    assert!(!r.feasible);
    assert!(r.violations.iter().all(|x| x.kind == ViolationKind::Curvature));
    // The kinematic turn test (default) gives the same keys: the legs of
    // 55 m and 60 m hold the 10.6 m a 90° blend needs.
    let r = smooth_path(&map.view(), &path, &v, Smoother::Bezier, &FilterParams::default(), &sp).unwrap();
    assert_eq!(r.key_cells, vec![(5, 5), (5, 60), (65, 60)]);
    assert!(r.feasible);
}

/// Brute force: distance from the segment `a → b`, sampled at 1 mm, to the
/// squares of the impassable cells (a point's distance to a square is the
/// length of its excess over the square's half sides).
fn brute_clearance(map: &Map, a: (f64, f64), b: (f64, f64)) -> f64 {
    let n = (((b.0 - a.0).hypot(b.1 - a.1) / 1e-3).ceil() as usize).max(1);
    let mut best = f64::INFINITY;
    for i in (0..map.shape.len()).filter(|&i| map.blocked[i]) {
        let q = cell_center(map.shape.cell(i), map.cell);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            let ex = ((p.0 - q.0).abs() - 0.5 * map.cell.dx).max(0.0);
            let ey = ((p.1 - q.1).abs() - 0.5 * map.cell.dy).max(0.0);
            best = best.min(ex.hypot(ey));
        }
    }
    best
}

#[test]
fn on_random_maps_the_verdict_matches_a_brute_force_check() {
    let v = narrow();
    let need = v.required_clearance_m();
    let sp = SmoothParams { sample_spacing_m: Some(0.25), ..SmoothParams::default() };
    let mut feasible = 0;
    for seed in 0..30 {
        let Some((map, path)) = random_case(100 + seed) else { continue };
        for sm in [Smoother::Bezier, Smoother::G2] {
            let r = smooth_path(&map.view(), &path, &v, sm, &FilterParams::default(), &sp).unwrap();
            assert_well_formed(&map, &r, path[0], *path.last().unwrap(), 0.25);
            for i in 0..r.x.len() {
                let p = (r.x[i], r.y[i]);
                let q = if i == 0 { p } else { (r.x[i - 1], r.y[i - 1]) };
                let cell = point_to_cell(p.0, p.1, &map.view());
                let collides = cell.is_none_or(|c| map.blocked[map.shape.idx(c)]);
                let listed = |k| r.violations.iter().any(|x| x.sample == i && x.kind == k);
                assert_eq!(collides, listed(ViolationKind::Collision), "seed {seed} sample {i}");
                // The segment from the previous sample keeps the footprint
                // clearance (1 mm of sampling error, so not within 1 mm of it).
                let d = brute_clearance(&map, q, p);
                if !collides && (d - need).abs() > 1e-3 {
                    assert_eq!(d < need, listed(ViolationKind::Clearance), "seed {seed} sample {i}: {d}");
                }
                let steep = r.curvature[i].abs() > v.max_curvature_per_m * (1.0 + 1e-9);
                assert_eq!(steep, listed(ViolationKind::Curvature));
                if r.feasible {
                    assert!(!collides && d >= need - 1e-3 && !steep);
                }
            }
            feasible += usize::from(r.feasible);
        }
    }
    assert!(feasible > 0, "some random paths must be drivable");
}

#[test]
fn bad_paths_are_rejected() {
    let map = Map::open(10, 10);
    let (v, f, s) = (Vehicle::default(), FilterParams::default(), SmoothParams::default());
    let go = |cells: &[Cell]| smooth_path(&map.view(), cells, &v, Smoother::Bezier, &f, &s);
    assert!(matches!(go(&[]), Err(OffroadError::InvalidInput(_))));
    assert!(matches!(go(&[(0, 0), (0, 10)]), Err(OffroadError::InvalidInput(_))));
    assert!(matches!(go(&[(0, 0), (0, 3)]), Err(OffroadError::InvalidInput(_))));
    assert!(matches!(go(&[(0, 0), (0, 0)]), Err(OffroadError::InvalidInput(_))));
    // D10 long moves (knight and two-cell steps) are fine, as is a single cell.
    assert!(go(&[(0, 0), (2, 1), (4, 1), (6, 3)]).unwrap().feasible);
    let one = go(&[(4, 4)]).unwrap();
    assert_eq!((one.x.len(), one.s[0]), (1, 0.0));
    let bad = SmoothParams { sample_spacing_m: Some(0.0), ..SmoothParams::default() };
    assert!(matches!(
        smooth_path(&map.view(), &[(1, 1)], &v, Smoother::G2, &f, &bad),
        Err(OffroadError::InvalidParameter(_))
    ));
}

#[test]
fn bezier_takes_the_cheapest_factor_that_passes_and_reports_a_corner_none_passes() {
    // 90° right turn with L = 60 m: the cubic bulges east by 3·(4/27)·α0·L at
    // t = 1/3 (row ≈ 16): 10.67 m at α0 = 0.4, 9.33 m at α0 = 0.35; α0 = 0.3
    // would break κ_max (≈ 0.165 1/m). On uniform cost the flatter 0.35 is
    // the shorter, cheaper curve.
    let keys = [(5, 5), (5, 60), (65, 60)];
    let (v, sp) = (Vehicle::default(), SmoothParams::default());
    let bulge = |r: &SmoothResult| r.x.iter().fold(f64::MIN, |m, &x| m.max(x)) - 60.5;
    let open = Map::open(70, 85);
    let r = smooth_keys(&open.view(), &keys, &v, Smoother::Bezier, &sp).unwrap();
    assert!(r.feasible && (bulge(&r) - 4.0 / 9.0 * 0.35 * 60.0).abs() < 1e-3, "{}", bulge(&r));
    // Only 0.4 allowed: it is taken.
    let only = SmoothParams { alpha_min: 0.4, ..SmoothParams::default() };
    let r = smooth_keys(&open.view(), &keys, &v, Smoother::Bezier, &only).unwrap();
    assert!(r.feasible && (bulge(&r) - 4.0 / 9.0 * 0.4 * 60.0).abs() < 1e-3, "{}", bulge(&r));
    // An obstacle 10 m east of the corner's column: 0.35 comes within 0.17 m
    // of it and 0.4 runs into it, so no factor passes: the segment stays
    // straight and the corner is reported.
    let mut walled = Map::open(70, 85);
    for row in 13..19 {
        walled.block(row, 70);
    }
    let r = smooth_keys(&walled.view(), &keys, &v, Smoother::Bezier, &sp).unwrap();
    assert!(!r.feasible && bulge(&r).abs() < 1e-12);
    assert_eq!(r.violations.len(), 1);
    assert_eq!(r.violations[0].kind, ViolationKind::Curvature);
    assert_eq!((r.x[r.violations[0].sample], r.y[r.violations[0].sample]), (60.5, -5.5));
}

#[test]
fn g2_shrinks_the_blend_when_it_cuts_too_close_to_an_obstacle() {
    // The first blend is sized for κ_max/2; its apex lies 6.79 m from the
    // corner (60.5, −5.5) along the bisector, one shrink (× 0.8) 5.43 m. The
    // obstacle (11, 54) has its nearest corner (55, −11) on the bisector,
    // 7.78 m from the corner: 0.99 m from the first apex, 2.35 m from the
    // second. A 2.4 m vehicle needs 1.2 m: one shrink.
    let keys = [(5, 5), (5, 60), (65, 60)];
    let (v, sp) = (Vehicle { width_m: 2.4, ..Vehicle::default() }, SmoothParams::default());
    let open = Map::open(70, 85);
    let r = smooth_keys(&open.view(), &keys, &v, Smoother::G2, &sp).unwrap();
    assert!(r.feasible && (max_abs_kappa(&r) - 0.075).abs() < 1e-9, "{}", max_abs_kappa(&r));
    let mut map = Map::open(70, 85);
    map.block(11, 54);
    let r = smooth_keys(&map.view(), &keys, &v, Smoother::G2, &sp).unwrap();
    // One shrink step suffices: the peak curvature grows by 1/0.8.
    assert!(r.feasible && (max_abs_kappa(&r) - 0.075 / 0.8).abs() < 1e-9, "{}", max_abs_kappa(&r));
    // A 2.5 m clearance (width 5 m) is broken by the second blend too; the
    // third, 4.34 m deep, keeps 3.44 m.
    let wide = Vehicle { width_m: 5.0, ..Vehicle::default() };
    let r = smooth_keys(&map.view(), &keys, &wide, Smoother::G2, &sp).unwrap();
    assert!(r.feasible && (max_abs_kappa(&r) - 0.075 / 0.64).abs() < 1e-9, "{}", max_abs_kappa(&r));
}

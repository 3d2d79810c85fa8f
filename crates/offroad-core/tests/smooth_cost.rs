//! Smoothing keeps what the planner won (issue #10 item 4): node filtering
//! compares a key segment's total cost with the grid sub-path it replaces,
//! the keys are chosen cheapest first, and both smoothers shrink a corner
//! while its total cost exceeds the allowance over the polyline it replaces.

use offroad_core::cost::curve_costs;
use offroad_core::geom::{cell_center, Point};
use offroad_core::grid::Cell;
use offroad_core::params::Vehicle;
use offroad_core::rng::SplitMix64;
use offroad_core::smooth::{filter_nodes, smooth_keys, FilterParams, SmoothParams, SmoothResult, Smoother};
use offroad_core::TerrainView;
mod common;

use common::Map;

fn segment_cost(view: &TerrainView<'_>, a: Point, b: Point) -> f64 {
    curve_costs(view, &[a, b]).unwrap().terrain
}

/// A random open map with random costs and an 8-connected staircase path.
fn random_case(seed: u64) -> (Map, Vec<Cell>) {
    let mut rng = SplitMix64::new(seed);
    let mut map = Map::open(30, 30);
    for c in &mut map.cost {
        *c = 1.0 + 3.0 * rng.next_f64();
    }
    let mut path = vec![(1, 1)];
    while *path.last().unwrap() != (28, 28) {
        let (r, c) = *path.last().unwrap();
        let step = match (r < 28, c < 28, rng.next_f64()) {
            (true, true, x) if x < 0.4 => (r + 1, c + 1),
            (true, _, x) if x < 0.7 || c == 28 => (r + 1, c),
            _ => (r, c + 1),
        };
        path.push(step);
    }
    (map, path)
}

#[test]
fn the_key_polyline_never_costs_more_than_the_allowance_over_the_grid_path() {
    let v = Vehicle::default();
    for seed in 0..20 {
        let (map, path) = random_case(seed);
        let view = map.view();
        let pts: Vec<Point> = path.iter().map(|&c| cell_center(c, view.cell)).collect();
        let grid: f64 = pts.windows(2).map(|w| segment_cost(&view, w[0], w[1])).sum();
        for ratio in [1.0, 1.2, 1.5] {
            let fp = FilterParams { cost_ratio_max: ratio, ..FilterParams::default() };
            let keys = filter_nodes(&view, &path, &v, &fp).unwrap();
            assert_eq!((keys[0], *keys.last().unwrap()), (0, path.len() - 1));
            let cost: f64 = keys.windows(2).map(|w| segment_cost(&view, pts[w[0]], pts[w[1]])).sum();
            assert!(cost <= ratio * grid * (1.0 + 1e-9), "seed {seed} ratio {ratio}: {cost} vs {grid}");
            if ratio <= 1.0 {
                // Totals, not per metre: at 1.0 no key segment costs more than its sub-path.
                for w in keys.windows(2) {
                    let sub: f64 = (w[0]..w[1]).map(|i| segment_cost(&view, pts[i], pts[i + 1])).sum();
                    assert!(segment_cost(&view, pts[w[0]], pts[w[1]]) <= sub * (1.0 + 1e-9), "seed {seed}");
                }
            }
        }
    }
}

#[test]
fn a_shortcut_is_judged_on_its_total_cost_not_per_metre() {
    // An L-shaped grid path (east 10 m along row 1, then south 10 m down
    // column 11) on cost-1 cells around a block of cost-1.6 cells: the
    // diagonal shortcut is 14.1 m, mostly at 1.6 per metre. Per metre it is
    // about 1.5 times the path's rate, in total only about 1.1 times: the
    // total rule accepts it just above that ratio and refuses it just below.
    let mut map = Map::open(14, 14);
    for r in 2..=12 {
        for c in 1..=10 {
            map.cost[map.shape.idx((r, c))] = 1.6;
        }
    }
    let mut path: Vec<Cell> = (1..=11).map(|c| (1, c)).collect();
    path.extend((2..=11).map(|r| (r, 11)));
    let v = Vehicle::default();
    let view = map.view();
    let pts: Vec<Point> = path.iter().map(|&c| cell_center(c, view.cell)).collect();
    let sub: f64 = pts.windows(2).map(|w| segment_cost(&view, w[0], w[1])).sum();
    let diagonal = segment_cost(&view, pts[0], *pts.last().unwrap());
    let ratio = diagonal / sub;
    assert!(ratio > 1.05 && ratio < 1.2 && diagonal / 14.142 > 1.4 * sub / 20.0, "{diagonal} vs {sub}");
    let keys = |ratio: f64| {
        let fp = FilterParams { cost_ratio_max: ratio, ..FilterParams::default() };
        filter_nodes(&view, &path, &v, &fp).unwrap().iter().map(|&i| path[i]).collect::<Vec<_>>()
    };
    // The 90° corner fails test 4 (its 10 m legs hold 5 m, the blend needs
    // 10.6 m), so the diagonal is taken as soon as test 3 allows it.
    assert_eq!(keys(ratio * 1.001), vec![(1, 1), (11, 11)]);
    let below = keys(ratio * 0.999);
    assert!(below.len() >= 3 && below != vec![(1, 1), (11, 11)], "{below:?}");
}

fn max_kappa(r: &SmoothResult) -> f64 {
    r.curvature.iter().fold(0.0f64, |m, k| m.max(k.abs()))
}

/// A 90° right turn at (5, 60) on a 70 × 85 map, cost 1 except `costly`
/// cells of cost `high`.
fn corner_map(high: f64, costly: impl Fn(usize, usize) -> bool) -> Map {
    let mut map = Map::open(70, 85);
    for r in 0..70 {
        for c in 0..85 {
            if costly(r, c) {
                map.cost[map.shape.idx((r, c))] = high;
            }
        }
    }
    map
}

#[test]
fn g2_takes_the_cheapest_blend_and_shrinks_one_whose_cost_exceeds_the_allowance() {
    let keys = [(5, 5), (5, 60), (65, 60)];
    let v = Vehicle::default();
    let run = |map: &Map, ratio: f64| {
        let sp = SmoothParams { cost_ratio_max: ratio, ..SmoothParams::default() };
        smooth_keys(&map.view(), &keys, &v, Smoother::G2, &sp).unwrap()
    };
    let cost = |map: &Map, r: &SmoothResult| {
        let pts: Vec<Point> = r.x.iter().zip(&r.y).map(|(&x, &y)| (x, y)).collect();
        curve_costs(&map.view(), &pts).unwrap().terrain
    };
    // Uniform cost: the largest blend (peak κ_max/2) cuts most and is cheapest.
    let open = Map::open(70, 85);
    let wide = run(&open, 1.5);
    assert!(wide.feasible && (max_kappa(&wide) - 0.075).abs() < 1e-9, "{}", max_kappa(&wide));
    // Expensive cells inside the corner: the first blend (apex 6.8 m deep,
    // cell (10, 55)) crosses them for metres; smaller ones graze them or miss.
    let map = corner_map(4.0, |r, c| (9..30).contains(&r) && (35..=56).contains(&c));
    for ratio in [1.0, 1.5, 100.0] {
        let r = run(&map, ratio);
        assert!(r.feasible, "{ratio}: {:?}", &r.violations[..r.violations.len().min(2)]);
        assert!(max_kappa(&r) > 0.075 * 1.2, "{ratio}: the blend shrank: {}", max_kappa(&r));
        assert!(cost(&map, &r) < cost(&map, &wide), "{ratio}: cheaper than the first blend");
    }
}

#[test]
fn bezier_takes_the_roundest_factor_within_one_percent_of_the_cheapest() {
    // Very expensive cells east of x = 70 (where the rounder cubics bulge):
    // an independent scan of the schedule (sampled cubics, their curvature
    // on a parameter grid, the integral of cost.rs) names the roundest factor
    // that keeps κ_max and costs at most 1 % of the chord's cost more than
    // the cheapest such, and the smoother takes that one.
    let keys = [(5, 5), (5, 60), (65, 60)];
    let v = Vehicle::default();
    let map = corner_map(50.0, |r, c| (8..30).contains(&r) && (70..80).contains(&c));
    let view = map.view();
    let (p0, p3) = (cell_center(keys[1], view.cell), cell_center(keys[2], view.cell));
    let (t0, t3) = ((1.0, 0.0), (0.0, -1.0));
    let sp = SmoothParams::default();
    let mut passing: Vec<(f64, f64)> = Vec::new(); // (cost, bulge), roundest first
    for k in 0..=6 {
        let f = sp.alpha_start - f64::from(k) * sp.alpha_step;
        let c = offroad_core::smooth::paper_cubic(p0, p3, t0, t3, f, f);
        if (0..=2000).any(|s| c.curvature(f64::from(s) / 2000.0).abs() > v.max_curvature_per_m) {
            continue;
        }
        let pts: Vec<Point> = (0..=4000).map(|s| c.point(f64::from(s) / 4000.0)).collect();
        let cost = curve_costs(&view, &pts).unwrap().terrain;
        let bulge = pts.iter().fold(f64::MIN, |m, p| m.max(p.0)) - 60.5;
        passing.push((cost, bulge));
    }
    let chord = segment_cost(&view, p0, p3);
    let least = passing.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let want = passing.iter().find(|p| p.0 <= least + 0.01 * chord).unwrap().1;
    let r = smooth_keys(&view, &keys, &v, Smoother::Bezier, &sp).unwrap();
    let got = r.x.iter().fold(f64::MIN, |m, &x| m.max(x)) - 60.5;
    assert!(r.feasible && (got - want).abs() < 1e-2, "{got} vs {want}");
}

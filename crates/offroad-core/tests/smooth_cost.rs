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
fn g2_shrinks_a_blend_whose_cost_exceeds_the_allowance() {
    let keys = [(5, 5), (5, 60), (65, 60)];
    let v = Vehicle::default();
    // Expensive cells inside the corner: the first blend (apex 6.8 m deep,
    // cell (10, 55)) crosses them for metres and costs more than the legs it
    // replaces; the second (apex 5.4 m deep, on their corner cell (9, 56))
    // only grazes them and is cheaper than the legs.
    let map = corner_map(4.0, |r, c| (9..30).contains(&r) && (35..=56).contains(&c));
    let run = |ratio: f64| {
        let sp = SmoothParams { cost_ratio_max: ratio, ..SmoothParams::default() };
        smooth_keys(&map.view(), &keys, &v, Smoother::G2, &sp).unwrap()
    };
    let loose = run(100.0);
    assert!(loose.feasible && (max_kappa(&loose) - 0.075).abs() < 1e-9, "{}", max_kappa(&loose));
    let tight = run(1.0);
    assert!(tight.feasible, "{:?}", &tight.violations[..tight.violations.len().min(2)]);
    assert!((max_kappa(&tight) - 0.075 / 0.8).abs() < 1e-9, "the blend shrank once: {}", max_kappa(&tight));
    let cost = |r: &SmoothResult| {
        let pts: Vec<Point> = r.x.iter().zip(&r.y).map(|(&x, &y)| (x, y)).collect();
        curve_costs(&map.view(), &pts).unwrap().terrain
    };
    assert!(cost(&tight) < cost(&loose));
}

#[test]
fn bezier_lowers_alpha_while_its_cost_exceeds_the_allowance() {
    // The paper's cubic bulges east of the corner's column, 10.7 m at α0 =
    // 0.4 (to x = 71.2), 9.3 m at 0.35: very expensive cells east of x = 71
    // make the first factor fail the cost check and the second pass.
    let keys = [(5, 5), (5, 60), (65, 60)];
    let v = Vehicle::default();
    let map = corner_map(50.0, |r, c| (8..30).contains(&r) && (71..80).contains(&c));
    let bulge = |r: &SmoothResult| r.x.iter().fold(f64::MIN, |m, &x| m.max(x)) - 60.5;
    let run = |ratio: f64| {
        let sp = SmoothParams { cost_ratio_max: ratio, ..SmoothParams::default() };
        smooth_keys(&map.view(), &keys, &v, Smoother::Bezier, &sp).unwrap()
    };
    let loose = run(100.0);
    assert!(loose.feasible && (bulge(&loose) - 4.0 / 9.0 * 0.4 * 60.0).abs() < 1e-3);
    let tight = run(1.5);
    assert!(tight.feasible && (bulge(&tight) - 4.0 / 9.0 * 0.35 * 60.0).abs() < 1e-3, "{}", bulge(&tight));
}

//! Path metrics (D13) on tiny hand-checked maps and against brute force.

// Pinning exact numbers (45°, 90°, start/goal coordinates) is the point here.
#![allow(clippy::float_cmp)]

use offroad_core::geom::cell_center;
use offroad_core::grid::CellSize;
use offroad_core::metrics::{evaluate, evaluate_cells};
use offroad_core::params::Vehicle;
use offroad_core::rng::SplitMix64;
mod common;

use common::Map;
use offroad_core::OffroadError;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, FRAC_PI_4, SQRT_2};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

/// East 1 m, then north-east √2 m, over hand-set layers.
fn hand_map() -> Map {
    let mut m = Map::open(4, 4);
    m.set((1, 1), 1.0, FRAC_PI_3, 2.0, 10.0, 0.5);
    m.set((0, 2), 0.5, 0.0, 3.0, 5.0, 2.0);
    m.blocked[m.shape.idx((3, 3))] = true;
    m
}

#[test]
fn exact_numbers_on_a_hand_checked_path() {
    let m = hand_map();
    let v = Vehicle::default();
    let path = [(1, 0), (1, 1), (0, 2)];
    let r = evaluate_cells(&m.view(), &path, &v, 2.0).unwrap();
    // D4: 2·1·sec 60° + 10·(1 − 0) = 14, then 3·√2·1 + 5·max(0, 0.5 − 1) = 3√2.
    let terrain = 14.0 + 3.0 * SQRT_2;
    assert!(close(r.terrain_cost, terrain), "{}", r.terrain_cost);
    assert!(close(r.risk, 0.5 + 2.0 * SQRT_2));
    assert!(close(r.cost_j, terrain + 2.0 * (0.5 + 2.0 * SQRT_2)));
    assert!(close(r.length_2d_m, 1.0 + SQRT_2));
    assert!(close(r.length_3d_m, SQRT_2 + 1.5));
    assert!(close(r.max_slope_percent, 100.0 * FRAC_PI_3.tan()));
    assert!(close(r.max_turn_deg, 45.0));
    let kappa = FRAC_PI_4 / (0.5 * (1.0 + SQRT_2));
    assert!(close(r.profile_kappa[1], kappa), "a left turn is positive");
    assert_eq!((r.profile_kappa[0], r.profile_kappa[2]), (0.0, 0.0));
    assert!(close(r.max_curvature, kappa));
    assert!(close(r.max_steering_deg, (2.8 * kappa).atan().to_degrees()));
    assert!(close(r.profile_s[2], 1.0 + SQRT_2));
    // Nearest impassable square (3, 3) is 1.5 m off in x and y from (1, 1).
    assert!(close(r.min_clearance_m, 1.5 * SQRT_2));
    // The same path as points of cell centres: the same numbers.
    let pts: Vec<(f64, f64)> = path.iter().map(|&c| cell_center(c, m.cell)).collect();
    let p = evaluate(&m.view(), &pts, &v, 2.0).unwrap();
    for (a, b) in [(p.terrain_cost, r.terrain_cost), (p.risk, r.risk), (p.length_3d_m, r.length_3d_m)] {
        assert!(close(a, b), "{a} vs {b}");
    }
}

#[test]
fn staircases_turn_exactly_45_and_90_degrees() {
    let m = Map::open(6, 6);
    let v = Vehicle::default();
    let square = [(5, 0), (5, 1), (4, 1), (4, 2), (3, 2), (3, 3)];
    let diag = [(5, 0), (5, 1), (4, 2), (4, 3), (3, 4), (3, 5)];
    assert_eq!(evaluate_cells(&m.view(), &square, &v, 0.0).unwrap().max_turn_deg, 90.0);
    assert_eq!(evaluate_cells(&m.view(), &diag, &v, 0.0).unwrap().max_turn_deg, 45.0);
    // East then south is a right turn: negative curvature.
    let r = evaluate_cells(&m.view(), &[(1, 0), (1, 1), (2, 1)], &v, 0.0).unwrap();
    assert!(close(r.profile_kappa[1], -FRAC_PI_2));
    assert_eq!(r.min_clearance_m, f64::INFINITY, "no impassable cell at all");
    let straight = evaluate_cells(&m.view(), &[(0, 0), (0, 1), (0, 2)], &v, 0.0).unwrap();
    assert_eq!((straight.max_turn_deg, straight.max_curvature, straight.max_steering_deg), (0.0, 0.0, 0.0));
}

#[test]
fn long_moves_blocked_cells_and_single_points() {
    let mut m = Map::open(6, 6);
    let v = Vehicle::default();
    // A D10 knight move (d = √5) crosses (0,0), (1,0), (1,1), (2,1), d/4
    // in each (D4); the start's quarter is charged on the end cell, cost 2:
    // 2·(d/2) + 1·(d/4) + 1·(d/4).
    m.set((2, 1), 0.0, 0.0, 2.0, 0.0, 0.0);
    let r = evaluate_cells(&m.view(), &[(0, 0), (2, 1)], &v, 0.0).unwrap();
    assert!(close(r.terrain_cost, 1.5 * 5f64.sqrt()), "{}", r.terrain_cost);
    // A crossed cell that is impassable makes the move infinite.
    m.blocked[m.shape.idx((1, 1))] = true;
    let r = evaluate_cells(&m.view(), &[(0, 0), (2, 1)], &v, 0.0).unwrap();
    assert_eq!(r.terrain_cost, f64::INFINITY);
    m.blocked[m.shape.idx((1, 1))] = false;
    // Entering an impassable cell: infinite cost, zero clearance.
    m.blocked[m.shape.idx((0, 1))] = true;
    let r = evaluate_cells(&m.view(), &[(0, 0), (0, 1)], &v, 0.0).unwrap();
    assert_eq!((r.terrain_cost, r.min_clearance_m), (f64::INFINITY, 0.0));
    let one = evaluate_cells(&m.view(), &[(4, 4)], &v, 0.0).unwrap();
    assert_eq!((one.length_2d_m, one.terrain_cost, one.profile_s.len()), (0.0, 0.0, 1));
}

#[test]
fn bad_inputs_are_rejected() {
    let m = Map::open(4, 4);
    let v = Vehicle::default();
    assert!(matches!(evaluate(&m.view(), &[], &v, 0.0), Err(OffroadError::InvalidInput(_))));
    assert!(matches!(
        evaluate(&m.view(), &[(0.5, -0.5), (4.5, -0.5)], &v, 0.0),
        Err(OffroadError::InvalidInput(_))
    ));
    assert!(matches!(
        evaluate_cells(&m.view(), &[(0, 0), (0, 3)], &v, 0.0),
        Err(OffroadError::InvalidInput(_))
    ));
    assert!(matches!(
        evaluate_cells(&m.view(), &[(0, 0), (4, 0)], &v, 0.0),
        Err(OffroadError::InvalidInput(_))
    ));
    assert!(matches!(evaluate_cells(&m.view(), &[(0, 0)], &v, -1.0), Err(OffroadError::InvalidParameter(_))));
}

#[test]
fn min_clearance_matches_brute_force_on_random_maps() {
    let mut rng = SplitMix64::new(11);
    let v = Vehicle::default();
    for _ in 0..30 {
        let mut m = Map::open(15, 12);
        m.cell = CellSize::new(1.0 + rng.next_f64(), 0.5 + rng.next_f64()).unwrap();
        for b in &mut m.blocked {
            *b = rng.next_f64() < 0.05;
        }
        let (w, h) = (12.0 * m.cell.dx, 15.0 * m.cell.dy);
        let pts: Vec<(f64, f64)> = (0..8).map(|_| (w * rng.next_f64(), -h * rng.next_f64())).collect();
        let r = evaluate(&m.view(), &pts, &v, 0.0).unwrap();
        // Every point of every segment, sampled at 2 mm, to every impassable square.
        let mut dense = vec![pts[0]];
        for w in pts.windows(2) {
            let n = ((w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) / 2e-3).ceil().max(1.0) as usize;
            dense.extend((1..=n).map(|k| {
                let t = k as f64 / n as f64;
                (w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1))
            }));
        }
        let mut brute = f64::INFINITY;
        for i in (0..m.shape.len()).filter(|&i| m.blocked[i]) {
            let c = cell_center(m.shape.cell(i), m.cell);
            for p in &dense {
                let ex = ((p.0 - c.0).abs() - 0.5 * m.cell.dx).max(0.0);
                let ey = ((p.1 - c.1).abs() - 0.5 * m.cell.dy).max(0.0);
                brute = brute.min(ex.hypot(ey));
            }
        }
        let d = r.min_clearance_m;
        assert!(
            (d.is_infinite() && brute.is_infinite()) || (d <= brute + 1e-12 && d > brute - 1e-3),
            "{d} vs {brute}"
        );
        // Every step charged on its end cell: the polyline's length adds up.
        let len: f64 = pts.windows(2).map(|p| (p[1].0 - p[0].0).hypot(p[1].1 - p[0].1)).sum();
        assert!(close(r.length_2d_m, len));
    }
}

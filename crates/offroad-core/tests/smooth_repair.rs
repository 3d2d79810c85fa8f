//! The kinematic turn test (D11 test 4, our reading) and the corner repair
//! between filtering and smoothing (docs/smoothing.md).

use offroad_core::geom::{cell_center, point_to_cell};
use offroad_core::grid::Cell;
use offroad_core::params::Vehicle;
use offroad_core::rng::SplitMix64;
use offroad_core::smooth::{
    g2_blend, g2_c4, repair_keys, smooth_keys, smooth_path, turn_fits, FilterParams, SmoothParams, Smoother,
};
mod common;

use common::Map;

/// Brute force: does the straight segment between two cell centres stay
/// on passable cells (dense sampling)?
fn segment_free(map: &Map, a: Cell, b: Cell) -> bool {
    let (p, q) = (cell_center(a, map.cell), cell_center(b, map.cell));
    (0..=2000).all(|j| {
        let t = f64::from(j) / 2000.0;
        let (x, y) = (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
        point_to_cell(x, y, &map.view()).is_some_and(|c| !map.blocked[map.shape.idx(c)])
    })
}

/// Grid path through the given corners, one 8-connected step at a time.
fn polyline(points: &[Cell]) -> Vec<Cell> {
    let mut p = vec![points[0]];
    for &to in &points[1..] {
        let mut cur = *p.last().unwrap();
        while cur != to {
            cur.0 = (cur.0 as isize + (to.0 as isize - cur.0 as isize).signum()) as usize;
            cur.1 = (cur.1 as isize + (to.1 as isize - cur.1 as isize).signum()) as usize;
            p.push(cur);
        }
    }
    p
}

fn index_of(path: &[Cell], c: Cell) -> usize {
    path.iter().position(|&q| q == c).unwrap()
}

#[test]
fn turn_test_pins_the_g2_blend_size() {
    use std::f64::consts::FRAC_PI_2;
    // 90°: c4·sin45°/(0.15·cos²45°) = 10.579 m on each half-leg.
    let need = g2_c4() * 45f64.to_radians().sin() / (0.15 * 0.5);
    assert!((need - 10.579).abs() < 1e-3, "{need}");
    assert!(turn_fits(FRAC_PI_2, 2.0 * need + 1e-6, 100.0, 0.15));
    assert!(!turn_fits(FRAC_PI_2, 2.0 * need - 1e-3, 100.0, 0.15));
    assert!(!turn_fits(FRAC_PI_2, 100.0, 2.0 * need - 1e-3, 0.15), "symmetric in the legs");
    // Straight always fits; a reversal never does.
    assert!(turn_fits(0.0, 0.0, 0.0, 0.15));
    assert!(!turn_fits(std::f64::consts::PI, 1e6, 1e6, 0.15));
    // 30° on 4.2 m legs: needs 2.075 m per half-leg, so 4.2 m passes and 4.1 m fails.
    assert!(turn_fits(30f64.to_radians(), 4.2, 50.0, 0.15));
    assert!(!turn_fits(30f64.to_radians(), 4.1, 50.0, 0.15));
}

#[test]
fn turn_test_agrees_with_the_sampled_curvature_of_the_blend() {
    // Brute force: the blend sized to half the shorter leg, sampled densely,
    // stays within κ_max exactly when the test says the turn fits.
    let mut rng = SplitMix64::new(11);
    let mut both = [0, 0];
    for _ in 0..300 {
        let theta = 3.0 * rng.next_f64();
        let (l1, l2) = (1.0 + 40.0 * rng.next_f64(), 1.0 + 40.0 * rng.next_f64());
        let kappa = 0.05 + 0.3 * rng.next_f64();
        let d = 0.5 * l1.min(l2);
        let u2 = (theta.cos(), theta.sin());
        let [a, b] = g2_blend((0.0, 0.0), (1.0, 0.0), u2, d);
        let peak = (0..=400)
            .flat_map(|j| {
                let t = f64::from(j) / 400.0;
                [a.curvature(t).abs(), b.curvature(t).abs()]
            })
            .fold(0.0f64, f64::max);
        let fits = turn_fits(theta, l1, l2, kappa);
        // Rounding margin around the boundary only.
        if (peak / kappa - 1.0).abs() > 1e-6 {
            assert_eq!(fits, peak <= kappa, "θ={theta} l1={l1} l2={l2} κ={kappa}: peak {peak}");
        }
        both[usize::from(fits)] += 1;
    }
    assert!(both[0] > 30 && both[1] > 30, "{both:?}");
}

#[test]
fn a_cluster_of_close_corners_becomes_blendable() {
    // Keys 3-4 m apart bending 90° in three steps, in open space: neither
    // smoother can blend them; the repair drops / moves them and both can.
    let map = Map::open(60, 60);
    let corners = [(5, 5), (5, 30), (8, 33), (11, 33), (14, 36), (50, 36)];
    let path = polyline(&corners);
    let keys: Vec<usize> = corners.iter().map(|&c| index_of(&path, c)).collect();
    let (v, f, sp) = (Vehicle::default(), FilterParams::default(), SmoothParams::default());
    for sm in [Smoother::Bezier, Smoother::G2] {
        let cells: Vec<Cell> = keys.iter().map(|&i| path[i]).collect();
        let before = smooth_keys(&map.view(), &cells, &v, sm, &sp).unwrap();
        assert!(!before.feasible, "{sm:?}: the cluster is not blendable as given");
        let fixed = repair_keys(&map.view(), &path, &keys, &v, sm, &f, &sp).unwrap();
        assert_eq!((fixed[0], *fixed.last().unwrap()), (0, path.len() - 1));
        assert!(fixed.windows(2).all(|w| w[0] < w[1]));
        assert!(fixed.len() < keys.len(), "{sm:?}: {fixed:?}");
        let cells: Vec<Cell> = fixed.iter().map(|&i| path[i]).collect();
        let after = smooth_keys(&map.view(), &cells, &v, sm, &sp).unwrap();
        assert!(after.feasible, "{sm:?} {cells:?}: {:?}", &after.violations[..after.violations.len().min(3)]);
        // Deterministic, and a fixed point: repairing again changes nothing.
        assert_eq!(repair_keys(&map.view(), &path, &keys, &v, sm, &f, &sp).unwrap(), fixed);
        assert_eq!(repair_keys(&map.view(), &path, &fixed, &v, sm, &f, &sp).unwrap(), fixed);
    }
}

#[test]
fn the_repair_never_drops_or_moves_a_node_through_a_wall() {
    // A U-turn around the end of a wall on row 10 (columns 0-27): the two 90°
    // corners 10 m apart cannot both be blended, and every shortcut that would
    // help crosses the wall. Whatever the repair does, no key segment may.
    let mut map = Map::open(30, 50);
    for c in 0..28 {
        map.block(10, c);
    }
    let corners = [(5, 5), (5, 30), (15, 30), (15, 5)];
    let path = polyline(&corners);
    let keys: Vec<usize> = corners.iter().map(|&c| index_of(&path, c)).collect();
    let (v, f, sp) = (Vehicle::default(), FilterParams::default(), SmoothParams::default());
    for sm in [Smoother::Bezier, Smoother::G2] {
        let fixed = repair_keys(&map.view(), &path, &keys, &v, sm, &f, &sp).unwrap();
        for w in fixed.windows(2) {
            assert!(
                segment_free(&map, path[w[0]], path[w[1]]),
                "{sm:?}: {:?} -> {:?}",
                path[w[0]],
                path[w[1]]
            );
        }
        let r = smooth_path(&map.view(), &path, &v, sm, &f, &sp).unwrap();
        assert!(!r.feasible, "{sm:?}: a 180° turn in 10 m is not drivable at κ_max = 0.15");
        for w in r.key_cells.windows(2) {
            assert!(segment_free(&map, w[0], w[1]), "{sm:?}: {:?} -> {:?}", w[0], w[1]);
        }
    }
}

/// A random map (4 % blocked, random cost) and a greedy 8-connected path
/// that walks around obstacles: enough corners for the repair to work on.
fn random_case(seed: u64) -> Option<(Map, Vec<Cell>)> {
    let (rows, cols) = (60, 60);
    let mut rng = SplitMix64::new(seed);
    let mut map = Map::open(rows, cols);
    for i in 0..rows * cols {
        map.blocked[i] = rng.next_f64() < 0.04;
        map.cost[i] = 1.0 + rng.next_f64();
    }
    let (s, g) = ((2, 2), (rows - 3, cols - 3));
    for c in [s, g] {
        let i = map.shape.idx(c);
        map.blocked[i] = false;
    }
    // BFS shortest 8-connected path without corner cutting.
    let n = rows * cols;
    let mut prev = vec![usize::MAX; n];
    let mut queue = std::collections::VecDeque::from([map.shape.idx(s)]);
    prev[map.shape.idx(s)] = map.shape.idx(s);
    let free = |r: isize, c: isize| {
        map.shape.contains(r, c) && !map.blocked[map.shape.idx((r as usize, c as usize))]
    };
    while let Some(u) = queue.pop_front() {
        let (r, c) = map.shape.cell(u);
        for (dr, dc) in [(0, 1), (1, 0), (1, 1), (-1, 1), (1, -1), (0, -1), (-1, 0), (-1, -1)] {
            let (nr, nc) = (r as isize + dr, c as isize + dc);
            if free(nr, nc) && free(r as isize + dr, c as isize) && free(r as isize, c as isize + dc) {
                let w = map.shape.idx((nr as usize, nc as usize));
                if prev[w] == usize::MAX {
                    prev[w] = u;
                    queue.push_back(w);
                }
            }
        }
    }
    let gi = map.shape.idx(g);
    if prev[gi] == usize::MAX {
        return None;
    }
    let mut out = vec![g];
    let mut cur = gi;
    while cur != map.shape.idx(s) {
        cur = prev[cur];
        out.push(map.shape.cell(cur));
    }
    out.reverse();
    Some((map, out))
}

#[test]
fn on_random_maps_the_repair_keeps_segments_free_and_never_hurts() {
    // 1 m wide (0.5 m from impassable edges): the BFS paths run beside obstacles.
    let v = Vehicle { width_m: 1.0, ..Vehicle::default() };
    let f = FilterParams::default();
    let on = SmoothParams { sample_spacing_m: Some(0.25), ..SmoothParams::default() };
    let off = SmoothParams { repair_corners: false, ..on.clone() };
    let (mut feasible_on, mut feasible_off, mut cases) = (0, 0, 0);
    for seed in 0..12 {
        let Some((map, path)) = random_case(200 + seed) else { continue };
        cases += 1;
        for sm in [Smoother::Bezier, Smoother::G2] {
            let r_on = smooth_path(&map.view(), &path, &v, sm, &f, &on).unwrap();
            let r_off = smooth_path(&map.view(), &path, &v, sm, &f, &off).unwrap();
            for w in r_on.key_cells.windows(2) {
                let (a, b) = (index_of(&path, w[0]), index_of(&path, w[1]));
                assert!(a < b);
                assert!(b == a + 1 || segment_free(&map, w[0], w[1]), "seed {seed} {sm:?}: {w:?}");
            }
            let sharp = |r: &offroad_core::smooth::SmoothResult| {
                r.curvature.iter().filter(|k| k.is_infinite()).count()
            };
            assert!(sharp(&r_on) <= sharp(&r_off) + 1, "seed {seed} {sm:?}");
            assert_eq!(r_on.feasible, r_on.violations.is_empty());
            feasible_on += usize::from(r_on.feasible);
            feasible_off += usize::from(r_off.feasible);
        }
    }
    assert!(cases >= 8, "{cases}");
    eprintln!("feasible: repair on {feasible_on}, off {feasible_off}");
    assert!(feasible_on > feasible_off, "repair on {feasible_on} vs off {feasible_off}");
}

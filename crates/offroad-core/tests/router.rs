//! `Router` (issue #11 item 1): exact answers equal `optimal`'s on seeded
//! random terrains (both move sets, with and without heading limits and
//! `inflate_by_vehicle`), with fewer expansions on open maps; `plan_many`
//! equals the sequential answers; blocking cells keeps the answers exact.

use offroad_core::heading::Gradient;
use offroad_core::planners::{plan_with_gradient, OptimalNeighbourhood, PlanOptions, PlannerKind, Router};
use offroad_core::rng::SplitMix64;
use offroad_core::terrain::slope::compute_gradient;
use offroad_core::{Cell, OffroadError, SlopeMethod, Vehicle};
mod common;

use common::Map;

/// A random hilly map: smooth bumps, random surface costs and potentials,
/// a few blocked cells.
fn terrain(seed: u64, rows: usize, cols: usize) -> Map {
    let mut rng = SplitMix64::new(seed);
    let mut m = Map::open(rows, cols);
    let (a, b, ph) = (rng.next_f64() * 0.6, rng.next_f64() * 0.6, rng.next_f64() * 6.0);
    for i in 0..rows * cols {
        let (r, c) = (i / cols, i % cols);
        m.z[i] = 3.0 * (a * r as f64 + ph).sin() + 2.0 * (b * c as f64).cos();
        m.theta[i] = 0.2 * rng.next_f64();
        m.cost[i] = 0.5 + rng.next_f64();
        m.k0[i] = 0.3 * rng.next_f64();
        m.pot[i] = rng.next_f64();
        m.blocked[i] = rng.next_f64() < 0.12;
    }
    m
}

fn opts(neigh: OptimalNeighbourhood, inflate: bool) -> PlanOptions {
    PlanOptions {
        planner: PlannerKind::Optimal,
        optimal_neighbourhood: neigh,
        risk_weight: 0.7,
        inflate_by_vehicle: inflate,
        ..PlanOptions::default()
    }
}

fn free_cells(m: &Map, blocked: &[bool], rng: &mut SplitMix64, n: usize) -> Vec<(Cell, Cell)> {
    let free: Vec<usize> = (0..m.shape.len()).filter(|&i| !blocked[i]).collect();
    let mut pick = || m.shape.cell(free[(rng.next_u64() % free.len() as u64) as usize]);
    (0..n).map(|_| (pick(), pick())).collect()
}

/// Router and `optimal` agree on `J` (1e-9 relative) or on the error.
fn same(
    router: &Router,
    m: &Map,
    g: &(Vec<f64>, Vec<f64>),
    vehicle: &Vehicle,
    o: &PlanOptions,
    (s, t): (Cell, Cell),
) -> u64 {
    let grad = Gradient { east: &g.0, north: &g.1 };
    let want = plan_with_gradient(&m.view(), Some(grad), s, t, o, vehicle);
    let got = router.plan(s, t, o);
    match (want, got) {
        (Ok(w), Ok(r)) => {
            assert!(
                (w.cost_j - r.cost_j).abs() <= 1e-9 * w.cost_j.max(1.0),
                "{s:?}->{t:?}: {} vs {}",
                w.cost_j,
                r.cost_j
            );
            assert!(
                r.search_nodes <= w.search_nodes + 1,
                "{s:?}->{t:?}: {} vs {}",
                r.search_nodes,
                w.search_nodes
            );
            w.search_nodes
        }
        (Err(a), Err(b)) => {
            assert_eq!(std::mem::discriminant(&a), std::mem::discriminant(&b), "{a} / {b}");
            0
        }
        (w, r) => panic!("{s:?}->{t:?}: optimal {w:?}, router {r:?}"),
    }
}

#[test]
fn router_equals_optimal_on_random_terrains() {
    let limited = Vehicle {
        max_pitch_up_percent: Some(35.0),
        max_roll_percent: Some(40.0),
        roll_penalty: 5.0,
        width_m: 1.0,
        ..Vehicle::default()
    };
    for seed in 0..8u64 {
        let m = terrain(seed, 24 + seed as usize, 30);
        let g = compute_gradient(m.shape, m.cell, &m.z, SlopeMethod::Paper);
        let grad = Gradient { east: &g.0, north: &g.1 };
        let neigh =
            if seed % 2 == 0 { OptimalNeighbourhood::TwentyFour } else { OptimalNeighbourhood::Eight };
        let vehicle =
            if seed % 3 == 0 { limited.clone() } else { Vehicle { width_m: 1.0, ..Vehicle::default() } };
        let o = opts(neigh, seed % 4 == 1);
        let mut router = Router::new(&m.view(), Some(grad), &o, &vehicle, 4).unwrap();
        router.build(Some(2)).unwrap();
        assert!(!router.landmarks().cells().is_empty());
        let mut rng = SplitMix64::new(seed + 100);
        for pair in free_cells(&m, &m.blocked, &mut rng, 12) {
            same(&router, &m, &g, &vehicle, &o, pair);
        }
    }
}

#[test]
fn fewer_expansions_on_an_open_map() {
    let mut m = terrain(3, 60, 60);
    m.blocked.iter_mut().for_each(|b| *b = false);
    let g = compute_gradient(m.shape, m.cell, &m.z, SlopeMethod::Paper);
    let o = opts(OptimalNeighbourhood::TwentyFour, false);
    let vehicle = Vehicle::default();
    let mut router = Router::new(&m.view(), None, &o, &vehicle, 8).unwrap();
    router.build(None).unwrap();
    assert_eq!(router.landmarks().cells().len(), 8);
    assert_eq!(router.landmarks().bytes_per_cell(), 64);
    let (s, t) = ((2, 3), (57, 55));
    let full = same(&router, &m, &g, &vehicle, &o, (s, t));
    let r = router.plan(s, t, &o).unwrap();
    assert!(r.search_nodes * 3 < full, "{} vs {full}", r.search_nodes);
}

#[test]
fn plan_many_equals_sequential() {
    let m = terrain(5, 30, 30);
    let o = opts(OptimalNeighbourhood::TwentyFour, false);
    let mut router = Router::new(&m.view(), None, &o, &Vehicle::default(), 3).unwrap();
    router.build(Some(1)).unwrap();
    let pairs = free_cells(&m, &m.blocked, &mut SplitMix64::new(9), 17);
    let many = router.plan_many(&pairs, &o, Some(3));
    assert_eq!(many.len(), pairs.len());
    for (&(s, t), r) in pairs.iter().zip(many) {
        let one = router.plan(s, t, &o);
        match (one, r) {
            (Ok(a), Ok(b)) => assert_eq!((a.cells, a.cost_j.to_bits()), (b.cells, b.cost_j.to_bits())),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            (a, b) => panic!("{a:?} / {b:?}"),
        }
    }
}

#[test]
fn blocking_keeps_queries_exact() {
    for (seed, inflate) in [(11u64, false), (12, true)] {
        let mut m = terrain(seed, 32, 32);
        let o = opts(OptimalNeighbourhood::TwentyFour, inflate);
        let vehicle = Vehicle { width_m: 1.0, ..Vehicle::default() };
        let mut router = Router::new(&m.view(), None, &o, &vehicle, 4).unwrap();
        router.build(Some(2)).unwrap();
        // A wall across the middle with one gap, added after the landmarks.
        let wall: Vec<bool> = (0..m.shape.len()).map(|i| i / 32 == 16 && i % 32 != 5).collect();
        router.block(&wall).unwrap();
        for (b, w) in m.blocked.iter_mut().zip(&wall) {
            *b |= *w;
        }
        let g = compute_gradient(m.shape, m.cell, &m.z, SlopeMethod::Paper);
        let mut rng = SplitMix64::new(seed);
        let mut solved = 0;
        for pair in free_cells(&m, &m.blocked, &mut rng, 15) {
            solved += u64::from(same(&router, &m, &g, &vehicle, &o, pair) > 0);
        }
        assert!(solved > 3, "{solved}");
        assert!(router.block(&[true; 3]).is_err());
    }
}

#[test]
fn other_queries_are_refused() {
    let m = terrain(1, 10, 10);
    let o = opts(OptimalNeighbourhood::TwentyFour, false);
    let router = Router::new(&m.view(), None, &o, &Vehicle::default(), 2).unwrap();
    let other = PlanOptions { risk_weight: 2.0, ..o.clone() };
    let e = router.plan((0, 0), (1, 1), &other).unwrap_err();
    assert!(matches!(e, OffroadError::InvalidParameter(_)), "{e}");
    let ta = PlanOptions { planner: PlannerKind::TaBvns, ..o };
    assert!(router.plan((0, 0), (1, 1), &ta).is_err());
}

#[test]
fn save_and_load_round_trip_and_mismatches() {
    let dir = std::env::temp_dir().join(format!("offroad-router-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("r.bin");
    let mut m = terrain(21, 20, 22);
    let o = opts(OptimalNeighbourhood::TwentyFour, false);
    let vehicle = Vehicle::default();
    let mut router = Router::new(&m.view(), None, &o, &vehicle, 3).unwrap();
    router.build(Some(2)).unwrap();
    let mut wall = vec![false; m.shape.len()];
    wall[m.shape.idx((10, 10))] = true;
    router.block(&wall).unwrap();
    router.save(&path).unwrap();
    let back = Router::load(&path, &m.view(), None, &o, &vehicle).unwrap();
    assert_eq!(back.landmarks().cells(), router.landmarks().cells());
    let pairs = free_cells(&m, &m.blocked, &mut SplitMix64::new(4), 10);
    for &(s, t) in &pairs {
        let (a, b) = (router.plan(s, t, &o), back.plan(s, t, &o));
        assert_eq!(a.map(|r| r.cost_j.to_bits()).ok(), b.map(|r| r.cost_j.to_bits()).ok());
    }
    let msg = |r: Result<Router, OffroadError>| match r {
        Err(OffroadError::InvalidInput(m)) => m,
        other => panic!("{:?}", other.map(|_| ())),
    };
    let other = PlanOptions { risk_weight: 0.5, ..o.clone() };
    assert!(msg(Router::load(&path, &m.view(), None, &other, &vehicle)).contains("risk_weight"));
    let eight = PlanOptions { optimal_neighbourhood: OptimalNeighbourhood::Eight, ..o.clone() };
    assert!(msg(Router::load(&path, &m.view(), None, &eight, &vehicle)).contains("optimal_neighbourhood"));
    let small = terrain(21, 20, 21);
    assert!(msg(Router::load(&path, &small.view(), None, &o, &vehicle)).contains("20 x 22"));
    m.cost[7] += 1.0;
    assert!(msg(Router::load(&path, &m.view(), None, &o, &vehicle)).contains("layers"));
    std::fs::write(&path, b"not a router file").unwrap();
    assert!(msg(Router::load(&path, &m.view(), None, &o, &vehicle)).contains("magic"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bounded_on_a_router_keeps_its_guarantee() {
    for seed in [31u64, 32, 33] {
        let m = terrain(seed, 40, 44);
        let o = opts(OptimalNeighbourhood::TwentyFour, false);
        let vehicle = Vehicle::default();
        let mut router = Router::new(&m.view(), None, &o, &vehicle, 4).unwrap();
        router.build(Some(2)).unwrap();
        for eps in [0.0, 0.05, 0.3] {
            let b = PlanOptions { planner: PlannerKind::Bounded, suboptimality: eps, ..o.clone() };
            for (s, t) in free_cells(&m, &m.blocked, &mut SplitMix64::new(seed), 8) {
                let Ok(exact) = router.plan(s, t, &o) else { continue };
                let r = router.plan(s, t, &b).unwrap();
                let star = exact.cost_j;
                assert!(r.cost_j <= (1.0 + eps) * star * (1.0 + 1e-12), "{} vs {star}", r.cost_j);
                let lb = r.lower_bound.unwrap();
                assert!(lb <= star * (1.0 + 1e-12), "{lb} vs {star}");
                assert!(r.gap_bound.is_none_or(|g| g <= eps + 1e-9), "{:?}", r.gap_bound);
                assert!(r.search_nodes <= exact.search_nodes + 1);
                assert!(exact.gap_bound.is_some_and(|g| g.abs() < 1e-15), "{:?}", exact.gap_bound);
            }
        }
    }
}

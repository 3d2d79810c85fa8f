//! Heading-dependent slope limits (issue #10 item 5) in every planner: a
//! planar ramp by hand, a goal reachable only across it, direction symmetry
//! with equal limits and no climb, mirror invariance, and the roll penalty.

use offroad_core::heading::Gradient;
use offroad_core::metrics::evaluate_cells_with_gradient;
use offroad_core::planners::{plan_with_gradient, OptimalNeighbourhood, PlanOptions, PlannerKind};
use offroad_core::terrain::slope::compute_gradient;
use offroad_core::{Cell, OffroadError, SlopeMethod, Vehicle};
mod common;

use common::Map;

const ALL: [PlannerKind; 5] = [
    PlannerKind::Astar2d,
    PlannerKind::Astar3d,
    PlannerKind::TaAstar,
    PlannerKind::TaBvns,
    PlannerKind::Optimal,
];

/// A plane rising `grade` per metre northwards (row 0 highest), 1 m cells.
fn ramp(rows: usize, cols: usize, grade: f64) -> Map {
    let mut m = Map::open(rows, cols);
    for i in 0..rows * cols {
        m.z[i] = grade * (rows - 1 - i / cols) as f64;
    }
    m
}

fn gradient(m: &Map) -> (Vec<f64>, Vec<f64>) {
    compute_gradient(m.shape, m.cell, &m.z, SlopeMethod::Paper)
}

fn run(
    m: &Map,
    g: &(Vec<f64>, Vec<f64>),
    a: Cell,
    b: Cell,
    p: PlannerKind,
    v: &Vehicle,
) -> Result<f64, OffroadError> {
    let opts = PlanOptions { planner: p, ..PlanOptions::default() };
    let grad = Gradient { east: &g.0, north: &g.1 };
    plan_with_gradient(&m.view(), Some(grad), a, b, &opts, v).map(|r| r.cost_j)
}

/// On a planar 30 % ramp with `max_roll_percent = 20` every planner drives
/// straight up and straight down; across it, no east-west or diagonal move
/// is allowed (roll 30 % and 21.2 %): the 8-move planners find no path, and
/// `optimal` switchbacks with the steep knight moves `(±2, ±1)` (roll
/// 30/√5 = 13.4 %).
#[test]
fn a_30_percent_ramp_can_be_climbed_and_descended_but_not_traversed() {
    let mut m = ramp(9, 9, 0.3);
    // The border rows replicate their neighbours, halving the gradient there:
    // block them so every open cell sees the whole plane.
    for c in 0..9 {
        m.blocked[m.shape.idx((0, c))] = true;
        m.blocked[m.shape.idx((8, c))] = true;
    }
    let g = gradient(&m);
    // Interior cells see the whole plane: 30 % northwards.
    assert!((g.1[m.shape.idx((4, 4))] - 0.3).abs() < 1e-12 && g.0[m.shape.idx((4, 4))].abs() < 1e-12);
    let v = Vehicle { max_roll_percent: Some(20.0), ..Vehicle::default() };
    for p in ALL {
        let up = run(&m, &g, (7, 4), (1, 4), p, &v).unwrap();
        let down = run(&m, &g, (1, 4), (7, 4), p, &v).unwrap();
        assert!(up.is_finite() && down.is_finite(), "{p:?}");
        // Across the slope.
        let opts = PlanOptions { planner: p, ..PlanOptions::default() };
        let grad = Gradient { east: &g.0, north: &g.1 };
        match plan_with_gradient(&m.view(), Some(grad), (4, 0), (4, 8), &opts, &v) {
            Err(OffroadError::NoPath(..)) => assert!(p != PlannerKind::Optimal),
            Ok(r) => {
                assert!(matches!(p, PlannerKind::Optimal | PlannerKind::TaBvns), "{p:?}");
                let met = evaluate_cells_with_gradient(&m.view(), Some(grad), &r.cells, &v, 0.0).unwrap();
                assert!(met.max_roll_percent <= 20.0 && met.max_roll_percent > 13.0, "{p:?}: {met:?}");
                for w in r.cells.windows(2) {
                    let (dr, dc) = (w[1].0.abs_diff(w[0].0), w[1].1.abs_diff(w[0].1));
                    assert!((dr, dc) == (2, 1) || dc == 0, "{p:?}: move {w:?}");
                }
            }
            Err(e) => panic!("{p:?}: {e}"),
        }
        // Without the limit the same goal is reached.
        assert!(run(&m, &g, (4, 0), (4, 8), p, &Vehicle::default()).is_ok());
    }
    // A roll limit above the ramp's 30 % lets it across.
    let loose = Vehicle { max_roll_percent: Some(31.0), ..Vehicle::default() };
    assert!(run(&m, &g, (4, 0), (4, 8), PlannerKind::Optimal, &loose).is_ok());
    // A pitch limit of 10 % refuses every move that gains height (a knight
    // move (1, 2) climbs 13.4 %), so no path leads up; down is not limited.
    let weak = Vehicle { max_pitch_up_percent: Some(10.0), ..Vehicle::default() };
    assert!(matches!(
        run(&m, &g, (7, 4), (1, 4), PlannerKind::Optimal, &weak),
        Err(OffroadError::NoPath(..))
    ));
    assert!(run(&m, &g, (1, 4), (7, 4), PlannerKind::Optimal, &weak).is_ok());
    // Metrics: straight up pitches 30 % and does not roll.
    let grad = Gradient { east: &g.0, north: &g.1 };
    let cells: Vec<Cell> = (2..7).rev().map(|r| (r, 4)).collect();
    let r = evaluate_cells_with_gradient(&m.view(), Some(grad), &cells, &v, 0.0).unwrap();
    assert!((r.max_pitch_up_percent - 30.0).abs() < 1e-9 && r.max_pitch_down_percent == 0.0, "{r:?}");
    assert!(r.max_roll_percent.abs() < 1e-9);
    let across = [(4, 2), (4, 3), (4, 4)];
    let r = evaluate_cells_with_gradient(&m.view(), Some(grad), &across, &v, 0.0).unwrap();
    assert!((r.max_roll_percent - 30.0).abs() < 1e-9, "{r:?}");
}

/// A goal on a shelf that can only be reached by driving across the ramp:
/// the ramp fills the map between two walls that leave only an east-west
/// passage. `NoPathError` with the roll limit, a path without it.
#[test]
fn a_goal_reachable_only_across_the_ramp_has_no_path() {
    let mut m = ramp(5, 12, 0.3);
    // Walls: only row 2 is open between columns 3 and 8.
    for r in 0..5 {
        for c in 3..9 {
            if r != 2 {
                m.blocked[m.shape.idx((r, c))] = true;
            }
        }
    }
    let g = gradient(&m);
    let v = Vehicle { max_roll_percent: Some(20.0), ..Vehicle::default() };
    for p in ALL {
        assert!(run(&m, &g, (2, 0), (2, 11), p, &Vehicle::default()).is_ok(), "{p:?}");
        let e = run(&m, &g, (2, 0), (2, 11), p, &v).unwrap_err();
        assert!(matches!(e, OffroadError::NoPath(..)), "{p:?}: {e}");
    }
    // Heading limits need the gradient.
    let opts = PlanOptions { planner: PlannerKind::Optimal, ..PlanOptions::default() };
    let e = plan_with_gradient(&m.view(), None, (2, 0), (2, 11), &opts, &v).unwrap_err();
    assert!(matches!(e, OffroadError::InvalidParameter(_)), "{e}");
}

/// A random hilly DEM, uniform surface, no climb term (`k0 = 0`).
fn hills(rows: usize, cols: usize, seed: u64) -> Map {
    let mut m = Map::open(rows, cols);
    let mut s = seed | 1;
    for i in 0..rows * cols {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let (r, c) = ((i / cols) as f64, (i % cols) as f64);
        m.z[i] = 0.6 * (0.7 * r).sin()
            + 0.5 * (0.45 * c + 0.3 * r).cos()
            + 0.1 * (s >> 11) as f64 / (1u64 << 53) as f64;
    }
    m
}

/// With equal up and down limits and no climb term, a move is allowed in
/// one direction exactly when it is in the other (the pitch changes sign,
/// the roll does not) and, on a uniform surface, costs the same: the
/// optimum A → B equals B → A. With a roll penalty too (the roll does not
/// depend on the direction).
#[test]
fn equal_limits_without_climb_cost_the_same_both_ways() {
    for seed in 0..12u64 {
        let m = hills(11, 13, seed);
        let g = gradient(&m);
        let v = Vehicle {
            max_pitch_up_percent: Some(18.0),
            max_pitch_down_percent: Some(18.0),
            max_roll_percent: Some(15.0),
            roll_penalty: if seed % 2 == 0 { 0.0 } else { 40.0 },
            ..Vehicle::default()
        };
        let (a, b) = ((1, 1), (9, 11));
        for neigh in [OptimalNeighbourhood::Eight, OptimalNeighbourhood::TwentyFour] {
            let opts = PlanOptions {
                planner: PlannerKind::Optimal,
                optimal_neighbourhood: neigh,
                ..PlanOptions::default()
            };
            let grad = Gradient { east: &g.0, north: &g.1 };
            let ab = plan_with_gradient(&m.view(), Some(grad), a, b, &opts, &v);
            let ba = plan_with_gradient(&m.view(), Some(grad), b, a, &opts, &v);
            match (ab, ba) {
                (Ok(x), Ok(y)) => assert!(
                    (x.cost_j - y.cost_j).abs() <= 1e-9 * x.cost_j,
                    "{seed}: {} vs {}",
                    x.cost_j,
                    y.cost_j
                ),
                (Err(OffroadError::NoPath(..)), Err(OffroadError::NoPath(..))) => {}
                (x, y) => panic!("seed {seed}: {x:?} vs {y:?}"),
            }
        }
    }
}

/// Mirroring the map east-west mirrors every gradient and heading: the
/// optimum between mirrored endpoints costs the same, with asymmetric limits
/// and a climb term.
#[test]
fn mirrored_inputs_give_the_same_cost() {
    for seed in 0..8u64 {
        let mut m = hills(10, 12, 100 + seed);
        m.k0.iter_mut().for_each(|k| *k = 3.0);
        let mut mm = Map::open(10, 12);
        for r in 0..10 {
            for c in 0..12 {
                mm.z[mm.shape.idx((r, 11 - c))] = m.z[m.shape.idx((r, c))];
            }
        }
        mm.k0.iter_mut().for_each(|k| *k = 3.0);
        let v = Vehicle {
            max_pitch_up_percent: Some(25.0),
            max_pitch_down_percent: Some(12.0),
            max_roll_percent: Some(20.0),
            roll_penalty: 10.0,
            ..Vehicle::default()
        };
        let (g, gm) = (gradient(&m), gradient(&mm));
        for p in [PlannerKind::Optimal, PlannerKind::Astar2d] {
            let x = run(&m, &g, (1, 2), (8, 10), p, &v);
            let y = run(&mm, &gm, (1, 9), (8, 1), p, &v);
            match (x, y) {
                (Ok(x), Ok(y)) => assert!((x - y).abs() <= 1e-9 * x, "{seed} {p:?}: {x} vs {y}"),
                (Err(OffroadError::NoPath(..)), Err(OffroadError::NoPath(..))) => {}
                (x, y) => panic!("seed {seed}: {x:?} vs {y:?}"),
            }
        }
    }
}

/// The roll penalty makes a side slope cost more and never lowers J below
/// the unpenalised optimum; with it off the numbers are those of `plan`.
#[test]
fn the_roll_penalty_only_adds() {
    let m = hills(9, 9, 7);
    let g = gradient(&m);
    let plain = run(&m, &g, (0, 0), (8, 8), PlannerKind::Optimal, &Vehicle::default()).unwrap();
    let opts = PlanOptions { planner: PlannerKind::Optimal, ..PlanOptions::default() };
    let base = offroad_core::planners::plan(&m.view(), (0, 0), (8, 8), &opts).unwrap();
    assert_eq!(plain.to_bits(), base.cost_j.to_bits());
    let pen = Vehicle { roll_penalty: 100.0, ..Vehicle::default() };
    let j = run(&m, &g, (0, 0), (8, 8), PlannerKind::Optimal, &pen).unwrap();
    assert!(j > plain, "{j} vs {plain}");
    assert!(Vehicle { roll_penalty: -1.0, ..Vehicle::default() }.validate().is_err());
    assert!(Vehicle { max_roll_percent: Some(f64::NAN), ..Vehicle::default() }.validate().is_err());
}

/// The two-thread search charges the backward moves with the forward move's
/// heading (refusals and roll penalty of the driving direction): it finds the
/// one-thread cost, with asymmetric limits.
#[test]
fn two_threads_keep_the_driving_direction() {
    let mut m = hills(512, 512, 3);
    m.k0.iter_mut().for_each(|k| *k = 2.0);
    let g = gradient(&m);
    let v = Vehicle {
        max_pitch_up_percent: Some(35.0),
        max_pitch_down_percent: Some(60.0),
        max_roll_percent: Some(40.0),
        roll_penalty: 5.0,
        ..Vehicle::default()
    };
    let grad = Gradient { east: &g.0, north: &g.1 };
    let opts = PlanOptions { planner: PlannerKind::Optimal, record_closed: false, ..PlanOptions::default() };
    let uni = plan_with_gradient(&m.view(), Some(grad), (500, 3), (4, 509), &opts, &v).unwrap();
    let bi = plan_with_gradient(
        &m.view(),
        Some(grad),
        (500, 3),
        (4, 509),
        &PlanOptions { parallel: true, ..opts },
        &v,
    )
    .unwrap();
    // The limits and the penalty change the optimum (the test is not vacuous).
    let free =
        plan_with_gradient(&m.view(), Some(grad), (500, 3), (4, 509), &opts, &Vehicle::default()).unwrap();
    assert!(uni.cost_j > free.cost_j * 1.01 && uni.cells != free.cells, "{} vs {}", uni.cost_j, free.cost_j);
    let two = std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2);
    assert_eq!(bi.backward_nodes > 0, two);
    assert!((bi.cost_j - uni.cost_j).abs() <= 1e-9 * uni.cost_j, "{} vs {}", bi.cost_j, uni.cost_j);
}

/// The smoother checks the same limits along its samples: a straight run
/// across the 30 % ramp breaks `max_roll_percent = 20` on every segment (a
/// `Roll` violation of 30 %, infeasible); with the limit at 35 % or no
/// limit it is feasible.
#[test]
fn the_smoother_reports_roll_across_the_ramp() {
    use offroad_core::heading::Heading;
    use offroad_core::smooth::{
        smooth_path_with_heading, FilterParams, SmoothParams, Smoother, ViolationKind,
    };

    let mut m = ramp(9, 30, 0.3);
    for c in 0..30 {
        m.blocked[m.shape.idx((0, c))] = true;
        m.blocked[m.shape.idx((8, c))] = true;
    }
    let g = gradient(&m);
    let view = m.view();
    let cells: Vec<Cell> = (2..28).map(|c| (4, c)).collect();
    let smooth = |v: &Vehicle| {
        let h = Heading { gradient: Gradient { east: &g.0, north: &g.1 }, limits: v.heading_limits() };
        let (f, p) = (FilterParams::default(), SmoothParams::default());
        smooth_path_with_heading(&view, Some(&h), &cells, v, Smoother::G2, &f, &p).unwrap()
    };
    let tight = smooth(&Vehicle { max_roll_percent: Some(20.0), width_m: 1.0, ..Vehicle::default() });
    assert!(!tight.feasible);
    let rolls: Vec<_> = tight.violations.iter().filter(|v| v.kind == ViolationKind::Roll).collect();
    assert!(!rolls.is_empty());
    for v in rolls {
        assert!((v.value - 30.0).abs() < 1e-9 && (v.limit - 20.0).abs() < 1e-12, "{v:?}");
    }
    let loose = smooth(&Vehicle { max_roll_percent: Some(35.0), width_m: 1.0, ..Vehicle::default() });
    assert!(loose.feasible, "{:?}", loose.violations);
    let off = smooth(&Vehicle { width_m: 1.0, ..Vehicle::default() });
    assert!(off.feasible && off.violations.is_empty());
}

//! `planner = "bounded"` and the lower bounds of every planner (issue #11
//! item 2): J ≤ (1 + ε)·J*, `lower_bound` ≤ J*, `gap_bound` = J / `lower_bound` − 1,
//! ε = 0 exact; golden numbers on a 1×5 ramp by hand.

use offroad_core::planners::{plan, OptimalNeighbourhood, PlanOptions, PlannerKind};
use offroad_core::{CellSize, GridShape, TerrainView};
use proptest::prelude::*;

/// Owned layers of a small terrain.
struct Layers {
    shape: GridShape,
    cell: CellSize,
    elev: Vec<f64>,
    theta: Vec<f64>,
    imp: Vec<bool>,
    surf: Vec<f64>,
    k0: Vec<f64>,
    pot: Vec<f64>,
}

impl Layers {
    fn view(&self) -> TerrainView<'_> {
        TerrainView {
            shape: self.shape,
            cell: self.cell,
            elevation: &self.elev,
            theta: &self.theta,
            impassable: &self.imp,
            surface_cost: &self.surf,
            slope_penalty: &self.k0,
            potential: &self.pot,
        }
    }

    /// A random map from a seed (a small LCG: proptest shrinks the seed).
    fn random(rows: usize, cols: usize, seed: u64, blocked: f64, dx: f64) -> Self {
        let mut s = seed | 1;
        let mut next = move || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let n = rows * cols;
        let mut m = Self {
            shape: GridShape::new(rows, cols),
            cell: CellSize::new(dx, 1.0).unwrap(),
            elev: (0..n).map(|_| 3.0 * next()).collect(),
            theta: (0..n).map(|_| 0.4 * next()).collect(),
            imp: (0..n).map(|_| next() < blocked).collect(),
            surf: (0..n).map(|_| 0.5 + 4.0 * next()).collect(),
            k0: (0..n).map(|_| 1.0 + 5.0 * next()).collect(),
            pot: (0..n).map(|_| next()).collect(),
        };
        m.imp[0] = false;
        m.imp[n - 1] = false;
        m
    }
}

fn opts(planner: PlannerKind) -> PlanOptions {
    PlanOptions { planner, record_closed: false, ..PlanOptions::default() }
}

/// The 1×5 ramp: unit cells, surface cost 1, θ = 0, k0 = 2, heights 0 1 0 1 2.
/// Every path drives 4 m and climbs 1 + 1 + 1 m: J* = 4 + 2·3 = 10. The
/// bound at the start: 1 per metre × 4 m + `k0_min`·(2 − 0) = 8.
#[test]
fn golden_numbers_on_a_ramp_by_hand() {
    let m = Layers {
        shape: GridShape::new(1, 5),
        cell: CellSize::square(1.0).unwrap(),
        elev: vec![0.0, 1.0, 0.0, 1.0, 2.0],
        theta: vec![0.0; 5],
        imp: vec![false; 5],
        surf: vec![1.0; 5],
        k0: vec![2.0; 5],
        pot: vec![0.0; 5],
    };
    let (start, goal) = ((0, 0), (0, 4));
    let optimal = plan(&m.view(), start, goal, &opts(PlannerKind::Optimal)).unwrap();
    assert!((optimal.cost_j - 10.0).abs() < 1e-12);
    assert_eq!((optimal.lower_bound, optimal.gap_bound), (Some(optimal.cost_j), Some(0.0)));
    let astar = plan(&m.view(), start, goal, &opts(PlannerKind::Astar2d)).unwrap();
    assert!((astar.cost_j - 10.0).abs() < 1e-12);
    assert!((astar.lower_bound.unwrap() - 8.0).abs() < 1e-12);
    assert!((astar.gap_bound.unwrap() - 0.25).abs() < 1e-12);
    // Pops, f = g + h: (0,0) 8, (0,1) 3 + 5 = 8, (0,3) 7 + 3 = 10 (LIFO over
    // (0,2) at 4 + 6 = 10), which labels the goal 10; the goal pops at 10.
    let bounded = plan(&m.view(), start, goal, &opts(PlannerKind::Bounded)).unwrap();
    assert!((bounded.cost_j - 10.0).abs() < 1e-12);
    assert_eq!((bounded.forward_nodes, bounded.backward_nodes), (4, 0));
    assert!((bounded.lower_bound.unwrap() - 10.0).abs() < 1e-12);
    assert!(bounded.gap_bound.unwrap().abs() < 1e-12);
    // start == goal: a zero bound, no gap.
    let same = plan(&m.view(), start, start, &opts(PlannerKind::Bounded)).unwrap();
    assert_eq!((same.lower_bound, same.gap_bound), (Some(0.0), None));
}

/// A negative or non-finite suboptimality is refused.
#[test]
fn suboptimality_is_validated() {
    let m = Layers::random(3, 3, 1, 0.0, 1.0);
    for eps in [-0.1, f64::NAN, f64::INFINITY] {
        let o = PlanOptions { suboptimality: eps, ..opts(PlannerKind::Bounded) };
        let e = plan(&m.view(), (0, 0), (2, 2), &o).unwrap_err();
        assert!(e.to_string().contains("suboptimality"), "{e}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// On random maps (non-square cells, a risk term, both move sets):
    /// `bounded` is within (1 + ε) of `optimal` and proves it, ε = 0 is the
    /// optimum, it never closes more cells than `optimal`, and every planner's
    /// lower bound is at most J*.
    #[test]
    fn bounded_proves_its_gap(
        rows in 2usize..13, cols in 2usize..13, seed in any::<u64>(), blocked in 0.0f64..0.3,
        dx in prop_oneof![Just(1.0), 0.5f64..2.0], rw in prop_oneof![Just(0.0), 0.0f64..2.0],
        eight in any::<bool>(), eps in prop_oneof![Just(0.0), Just(0.05), 0.0f64..1.0],
    ) {
        let m = Layers::random(rows, cols, seed, blocked, dx);
        let (start, goal) = ((0, 0), (rows - 1, cols - 1));
        let neigh = if eight { OptimalNeighbourhood::Eight } else { OptimalNeighbourhood::TwentyFour };
        let base = PlanOptions { risk_weight: rw, optimal_neighbourhood: neigh, ..opts(PlannerKind::Optimal) };
        let Ok(best) = plan(&m.view(), start, goal, &base) else { return Ok(()) };
        let o = PlanOptions { planner: PlannerKind::Bounded, suboptimality: eps, ..base.clone() };
        let b = plan(&m.view(), start, goal, &o).unwrap();
        let lb = b.lower_bound.unwrap();
        let j_star = best.cost_j;
        prop_assert!(b.cost_j <= (1.0 + eps) * j_star * (1.0 + 1e-12) + 1e-12, "{} vs {j_star}", b.cost_j);
        prop_assert!(b.cost_j >= j_star * (1.0 - 1e-12));
        prop_assert!(lb <= j_star * (1.0 + 1e-12), "{lb} vs {j_star}");
        if lb > 0.0 {
            prop_assert_eq!(b.gap_bound.unwrap().to_bits(), (b.cost_j / lb - 1.0).to_bits());
            prop_assert!(b.gap_bound.unwrap() <= eps + 1e-12);
        }
        if eps == 0.0 {
            prop_assert!((b.cost_j - j_star).abs() <= 1e-12 * j_star);
        }
        // The same queue and heuristic: a prefix of the exact search's pops.
        prop_assert!(b.search_nodes <= best.search_nodes);
        prop_assert_eq!(best.gap_bound, Some(0.0));
        // The paper planners: their admissible h(start) bounds the 24-move optimum.
        let o24 = PlanOptions { optimal_neighbourhood: OptimalNeighbourhood::TwentyFour, ..base.clone() };
        let j24 = plan(&m.view(), start, goal, &o24).unwrap().cost_j;
        for p in [PlannerKind::Astar2d, PlannerKind::Astar3d, PlannerKind::TaAstar, PlannerKind::TaBvns] {
            let r = plan(&m.view(), start, goal, &PlanOptions { planner: p, ..base.clone() }).unwrap();
            let lb = r.lower_bound.unwrap();
            prop_assert!(lb <= j24 * (1.0 + 1e-12), "{p:?}: {lb} vs {j24}");
            prop_assert!(lb > 0.0);
            prop_assert_eq!(r.gap_bound.unwrap().to_bits(), (r.cost_j / lb - 1.0).to_bits());
        }
    }
}

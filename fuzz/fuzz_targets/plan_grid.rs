//! Every planner on arbitrary small terrains and endpoints (inside or not):
//! only typed errors or valid paths (start → goal, passable, allowed moves,
//! no corner cut); never a panic. `optimal` is never beaten on J.
#![no_main]

use libfuzzer_sys::fuzz_target;
use offroad_core::planners::{plan, PlanOptions, PlannerKind};
use offroad_core::OffroadError;
use offroad_fuzz::{assert_valid_path, small_terrain, Reader};

const ALL: [PlannerKind; 5] =
    [PlannerKind::Astar2d, PlannerKind::Astar3d, PlannerKind::TaAstar, PlannerKind::TaBvns, PlannerKind::Optimal];

fuzz_target!(|data: &[u8]| {
    let mut rd = Reader::new(data);
    let Some(t) = small_terrain(&mut rd) else { return };
    let view = t.view();
    let shape = view.shape;
    let start = (rd.range(0, shape.rows), rd.range(0, shape.cols));
    let goal = (rd.range(0, shape.rows), rd.range(0, shape.cols));
    let mut best: Option<f64> = None;
    let mut optimal_j: Option<f64> = None;
    for kind in ALL {
        let opts = PlanOptions { planner: kind, max_expansions: Some(10_000), ..PlanOptions::default() };
        match plan(&view, start, goal, &opts) {
            Ok(r) => {
                let long = matches!(kind, PlannerKind::TaBvns | PlannerKind::Optimal);
                assert_valid_path(shape, view.impassable, &r.cells, start, goal, if long { 2 } else { 1 });
                assert!(r.cost_j.is_finite() && r.cost_j >= 0.0);
                if kind == PlannerKind::Optimal {
                    optimal_j = Some(r.cost_j);
                } else {
                    best = Some(best.map_or(r.cost_j, |b: f64| b.min(r.cost_j)));
                }
            }
            Err(
                OffroadError::StartOutsideMap(..)
                | OffroadError::GoalOutsideMap(..)
                | OffroadError::StartBlocked(_)
                | OffroadError::GoalBlocked(_)
                | OffroadError::NoPath(..),
            ) => {}
            Err(e) => panic!("{} gave an unexpected error: {e}", kind.name()),
        }
    }
    if let (Some(b), Some(o)) = (best, optimal_j) {
        assert!(o <= b * (1.0 + 1e-9) + 1e-9, "optimal J {o} beaten by {b}");
    }
});

//! Feasible means the vehicle fits (issue #10 item 6): the smoother's
//! re-check keeps `width_m/2 + safety_distance_m` from impassable cells'
//! edges, in metres, on any cell size; the planners' hazard inflation
//! (`inflate_by_vehicle`) makes a planned path keep it.

// Exact limits (0.5 m, 0.7 m) and ∞ are the values under test.
#![allow(clippy::float_cmp)]

use offroad_core::clearance::path_clearance;
use offroad_core::geom::cell_center;
use offroad_core::grid::{Cell, CellSize};
use offroad_core::params::Vehicle;
use offroad_core::planners::{inflated_mask, plan_for_vehicle, PlanOptions, PlannerKind};
use offroad_core::smooth::{smooth_keys, smooth_path, FilterParams, SmoothParams, Smoother, ViolationKind};
use offroad_core::OffroadError;
mod common;

use common::Map;

fn width(w: f64) -> Vehicle {
    Vehicle { width_m: w, ..Vehicle::default() }
}

/// A 3-row map whose top row is impassable, with cells `dx × dy`: the centres
/// of row 1 lie `dy/2` from the wall's edge.
fn walled(dx: f64, dy: f64) -> Map {
    let mut map = Map::open(3, 30);
    map.cell = CellSize::new(dx, dy).unwrap();
    for c in 0..30 {
        map.block(0, c);
    }
    map
}

#[test]
fn a_straight_run_beside_a_wall_is_measured_from_the_wall_edge() {
    let keys: [Cell; 2] = [(1, 2), (1, 27)];
    let sp = SmoothParams::default();
    for sm in [Smoother::Bezier, Smoother::G2] {
        // 0.8 m rows: the path is 0.4 m from the edge; a 1 m vehicle needs 0.5 m.
        let map = walled(1.0, 0.8);
        let r = smooth_keys(&map.view(), &keys, &width(1.0), sm, &sp).unwrap();
        assert!(!r.feasible);
        assert!(r.violations.iter().all(|v| v.kind == ViolationKind::Clearance));
        assert!(
            r.violations.iter().all(|v| (v.value - 0.4).abs() < 1e-9 && v.limit == 0.5),
            "{:?}",
            r.violations[0]
        );
        assert_eq!(r.violations.len(), r.x.len(), "every sample is too close");
        // 1.2 m rows: 0.6 m from the edge, feasible; a 0.2 m safety distance breaks it.
        let map = walled(1.0, 1.2);
        assert!(smooth_keys(&map.view(), &keys, &width(1.0), sm, &sp).unwrap().feasible);
        let margin = Vehicle { safety_distance_m: 0.2, ..width(1.0) };
        let r = smooth_keys(&map.view(), &keys, &margin, sm, &sp).unwrap();
        assert!(
            !r.feasible && r.violations.iter().all(|v| v.kind == ViolationKind::Clearance && v.limit == 0.7)
        );
        // Wide cells change nothing across the row: it is the edge, not "one cell".
        let map = walled(5.0, 1.2);
        let keys: [Cell; 2] = [(1, 1), (1, 28)];
        assert!(smooth_keys(&map.view(), &keys, &width(1.0), sm, &sp).unwrap().feasible);
        assert!(!smooth_keys(&map.view(), &keys, &width(1.3), sm, &sp).unwrap().feasible);
    }
}

#[test]
fn the_metric_is_the_distance_to_the_nearest_edge_of_the_whole_polyline() {
    let map = walled(1.0, 0.8);
    let view = map.view();
    // Row-1 centres: 0.4 m from the wall's edge at y = −0.8.
    let pts = [cell_center((1, 2), map.cell), cell_center((1, 20), map.cell)];
    assert!((path_clearance(&view, &pts) - 0.4).abs() < 1e-12);
    // A segment dipping between two vertices far from the wall: the middle counts.
    let mut map = Map::open(9, 9);
    map.block(4, 4);
    let (a, b) = (cell_center((3, 0), map.cell), cell_center((3, 8), map.cell));
    assert!((path_clearance(&map.view(), &[a, b]) - 0.5).abs() < 1e-12);
    assert_eq!(path_clearance(&Map::open(4, 4).view(), &[a]), f64::INFINITY);
}

/// A 20 × 40 map with a block of obstacles the straight line hugs.
fn blocked_corridor() -> Map {
    let mut map = Map::open(20, 40);
    for r in 0..12 {
        for c in 18..22 {
            map.block(r, c);
        }
    }
    map
}

#[test]
fn inflating_by_the_footprint_makes_the_smoothed_route_keep_the_clearance() {
    let map = blocked_corridor();
    let view = map.view();
    let v = Vehicle::default(); // 1 m from edges
    let opts = PlanOptions { planner: PlannerKind::Optimal, ..PlanOptions::default() };
    let (fp, sp) = (FilterParams::default(), SmoothParams::default());
    let (start, goal) = ((5, 2), (5, 37));
    let clearance_hits = |inflate: bool, sm: Smoother| {
        let o = PlanOptions { inflate_by_vehicle: inflate, ..opts.clone() };
        let res = plan_for_vehicle(&view, start, goal, &o, &v).unwrap();
        let pts: Vec<_> = res.cells.iter().map(|&c| cell_center(c, view.cell)).collect();
        let r = smooth_path(&view, &res.cells, &v, sm, &fp, &sp).unwrap();
        (
            path_clearance(&view, &pts),
            r.violations.iter().filter(|x| x.kind == ViolationKind::Clearance).count(),
        )
    };
    for sm in [Smoother::Bezier, Smoother::G2] {
        // The grid path hugs the block (it passes a corner at most 0.5 m
        // away, the vehicle needs 1 m): reported, not feasible.
        let (raw, hits) = clearance_hits(false, sm);
        assert!(raw <= 0.5 && hits > 0, "{sm:?}: {raw} {hits}");
        // Inflated: the grid path and its smoothed version keep 1 m.
        let (raw, hits) = clearance_hits(true, sm);
        assert!(raw >= 1.0 && hits == 0, "{sm:?}: {raw} {hits}");
    }
    // The mask: the block grown by one cell where centres are 0.5 m or 0.71 m away.
    let mask = inflated_mask(&view, 1.0);
    for (i, &m) in mask.iter().enumerate() {
        let (r, c) = view.shape.cell(i);
        assert_eq!(m, r <= 12 && (17..=22).contains(&c), "{r},{c}");
    }
}

#[test]
fn an_endpoint_inside_the_footprint_is_refused_naming_it() {
    let map = blocked_corridor();
    let view = map.view();
    let opts =
        PlanOptions { planner: PlannerKind::Optimal, inflate_by_vehicle: true, ..PlanOptions::default() };
    let e = plan_for_vehicle(&view, (5, 17), (5, 37), &opts, &Vehicle::default()).unwrap_err();
    assert_eq!(e, OffroadError::StartInFootprint { cell: (5, 17), clearance_m: 0.5, required_m: 1.0 });
    assert!(e.to_string().contains("footprint") && e.to_string().contains("safety_distance_m"), "{e}");
    let e = plan_for_vehicle(&view, (5, 2), (12, 22), &opts, &Vehicle::default()).unwrap_err();
    assert!(matches!(e, OffroadError::GoalInFootprint { cell: (12, 22), .. }), "{e}");
    // An impassable endpoint is still StartBlocked; a narrow vehicle fits where a wide one does not.
    let e = plan_for_vehicle(&view, (5, 19), (5, 37), &opts, &Vehicle::default()).unwrap_err();
    assert_eq!(e, OffroadError::StartBlocked((5, 19)));
    assert!(plan_for_vehicle(&view, (5, 17), (5, 37), &opts, &width(1.0)).is_ok());
    // Off, the footprint changes nothing.
    let off = PlanOptions { inflate_by_vehicle: false, ..opts };
    assert!(plan_for_vehicle(&view, (5, 17), (5, 37), &off, &Vehicle::default()).is_ok());
}

//! The planners of the paper and the exact yardstick, selected by name
//! (DESIGN "The planners"): `astar-2d`, `astar-3d`, `ta-astar`, `ta-bvns`,
//! `optimal`, `bounded`; and [`plan_on_costmap`] for a user's own cost raster. This
//! module is the facade: [`plan`], [`plan_on_costmap`] and the re-exported
//! plain data. Underneath, one module per job, none importing this one:
//!
//! - `types`: [`PlannerKind`], [`PlanOptions`], [`OptimalNeighbourhood`],
//!   [`PlanResult`] and the search outcome every planner returns;
//! - `checks`: endpoint and layer checks run before any search;
//! - `footprint`: the hazard inflation of `inflate_by_vehicle` ([`inflated_mask`]);
//! - [`moves`]: the move sets, crossed cells and D10 extras;
//! - `baselines`: `astar-2d`, `astar-3d` on the generic search;
//! - `ta`: `ta-astar` / `ta-bvns` (D7–D10);
//! - `optimal` and `costmap`: the two exact searches, on the padded engine of
//!   `exact/` (one thread, or both ends on two threads);
//! - `surface`: accumulated-cost surfaces (floods from sources) on either graph;
//! - `router`, `router_graph`, `router_io`, `landmarks`: exact repeated queries (ALT).
//!
//! The D4 cost itself lives in [`crate::cost`].

mod baselines;
mod checks;
mod costmap;
mod exact;
mod footprint;
mod landmarks;
pub mod moves;
mod optimal;
mod router;
mod router_graph;
mod router_io;
mod surface;
mod ta;
mod types;

use std::time::Instant;

pub use footprint::inflated_mask;
pub use landmarks::Landmarks;
pub use optimal::MoveMetric;
pub use router::Router;
pub use surface::{
    cost_surface, cost_surface_on_costmap, CostSurface, SurfaceQuery, NO_DIRECTION, NO_SOURCE,
};
pub use types::{validate_options, OptimalNeighbourhood, PlanOptions, PlanResult, PlannerKind};

use crate::cost::path_costs_heading;
use crate::error::{bad_param, Result};
use crate::grid::{Cell, CellSize, GridShape};
use crate::heading::{Gradient, Heading};
use crate::params::Vehicle;
use crate::terrain::TerrainView;
use types::Searched;

/// Plans a path from `start` to `goal` (row, col) on the terrain with the
/// planner of `opts.planner` (DESIGN "The planners"). `start == goal` gives a
/// one-cell path of zero cost. Whatever the planner's own step cost, the
/// result's `terrain_cost` is `Σ` D4 over the path's moves, `risk` is
/// `Σ P(b)·d` and `cost_j = terrain_cost + risk_weight·risk`.
///
/// ```
/// use offroad_core::planners::{plan, PlanOptions, PlannerKind};
/// use offroad_core::{CellSize, GridShape, TerrainView};
/// // A flat, open 3×3 map of unit surface cost.
/// let (zero, one, open) = (vec![0.0; 9], vec![1.0; 9], vec![false; 9]);
/// let view = TerrainView {
///     shape: GridShape::new(3, 3),
///     cell: CellSize::square(1.0).unwrap(),
///     elevation: &zero,
///     theta: &zero,
///     impassable: &open,
///     surface_cost: &one,
///     slope_penalty: &zero,
///     potential: &zero,
/// };
/// let opts = PlanOptions { planner: PlannerKind::Astar2d, ..PlanOptions::default() };
/// let res = plan(&view, (0, 0), (2, 2), &opts).unwrap();
/// assert_eq!(res.cells, vec![(0, 0), (1, 1), (2, 2)]);
/// assert!((res.terrain_cost - 2.0 * 2f64.sqrt()).abs() < 1e-12);
/// ```
///
/// # Errors
/// `StartOutsideMap` / `GoalOutsideMap`, `StartBlocked` / `GoalBlocked`,
/// `NoPath`, `Timeout` (a limit hit first), `InvalidParameter` (bad options),
/// `InvalidInput` (a layer of the wrong length, or a passable cell with a
/// non-finite or negative layer value); with `inflate_by_vehicle` (the
/// default [`Vehicle`]) as [`plan_for_vehicle`].
pub fn plan(view: &TerrainView<'_>, start: Cell, goal: Cell, opts: &PlanOptions) -> Result<PlanResult> {
    plan_for_vehicle(view, start, goal, opts, &Vehicle::default())
}

/// [`plan`] for `vehicle`: with `opts.inflate_by_vehicle`, every planner
/// searches the map with each cell whose centre lies closer than
/// `vehicle.required_clearance_m()` to an impassable cell's edge treated as
/// impassable ([`inflated_mask`]); without it, exactly [`plan`].
///
/// ```
/// use offroad_core::planners::{plan_for_vehicle, PlanOptions, PlannerKind};
/// use offroad_core::{CellSize, GridShape, TerrainView, Vehicle, OffroadError};
/// // A 5×9 open map with a wall across row 2 except a gap at column 4.
/// let (zero, one) = (vec![0.0; 45], vec![1.0; 45]);
/// let blocked: Vec<bool> = (0..45).map(|i| i / 9 == 2 && i % 9 != 4).collect();
/// let view = TerrainView {
///     shape: GridShape::new(5, 9),
///     cell: CellSize::square(1.0).unwrap(),
///     elevation: &zero, theta: &zero, impassable: &blocked,
///     surface_cost: &one, slope_penalty: &zero, potential: &zero,
/// };
/// let opts = PlanOptions { planner: PlannerKind::Optimal, ..PlanOptions::default() };
/// let narrow = Vehicle { width_m: 1.0, ..Vehicle::default() };
/// assert!(plan_for_vehicle(&view, (0, 4), (4, 4), &opts, &narrow).is_ok());
/// // Inflated by a 1 m half width the one-cell gap closes.
/// let inflate = PlanOptions { inflate_by_vehicle: true, ..opts };
/// assert!(plan_for_vehicle(&view, (0, 4), (4, 4), &inflate, &narrow).is_ok());
/// let e = plan_for_vehicle(&view, (0, 4), (4, 4), &inflate, &Vehicle::default()).unwrap_err();
/// assert!(matches!(e, OffroadError::NoPath(..)));
/// ```
///
/// # Errors
/// As [`plan`]; `InvalidParameter` for a bad vehicle; with
/// `inflate_by_vehicle`, `StartInFootprint` / `GoalInFootprint` for a
/// passable start or goal inside the footprint of an impassable cell.
pub fn plan_for_vehicle(
    view: &TerrainView<'_>,
    start: Cell,
    goal: Cell,
    opts: &PlanOptions,
    vehicle: &Vehicle,
) -> Result<PlanResult> {
    plan_with_gradient(view, None, start, goal, opts, vehicle)
}

/// [`plan_for_vehicle`] with the DEM gradient the vehicle's heading limits
/// read ([`crate::heading`]: `max_pitch_up_percent`, `max_pitch_down_percent`,
/// `max_roll_percent`, `roll_penalty`). With a limit on, every planner refuses
/// a move when a cell it crosses (start and end included) breaks a limit for
/// the move's heading (a direction-dependent obstacle; `optimal` stays exact
/// on the directed graph); the roll penalty is added to the per-metre rate of
/// `ta-astar`, `ta-bvns` and `optimal` (the baselines keep their own costs)
/// and to the reported `terrain_cost` and `cost_j` of every result.
///
/// # Errors
/// As [`plan_for_vehicle`]; `InvalidParameter` when a heading limit is on
/// and `gradient` is `None`; `InvalidInput` for a gradient of the wrong length.
pub fn plan_with_gradient(
    view: &TerrainView<'_>,
    gradient: Option<Gradient<'_>>,
    start: Cell,
    goal: Cell,
    opts: &PlanOptions,
    vehicle: &Vehicle,
) -> Result<PlanResult> {
    vehicle.validate()?;
    let limits = vehicle.heading_limits();
    let heading = match (gradient, limits.is_on()) {
        (_, false) => None,
        (Some(gradient), true) => Some(Heading { gradient, limits }),
        (None, true) => {
            return Err(bad_param("the vehicle's heading limits need the DEM gradient (plan_with_gradient)"))
        }
    };
    if let Some(h) = &heading {
        h.validate(view.shape)?;
    }
    if !opts.inflate_by_vehicle {
        return search(view, heading.as_ref(), start, goal, opts);
    }
    validate_options(opts)?;
    view.validate()?;
    checks::check_endpoints(view.shape, start, goal, |i| view.impassable[i])?;
    let mask = footprint::inflate_for(view, vehicle, start, goal)?;
    search(&TerrainView { impassable: &mask, ..*view }, heading.as_ref(), start, goal, opts)
}

/// The search of [`plan`] on the view as given.
fn search(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    start: Cell,
    goal: Cell,
    opts: &PlanOptions,
) -> Result<PlanResult> {
    validate_options(opts)?;
    view.validate()?;
    let shape = view.shape;
    checks::check_endpoints(shape, start, goal, |i| view.impassable[i])?;
    let (min_surface, min_potential) = checks::check_layers(view)?;
    let clock = Instant::now();
    let mins = (min_surface, min_potential);
    // The proven lower bound of an exact or bounded search (below: the
    // paper planners' admissible h(start)).
    let mut lower_bound = None;
    let searched = if start == goal {
        Searched::trivial(shape, start, opts.record_closed)
    } else {
        match opts.planner {
            PlannerKind::Astar2d => baselines::astar_2d(view, heading, start, goal, opts)?,
            PlannerKind::Astar3d => baselines::astar_3d(view, heading, start, goal, opts)?,
            PlannerKind::Optimal | PlannerKind::Bounded => {
                let (searched, bound) = optimal::optimal(view, heading, (start, goal), opts, mins)?;
                lower_bound = Some(bound);
                searched
            }
            PlannerKind::TaAstar => ta::run(view, heading, (start, goal), opts, ta::Mechanisms::NONE)?,
            PlannerKind::TaBvns => ta::run(
                view,
                heading,
                (start, goal),
                opts,
                ta::Mechanisms {
                    bidirectional: opts.bidirectional,
                    variable_neighbourhood: opts.variable_neighbourhood,
                    exponential_weighting: opts.exponential_weighting,
                },
            )?,
        }
    };
    let mut res = searched.into_result(shape, start, goal, clock)?;
    let costs = path_costs_heading(view, heading, &res.cells, opts.risk_weight);
    res.terrain_cost = costs.terrain;
    res.risk = costs.risk;
    res.cost_j = costs.j;
    let bound = match (start == goal, opts.planner, lower_bound) {
        (true, ..) => 0.0,
        (false, PlannerKind::Optimal, _) => res.cost_j,
        (false, _, Some(b)) => b,
        (false, _, None) => optimal::start_bound(view, (start, goal), opts, mins),
    };
    set_gap(&mut res, bound);
    Ok(res)
}

/// Records a proven lower bound on the optimum and the gap it proves,
/// `J / bound − 1` (none for a zero bound, as for a zero-cost optimum). The
/// bound is capped at the re-summed `J` (a rounding below the search's own
/// sum), so the gap is never negative.
pub(super) fn set_gap(res: &mut PlanResult, bound: f64) {
    let bound = bound.min(res.cost_j);
    res.lower_bound = Some(bound);
    res.gap_bound = (bound > 0.0).then(|| res.cost_j / bound - 1.0);
}

/// Exact least-cost path on a user's cost raster with cells of `cell`
/// metres (scikit-image `MCP_Geometric`'s model and `sampling`): the move
/// `a → b` of `d` metres (`dx` along a row, `dy` along a column,
/// `hypot(dx, dy)` diagonally) costs `d·(c_a + c_b)/2`; a NaN or infinite
/// cost blocks the cell. A* with the consistent heuristic `min finite cost ×
/// octile distance in metres`. With `corner_cutting` false a diagonal needs
/// both orthogonal cells unblocked. `cost_j` and `terrain_cost` are the
/// path's total cost; `risk` is 0.
///
/// ```
/// use offroad_core::planners::{plan_on_costmap, PlanOptions};
/// use offroad_core::{CellSize, GridShape};
/// let cost = [1.0, 1.0, 1.0, f64::NAN, 1.0, 1.0];
/// let cell = CellSize::new(2.0, 1.0).unwrap();
/// let opts = PlanOptions::default();
/// let res = plan_on_costmap(&cost, GridShape::new(2, 3), (0, 0), (1, 2), cell, false, &opts).unwrap();
/// assert_eq!(res.cells, vec![(0, 0), (0, 1), (1, 2)]);
/// // 2 m east, then the diagonal of a 2 m × 1 m cell.
/// assert!((res.cost_j - (2.0 + 5f64.sqrt())).abs() < 1e-12);
/// ```
///
/// # Errors
/// As [`plan`]; `InvalidInput` for a negative cost or a wrong length;
/// `InvalidParameter` for `inflate_by_vehicle` (a cost raster has no vehicle
/// and no impassable layer to inflate: block the cells in `cost` instead).
pub fn plan_on_costmap(
    cost: &[f64],
    shape: GridShape,
    start: Cell,
    goal: Cell,
    cell: CellSize,
    corner_cutting: bool,
    opts: &PlanOptions,
) -> Result<PlanResult> {
    if opts.inflate_by_vehicle {
        return Err(bad_param(
            "inflate_by_vehicle is for plan on a terrain; plan_on_costmap has no vehicle: block the cells in cost",
        ));
    }
    let mut res = costmap::run(cost, shape, (start, goal), cell, corner_cutting, opts)?;
    // Exact: the optimum is its own lower bound.
    let j = res.cost_j;
    set_gap(&mut res, j);
    Ok(res)
}

//! Accumulated-cost surfaces: the least cost from the nearest of several
//! sources to every cell (or, `backward`, from every cell to the nearest
//! source), the step toward that source from each cell (a backlink raster)
//! and which source it is (allocation): GRASS `r.cost`'s and
//! Whitebox Tools' `CostDistance` outputs, on the exact engine.
//!
//! - [`cost_surface`]: on a terrain, with exactly `optimal`'s graph (its
//!   move set, per-metre factors, crossed-cell rule, heading masks and roll
//!   penalty, `inflate_by_vehicle` mask), so `cost[goal]` is `optimal`'s J;
//! - [`cost_surface_on_costmap`]: on a user's cost raster with the model of
//!   [`super::plan_on_costmap`] (`d·(c_a + c_b)/2`; with `corner_cutting`
//!   Whitebox Tools' and scikit-image `MCP_Geometric`'s).
//!
//! Both are one flood of `exact::flood` from every source at cost 0, stopped
//! early when every target is settled or the next cell costs more than
//! `max_cost`. Cells the flood did not settle have cost `inf`, no direction
//! and no source.

use std::time::Instant;

use super::costmap::{self, HalfSum};
use super::exact::flood::{Flooded, Stop};
use super::exact::{Graph, MoveTable, Padded};
use super::moves::EIGHT;
use super::router_graph::graph_of_view;
use super::types::{validate_options, PlanOptions};
use crate::error::{bad_param, invalid, Result};
use crate::grid::{Cell, CellSize, GridShape};
use crate::heading::Gradient;
use crate::params::Vehicle;
use crate::search::Limits;
use crate::terrain::TerrainView;

/// The direction code of a cell with no step toward a source: a source
/// itself, or a cell the flood did not settle.
pub const NO_DIRECTION: u8 = u8::MAX;

/// The allocation of a cell the flood did not settle.
pub const NO_SOURCE: i32 = -1;

/// What a surface is asked for.
#[derive(Debug, Clone, Default)]
pub struct SurfaceQuery {
    /// The sources, at least one, each inside the map and passable.
    pub sources: Vec<Cell>,
    /// The initial cost of each source (empty: 0 for all): a flood that
    /// continues from known costs (the tiles of an out-of-core search).
    pub source_costs: Vec<f64>,
    /// Stop once every one of these is settled (empty: flood everything).
    pub targets: Vec<Cell>,
    /// Settle no cell costing more (`None`: no budget).
    pub max_cost: Option<f64>,
    /// The cost of driving from each cell *to* the nearest source (the
    /// moves reversed) instead of from it.
    pub backward: bool,
    /// Compute [`CostSurface::source_index`].
    pub allocation: bool,
    /// Expansion and time limits.
    pub limits: Limits,
    /// Known costs of other cells (not roots): each keeps its label unless
    /// the flood finds it cheaper, and only cheaper cells are settled (then
    /// `inf` in [`CostSurface::cost`] means "not improved").
    pub bounds: Vec<(Cell, f64)>,
}

/// An accumulated-cost surface, per row-major cell.
#[derive(Debug, Clone, PartialEq)]
pub struct CostSurface {
    /// The raster's shape.
    pub shape: GridShape,
    /// Least cost from the nearest source (to it, `backward`); `inf` where
    /// not settled.
    pub cost: Vec<f64>,
    /// Index into [`CostSurface::steps`] of the step from the cell to the
    /// next cell of its least-cost path toward its source;
    /// [`NO_DIRECTION`] at the sources and the unsettled cells.
    pub direction: Vec<u8>,
    /// The `(dr, dc)` of each direction code: the move set of the search.
    pub steps: Vec<(isize, isize)>,
    /// Which source (index into the query's) each cell is cheapest from;
    /// [`NO_SOURCE`] where not settled. `None` unless asked for.
    pub source_index: Option<Vec<i32>>,
    /// Cells settled by the flood.
    pub settled: u64,
    /// Wall time of the flood and its outputs, milliseconds.
    pub time_ms: f64,
}

impl CostSurface {
    /// The cells of the least-cost path from `cell` along the directions to
    /// its source (`cell` first, the source last); `None` when `cell` is
    /// outside or not settled.
    #[must_use]
    pub fn trace(&self, cell: Cell) -> Option<Vec<Cell>> {
        if cell.0 >= self.shape.rows
            || cell.1 >= self.shape.cols
            || !self.cost[self.shape.idx(cell)].is_finite()
        {
            return None;
        }
        let mut out = vec![cell];
        let mut cur = cell;
        loop {
            let code = self.direction[self.shape.idx(cur)];
            if code == NO_DIRECTION {
                return Some(out);
            }
            let (dr, dc) = self.steps[usize::from(code)];
            cur = (cur.0.wrapping_add_signed(dr), cur.1.wrapping_add_signed(dc));
            out.push(cur);
        }
    }
}

/// The accumulated-cost surface of `query` on a terrain, on `optimal`'s
/// graph for `opts` and `vehicle` (see the module notes): `cost[c]` equals
/// `optimal`'s J from the nearest source to `c` (from `c`, `backward`).
///
/// # Errors
/// `InvalidParameter` for bad options, vehicle, budget, or heading limits
/// without a gradient; `InvalidInput` for no source, a source or target
/// outside the map or impassable (or, with `inflate_by_vehicle`, inside
/// the footprint of an impassable cell), or bad layers; `Timeout` when a
/// limit is hit first.
pub fn cost_surface(
    view: &TerrainView<'_>,
    gradient: Option<Gradient<'_>>,
    query: &SurfaceQuery,
    opts: &PlanOptions,
    vehicle: &Vehicle,
) -> Result<CostSurface> {
    validate_options(opts)?;
    vehicle.validate()?;
    view.validate()?;
    let limits = vehicle.heading_limits();
    if limits.is_on() && gradient.is_none() {
        return Err(bad_param("the vehicle's heading limits need the DEM gradient"));
    }
    let clock = Instant::now();
    check_cells(view.shape, query, |i| view.impassable[i], "impassable")?;
    let gradient = if limits.is_on() { gradient } else { None };
    let (mask, engine, _) = graph_of_view(view, gradient, opts, vehicle)?;
    if opts.inflate_by_vehicle {
        let required = vehicle.required_clearance_m();
        let inside = format!(
            "inside the vehicle's footprint of an impassable cell (width_m/2 + safety_distance_m = {required} m, \
             inflate_by_vehicle)"
        );
        check_cells(view.shape, query, |i| mask[i], &inside)?;
    }
    drop(mask);
    let grid = engine.grid();
    let steps = engine.steps();
    let (roots, stop) = roots_and_stop(grid, query)?;
    let flooded = engine.into_flood(&roots, query.backward, &stop)?;
    Ok(finish(view.shape, flooded, steps, query, clock))
}

/// The accumulated-cost surface of `query` on a cost raster (per-metre
/// cost of each cell; NaN or `inf` blocks it) with cells of `cell` metres,
/// the model of [`super::plan_on_costmap`] over the 8 moves (a diagonal
/// needs both orthogonal cells open unless `corner_cutting`).
///
/// # Errors
/// `InvalidInput` for an empty raster, a wrong length, a negative cost, no
/// source, or a source or target outside or blocked; `InvalidParameter` for
/// a bad budget; `Timeout` when a limit is hit first.
pub fn cost_surface_on_costmap(
    cost: &[f64],
    shape: GridShape,
    cell: CellSize,
    corner_cutting: bool,
    query: &SurfaceQuery,
) -> Result<CostSurface> {
    if shape.is_empty() {
        return Err(invalid("cost raster is empty"));
    }
    shape.check_len("cost", cost)?;
    costmap::min_cost(cost)?;
    let clock = Instant::now();
    check_cells(shape, query, |i| !cost[i].is_finite(), "blocked (NaN or infinite cost)")?;
    let grid = Padded::new(shape, 1)?;
    let moves = MoveTable::<8>::new(&EIGHT, grid.width, cell, corner_cutting);
    let graph = Graph::new(grid, moves, HalfSum, costmap::half_cost_nodes(grid, cost));
    let steps = graph.steps();
    let (roots, stop) = roots_and_stop(grid, query)?;
    let flooded = graph.into_flood(&roots, query.backward, &stop)?;
    Ok(finish(shape, flooded, steps, query, clock))
}

/// Refuses a query without sources, or with a source or target outside the
/// map or `blocked` (`why` says how).
fn check_cells(
    shape: GridShape,
    query: &SurfaceQuery,
    blocked: impl Fn(usize) -> bool,
    why: &str,
) -> Result<()> {
    if query.sources.is_empty() {
        return Err(invalid("a cost surface needs at least one source"));
    }
    let named = query.sources.iter().map(|&c| ("source", c)).enumerate();
    let targets = query.targets.iter().map(|&c| ("target", c)).enumerate();
    for (k, (what, c)) in named.chain(targets) {
        if c.0 >= shape.rows || c.1 >= shape.cols {
            return Err(invalid(format!(
                "{what} {k} {c:?} is outside the map of {} rows x {} columns",
                shape.rows, shape.cols
            )));
        }
        if blocked(shape.idx(c)) {
            return Err(invalid(format!("{what} {k} {c:?} is {why}")));
        }
    }
    Ok(())
}

/// The padded roots with their initial costs (in the query's order) and the stopping rule.
fn roots_and_stop(grid: Padded, query: &SurfaceQuery) -> Result<(Vec<(usize, f64)>, Stop)> {
    if let Some(m) = query.max_cost {
        if m.is_nan() || m < 0.0 {
            return Err(bad_param(format!("max_cost must be a number >= 0, got {m}")));
        }
    }
    let costs = &query.source_costs;
    if !costs.is_empty() && costs.len() != query.sources.len() {
        return Err(invalid(format!(
            "{} source costs for {} sources: give one per source or none",
            costs.len(),
            query.sources.len()
        )));
    }
    if let Some((k, g)) = costs.iter().enumerate().find(|(_, g)| !(g.is_finite() && **g >= 0.0)) {
        return Err(invalid(format!("source cost {k} must be a finite number >= 0, got {g}")));
    }
    let roots = query
        .sources
        .iter()
        .enumerate()
        .map(|(k, &c)| (grid.idx(c), costs.get(k).copied().unwrap_or(0.0)))
        .collect();
    let mut targets: Vec<usize> = query.targets.iter().map(|&c| grid.idx(c)).collect();
    targets.sort_unstable();
    targets.dedup();
    if let Some((c, g)) = query.bounds.iter().find(|(_, g)| !(g.is_finite() && *g >= 0.0)) {
        return Err(invalid(format!("the known cost of {c:?} must be a finite number >= 0, got {g}")));
    }
    let bounds = query.bounds.iter().map(|&(c, g)| (grid.idx(c), g)).collect();
    Ok((roots, Stop { targets, max_cost: query.max_cost, limits: query.limits, bounds }))
}

/// The surface of a flood: parent moves turned into direction codes (the
/// step toward the root: the reversed parent move forward, the parent move
/// itself backward, whose table is the forward one negated) and, when
/// asked, the allocation.
fn finish(
    shape: GridShape,
    flooded: Flooded,
    steps: Vec<(isize, isize)>,
    query: &SurfaceQuery,
    clock: Instant,
) -> CostSurface {
    let Flooded { cost, parent: mut direction, counters } = flooded;
    if !query.backward {
        let opposite: Vec<u8> = steps
            .iter()
            .map(|&(dr, dc)| steps.iter().position(|&s| s == (-dr, -dc)).expect("a symmetric move set") as u8)
            .collect();
        for d in &mut direction {
            if *d != NO_DIRECTION {
                *d = opposite[usize::from(*d)];
            }
        }
    }
    let mut surface = CostSurface {
        shape,
        cost,
        direction,
        steps,
        source_index: None,
        settled: counters.closed,
        time_ms: 0.0,
    };
    if query.allocation {
        surface.source_index = Some(allocation(&surface, &query.sources, &query.source_costs));
    }
    surface.time_ms = clock.elapsed().as_secs_f64() * 1e3;
    surface
}

/// Which source each settled cell's path leads to: the roots' own indices
/// (a source the flood kept as a root; of sources on one cell the cheapest,
/// then the first), then each cell's along its direction chain, every chain
/// walked once.
fn allocation(surface: &CostSurface, sources: &[Cell], costs: &[f64]) -> Vec<i32> {
    let shape = surface.shape;
    let mut owner = vec![NO_SOURCE; shape.len()];
    let cost_of = |k: usize| costs.get(k).copied().unwrap_or(0.0);
    for (k, &c) in sources.iter().enumerate() {
        let o = shape.idx(c);
        let cheaper = owner[o] == NO_SOURCE || cost_of(k) < cost_of(owner[o] as usize);
        if surface.direction[o] == NO_DIRECTION && surface.cost[o].is_finite() && cheaper {
            owner[o] = i32::try_from(k).unwrap_or(i32::MAX);
        }
    }
    let mut chain = Vec::new();
    for o in 0..shape.len() {
        if owner[o] != NO_SOURCE || !surface.cost[o].is_finite() {
            continue;
        }
        let mut cur = o;
        while owner[cur] == NO_SOURCE {
            chain.push(cur);
            let code = surface.direction[cur];
            if code == NO_DIRECTION {
                // A root always has an owner; kept total for safety.
                break;
            }
            let (dr, dc) = surface.steps[usize::from(code)];
            let (r, c) = shape.cell(cur);
            cur = shape.idx((r.wrapping_add_signed(dr), c.wrapping_add_signed(dc)));
        }
        let k = owner[cur];
        for &i in &chain {
            owner[i] = k;
        }
        chain.clear();
    }
    owner
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;

    const UNIT: f64 = 1.0;

    fn query(sources: &[Cell]) -> SurfaceQuery {
        SurfaceQuery { sources: sources.to_vec(), allocation: true, ..SurfaceQuery::default() }
    }

    /// A 3×3 raster of ones with corner cutting, one source in a corner: the
    /// costs are octile distances, the directions point back, the trace ends
    /// at the source.
    #[test]
    fn unit_costmap_by_hand() {
        let cell = CellSize::square(UNIT).unwrap();
        let s =
            cost_surface_on_costmap(&[1.0; 9], GridShape::new(3, 3), cell, true, &query(&[(0, 0)])).unwrap();
        let r2 = 2f64.sqrt();
        let want = [0.0, 1.0, 2.0, 1.0, r2, 1.0 + r2, 2.0, 1.0 + r2, 2.0 * r2];
        for (a, b) in s.cost.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{:?}", s.cost);
        }
        // (2, 2) steps north-west, (0, 2) west; the source has none.
        let code = |c: Cell| s.direction[s.shape.idx(c)];
        assert_eq!(s.steps[usize::from(code((2, 2)))], (-1, -1));
        assert_eq!(s.steps[usize::from(code((0, 2)))], (0, -1));
        assert_eq!(code((0, 0)), NO_DIRECTION);
        assert_eq!(s.trace((2, 2)).unwrap(), vec![(2, 2), (1, 1), (0, 0)]);
        assert!(s.source_index.unwrap().iter().all(|&k| k == 0));
    }

    /// Two sources split a row; backward reverses a one-way cost (here the
    /// model is symmetric, so backward equals forward).
    #[test]
    fn allocation_and_backward() {
        let cell = CellSize::square(UNIT).unwrap();
        let cost = [1.0, 1.0, 1.0, 1.0, 3.0, 1.0, 1.0];
        let shape = GridShape::new(1, 7);
        let q = query(&[(0, 0), (0, 6)]);
        let s = cost_surface_on_costmap(&cost, shape, cell, false, &q).unwrap();
        assert_eq!(s.cost, vec![0.0, 1.0, 2.0, 3.0, 3.0, 1.0, 0.0]);
        assert_eq!(s.source_index.clone().unwrap(), vec![0, 0, 0, 0, 1, 1, 1]);
        let back = cost_surface_on_costmap(&cost, shape, cell, false, &SurfaceQuery { backward: true, ..q })
            .unwrap();
        assert_eq!(back.cost, s.cost);
    }

    /// Initial source costs: the flood continues from them (a source
    /// costing more than a path from another is overtaken); bad costs are refused.
    #[test]
    fn source_costs() {
        let cell = CellSize::square(UNIT).unwrap();
        let shape = GridShape::new(1, 5);
        let q = SurfaceQuery { source_costs: vec![10.0, 1.0], ..query(&[(0, 0), (0, 4)]) };
        let s = cost_surface_on_costmap(&[1.0; 5], shape, cell, false, &q).unwrap();
        assert_eq!(s.cost, vec![5.0, 4.0, 3.0, 2.0, 1.0]);
        assert_eq!(s.source_index.unwrap(), vec![1; 5]);
        assert_eq!(s.direction[0], 2, "(0, 0) is reached from the east, not a root any more");
        for costs in [vec![1.0], vec![-1.0, 0.0], vec![f64::NAN, 0.0]] {
            let q = SurfaceQuery { source_costs: costs, ..query(&[(0, 0), (0, 4)]) };
            assert!(cost_surface_on_costmap(&[1.0; 5], shape, cell, false, &q).is_err());
        }
    }

    /// A budget and targets stop the flood; bad queries are refused.
    #[test]
    fn stops_and_errors() {
        let cell = CellSize::square(UNIT).unwrap();
        let shape = GridShape::new(1, 5);
        let q = SurfaceQuery { max_cost: Some(2.0), ..query(&[(0, 0)]) };
        let s = cost_surface_on_costmap(&[1.0; 5], shape, cell, false, &q).unwrap();
        assert_eq!(s.cost[..3], [0.0, 1.0, 2.0]);
        assert!(s.cost[3].is_infinite() && s.direction[3] == NO_DIRECTION);
        assert_eq!(s.source_index.unwrap()[4], NO_SOURCE);
        let q = SurfaceQuery { targets: vec![(0, 1)], ..query(&[(0, 0)]) };
        assert_eq!(cost_surface_on_costmap(&[1.0; 5], shape, cell, false, &q).unwrap().settled, 2);
        let bad = |q: SurfaceQuery, cost: &[f64]| {
            cost_surface_on_costmap(cost, shape, cell, false, &q).unwrap_err().to_string()
        };
        assert!(bad(query(&[]), &[1.0; 5]).contains("at least one source"));
        assert!(bad(query(&[(0, 5)]), &[1.0; 5]).contains("source 0 (0, 5) is outside"));
        let blocked = [1.0, f64::NAN, 1.0, 1.0, 1.0];
        assert!(bad(query(&[(0, 1)]), &blocked).contains("source 0 (0, 1) is blocked"));
        let q = SurfaceQuery { targets: vec![(0, 0), (1, 0)], ..query(&[(0, 2)]) };
        assert!(bad(q, &[1.0; 5]).contains("target 1 (1, 0) is outside"));
        let q = SurfaceQuery { max_cost: Some(-1.0), ..query(&[(0, 0)]) };
        assert!(bad(q, &[1.0; 5]).contains("max_cost"));
    }
}

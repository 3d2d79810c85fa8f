//! The kept graph of a [`super::router::Router`]: owned copies of the
//! layers, the searched mask, and `optimal`'s padded nodes and step model
//! behind one object-safe [`Engine`] (whatever the move count and model).

use super::exact::flood::{Flooded, Stop};
use super::exact::{Graph, MoveTable, Padded, StepModel, StepTable, TwoBounds};
use super::landmarks::up;
use super::optimal::{climbs, Climbing, Level, Steer, Steered};
use super::types::{OptimalNeighbourhood, PlanOptions, Searched};
use super::{checks, footprint};
use crate::cost::cost_per_m;
use crate::error::{OffroadError, Result};
use crate::grid::{Cell, CellSize, GridShape};
use crate::heading::{Gradient, Heading};
use crate::pages::Pages;
use crate::params::Vehicle;
use crate::search::Limits;
use crate::terrain::TerrainView;

/// The searches a router runs on its kept graph, whatever its move count
/// and step model.
pub(super) trait Engine: Send + Sync + std::panic::RefUnwindSafe {
    /// The floods on the engine's own nodes (exact steps): when the step
    /// table could not be made.
    fn as_flood(&self) -> &dyn Flood;
    /// The landmark floods on a table of the graph's step costs
    /// (`exact::StepTable`), `None` when its memory cannot be reserved.
    fn step_table(&self) -> Option<Box<dyn Flood>>;
    fn astar(
        &self,
        ends: (Cell, Cell),
        h: &dyn Fn(usize) -> f64,
        stop: (Limits, Option<f64>),
        record: bool,
    ) -> Result<(Searched, Option<f64>)>;
    /// The two-thread search of `exact::Graph::astar_two_threads`.
    fn astar_two_threads(
        &self,
        ends: (Cell, Cell),
        bounds: TwoBounds<'_>,
        eps: Option<f64>,
        record: bool,
    ) -> Result<(Searched, Option<f64>)>;
    fn block(&mut self, o: usize);
    fn grid(&self) -> Padded;
    /// A flood on the graph's own nodes, consuming it (`planners::surface`).
    fn into_flood(self: Box<Self>, roots: &[(usize, f64)], backward: bool, stop: &Stop) -> Result<Flooded>;
    /// The forward move steps, in the order of the parent indices.
    fn steps(&self) -> Vec<(isize, isize)>;
}

/// Floods from one root over a graph's moves (forward) or to it (backward).
pub(super) trait Flood: Send + Sync + std::panic::RefUnwindSafe {
    /// The distances per original row-major cell, rounded up to `f32`
    /// (`landmarks::up`: the form the landmarks store; `inf` where
    /// unreachable).
    fn flood_up(&self, root: Cell, backward: bool) -> Result<Pages<f32>>;
    /// The cells reachable from `root` (forward), per original row-major cell.
    fn reach(&self, root: Cell) -> Result<Vec<bool>> {
        Ok(self.flood_up(root, false)?.iter().map(|d| d.is_finite()).collect())
    }
    /// Makes what speeds up the backward floods (the step table's table of
    /// the steps into each cell), reading only shared data so that it may
    /// run beside [`Flood::reach`]; nothing when there is nothing to make or
    /// no memory for it.
    fn prepare_backward(&self) {}
    /// Takes back distances of [`Flood::flood_up`] once they are stored, for
    /// a later flood to write into (fresh memory costs the kernel's zeroing
    /// of every page); dropped when there is nothing to reuse them for.
    fn recycle(&self, _spent: Pages<f32>) {}
}

impl<const N: usize, M> Flood for Graph<N, M>
where
    M: StepModel + Send + Sync + std::panic::RefUnwindSafe,
    M::X: Send + Sync + std::panic::RefUnwindSafe,
{
    fn flood_up(&self, root: Cell, backward: bool) -> Result<Pages<f32>> {
        let d = Graph::flood(self, root, backward)?;
        let mut out = Pages::zeroed(d.len())
            .ok_or_else(|| OffroadError::TooLarge("no memory for a landmark's distances".into()))?;
        for (o, &x) in out.iter_mut().zip(&d) {
            *o = up(x);
        }
        Ok(out)
    }
}

impl<const N: usize> Flood for StepTable<N> {
    fn reach(&self, root: Cell) -> Result<Vec<bool>> {
        StepTable::reach(self, root)
    }
    fn flood_up(&self, root: Cell, backward: bool) -> Result<Pages<f32>> {
        StepTable::flood_up(self, root, backward)
    }
    fn recycle(&self, spent: Pages<f32>) {
        StepTable::recycle(self, spent);
    }
    fn prepare_backward(&self) {
        StepTable::prepare_backward(self);
    }
}

impl<const N: usize, M> Engine for Graph<N, M>
where
    M: StepModel + Send + Sync + std::panic::RefUnwindSafe,
    M::X: Send + Sync + std::panic::RefUnwindSafe,
{
    fn as_flood(&self) -> &dyn Flood {
        self
    }
    fn step_table(&self) -> Option<Box<dyn Flood>> {
        Graph::step_table(self).map(|t| Box::new(t) as Box<dyn Flood>)
    }
    fn astar(
        &self,
        ends: (Cell, Cell),
        h: &dyn Fn(usize) -> f64,
        stop: (Limits, Option<f64>),
        record: bool,
    ) -> Result<(Searched, Option<f64>)> {
        Graph::astar(self, ends, h, stop, record)
    }
    fn astar_two_threads(
        &self,
        ends: (Cell, Cell),
        bounds: TwoBounds<'_>,
        eps: Option<f64>,
        record: bool,
    ) -> Result<(Searched, Option<f64>)> {
        Graph::astar_two_threads(self, ends, bounds, eps, record)
    }
    fn block(&mut self, o: usize) {
        Graph::block(self, o);
    }
    fn grid(&self) -> Padded {
        Graph::grid(self)
    }
    fn into_flood(self: Box<Self>, roots: &[(usize, f64)], backward: bool, stop: &Stop) -> Result<Flooded> {
        Graph::into_flood(*self, roots, backward, stop)
    }
    fn steps(&self) -> Vec<(isize, isize)> {
        Graph::steps(self)
    }
}

/// Owned copies of the layers a router reads (the view of its queries).
#[derive(Debug, Clone)]
pub(super) struct OwnedLayers {
    pub shape: GridShape,
    pub cell: CellSize,
    pub elevation: Vec<f64>,
    pub theta: Vec<f64>,
    pub impassable: Vec<bool>,
    pub surface_cost: Vec<f64>,
    pub slope_penalty: Vec<f64>,
    pub potential: Vec<f64>,
    pub gradient: Option<(Vec<f64>, Vec<f64>)>,
}

impl OwnedLayers {
    pub(super) fn of(view: &TerrainView<'_>, gradient: Option<Gradient<'_>>) -> Self {
        Self {
            shape: view.shape,
            cell: view.cell,
            elevation: view.elevation.to_vec(),
            theta: view.theta.to_vec(),
            impassable: view.impassable.to_vec(),
            surface_cost: view.surface_cost.to_vec(),
            slope_penalty: view.slope_penalty.to_vec(),
            potential: view.potential.to_vec(),
            gradient: gradient.map(|g| (g.east.to_vec(), g.north.to_vec())),
        }
    }

    pub fn view(&self) -> TerrainView<'_> {
        TerrainView {
            shape: self.shape,
            cell: self.cell,
            elevation: &self.elevation,
            theta: &self.theta,
            impassable: &self.impassable,
            surface_cost: &self.surface_cost,
            slope_penalty: &self.slope_penalty,
            potential: &self.potential,
        }
    }
}

/// The mask the graph blocks: the impassable layer, inflated with `inflate_by_vehicle`.
pub(super) fn mask_of(view: &TerrainView<'_>, opts: &PlanOptions, vehicle: &Vehicle) -> Vec<bool> {
    if opts.inflate_by_vehicle {
        footprint::inflated_mask(view, vehicle.required_clearance_m())
    } else {
        view.impassable.to_vec()
    }
}

/// The searched mask, the kept graph and `optimal`'s rate slope of the layers.
pub(super) fn graph_of(
    layers: &OwnedLayers,
    opts: &PlanOptions,
    vehicle: &Vehicle,
) -> Result<(Vec<bool>, Box<dyn Engine>, f64)> {
    let gradient = layers.gradient.as_ref().map(|(east, north)| Gradient { east, north });
    graph_of_view(&layers.view(), gradient, opts, vehicle)
}

/// [`graph_of`] on a borrowed view and gradient (the gradient read only
/// when the vehicle's heading limits are on).
pub(super) fn graph_of_view(
    view: &TerrainView<'_>,
    gradient: Option<Gradient<'_>>,
    opts: &PlanOptions,
    vehicle: &Vehicle,
) -> Result<(Vec<bool>, Box<dyn Engine>, f64)> {
    let (min_surface, min_potential) = checks::check_layers(view)?;
    let h = min_surface + opts.risk_weight * min_potential;
    let mask = mask_of(view, opts, vehicle);
    let limits = vehicle.heading_limits();
    let heading = gradient.map(|gradient| Heading { gradient, limits });
    let masked = TerrainView { impassable: &mask, ..*view };
    let engine = match opts.optimal_neighbourhood {
        OptimalNeighbourhood::TwentyFour => engine::<24>(&masked, heading.as_ref(), opts)?,
        OptimalNeighbourhood::Eight => engine::<8>(&masked, heading.as_ref(), opts)?,
    };
    Ok((mask, engine, if h.is_finite() { h } else { 0.0 }))
}

/// The kept graph of `optimal` over `N` moves: the nodes and step model of
/// `optimal_n` (same factors, same heading masks, same model choice).
fn engine<const N: usize>(
    view: &TerrainView<'_>,
    heading: Option<&Heading<'_>>,
    opts: &PlanOptions,
) -> Result<Box<dyn Engine>> {
    let rw = opts.risk_weight;
    let grid = Padded::new(view.shape, if N == 24 { 2 } else { 1 })?;
    let moves = MoveTable::<N>::new(&opts.optimal_neighbourhood.moves(), grid.width, view.cell, false);
    let factor = |i: usize| {
        if view.impassable[i] {
            f64::INFINITY
        } else {
            cost_per_m(view, i) + rw * view.potential[i]
        }
    };
    if let Some(h) = heading {
        let headings: [(f64, f64); N] = std::array::from_fn(|k| moves.link[k].u);
        let border = Steer { h: 0.0, k0: 0.0, east: 0.0, north: 0.0, bad: 0 };
        let nodes = grid.nodes(border, |i| {
            let bad = if h.limits.limits_on() {
                (0..N).fold(0u32, |m, k| m | u32::from(!h.allows(i, headings[k])) << k)
            } else {
                0
            };
            let (east, north) = (h.gradient.east[i], h.gradient.north[i]);
            (factor(i), Steer { h: view.elevation[i], k0: view.slope_penalty[i], east, north, bad })
        });
        return Ok(Box::new(Graph::new(grid, moves, Steered { penalty: h.limits.roll_penalty }, nodes)));
    }
    if climbs(view) {
        let nodes = grid.nodes([0.0; 2], |i| (factor(i), [view.elevation[i], view.slope_penalty[i]]));
        Ok(Box::new(Graph::new(grid, moves, Climbing, nodes)))
    } else {
        Ok(Box::new(Graph::new(grid, moves, Level, grid.nodes((), |i| (factor(i), ())))))
    }
}

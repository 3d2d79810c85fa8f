//! [`Router`]: exact repeated queries on one terrain with landmarks (ALT,
//! [`super::landmarks`]). The graph `optimal` searches — its move set (24 or
//! 8), risk weight, the vehicle's heading limits and roll penalty, the
//! `inflate_by_vehicle` mask — is fixed at construction and kept
//! (`exact::Graph`: the padded nodes once, each query its own labels), the
//! landmark distances are computed by floods over a table of its steps
//! rounded down to 13 mantissa bits (`exact::StepTable`, held while the landmarks are
//! built; forward and backward of a landmark on two threads), and every query is the exact
//! search of `optimal` with the landmark bound — from both ends on two
//! threads on a large map (`exact::two_threads`, the bounds toward the goal
//! and from the start), else the one-thread A* — so its `J` is the optimum
//! (`tests/router.rs` checks it against `optimal`).
//!
//! [`Router::block`] applies new obstacles: a blocked cell only removes
//! moves, so every distance can only grow, the stored landmark bounds (of
//! the graph before) stay admissible and the queries stay exact; a cost
//! decrease is not offered (it would break them).

use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::time::Instant;

use super::landmarks::{Landmarks, SEED_TRIES};
use super::router_graph::{graph_of, mask_of, Engine, Flood, OwnedLayers};
use super::router_io::layers_fingerprint;
use super::types::{validate_options, PlanOptions, PlanResult, PlannerKind, Searched};
use super::{checks, exact, footprint, set_gap};
use crate::cost::path_costs_heading;
use crate::error::{bad_param, invalid, Result};
use crate::grid::Cell;
use crate::heading::{Gradient, Heading};
use crate::params::Vehicle;
use crate::search::cancel;
use crate::terrain::TerrainView;

/// Exact repeated queries with landmarks; see the module notes.
pub struct Router {
    pub(super) layers: OwnedLayers,
    pub(super) opts: PlanOptions,
    pub(super) vehicle: Vehicle,
    /// The mask the graph blocks (the impassable layer, inflated with
    /// `inflate_by_vehicle`).
    mask: Vec<bool>,
    engine: Box<dyn Engine>,
    /// The engine's step table while landmarks are still to come
    /// (`exact::StepTable`; dropped once the set is full or on a block).
    table: Option<Box<dyn Flood>>,
    pub(super) marks: Landmarks,
    /// `optimal`'s rate × Euclid slope (the bound is the max with it).
    h_per_m: f64,
    /// Cells blocked by [`Router::block`] (row-major, in order).
    pub(super) blocked: Vec<usize>,
    /// The fingerprint of the layers at construction (`router_io`), taken
    /// when first needed: by `save`, or before `block` changes the layers
    /// (hashing 16.8 M cells' layers takes about half a second).
    fingerprint: std::sync::OnceLock<u64>,
    /// The landmarks' [`Landmarks::rounding_slack`].
    pub(super) slack: f64,
    /// The landmarks' [`Landmarks::top`] (kept: a scan of every distance).
    pub(super) top: f64,
}

impl Router {
    /// A router for `opts` (the graph options of `optimal`: move set, risk
    /// weight, `inflate_by_vehicle`) and `vehicle` (its heading limits read
    /// `gradient`) with room for `landmarks` landmarks, none computed yet
    /// (see [`Router::add_landmark`], [`Router::build`]).
    ///
    /// # Errors
    /// As `plan_with_gradient` for bad options, vehicle, layers or gradient.
    pub fn new(
        view: &TerrainView<'_>,
        gradient: Option<Gradient<'_>>,
        opts: &PlanOptions,
        vehicle: &Vehicle,
        landmarks: usize,
    ) -> Result<Self> {
        validate_options(opts)?;
        vehicle.validate()?;
        view.validate()?;
        let layers = OwnedLayers::of(view, if vehicle.heading_limits().is_on() { gradient } else { None });
        if vehicle.heading_limits().is_on() && layers.gradient.is_none() {
            return Err(bad_param("the vehicle's heading limits need the DEM gradient"));
        }
        cancel::check()?; // Ctrl-C in the binding: between the stages of the build
        let (mask, engine, h_per_m) = graph_of(&layers, opts, vehicle)?;
        cancel::check()?;
        Ok(Self {
            fingerprint: std::sync::OnceLock::new(),
            slack: 0.0,
            top: 0.0,
            marks: Landmarks::new(view.shape, landmarks)?,
            mask,
            engine,
            table: None,
            h_per_m,
            layers,
            opts: opts.clone(),
            vehicle: vehicle.clone(),
            blocked: Vec::new(),
        })
    }

    /// The fingerprint of the layers the router was built for (`router_io`).
    pub(super) fn fingerprint(&self) -> u64 {
        *self.fingerprint.get_or_init(|| {
            let grad = self.layers.gradient.as_ref().map(|(east, north)| Gradient { east, north });
            layers_fingerprint(&self.layers.view(), grad)
        })
    }

    /// The landmarks computed so far.
    #[must_use]
    pub fn landmarks(&self) -> &Landmarks {
        &self.marks
    }

    /// Computes the next landmark by the border rule of `landmarks` (the
    /// seed's flood first), its forward and backward floods on two threads when
    /// `threads ≥ 2`. Returns the landmark, or `None` when the set is full
    /// or the component has no farther cell.
    ///
    /// # Errors
    /// [`crate::OffroadError::Cancelled`] when the work is cancelled (the
    /// landmarks computed before are kept).
    ///
    /// # Panics
    /// When a flood thread panics (it does not).
    pub fn add_landmark(&mut self, threads: usize) -> Result<Option<Cell>> {
        if self.marks.room() == 0 {
            self.table = None;
            return Ok(None);
        }
        if self.table.is_none() {
            self.table = self.engine.step_table();
            cancel::check()?;
            if !self.marks.cells().is_empty() {
                // A build resumed (the selection's seed walk, beside which this runs, is done).
                self.floods().prepare_backward();
            }
        }
        let added = self.next_landmark(threads);
        if !matches!(added, Ok(Some(_))) || self.marks.room() == 0 {
            // Done (full, nothing farther, or an error): the table is not needed any more.
            self.table = None;
        }
        added
    }

    /// The floods of the landmarks: on the step table, else on the engine.
    fn floods(&self) -> &dyn Flood {
        match &self.table {
            Some(t) => &**t,
            None => self.engine.as_flood(),
        }
    }

    /// [`Router::add_landmark`] once the step table is made (or failed to be).
    fn next_landmark(&mut self, threads: usize) -> Result<Option<Cell>> {
        if self.marks.cells().is_empty() {
            let Some(d) = self.seed_component(threads)? else { return Ok(None) };
            self.marks.start_component(d);
        }
        let Some(cell) = self.marks.next_cell() else { return Ok(None) };
        let floods = self.floods();
        let (fwd, bwd) = if threads >= 2 {
            std::thread::scope(|s| {
                let b = s.spawn(|| floods.flood_up(cell, true));
                let f = floods.flood_up(cell, false);
                (f, b.join().expect("a flood does not panic"))
            })
        } else {
            (floods.flood_up(cell, false), floods.flood_up(cell, true))
        };
        let (fwd, bwd) = (fwd?, bwd?);
        self.marks.push(cell, &fwd, &bwd);
        let floods = self.floods();
        floods.recycle(fwd);
        floods.recycle(bwd);
        (self.slack, self.top) = (self.marks.rounding_slack(), self.marks.top());
        Ok(Some(cell))
    }

    /// The component the landmarks cover: the cells reached by the seed
    /// (of the [`SEED_TRIES`] passable cells nearest the centre, the first
    /// reaching half the passable cells, else the one reaching most; `None`
    /// when no cell is passable); what speeds up the backward floods is
    /// made beside the seeds' walks when `threads ≥ 2` (both only read the
    /// table).
    ///
    /// # Panics
    /// When the preparing thread panics (it does not).
    fn seed_component(&self, threads: usize) -> Result<Option<Vec<bool>>> {
        let floods = self.floods();
        let walk = || -> Result<Option<Vec<bool>>> {
            let passable = self.mask.iter().filter(|&&b| !b).count();
            let mut best: Option<(usize, Vec<bool>)> = None;
            for seed in Landmarks::seeds(self.layers.shape, |i| !self.mask[i], SEED_TRIES) {
                let d = floods.reach(seed)?;
                let reached = d.iter().filter(|&&x| x).count();
                if best.as_ref().is_none_or(|(b, _)| reached > *b) {
                    best = Some((reached, d));
                }
                if 2 * reached >= passable {
                    break;
                }
            }
            Ok(best.map(|(_, d)| d))
        };
        if threads >= 2 {
            std::thread::scope(|s| {
                let prepared = s.spawn(|| floods.prepare_backward());
                let component = walk();
                prepared.join().expect("the preparation does not panic");
                component
            })
        } else {
            floods.prepare_backward();
            walk()
        }
    }

    /// Adds landmarks until the set is full (or no farther cell exists).
    ///
    /// # Errors
    /// [`crate::OffroadError::Cancelled`] when the work is cancelled.
    pub fn build(&mut self, threads: Option<usize>) -> Result<()> {
        let threads = resolve(threads);
        while self.add_landmark(threads)?.is_some() {}
        Ok(())
    }

    /// The exact query of `optimal` from `start` to `goal` with the landmark
    /// bound, or with `planner = bounded` the bounded search of
    /// `exact::bounded` with it (`J ≤ (1 + suboptimality)·J*`, its proven
    /// lower bound in `lower_bound`). `opts` must have the router's graph
    /// options; its limits and `record_closed` apply.
    ///
    /// # Errors
    /// As `plan_with_gradient`; `InvalidParameter` for another planner or
    /// other graph options than the router's.
    pub fn plan(&self, start: Cell, goal: Cell, opts: &PlanOptions) -> Result<PlanResult> {
        self.plan_with(start, goal, opts, true)
    }

    /// [`Router::plan`]; `both_ends` lets a large query (with `parallel`)
    /// search from both ends on two threads (`plan_many` runs one query a
    /// thread instead).
    fn plan_with(&self, start: Cell, goal: Cell, opts: &PlanOptions, both_ends: bool) -> Result<PlanResult> {
        self.check_query(opts)?;
        let view = self.layers.view();
        let shape = view.shape;
        checks::check_endpoints(shape, start, goal, |i| view.impassable[i])?;
        let (s, t) = (shape.idx(start), shape.idx(goal));
        if self.mask[s] || self.mask[t] {
            // In the footprint only (the error says how close): as `plan`.
            footprint::inflate_for(&view, &self.vehicle, start, goal)?;
            return Err(invalid("an endpoint is blocked by the inflated mask"));
        }
        let clock = Instant::now();
        let eps = (opts.planner == PlannerKind::Bounded).then_some(opts.suboptimality);
        let (searched, bound) = if start == goal {
            (Searched::trivial(shape, start, opts.record_closed), Some(0.0))
        } else {
            let grid = self.engine.grid();
            let (cell, rate, keep) = (view.cell, self.h_per_m, self.consistent_scale());
            let to_goal = self.marks.goal(t);
            // Memoised by the engine: a cell pushed from several neighbours is bounded once.
            let h = |p: usize| {
                let c = grid.cell(p);
                keep * self.marks.bound(&to_goal, shape.idx(c)).max(rate * cell.dist_m(c, goal))
            };
            if both_ends && exact::on_two_threads(shape, &opts.limits(), opts.parallel) {
                let from_start = self.marks.origin(s);
                let h_from = |p: usize| {
                    let c = grid.cell(p);
                    keep * self.marks.bound(&from_start, shape.idx(c)).max(rate * cell.dist_m(start, c))
                };
                // Every bound is at most twice the largest landmark distance
                // (when the goal is reachable) or the rate times the diagonal.
                let (rows, cols) = (shape.rows.saturating_sub(1), shape.cols.saturating_sub(1));
                let diag = cell.dist_m((0, 0), (rows, cols));
                let top = (2.0 * self.top).max(rate * diag) * (1.0 + 1e-9);
                self.engine.astar_two_threads((start, goal), (&h, &h_from, top), eps, opts.record_closed)?
            } else {
                self.engine.astar((start, goal), &h, (opts.limits(), eps), opts.record_closed)?
            }
        };
        let mut res = searched.into_result(shape, start, goal, clock)?;
        let limits = self.vehicle.heading_limits();
        let heading = self
            .layers
            .gradient
            .as_ref()
            .map(|(east, north)| Heading { gradient: Gradient { east, north }, limits });
        let costs = path_costs_heading(&view, heading.as_ref(), &res.cells, opts.risk_weight);
        (res.terrain_cost, res.risk, res.cost_j) = (costs.terrain, costs.risk, costs.j);
        // optimal proves its own J; bounded the least open f when it stopped.
        let bound = bound.unwrap_or(res.cost_j);
        set_gap(&mut res, bound);
        Ok(res)
    }

    /// [`Router::plan`] for each pair, on `threads` threads (`None`: the
    /// available parallelism), results in the order of `pairs`.
    ///
    /// # Panics
    /// When a query thread panics (it does not).
    #[must_use]
    pub fn plan_many(
        &self,
        pairs: &[(Cell, Cell)],
        opts: &PlanOptions,
        threads: Option<usize>,
    ) -> Vec<Result<PlanResult>> {
        let threads = resolve(threads).clamp(1, pairs.len().max(1));
        let next = AtomicUsize::new(0);
        let work = || {
            let mut done = Vec::new();
            loop {
                let i = next.fetch_add(1, Relaxed);
                let Some(&(s, g)) = pairs.get(i) else { break done };
                done.push((i, self.plan_with(s, g, opts, threads == 1)));
            }
        };
        let mut all: Vec<(usize, Result<PlanResult>)> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads).map(|_| scope.spawn(work)).collect();
            handles.into_iter().flat_map(|h| h.join().expect("a query does not panic")).collect()
        });
        all.sort_by_key(|(i, _)| *i);
        all.into_iter().map(|(_, r)| r).collect()
    }

    /// Applies new obstacles (`mask`: row-major, true = now impassable):
    /// the cells join the impassable layer (and, with `inflate_by_vehicle`,
    /// their footprint the searched mask). Costs only increase, so the
    /// landmarks are kept and the queries stay exact.
    ///
    /// # Errors
    /// `InvalidInput` for a mask of the wrong length.
    pub fn block(&mut self, mask: &[bool]) -> Result<()> {
        if mask.len() != self.layers.shape.len() {
            return Err(invalid(format!(
                "the obstacle mask has {} cells, the map {}",
                mask.len(),
                self.layers.shape.len()
            )));
        }
        self.fingerprint(); // of the layers as built, before the new obstacles join them
        for (o, &m) in mask.iter().enumerate() {
            if m && !self.layers.impassable[o] {
                self.layers.impassable[o] = true;
                self.blocked.push(o);
            }
        }
        let before =
            std::mem::replace(&mut self.mask, mask_of(&self.layers.view(), &self.opts, &self.vehicle));
        for (o, (&now, &was)) in self.mask.iter().zip(&before).enumerate() {
            if now && !was {
                self.engine.block(o);
                self.table = None;
            }
        }
        Ok(())
    }

    /// `1 − δ` of the landmarks' notes: the factor that makes the rounded
    /// bound consistent (`δ = ε / c_min`, `c_min` = the least per-metre
    /// factor × the shortest move; 1 when every move may be free, then
    /// re-openings keep the search exact).
    fn consistent_scale(&self) -> f64 {
        let c_min = self.h_per_m * self.layers.cell.dx.min(self.layers.cell.dy);
        if c_min > 0.0 {
            (1.0 - self.slack / c_min).max(0.0)
        } else {
            1.0
        }
    }

    /// Refuses a query another graph would answer.
    fn check_query(&self, opts: &PlanOptions) -> Result<()> {
        validate_options(opts)?;
        if !matches!(opts.planner, PlannerKind::Optimal | PlannerKind::Bounded) {
            return Err(bad_param(format!(
                "a Router answers planner=\"optimal\" or \"bounded\" queries, not {:?}",
                opts.planner
            )));
        }
        let mine = &self.opts;
        #[allow(clippy::float_cmp)] // the same option value, bit for bit
        let same_weight = opts.risk_weight == mine.risk_weight;
        if !same_weight
            || opts.optimal_neighbourhood != mine.optimal_neighbourhood
            || opts.inflate_by_vehicle != mine.inflate_by_vehicle
        {
            return Err(bad_param(
                "this Router was built for other graph options (risk_weight, optimal_neighbourhood, inflate_by_vehicle): build one for these",
            ));
        }
        Ok(())
    }

    /// The graph options the router was built for.
    #[must_use]
    pub fn options(&self) -> &PlanOptions {
        &self.opts
    }
}

/// `threads`, or the available parallelism.
fn resolve(threads: Option<usize>) -> usize {
    threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, std::num::NonZero::get)).max(1)
}

//! The plain data of planning: which planner ([`PlannerKind`]), its options
//! ([`PlanOptions`], checked by [`validate_options`]), the move set of
//! `optimal` ([`OptimalNeighbourhood`]), what a search produced (`Searched`,
//! crate-internal) and what a plan returns ([`PlanResult`]). The facade
//! (`planners/mod.rs`) and every planner module read these; this module
//! imports no planner.

use std::time::Instant;

use super::moves::{EIGHT, RING16};
use crate::error::{bad_param, OffroadError, Result};
use crate::grid::{Cell, GridShape};
use crate::search::{BiOutcome, Counters, Limits, Outcome};

/// Which planner to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerKind {
    /// A*, 8-connected, obstacles only, Euclidean step and heuristic.
    Astar2d,
    /// A* with 3D distance `d·sec θ` and uphill slope cost; no surface, no potential.
    Astar3d,
    /// Unidirectional A* with the full terrain model (D4, D7, D8).
    TaAstar,
    /// TA-BVNS-A* (D7–D10).
    TaBvns,
    /// Exact least-cost path of `J` (D4 + optional risk term).
    Optimal,
    /// Bounded-suboptimal search on `optimal`'s moves and costs: `J ≤
    /// (1 + suboptimality)·J*`, with a proven lower bound on `J*`.
    Bounded,
}

impl PlannerKind {
    /// Every planner name, in table order.
    pub const NAMES: [&'static str; 6] =
        ["astar-2d", "astar-3d", "ta-astar", "ta-bvns", "optimal", "bounded"];

    /// Parses a planner name.
    ///
    /// # Errors
    /// [`OffroadError::UnknownName`] for an unknown name.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "astar-2d" => Ok(Self::Astar2d),
            "astar-3d" => Ok(Self::Astar3d),
            "ta-astar" => Ok(Self::TaAstar),
            "ta-bvns" => Ok(Self::TaBvns),
            "optimal" => Ok(Self::Optimal),
            "bounded" => Ok(Self::Bounded),
            _ => Err(OffroadError::UnknownName {
                kind: "planner",
                name: name.to_string(),
                choices: Self::NAMES.join(", "),
            }),
        }
    }

    /// The planner's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Astar2d => "astar-2d",
            Self::Astar3d => "astar-3d",
            Self::TaAstar => "ta-astar",
            Self::TaBvns => "ta-bvns",
            Self::Optimal => "optimal",
            Self::Bounded => "bounded",
        }
    }
}

/// The move set of `optimal`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OptimalNeighbourhood {
    /// The 8 neighbours: the plain 8-connected optimum.
    Eight,
    /// The 8 neighbours plus the 16 long moves of the 5×5 ring: a superset of
    /// every move any planner can make (D10 only ever adds ring moves), so no
    /// planner can beat `optimal` on `J`.
    #[default]
    TwentyFour,
}

impl OptimalNeighbourhood {
    /// The neighbourhood of `count` moves.
    ///
    /// ```
    /// use offroad_core::planners::OptimalNeighbourhood;
    /// assert_eq!(OptimalNeighbourhood::from_count(8).unwrap(), OptimalNeighbourhood::Eight);
    /// assert_eq!(OptimalNeighbourhood::from_count(24).unwrap().count(), 24);
    /// assert!(OptimalNeighbourhood::from_count(16).is_err());
    /// ```
    ///
    /// # Errors
    /// [`OffroadError::InvalidParameter`] for a count other than 8 or 24.
    pub fn from_count(count: i64) -> Result<Self> {
        match count {
            8 => Ok(Self::Eight),
            24 => Ok(Self::TwentyFour),
            _ => Err(bad_param(format!("optimal_neighbourhood must be 8 or 24, got {count}"))),
        }
    }

    /// Number of moves: 8 or 24.
    pub fn count(self) -> usize {
        match self {
            Self::Eight => 8,
            Self::TwentyFour => 24,
        }
    }

    /// The moves `(dr, dc)`, in relaxation order: the 8 neighbours clockwise
    /// from north, then (for 24) the ring clockwise from `(−2, 0)`.
    pub fn moves(self) -> Vec<(isize, isize)> {
        let mut m = EIGHT.to_vec();
        if self == Self::TwentyFour {
            m.extend_from_slice(&RING16);
        }
        m
    }
}

/// Options of [`super::plan`], with the paper's defaults.
// Plain data with one switch per mechanism (a config aggregate with a
// Python twin of the same field names), not a state machine.
#[allow(clippy::struct_excessive_bools)]
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// Which planner (default `bounded`: a route proven within `suboptimality` of the optimum).
    pub planner: PlannerKind,
    /// α of Eq. (9): weight of `g`.
    pub alpha: f64,
    /// β of Eq. (9): weight of the (exponentially weighted) heuristic.
    pub beta: f64,
    /// γ of Eq. (9): weight of the potential `P(n)`.
    pub gamma: f64,
    /// `w` of Eq. (12): cost per impassable cell near the segment.
    pub w: f64,
    /// `G` of Eq. (9); `None` = `1 / max(map width, map height)` in metres.
    pub g_balance: Option<f64>,
    /// Safety distance of D8, metres (half the vehicle width).
    pub safety_distance_m: f64,
    /// `ta-bvns`: alternate a forward and a backward search (D9).
    pub bidirectional: bool,
    /// `ta-bvns`: add the 11/13-neighbourhood moves (D10).
    pub variable_neighbourhood: bool,
    /// `ta-bvns`: multiply `h` by `e^{h·G}` (D7).
    pub exponential_weighting: bool,
    /// Weight of the risk term `Σ P(b)·d` in `J` (0 = pure terrain cost).
    pub risk_weight: f64,
    /// Stop after this many closed cells (reported as a timeout).
    pub max_expansions: Option<u64>,
    /// Stop after this much wall time (reported as a timeout).
    pub max_time_ms: Option<f64>,
    /// Keep the mask of closed cells in the result.
    pub record_closed: bool,
    /// Move set of `optimal` (default: all 24 moves of the 5×5 ring).
    pub optimal_neighbourhood: OptimalNeighbourhood,
    /// `optimal`, `bounded` and [`super::plan_on_costmap`] on rasters of at
    /// least 2^18 cells: search from both ends on two threads (in lockstep
    /// phases, so the results are the same every run; 1.6–2.6× faster on 2
    /// cores). On by default; off gives the one-thread search (whose node
    /// counts and, on exact ties, path differ from the two-thread one's; a
    /// machine with one hardware thread always runs it).
    pub parallel: bool,
    /// Treat as impassable, for every planner, each cell whose centre lies
    /// closer than the vehicle's footprint clearance (`width_m/2 +
    /// safety_distance_m`) to an impassable cell's edge
    /// ([`super::inflated_mask`]), so the path keeps the clearance the
    /// smoother checks. Off by default (and in the paper scenarios).
    pub inflate_by_vehicle: bool,
    /// `bounded`: the suboptimality ε of its guarantee `J ≤ (1 + ε)·J*`
    /// (0 gives the optimum).
    pub suboptimality: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            planner: PlannerKind::Bounded,
            alpha: 0.1,
            beta: 0.75,
            gamma: 0.15,
            w: 1.5,
            g_balance: None,
            safety_distance_m: 1.0,
            bidirectional: true,
            variable_neighbourhood: true,
            exponential_weighting: true,
            risk_weight: 0.0,
            max_expansions: None,
            max_time_ms: None,
            record_closed: true,
            optimal_neighbourhood: OptimalNeighbourhood::TwentyFour,
            parallel: true,
            inflate_by_vehicle: false,
            suboptimality: 0.05,
        }
    }
}

impl PlanOptions {
    /// The search limits of these options.
    pub fn limits(&self) -> Limits {
        Limits { max_expansions: self.max_expansions, max_time_ms: self.max_time_ms }
    }
}

/// Checks every option; the message names the first bad field.
///
/// # Errors
/// [`OffroadError::InvalidParameter`]: a negative or non-finite weight,
/// `G`, safety distance or suboptimality, `max_time_ms <= 0`, `max_expansions = 0`.
pub fn validate_options(opts: &PlanOptions) -> Result<()> {
    for (name, v) in [
        ("alpha", opts.alpha),
        ("beta", opts.beta),
        ("gamma", opts.gamma),
        ("w", opts.w),
        ("safety_distance_m", opts.safety_distance_m),
        ("risk_weight", opts.risk_weight),
        ("g_balance", opts.g_balance.unwrap_or(0.0)),
        ("suboptimality", opts.suboptimality),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad_param(format!("{name} must be a finite number >= 0, got {v}")));
        }
    }
    if let Some(ms) = opts.max_time_ms {
        if !(ms.is_finite() && ms > 0.0) {
            return Err(bad_param(format!("max_time_ms must be a finite number > 0, got {ms}")));
        }
    }
    if opts.max_expansions == Some(0) {
        return Err(bad_param("max_expansions must be at least 1"));
    }
    Ok(())
}

/// What a search produced, before the path's costs are summed: row-major
/// indices of the path, the counters of each direction, the meeting cell of
/// a search from both ends, the closed mask and the search's own cost.
#[derive(Debug, Clone)]
pub(crate) struct Searched {
    pub(super) path: Option<Vec<usize>>,
    pub(super) forward: Counters,
    pub(super) backward: Counters,
    pub(super) meeting: Option<usize>,
    pub(super) closed: Vec<u8>,
    pub(super) cost: f64,
}

impl Searched {
    /// The closed mask of a search (the one builder every search uses): per
    /// row-major cell `i`, `closed(i)` (bit 1 forward, bit 2 backward); empty
    /// unless `record`.
    pub(super) fn mask(shape: GridShape, record: bool, closed: impl Fn(usize) -> u8) -> Vec<u8> {
        if record {
            (0..shape.len()).map(closed).collect()
        } else {
            Vec::new()
        }
    }

    /// The search of `start == goal`: the start alone, closed once.
    pub(super) fn trivial(shape: GridShape, start: Cell, record: bool) -> Self {
        let s = shape.idx(start);
        Self {
            path: Some(vec![s]),
            forward: Counters { closed: 1, pushes: 1, reopenings: 0 },
            backward: Counters::default(),
            meeting: None,
            closed: Self::mask(shape, record, |i| u8::from(i == s)),
            cost: 0.0,
        }
    }

    pub(super) fn from_unidirectional(out: &Outcome, shape: GridShape, record: bool) -> Self {
        Self {
            path: out.found.map(|g| out.frontier.path_to(g)),
            forward: out.frontier.counters,
            backward: Counters::default(),
            meeting: None,
            closed: Self::mask(shape, record, |i| u8::from(out.frontier.is_closed(i))),
            cost: out.found.map_or(f64::INFINITY, |g| out.frontier.g(g)),
        }
    }

    pub(super) fn from_bidirectional(out: &BiOutcome, shape: GridShape, record: bool) -> Self {
        Self {
            path: out.path(),
            forward: out.forward.counters,
            backward: out.backward.counters,
            meeting: out.meeting,
            closed: Self::mask(shape, record, |i| {
                u8::from(out.forward.is_closed(i)) | (u8::from(out.backward.is_closed(i)) << 1)
            }),
            cost: out.meeting.map_or(f64::INFINITY, |m| out.forward.g(m) + out.backward.g(m)),
        }
    }

    /// The result with zero costs (the caller sums them).
    ///
    /// # Errors
    /// [`OffroadError::NoPath`] when the search found none.
    pub(super) fn into_result(
        self,
        shape: GridShape,
        start: Cell,
        goal: Cell,
        clock: Instant,
    ) -> Result<PlanResult> {
        let path = self.path.ok_or(OffroadError::NoPath(start, goal))?;
        Ok(PlanResult {
            cells: path.into_iter().map(|i| shape.cell(i)).collect(),
            search_nodes: self.forward.closed + self.backward.closed,
            forward_nodes: self.forward.closed,
            backward_nodes: self.backward.closed,
            pushes: self.forward.pushes + self.backward.pushes,
            reopenings: self.forward.reopenings + self.backward.reopenings,
            cost_j: 0.0,
            terrain_cost: 0.0,
            risk: 0.0,
            search_cost: self.cost,
            meeting_cell: self.meeting.map(|m| shape.cell(m)),
            closed: self.closed,
            search_time_ms: clock.elapsed().as_secs_f64() * 1e3,
            lower_bound: None,
            gap_bound: None,
        })
    }
}

/// What a successful search returns: always a path.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanResult {
    /// The path, start first, goal last.
    pub cells: Vec<Cell>,
    /// Cells closed by all searches together. With `parallel` on a large
    /// raster `optimal` and [`super::plan_on_costmap`] search from both ends
    /// on two threads: this count and its split vary slightly from run to
    /// run (where the threads stop), the cost does not; any limit selects the
    /// one-thread search.
    pub search_nodes: u64,
    /// Cells closed by the forward search.
    pub forward_nodes: u64,
    /// Cells closed by the backward search (0 for unidirectional planners).
    pub backward_nodes: u64,
    /// Heap pushes.
    pub pushes: u64,
    /// Closed cells re-opened with a better `g`.
    pub reopenings: u64,
    /// `J = Σ D4 step cost + risk_weight·Σ P(b)·d` of the path.
    pub cost_j: f64,
    /// `Σ` D4 step cost of the path.
    pub terrain_cost: f64,
    /// `Σ P(b)·d` of the path.
    pub risk: f64,
    /// The planner's own cost of the path as its search accumulated it
    /// (`g` at the goal; forward `g` + backward `g` at the meeting cell for
    /// D9): metres for `astar-2d`, D4 for `ta-*`, `J` for `optimal`.
    pub search_cost: f64,
    /// Where the two searches of `ta-bvns` met (and those of `optimal` and
    /// [`super::plan_on_costmap`] searched from both ends).
    pub meeting_cell: Option<Cell>,
    /// Per cell: 0 not closed, 1 closed forward, 2 closed backward, 3 both.
    /// Empty when `record_closed` is off.
    pub closed: Vec<u8>,
    /// Wall time of the search alone, milliseconds.
    pub search_time_ms: f64,
    /// A proven lower bound on `J*`, the least `J` over the 24 moves of
    /// `optimal` (over its own move set for `optimal` itself): `J` for
    /// `optimal`, the final least `g + h` over the open cells for `bounded`,
    /// the admissible `h(start)` for the paper planners.
    pub lower_bound: Option<f64>,
    /// `cost_j / lower_bound − 1` (0 for `optimal`, at most the suboptimality
    /// for `bounded`); `None` without a bound or with a zero bound.
    pub gap_bound: Option<f64>,
}

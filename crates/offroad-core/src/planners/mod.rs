//! The planners of the paper and the exact yardstick, selected by name
//! (DESIGN "The planners"): `astar-2d`, `astar-3d`, `ta-astar`, `ta-bvns`,
//! `optimal`; and [`plan_on_costmap`] for a user's own cost raster.

use crate::error::{OffroadError, Result};
use crate::grid::Cell;
use crate::terrain::TerrainView;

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
}

impl PlannerKind {
    /// Every planner name, in table order.
    pub const NAMES: [&'static str; 5] = ["astar-2d", "astar-3d", "ta-astar", "ta-bvns", "optimal"];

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
        }
    }
}

/// Options of [`plan`], with the paper's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// Which planner.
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
    /// `optimal`: 24 = the 8 neighbours plus every long move of D10 (so no
    /// planner can beat it on J), 8 = plain 8-connected.
    pub optimal_neighbourhood: u8,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            planner: PlannerKind::TaBvns,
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
            optimal_neighbourhood: 24,
        }
    }
}

/// What a successful search returns: always a path.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanResult {
    /// The path, start first, goal last.
    pub cells: Vec<Cell>,
    /// Cells closed by all searches together.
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
    /// Where the two searches of `ta-bvns` met.
    pub meeting_cell: Option<Cell>,
    /// Per cell: 0 not closed, 1 closed forward, 2 closed backward, 3 both.
    /// Empty when `record_closed` is off.
    pub closed: Vec<u8>,
    /// Wall time of the search alone, milliseconds.
    pub search_time_ms: f64,
}

/// Plans a path from `start` to `goal` (row, col) on the terrain.
///
/// # Errors
/// Start or goal outside the map or blocked, no path, timeout, bad options.
pub fn plan(view: &TerrainView<'_>, start: Cell, goal: Cell, opts: &PlanOptions) -> Result<PlanResult> {
    let _ = (view, start, goal, opts);
    todo!("planners: implemented by the planners work package")
}

/// Exact least-cost path on a user's cost raster: edge cost
/// `d·(c_a + c_b)/2` (scikit-image `MCP_Geometric`'s model), d in cells
/// (1 or √2); a non-finite or negative cost blocks the cell.
///
/// # Errors
/// As [`plan`].
pub fn plan_on_costmap(
    cost: &[f64],
    shape: crate::grid::GridShape,
    start: Cell,
    goal: Cell,
    corner_cutting: bool,
    opts: &PlanOptions,
) -> Result<PlanResult> {
    let _ = (cost, shape, start, goal, corner_cutting, opts);
    todo!("planners: implemented by the planners work package")
}

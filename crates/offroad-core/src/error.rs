//! The one error type of the core. The Python binding maps each variant to
//! exactly one exception class (see `crates/offroad-py/src/errors.rs`).

use crate::grid::Cell;

/// Everything that can go wrong in the core, as a typed value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OffroadError {
    /// An input array, size or value is unusable (empty DEM, wrong shape, NaN
    /// cell size, unknown surface code, ...). The message names the problem.
    #[error("{0}")]
    InvalidInput(String),
    /// A configuration value is out of range (negative radius, zero width, ...).
    #[error("{0}")]
    InvalidParameter(String),
    /// The requested planner or smoother name is not known.
    #[error("unknown {kind} '{name}'; choose one of: {choices}")]
    UnknownName {
        /// What was looked up ("planner", "smoother").
        kind: &'static str,
        /// The name given.
        name: String,
        /// The accepted names, comma separated.
        choices: String,
    },
    /// The start cell lies outside the map.
    #[error("start {0:?} is outside the map of {1} rows x {2} columns")]
    StartOutsideMap(Cell, usize, usize),
    /// The goal cell lies outside the map.
    #[error("goal {0:?} is outside the map of {1} rows x {2} columns")]
    GoalOutsideMap(Cell, usize, usize),
    /// The start cell is impassable.
    #[error("start {0:?} is on an impassable cell")]
    StartBlocked(Cell),
    /// The goal cell is impassable.
    #[error("goal {0:?} is on an impassable cell")]
    GoalBlocked(Cell),
    /// With `inflate_by_vehicle`: the start cell's centre lies closer to an
    /// impassable cell than the vehicle's footprint clearance.
    #[error(
        "start {cell:?} is {clearance_m:.3} m from an impassable cell, inside the vehicle's footprint \
         (width_m/2 + safety_distance_m = {required_m} m, inflate_by_vehicle)"
    )]
    StartInFootprint {
        /// The start cell.
        cell: Cell,
        /// Distance from its centre to the nearest impassable cell's square, metres.
        clearance_m: f64,
        /// The vehicle's footprint clearance, metres.
        required_m: f64,
    },
    /// With `inflate_by_vehicle`: the goal cell's centre lies closer to an
    /// impassable cell than the vehicle's footprint clearance.
    #[error(
        "goal {cell:?} is {clearance_m:.3} m from an impassable cell, inside the vehicle's footprint \
         (width_m/2 + safety_distance_m = {required_m} m, inflate_by_vehicle)"
    )]
    GoalInFootprint {
        /// The goal cell.
        cell: Cell,
        /// Distance from its centre to the nearest impassable cell's square, metres.
        clearance_m: f64,
        /// The vehicle's footprint clearance, metres.
        required_m: f64,
    },
    /// The search exhausted every reachable cell without reaching the goal.
    #[error("no path from {0:?} to {1:?}: the search exhausted every reachable cell")]
    NoPath(Cell, Cell),
    /// A search limit (`max_expansions` or `max_time_ms`) was hit first.
    #[error("search timed out after {expansions} expansions and {elapsed_ms:.1} ms ({limit})")]
    Timeout {
        /// Cells closed before the limit was hit.
        expansions: u64,
        /// Wall time spent, in milliseconds.
        elapsed_ms: f64,
        /// Which limit was hit, e.g. `max_expansions=1000`.
        limit: String,
    },
    /// The input is too large to process (estimated before allocating).
    #[error("{0}")]
    TooLarge(String),
    /// The work was cancelled while it ran ([`crate::search::cancel`]).
    #[error("cancelled")]
    Cancelled,
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, OffroadError>;

/// Shorthand for an [`OffroadError::InvalidInput`].
pub(crate) fn invalid(msg: impl Into<String>) -> OffroadError {
    OffroadError::InvalidInput(msg.into())
}

/// Shorthand for an [`OffroadError::InvalidParameter`].
pub(crate) fn bad_param(msg: impl Into<String>) -> OffroadError {
    OffroadError::InvalidParameter(msg.into())
}

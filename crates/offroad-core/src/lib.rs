//! # offroad-core
//!
//! The pure-Rust core of offroad: a global path planner for off-road vehicles
//! over a Digital Elevation Model, after Zhang et al., "Terrain-Adaptive Global
//! Path Planning Method Based on Bidirectional Variable Neighborhood Search A*"
//! (TA-BVNS-A*). The numbered design readings D1…D15 cited in comments, and
//! the sections cited as `DESIGN "…"`, are those of `docs/design.md`.
//!
//! The pipeline is DEM → [`terrain`] layers → grid search ([`search`], with the
//! planners of [`planners`]) → node filtering and smoothing ([`smooth`]) →
//! [`metrics`]. One home for each concept:
//!
//! - [`grid`]: shapes, cells and cell sizes (D1); [`geom`]: the local metric
//!   frame, cell centres, bilinear elevation and segment collision geometry;
//! - [`terrain`]: slope (D2), surface (D3), undulation (D5), potential (D6),
//!   and the borrowed [`TerrainView`] every later stage reads;
//! - [`clearance`]: the vehicle's footprint, distances to impassable cells'
//!   edges (feasibility, `min_clearance_m`, hazard inflation);
//! - [`cost`]: the D4 cost of a move (per-metre cost, climb, risk), used by
//!   every planner, the smoothers and the metrics;
//! - [`search`]: the generic best-first search and the paper's alternating
//!   bidirectional search (D9);
//! - [`planners`]: the five planners and `plan_on_costmap`; the exact engine
//!   lives in `planners/exact/`;
//! - [`smooth`]: filtering (D11), corner repair, Bézier (D12) and G2 smoothing;
//! - [`metrics`]: path metrics (D13); [`params`]: the configuration structs.
//!
//! This crate has no Python, no I/O and prints nothing.

pub mod asc;
pub mod clearance;
pub mod cost;
pub mod error;
pub mod geom;
pub mod grid;
pub mod heading;
pub mod metrics;
pub mod pages;
pub mod params;
pub mod planners;
pub mod rng;
pub mod search;
pub mod smooth;
pub mod terrain;

pub use error::{OffroadError, Result};
pub use grid::{Cell, CellSize, GridShape};
pub use params::{CostParams, SlopeMethod, SurfaceClass, UndulationMethod, Vehicle};
pub use terrain::{build_terrain, Terrain, TerrainInput, TerrainView};

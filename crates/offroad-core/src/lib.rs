//! # offroad-core
//!
//! The pure-Rust core of offroad: a global path planner for off-road vehicles
//! over a Digital Elevation Model, after Zhang et al., "Terrain-Adaptive Global
//! Path Planning Method Based on Bidirectional Variable Neighborhood Search A*"
//! (TA-BVNS-A*). The numbered readings D1…D15 cited in comments are those of the
//! project's `DESIGN.md`.
//!
//! The pipeline is DEM → [`terrain`] layers → grid search ([`search`], with the
//! planners of [`planners`]) → node filtering and smoothing ([`smooth`]) →
//! [`metrics`]. This crate has no Python, no I/O and prints nothing.

pub mod asc;
pub mod error;
pub mod grid;
pub mod metrics;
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

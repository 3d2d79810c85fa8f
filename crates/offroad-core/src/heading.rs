//! Heading-dependent slope limits (issue #10, beyond the paper): the pitch
//! and roll a vehicle meets on a cell depend on the direction it drives.
//!
//! The DEM gradient `g = (g_e, g_n)` of a cell (rise per metre eastwards and
//! northwards, from the slope window of D2 with the method chosen for the
//! slope, [`crate::terrain::slope::compute_gradient`]) and a unit heading `u`
//! in the local frame (x east, y north) give
//! - the pitch `100·(g·u)` percent, positive uphill along the motion;
//! - the roll `100·|g_e·u_y − g_n·u_x|` percent, the side slope across it.
//!
//! A move or a curve segment is not allowed when on any cell it crosses (start
//! and end included) the pitch exceeds `max_pitch_up_percent`, its opposite
//! exceeds `max_pitch_down_percent`, or the roll exceeds `max_roll_percent`
//! (each `None` = off, the paper's isotropic model). `roll_penalty` adds
//! `roll_penalty·(roll%/100)²` to the per-metre rate of each crossed cell,
//! charged with the D4 lengths ([`crate::cost`]).

use crate::error::{invalid, Result};
use crate::grid::GridShape;

/// The limits of a vehicle ([`crate::params::Vehicle::heading_limits`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeadingLimits {
    /// Steepest climb along the heading, percent.
    pub max_pitch_up_percent: Option<f64>,
    /// Steepest descent along the heading, percent.
    pub max_pitch_down_percent: Option<f64>,
    /// Steepest side slope across the heading, percent.
    pub max_roll_percent: Option<f64>,
    /// Per-metre cost of the roll, `roll_penalty·(roll%/100)²`.
    pub roll_penalty: f64,
}

impl HeadingLimits {
    /// True when a limit is set (some moves may be refused).
    pub fn limits_on(&self) -> bool {
        self.max_pitch_up_percent.is_some()
            || self.max_pitch_down_percent.is_some()
            || self.max_roll_percent.is_some()
    }

    /// True when anything is on: a limit or the roll penalty.
    pub fn is_on(&self) -> bool {
        self.limits_on() || self.roll_penalty > 0.0
    }

    /// True when a cell of this pitch and roll (percent) breaks a limit.
    #[inline]
    pub fn violated(&self, pitch: f64, roll: f64) -> bool {
        self.max_pitch_up_percent.is_some_and(|m| pitch > m)
            || self.max_pitch_down_percent.is_some_and(|m| -pitch > m)
            || self.max_roll_percent.is_some_and(|m| roll > m)
    }
}

/// `(pitch%, roll%)` of a cell of gradient `(east, north)` for the unit
/// heading `u = (u_x, u_y)` (local frame, x east, y north).
#[inline]
pub fn pitch_roll(east: f64, north: f64, u: (f64, f64)) -> (f64, f64) {
    (100.0 * (east * u.0 + north * u.1), 100.0 * (east * u.1 - north * u.0).abs())
}

/// The DEM gradient of every cell, borrowed: rise per metre eastwards and
/// northwards (NaN on nodata cells).
#[derive(Debug, Clone, Copy)]
pub struct Gradient<'a> {
    /// Rise per metre eastwards.
    pub east: &'a [f64],
    /// Rise per metre northwards.
    pub north: &'a [f64],
}

/// The gradient and the limits a planner, the smoother and the metrics read.
#[derive(Debug, Clone, Copy)]
pub struct Heading<'a> {
    /// The DEM gradient.
    pub gradient: Gradient<'a>,
    /// The vehicle's limits.
    pub limits: HeadingLimits,
}

impl Heading<'_> {
    /// Checks the gradient's length against the map.
    ///
    /// # Errors
    /// [`crate::OffroadError::InvalidInput`] for a layer of the wrong length.
    pub fn validate(&self, shape: GridShape) -> Result<()> {
        shape.check_len("gradient east", self.gradient.east)?;
        shape.check_len("gradient north", self.gradient.north)?;
        if self.limits.roll_penalty.is_finite() && self.limits.roll_penalty >= 0.0 {
            Ok(())
        } else {
            Err(invalid(format!("roll_penalty must be >= 0, got {}", self.limits.roll_penalty)))
        }
    }

    /// `(pitch%, roll%)` of cell `i` for the unit heading `u`.
    #[inline]
    pub fn pitch_roll(&self, i: usize, u: (f64, f64)) -> (f64, f64) {
        pitch_roll(self.gradient.east[i], self.gradient.north[i], u)
    }

    /// True when driving cell `i` with heading `u` keeps every limit.
    #[inline]
    pub fn allows(&self, i: usize, u: (f64, f64)) -> bool {
        let (pitch, roll) = self.pitch_roll(i, u);
        !self.limits.violated(pitch, roll)
    }

    /// The roll penalty's extra rate on cell `i` for heading `u`:
    /// `roll_penalty·(roll%/100)²` (0 when off).
    #[inline]
    pub fn roll_rate(&self, i: usize, u: (f64, f64)) -> f64 {
        let p = self.limits.roll_penalty;
        if p > 0.0 {
            let cross = self.gradient.east[i] * u.1 - self.gradient.north[i] * u.0;
            p * cross * cross
        } else {
            0.0
        }
    }
}

/// The unit heading of the grid move `(dr, dc)` on cells of `dx × dy` metres
/// in the local frame (row +1 is south).
#[inline]
pub fn move_heading(dr: isize, dc: isize, dx: f64, dy: f64) -> (f64, f64) {
    let (x, y) = (dc as f64 * dx, -(dr as f64) * dy);
    let n = x.hypot(y);
    (x / n, y / n)
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values on hand-checkable inputs
mod tests {
    use super::*;

    #[test]
    fn pitch_and_roll_by_hand() {
        // A plane rising 30 % to the north.
        let (east, north) = (0.0, 0.3);
        let (p, r) = pitch_roll(east, north, (0.0, 1.0));
        assert!((p - 30.0).abs() < 1e-12 && r == 0.0, "up the ramp");
        let (p, r) = pitch_roll(east, north, (0.0, -1.0));
        assert!((p + 30.0).abs() < 1e-12 && r == 0.0, "down the ramp");
        let (p, r) = pitch_roll(east, north, (1.0, 0.0));
        assert!(p == 0.0 && (r - 30.0).abs() < 1e-12, "across it");
        let lim = HeadingLimits { max_roll_percent: Some(20.0), ..HeadingLimits::default() };
        assert!(!lim.violated(30.0, 0.0) && !lim.violated(-30.0, 0.0) && lim.violated(0.0, 30.0));
        assert!(lim.limits_on() && lim.is_on() && !HeadingLimits::default().is_on());
        let up =
            HeadingLimits { max_pitch_up_percent: Some(10.0), max_pitch_down_percent: Some(20.0), ..lim };
        assert!(up.violated(11.0, 0.0) && !up.violated(-19.0, 0.0) && up.violated(-21.0, 0.0));
        // North on 2 m × 1 m cells is row −1; a knight (−1, 2) heads east-north-east.
        assert_eq!(move_heading(-1, 0, 2.0, 1.0), (0.0, 1.0));
        let u = move_heading(-1, 2, 2.0, 1.0);
        assert!((u.0 - 4.0 / 17f64.sqrt()).abs() < 1e-15 && (u.1 - 1.0 / 17f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn the_roll_penalty_grows_with_the_square_of_the_roll() {
        let (east, north) = ([0.2], [0.0]);
        let h = Heading {
            gradient: Gradient { east: &east, north: &north },
            limits: HeadingLimits { roll_penalty: 50.0, ..HeadingLimits::default() },
        };
        assert!((h.roll_rate(0, (0.0, 1.0)) - 50.0 * 0.04).abs() < 1e-12);
        assert_eq!(h.roll_rate(0, (1.0, 0.0)), 0.0);
        assert!(h.validate(GridShape::new(1, 1)).is_ok());
        assert!(h.validate(GridShape::new(1, 2)).is_err());
    }
}

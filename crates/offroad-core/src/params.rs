//! Configuration as plain data (public fields and `Default`, so a config is
//! built, read and compared like any value): the cost model's parameters and
//! the vehicle, with the paper's values as defaults. Each struct has a frozen
//! Python dataclass twin with the same field names (`python/offroad/config.py`).

use crate::error::{bad_param, Result};

/// Surface code of open water (impassable, D3).
pub const WATER_CODE: u8 = 6;
/// Surface code of a rigid obstacle such as a tree block (impassable, D3).
pub const OBSTACLE_CODE: u8 = 7;

/// One row of the paper's Table 1: a surface class with its rolling
/// resistance range and uphill slope penalty `k0` (D3).
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceClass {
    /// Machine name, e.g. `"sand"`.
    pub name: String,
    /// Code used in surface rasters.
    pub code: u8,
    /// Lower end of the rolling resistance coefficient range.
    pub fr_min: f64,
    /// Upper end of the rolling resistance coefficient range.
    pub fr_max: f64,
    /// Slope penalty coefficient `k0` (Eq. 6), charged per metre of climb.
    pub k0: f64,
}

impl SurfaceClass {
    fn new(name: &str, code: u8, fr_min: f64, fr_max: f64, k0: f64) -> Self {
        Self { name: name.to_string(), code, fr_min, fr_max, k0 }
    }
}

/// The six classes of Table 1, codes 0–5 (water is 6, obstacle is 7).
pub fn paper_surfaces() -> Vec<SurfaceClass> {
    vec![
        SurfaceClass::new("smooth_gravel", 0, 0.005, 0.015, 5.0),
        SurfaceClass::new("compacted_gravel", 1, 0.02, 0.03, 12.0),
        SurfaceClass::new("washboard_gravel", 2, 0.03, 0.04, 23.0),
        SurfaceClass::new("firm_dirt", 3, 0.04, 0.05, 29.0),
        SurfaceClass::new("dirt", 4, 0.05, 0.15, 40.0),
        SurfaceClass::new("sand", 5, 0.15, 0.35, 110.0),
    ]
}

/// How slope is computed from the DEM (D2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SlopeMethod {
    /// The paper's 3×3 window, Eq. (2)–(5): row and column sums over 6·g.
    #[default]
    Paper,
    /// Horn's (1981) weighted 3×3 method, as GDAL uses.
    Horn,
}

impl SlopeMethod {
    /// Parses `"paper"` or `"horn"`.
    ///
    /// # Errors
    /// [`crate::OffroadError::UnknownName`] for any other name.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "paper" => Ok(Self::Paper),
            "horn" => Ok(Self::Horn),
            _ => Err(crate::OffroadError::UnknownName {
                kind: "slope_method",
                name: name.to_string(),
                choices: "paper, horn".to_string(),
            }),
        }
    }
}

/// Which undulation measure marks a cell as undulating (D5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UndulationMethod {
    /// The paper's σ: population standard deviation of the 3×3 window.
    #[default]
    Sigma,
    /// Residual standard deviation of a least-squares plane over the 3×3
    /// window: zero on any uniform slope, so it marks roughness only.
    Roughness,
}

impl UndulationMethod {
    /// Parses `"sigma"` or `"roughness"`.
    ///
    /// # Errors
    /// [`crate::OffroadError::UnknownName`] for any other name.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "sigma" => Ok(Self::Sigma),
            "roughness" => Ok(Self::Roughness),
            _ => Err(crate::OffroadError::UnknownName {
                kind: "undulation_method",
                name: name.to_string(),
                choices: "sigma, roughness".to_string(),
            }),
        }
    }
}

/// Parameters of the terrain cost model (Sec. 2, D2–D6).
#[derive(Debug, Clone, PartialEq)]
pub struct CostParams {
    /// `C` of Eq. (7): `P_surface = C·f_r`.
    pub c: f64,
    /// Repulsive intensity `k` of Eq. (8).
    pub k: f64,
    /// `ε` of Eq. (8), metres.
    pub epsilon: f64,
    /// Influence radius of impassable cells, metres (`ρ_obs`).
    pub rho_obs_m: f64,
    /// Influence radius of undulating cells, metres (`ρ_und`).
    pub rho_und_m: f64,
    /// Undulation threshold `T`, metres: a cell is undulating above it.
    pub undulation_threshold_m: f64,
    /// Cells steeper than this slope (%) are impassable.
    pub max_gradeability_percent: f64,
    /// Cells with elevation below this (m) are water; `None` turns it off.
    pub water_level_m: Option<f64>,
    /// The surface table (Table 1).
    pub surfaces: Vec<SurfaceClass>,
    /// Surface code used where no surface raster is given.
    pub default_surface: u8,
    /// Slope method (D2).
    pub slope_method: SlopeMethod,
    /// Undulation measure behind `undulating` (D5).
    pub undulation_method: UndulationMethod,
}

impl Default for CostParams {
    fn default() -> Self {
        Self {
            c: 100.0,
            k: 1.0,
            epsilon: 0.001,
            rho_obs_m: 20.0,
            rho_und_m: 8.0,
            undulation_threshold_m: 0.5,
            max_gradeability_percent: 40.0,
            water_level_m: None,
            surfaces: paper_surfaces(),
            default_surface: 3,
            slope_method: SlopeMethod::Paper,
            undulation_method: UndulationMethod::Sigma,
        }
    }
}

fn positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad_param(format!("{name} must be a finite positive number, got {v}")))
    }
}

fn non_negative(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad_param(format!("{name} must be a finite number >= 0, got {v}")))
    }
}

impl CostParams {
    /// Checks every value; the message names the first bad field.
    ///
    /// # Errors
    /// [`crate::OffroadError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        positive("c", self.c)?;
        non_negative("k", self.k)?;
        positive("epsilon", self.epsilon)?;
        positive("rho_obs_m", self.rho_obs_m)?;
        positive("rho_und_m", self.rho_und_m)?;
        non_negative("undulation_threshold_m", self.undulation_threshold_m)?;
        positive("max_gradeability_percent", self.max_gradeability_percent)?;
        if let Some(w) = self.water_level_m {
            if !w.is_finite() {
                return Err(bad_param(format!("water_level_m must be finite or None, got {w}")));
            }
        }
        if self.surfaces.is_empty() {
            return Err(bad_param("surfaces must hold at least one surface class"));
        }
        for (i, s) in self.surfaces.iter().enumerate() {
            if s.code == WATER_CODE || s.code == OBSTACLE_CODE {
                return Err(bad_param(format!(
                    "surface '{}' uses code {}, reserved for water ({WATER_CODE}) and obstacles ({OBSTACLE_CODE})",
                    s.name, s.code
                )));
            }
            if self.surfaces[..i].iter().any(|o| o.code == s.code) {
                return Err(bad_param(format!("surface code {} appears twice in surfaces", s.code)));
            }
            if !(s.fr_min.is_finite()
                && s.fr_max.is_finite()
                && s.fr_min > 0.0
                && s.fr_max < 1.0
                && s.fr_min <= s.fr_max)
            {
                return Err(bad_param(format!(
                    "surface '{}' needs 0 < fr_min <= fr_max < 1, got {}..{}",
                    s.name, s.fr_min, s.fr_max
                )));
            }
            non_negative(&format!("k0 of surface '{}'", s.name), s.k0)?;
        }
        if self.surface(self.default_surface).is_none() {
            return Err(bad_param(format!(
                "default_surface {} is not a code of the surface table",
                self.default_surface
            )));
        }
        Ok(())
    }

    /// The class with this code, if the table has it.
    pub fn surface(&self, code: u8) -> Option<&SurfaceClass> {
        self.surfaces.iter().find(|s| s.code == code)
    }
}

/// The vehicle (Sec. 3.4, 5, D8, D12, D13).
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    /// Track width in metres; the safety distance of D8 is half of it.
    pub width_m: f64,
    /// Wheelbase `L` in metres (steering angle = atan(L·κ)).
    pub wheelbase_m: f64,
    /// Maximum front-wheel steering angle, degrees.
    pub max_steering_deg: f64,
    /// Curvature limit `κ_max = 1/R_min`, 1/m.
    pub max_curvature_per_m: f64,
    /// Extra margin, metres, beyond half the width: a feasible path keeps
    /// [`Vehicle::required_clearance_m`] from every impassable cell's edges.
    pub safety_distance_m: f64,
    /// Steepest grade the vehicle may climb along its heading, percent
    /// (`None` = no limit, the paper's isotropic model).
    pub max_pitch_up_percent: Option<f64>,
    /// Steepest grade it may descend along its heading, percent (`None` = off).
    pub max_pitch_down_percent: Option<f64>,
    /// Steepest side slope (across its heading) it may cross, percent (`None` = off).
    pub max_roll_percent: Option<f64>,
    /// Extra cost per metre `roll_penalty·(roll%/100)²` on each crossed cell
    /// (0 = off).
    pub roll_penalty: f64,
}

impl Default for Vehicle {
    fn default() -> Self {
        Self {
            width_m: 2.0,
            wheelbase_m: 2.8,
            max_steering_deg: 35.0,
            max_curvature_per_m: 0.15,
            safety_distance_m: 0.0,
            max_pitch_up_percent: None,
            max_pitch_down_percent: None,
            max_roll_percent: None,
            roll_penalty: 0.0,
        }
    }
}

impl Vehicle {
    /// Checks every value; the message names the first bad field.
    ///
    /// # Errors
    /// [`crate::OffroadError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        positive("width_m", self.width_m)?;
        positive("wheelbase_m", self.wheelbase_m)?;
        positive("max_curvature_per_m", self.max_curvature_per_m)?;
        non_negative("safety_distance_m", self.safety_distance_m)?;
        for (name, limit) in [
            ("max_pitch_up_percent", self.max_pitch_up_percent),
            ("max_pitch_down_percent", self.max_pitch_down_percent),
            ("max_roll_percent", self.max_roll_percent),
        ] {
            if let Some(v) = limit {
                non_negative(name, v)?;
            }
        }
        non_negative("roll_penalty", self.roll_penalty)?;
        if !(self.max_steering_deg.is_finite() && self.max_steering_deg > 0.0 && self.max_steering_deg < 90.0)
        {
            return Err(bad_param(format!(
                "max_steering_deg must lie in (0, 90), got {}",
                self.max_steering_deg
            )));
        }
        let reachable = self.max_steering_deg.to_radians().tan() / self.wheelbase_m;
        if self.max_curvature_per_m > reachable * (1.0 + 1e-12) {
            return Err(bad_param(format!(
                "max_curvature_per_m {} exceeds what the steering allows: tan({} deg) / {} m = {reachable:.4}",
                self.max_curvature_per_m, self.max_steering_deg, self.wheelbase_m
            )));
        }
        Ok(())
    }

    /// The footprint's clearance, metres: `width_m/2 + safety_distance_m`, the
    /// least distance a feasible path keeps from the square of every
    /// impassable cell (the smoother's re-check, `min_clearance_m` of the
    /// metrics, and the hazard inflation of `PlanOptions::inflate_by_vehicle`).
    ///
    /// ```
    /// use offroad_core::params::Vehicle;
    /// let v = Vehicle { width_m: 3.0, safety_distance_m: 0.25, ..Vehicle::default() };
    /// assert_eq!(v.required_clearance_m(), 1.75);
    /// ```
    pub fn required_clearance_m(&self) -> f64 {
        0.5 * self.width_m + self.safety_distance_m
    }

    /// The heading-dependent limits of this vehicle ([`crate::heading`]).
    pub fn heading_limits(&self) -> crate::heading::HeadingLimits {
        crate::heading::HeadingLimits {
            max_pitch_up_percent: self.max_pitch_up_percent,
            max_pitch_down_percent: self.max_pitch_down_percent,
            max_roll_percent: self.max_roll_percent,
            roll_penalty: self.roll_penalty,
        }
    }

    /// The front-wheel steering angle (degrees) needed for curvature `kappa`.
    pub fn steering_deg(&self, kappa: f64) -> f64 {
        (self.wheelbase_m * kappa.abs()).atan().to_degrees()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        CostParams::default().validate().unwrap();
        Vehicle::default().validate().unwrap();
    }

    #[test]
    fn bad_values_are_named() {
        let p = CostParams { rho_obs_m: -1.0, ..CostParams::default() };
        assert!(p.validate().unwrap_err().to_string().contains("rho_obs_m"));
        let v = Vehicle { width_m: 0.0, ..Vehicle::default() };
        assert!(v.validate().unwrap_err().to_string().contains("width_m"));
        let v = Vehicle { safety_distance_m: -0.1, ..Vehicle::default() };
        assert!(v.validate().unwrap_err().to_string().contains("safety_distance_m"));
        let p = CostParams { default_surface: 9, ..CostParams::default() };
        assert!(p.validate().unwrap_err().to_string().contains("default_surface"));
    }
}

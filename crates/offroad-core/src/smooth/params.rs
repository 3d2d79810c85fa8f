//! The plain data of smoothing: which smoother ([`Smoother`]) and its
//! parameters ([`SmoothParams`], D12), read by every smoothing module.

use crate::error::{bad_param, OffroadError, Result};
use crate::grid::CellSize;

/// The automatic `sample_spacing_m` ([`SmoothParams::sample_spacing_m`] =
/// `None`): a quarter of the smaller cell side, `min(dx, dy) / 4`.
///
/// Why a quarter of a cell: every check between samples is exact whatever
/// the spacing (the cost is integrated over the cells each chord crosses,
/// the clearance is that of each chord less its distance to the curve, the
/// curvature is the exact maximum of each piece), and curves get closer
/// samples by their own bending ([`super::MAX_TURN_PER_SAMPLE_RAD`]); what
/// the spacing still decides is how finely the output resolves the map
/// along straight runs. Four samples per cell give every cell a straight
/// run crosses (down to a corner clipped by a quarter of a cell) a sample
/// inside it, and the bilinear elevation profile `z` several points per
/// cell; the output then grows with the number of cells the route crosses,
/// not with its length in metres (0.25 m on a 1 m lidar DEM, 7.5 m on a 30 m DEM,
/// about 230 m on a 30″ one).
///
/// ```
/// use offroad_core::grid::CellSize;
/// use offroad_core::smooth::auto_sample_spacing_m;
/// assert_eq!(auto_sample_spacing_m(CellSize::new(30.0, 20.0).unwrap()), 5.0);
/// ```
pub fn auto_sample_spacing_m(cell: CellSize) -> f64 {
    0.25 * cell.dx.min(cell.dy)
}

/// Which smoother to run after filtering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Smoother {
    /// The paper's one cubic per filtered segment (D12): G1, curvature jumps at joints.
    #[default]
    Bezier,
    /// Corner blends of two zero-end-curvature cubics: curvature continuous (G2).
    G2,
}

impl Smoother {
    /// Every smoother name.
    pub const NAMES: [&'static str; 2] = ["bezier", "g2"];

    /// Parses `"bezier"` or `"g2"`.
    ///
    /// # Errors
    /// [`OffroadError::UnknownName`] for any other name.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "bezier" => Ok(Self::Bezier),
            "g2" => Ok(Self::G2),
            _ => Err(OffroadError::UnknownName {
                kind: "smoother",
                name: name.to_string(),
                choices: Self::NAMES.join(", "),
            }),
        }
    }

    /// The smoother's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bezier => "bezier",
            Self::G2 => "g2",
        }
    }
}

impl std::str::FromStr for Smoother {
    type Err = OffroadError;
    fn from_str(s: &str) -> Result<Self> {
        Self::parse(s)
    }
}

/// Parameters of the smoothers (D12), with the paper's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothParams {
    /// Largest distance between consecutive output samples, metres; `None`
    /// (the default) = automatic, [`auto_sample_spacing_m`] of the map's
    /// cells. Curves are sampled closer still, so that the tangent turns by at
    /// most [`super::MAX_TURN_PER_SAMPLE_RAD`] between samples. (Before 0.2.0:
    /// a plain 0.1 m on every map.)
    pub sample_spacing_m: Option<f64>,
    /// First value of `α0 = β0` (Eq. 17–18).
    pub alpha_start: f64,
    /// Amount `α0` is lowered by after a failed check.
    pub alpha_step: f64,
    /// Smallest `α0` tried.
    pub alpha_min: f64,
    /// Deprecated since 0.2.0, without effect: every sample keeps the
    /// vehicle's footprint, `Vehicle::required_clearance_m`, from impassable
    /// cells' edges. Still accepted (and validated, `>= 0`) for
    /// compatibility; the Python dataclass warns on a non-default value.
    #[deprecated(
        since = "0.2.0",
        note = "the clearance is the vehicle's footprint, Vehicle::required_clearance_m"
    )]
    pub clearance_cells: f64,
    /// A piece's total terrain cost (the exact integral of `cost.rs`) may be
    /// at most this many times that of the polyline it replaces (before
    /// 0.2.0: its cost per metre): a Bézier factor or a G2 blend size above it
    /// is refused and the next, flatter or smaller, is tried. It also bounds
    /// the smoother's verdict the corner repair uses (docs/smoothing.md has
    /// the measured trade-off).
    pub cost_ratio_max: f64,
    /// G2: the first blend tried at a corner is sized for a peak curvature of
    /// this fraction of `κ_max` (or as large as the legs allow); it then
    /// shrinks while a check fails, down to the size `κ_max` itself needs.
    pub g2_start_kappa_fraction: f64,
    /// Run the corner repair between filtering and smoothing
    /// ([`super::repair_keys`]) in [`super::smooth_path`].
    pub repair_corners: bool,
}

#[allow(deprecated)] // the deprecated field still has its default
impl Default for SmoothParams {
    fn default() -> Self {
        Self {
            sample_spacing_m: None,
            alpha_start: 0.4,
            alpha_step: 0.05,
            alpha_min: 0.1,
            clearance_cells: 1.0,
            cost_ratio_max: 1.5,
            g2_start_kappa_fraction: 0.5,
            repair_corners: true,
        }
    }
}

impl SmoothParams {
    /// The sample spacing on cells of `cell`: `sample_spacing_m`, or
    /// [`auto_sample_spacing_m`] when it is `None`.
    pub fn spacing_for(&self, cell: CellSize) -> f64 {
        self.sample_spacing_m.unwrap_or_else(|| auto_sample_spacing_m(cell))
    }

    /// Checks every value; the message names the first bad field.
    ///
    /// # Errors
    /// [`OffroadError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad_param(format!("{name} must be a finite positive number, got {v}")))
            }
        };
        if let Some(spacing) = self.sample_spacing_m {
            pos("sample_spacing_m", spacing)?;
        }
        pos("alpha_start", self.alpha_start)?;
        pos("alpha_step", self.alpha_step)?;
        pos("alpha_min", self.alpha_min)?;
        if self.alpha_min > self.alpha_start {
            return Err(bad_param(format!(
                "alpha_min {} must not exceed alpha_start {}",
                self.alpha_min, self.alpha_start
            )));
        }
        #[allow(deprecated)] // accepted values stay those of 0.1
        let clearance_cells = self.clearance_cells;
        if !(clearance_cells.is_finite() && clearance_cells >= 0.0) {
            return Err(bad_param(format!("clearance_cells must be >= 0, got {clearance_cells}")));
        }
        if !(self.cost_ratio_max.is_finite() && self.cost_ratio_max >= 1.0) {
            return Err(bad_param(format!("cost_ratio_max must be >= 1, got {}", self.cost_ratio_max)));
        }
        if !(self.g2_start_kappa_fraction > 0.0 && self.g2_start_kappa_fraction <= 1.0) {
            return Err(bad_param(format!(
                "g2_start_kappa_fraction must lie in (0, 1], got {}",
                self.g2_start_kappa_fraction
            )));
        }
        Ok(())
    }
}

//! What the posterior compares: the six lab observations (UCS, T, c, φ, E, ν), read off the
//! lab by the diagnosis's noise model (`diagnose::compare::observe`: lab scatter of the mean,
//! measured or assumed), the same responses read off a DEM evaluation, each in the space it
//! is emulated in (log for the positive magnitudes), and the Gaussian likelihood with
//! variance lab² + seed scatter²/seeds + emulator variance.

use anyhow::{anyhow, Result};
use serde::{Deserialize, Serialize};

use crate::calibrate::evaluate::TestStats;
use crate::calibrate::measure::{self, Measured};
use crate::diagnose::compare::{observe, LabView};

/// A response of the virtual tests the posterior is conditioned on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Response {
    Ucs,
    Tensile,
    Cohesion,
    FrictionAngle,
    YoungsModulus,
    PoissonRatio,
}

pub const RESPONSES: [Response; 6] = [
    Response::Ucs,
    Response::Tensile,
    Response::Cohesion,
    Response::FrictionAngle,
    Response::YoungsModulus,
    Response::PoissonRatio,
];

impl Response {
    pub fn label(self) -> &'static str {
        match self {
            Response::Ucs => "UCS (MPa)",
            Response::Tensile => "T (MPa)",
            Response::Cohesion => "c (MPa)",
            Response::FrictionAngle => "φ (°)",
            Response::YoungsModulus => "E (GPa)",
            Response::PoissonRatio => "ν",
        }
    }
    /// The diagnosis's id of the matching observation.
    fn observation_id(self) -> &'static str {
        match self {
            Response::Ucs => "ucs_mean",
            Response::Tensile => "tensile_mean",
            Response::Cohesion => "cohesion",
            Response::FrictionAngle => "friction_angle",
            Response::YoungsModulus => "youngs_modulus",
            Response::PoissonRatio => "poisson_ratio",
        }
    }
    /// Emulated as ln(value): strengths and moduli scale multiplicatively with the knobs.
    pub fn is_log(self) -> bool {
        !matches!(self, Response::FrictionAngle | Response::PoissonRatio)
    }
    /// Value → emulated space.
    pub fn to_space(self, v: f64) -> f64 {
        if self.is_log() {
            v.ln()
        } else {
            v
        }
    }
    pub fn from_space(self, y: f64) -> f64 {
        if self.is_log() {
            y.exp()
        } else {
            y
        }
    }
    /// A standard deviation `sd` at value `v` → emulated space (delta method for logs).
    pub fn sd_to_space(self, sd: f64, v: f64) -> f64 {
        if self.is_log() {
            sd / v.abs()
        } else {
            sd
        }
    }
    /// The model's value and seed scatter off one evaluation.
    pub fn read(self, stats: &[TestStats]) -> Result<Measured> {
        match self {
            Response::Ucs => measure::ucs(stats),
            Response::Tensile => measure::tensile(stats),
            Response::Cohesion => Ok(measure::mohr_coulomb(stats)?.1),
            Response::FrictionAngle => Ok(measure::mohr_coulomb(stats)?.0),
            Response::YoungsModulus => measure::youngs_modulus(stats),
            Response::PoissonRatio => measure::poisson_ratio(stats),
        }
    }
}

/// One lab observation as the likelihood uses it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LabObs {
    pub response: Response,
    pub value: f64,
    /// Standard deviation of the lab value as an estimate (the diagnosis's `lab_sd`).
    pub sd: f64,
    pub source: String,
}

/// The lab observations the file supports, with the diagnosis's scatter. `stats` is any
/// evaluation of the full tests (the diagnosis reads the lab side only where the model
/// ran the matching test).
pub fn lab_observations(view: &LabView, stats: &[TestStats]) -> Vec<LabObs> {
    let obs = observe(view, stats);
    RESPONSES
        .iter()
        .filter_map(|&r| {
            let o = obs.iter().find(|o| o.id == r.observation_id())?;
            (o.measured.is_finite() && o.lab_sd.is_finite() && o.lab_sd > 0.0).then(|| LabObs {
                response: r,
                value: o.measured,
                sd: o.lab_sd,
                source: o.lab_source.clone(),
            })
        })
        .collect()
}

/// The emulated-space value and one-seed scatter of each response at one evaluation.
pub fn responses(stats: &[TestStats], which: &[Response]) -> Result<Vec<(f64, f64)>> {
    which
        .iter()
        .map(|&r| {
            let m = r.read(stats).map_err(|e| anyhow!("{}: {e:#}", r.label()))?;
            if !(m.value.is_finite() && (!r.is_log() || m.value > 0.0)) {
                return Err(anyhow!("{}: the model gave {}", r.label(), m.value));
            }
            Ok((r.to_space(m.value), r.sd_to_space(m.std, m.value)))
        })
        .collect()
}

/// One term of the log likelihood: N(lab | emulated mean, lab² + seed²/K + emulator var).
pub fn log_normal(lab: f64, mean: f64, var: f64) -> f64 {
    -0.5 * (lab - mean).powi(2) / var - 0.5 * var.ln()
}

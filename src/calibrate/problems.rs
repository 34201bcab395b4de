//! The calibration's argmin problems: a knob (which micro-parameters a solver
//! moves, knob.rs), a target (a lab property with its tolerance band) and the virtual
//! tests that measure it. The cost is the relative miss, zero inside the band
//! max(tolerance, model noise), so no solver chases the model's own noise.

use std::sync::Mutex;

use anyhow::Result;
use argmin::core::{CostFunction, Error};
use serde::{Deserialize, Serialize};

use super::evaluate::{Evaluator, TestStats};
pub use super::knob::{set_strengths, Knob, STRENGTH_STD_FRACTION};
use super::measure::{self, Measured};
use super::virtual_tests::VirtualTest;
use crate::params::MicroParams;

/// A macro property the model must reproduce.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    YoungsModulus,
    PoissonRatio,
    Ucs,
    FrictionAngle,
    Tensile,
    /// Crack-closure toe of the UCS curves: initial tangent (0–10 % of peak) / E50.
    ToeRatio,
}

impl Quantity {
    pub fn label(self) -> &'static str {
        match self {
            Quantity::YoungsModulus => "E (GPa)",
            Quantity::PoissonRatio => "ν",
            Quantity::Ucs => "UCS (MPa)",
            Quantity::FrictionAngle => "φ (°)",
            Quantity::Tensile => "T (MPa)",
            Quantity::ToeRatio => "toe ratio",
        }
    }
    /// Read the quantity off an evaluation's statistics.
    pub fn read(self, stats: &[TestStats]) -> Result<Measured> {
        match self {
            Quantity::YoungsModulus => measure::youngs_modulus(stats),
            Quantity::PoissonRatio => measure::poisson_ratio(stats),
            Quantity::Ucs => measure::ucs(stats),
            Quantity::FrictionAngle => Ok(measure::mohr_coulomb(stats)?.0),
            Quantity::Tensile => measure::tensile(stats),
            Quantity::ToeRatio => measure::toe_ratio(stats),
        }
    }
}

/// Lab value and the relative tolerance it is matched to (at least the model noise).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Target {
    pub quantity: Quantity,
    pub value: f64,
    pub rel_tol: f64,
    /// Widen the band to the model's standard error (off only when the targets
    /// were made on the very samples the calibration uses).
    pub within_noise: bool,
}

impl Target {
    /// Band within which the model counts as matching: max(rel_tol·|target|, sem of the model).
    pub fn band(&self, m: &Measured) -> f64 {
        let tol = self.rel_tol * self.value.abs();
        if self.within_noise {
            tol.max(m.sem)
        } else {
            tol
        }
    }
    /// Relative miss, 0 inside the band.
    pub fn residual(&self, m: &Measured) -> f64 {
        let d = m.value - self.value;
        if d.abs() <= self.band(m) {
            0.0
        } else {
            d / self.value.abs()
        }
    }
}

/// One evaluated point of a 1-D problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    pub x: f64,
    pub measured: Measured,
    pub residual: f64,
}

/// Match one quantity by moving one knob: residual(x) for a root finder.
pub struct MatchProblem<'a> {
    pub eval: &'a Evaluator<'a>,
    pub base: MicroParams,
    pub knob: Knob,
    pub tests: Vec<VirtualTest>,
    pub target: Target,
    pub probes: Mutex<Vec<Probe>>,
}

impl<'a> MatchProblem<'a> {
    pub fn params_at(&self, x: f64) -> MicroParams {
        let mut p = self.base.clone();
        self.knob.apply(&mut p, x);
        p
    }
    /// Evaluate at x (recorded in `probes`).
    pub fn probe(&self, x: f64) -> Result<Probe> {
        let stats = self.eval.evaluate(&self.params_at(x), &self.tests)?;
        let measured = self.target.quantity.read(&stats)?;
        let pr = Probe {
            x,
            measured,
            residual: self.target.residual(&measured),
        };
        self.probes.lock().unwrap().push(pr.clone());
        Ok(pr)
    }
    /// The probe closest to the target so far.
    pub fn best(&self) -> Option<Probe> {
        self.probes
            .lock()
            .unwrap()
            .iter()
            .min_by(|a, b| a.residual.abs().partial_cmp(&b.residual.abs()).unwrap())
            .cloned()
    }
}

impl CostFunction for MatchProblem<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, x: &f64) -> Result<f64, Error> {
        Ok(self.probe(*x)?.residual)
    }
}

/// A joint problem over several knobs (the polish: σ̄c, τ̄c, μ against UCS, T and φ):
/// the sum of squared relative misses.
pub struct SimplexProblem<'a> {
    pub eval: &'a Evaluator<'a>,
    pub base: MicroParams,
    pub knobs: Vec<Knob>,
    /// The physical box of each coordinate, open below, closed above: outside it the
    /// cost is a wall the simplex turns back from.
    pub bounds: Vec<(f64, f64)>,
    pub tests: Vec<VirtualTest>,
    pub targets: Vec<Target>,
    /// (x, sum of squared residuals, measured values in target order)
    pub probes: Mutex<Vec<(Vec<f64>, f64, Vec<Measured>)>>,
}

impl<'a> SimplexProblem<'a> {
    pub fn params_at(&self, x: &[f64]) -> MicroParams {
        let mut p = self.base.clone();
        for (k, &v) in self.knobs.iter().zip(x) {
            k.apply(&mut p, v);
        }
        p
    }
}

impl CostFunction for SimplexProblem<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        if x.iter()
            .zip(&self.bounds)
            .any(|(v, b)| !(*v > b.0) || *v > b.1)
        {
            return Ok(1e6);
        }
        let stats = self.eval.evaluate(&self.params_at(x), &self.tests)?;
        let mut j = 0.0;
        let mut ms = Vec::new();
        for t in &self.targets {
            let m = t.quantity.read(&stats)?;
            j += t.residual(&m).powi(2);
            ms.push(m);
        }
        self.probes.lock().unwrap().push((x.clone(), j, ms));
        Ok(j)
    }
}

//! What a calibration is asked for: the lab targets, the driver's settings, and the virtual
//! tests the targets call for. Read by the plan (plan.rs) and the driver that runs it
//! (driver.rs), which re-exports them.

use anyhow::{anyhow, Result};
use serde::{Deserialize, Serialize};

use super::model::Model;
use super::virtual_tests::VirtualTest;
use crate::measured::MacroProps;
use crate::params::MicroParams;

/// Lab targets of a calibration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Targets {
    pub youngs_modulus_gpa: f64,
    pub poisson_ratio: f64,
    pub ucs_mpa: f64,
    /// None when the lab has no triaxial tests.
    pub friction_angle_deg: Option<f64>,
    pub tensile_mpa: Option<f64>,
    /// Confinements of the virtual triaxial tests, MPa (the lab's).
    pub confinements_mpa: Vec<f64>,
    /// Mean crack-closure toe ratio of the lab's UCS curves, for the families that fit it
    /// (`Model::CrackClosure`); None otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub toe_ratio: Option<f64>,
}

impl Targets {
    pub fn from_macro(m: &MacroProps) -> Result<Targets> {
        let need = |o: &Option<crate::measured::Stat>, what: &str| {
            o.as_ref()
                .map(|s| s.mean)
                .ok_or_else(|| anyhow!("the lab file gives no {what}; calibration needs it"))
        };
        Ok(Targets {
            youngs_modulus_gpa: need(
                &m.youngs_modulus_gpa,
                "Young's modulus (property youngs_modulus_gpa or UCS curves)",
            )?,
            poisson_ratio: need(
                &m.poisson_ratio,
                "Poisson's ratio (property poisson_ratio or UCS curves with lateral strain)",
            )?,
            ucs_mpa: need(&m.ucs_mpa, "UCS test")?,
            friction_angle_deg: m.mohr_coulomb.as_ref().map(|f| f.friction_angle_deg),
            tensile_mpa: m.tensile_mpa.as_ref().map(|s| s.mean),
            confinements_mpa: m.triaxial_peaks_mpa.iter().map(|(s3, _)| *s3).collect(),
            toe_ratio: None,
        })
    }
}

/// Settings of the driver (not of the virtual lab).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriverConfig {
    /// Starting micro-parameters (also fixes everything not calibrated).
    pub start: MicroParams,
    /// Relative tolerance of each match; the model noise widens it where larger.
    pub rel_tol: f64,
    /// Widen each tolerance to the model's standard error over seeds (default true).
    pub within_noise: bool,
    /// Passes of the whole sequence (1)–(5), repeated while E or ν drift.
    pub max_passes: usize,
    /// Rounds of stages 1–2 within a pass.
    pub max_elastic_rounds: usize,
    /// Solver iterations per 1-D stage.
    pub max_iters: u64,
    /// Nelder–Mead iterations of the polish (0: no polish).
    pub polish_iters: u64,
    /// Stage 5 and the polish read φ from UCS + every lab confinement (true) or from
    /// UCS + the highest confinement only (false, the default: a triaxial costs 1.3–1.6
    /// UCS tests, and the two ends of the σ3 range fix the Mohr–Coulomb slope; the
    /// check stages always report φ over every confinement).
    pub friction_all_confinements: bool,
    /// Bond strength used for "very high" in stages 1–3, MPa.
    pub elastic_strength_mpa: f64,
    /// Search ranges.
    pub modulus_range_gpa: (f64, f64),
    pub ratio_range: (f64, f64),
    pub strength_range_mpa: (f64, f64),
    pub friction_range: (f64, f64),
    /// The model family (its start switches are applied by the caller; its plan changes here).
    #[serde(default)]
    pub model: Model,
}

impl Default for DriverConfig {
    fn default() -> Self {
        DriverConfig {
            start: MicroParams::paper_table4(),
            rel_tol: 0.02,
            within_noise: true,
            max_passes: 3,
            max_elastic_rounds: 3,
            max_iters: 10,
            polish_iters: 8,
            friction_all_confinements: false,
            elastic_strength_mpa: 1e6,
            modulus_range_gpa: (0.01, 1000.0),
            // kr ≥ 1: shear springs stiffer than normal ones are not a physical contact
            // (genesis v4 with its bonding gap gives ν ≈ 0.18 at kr = 1, L/Dmin 15, so ν of
            // most rocks is reachable; where it is not, the stage reports the closest)
            ratio_range: (1.0, 10.0),
            strength_range_mpa: (0.01, 1000.0),
            friction_range: (0.05, 3.0),
            model: Model::ParallelBond,
        }
    }
}

/// The tests that give the full macro picture at one parameter set.
pub fn full_tests(t: &Targets) -> Vec<VirtualTest> {
    let mut v = compression_tests(t);
    if t.tensile_mpa.is_some() {
        v.push(VirtualTest::brazilian());
    }
    v
}

fn compression_tests(t: &Targets) -> Vec<VirtualTest> {
    let mut v = vec![VirtualTest::ucs()];
    v.extend(
        t.confinements_mpa
            .iter()
            .map(|&s| VirtualTest::triaxial_mpa(s)),
    );
    v
}

/// The tests stage 5 and the polish read φ from: UCS plus all confinements, or
/// plus the highest only (see `DriverConfig::friction_all_confinements`).
pub fn friction_tests(t: &Targets, all: bool) -> Vec<VirtualTest> {
    let max = t.confinements_mpa.iter().cloned().fold(f64::NAN, f64::max);
    if all || max.is_nan() {
        return compression_tests(t);
    }
    vec![VirtualTest::ucs(), VirtualTest::triaxial_mpa(max)]
}

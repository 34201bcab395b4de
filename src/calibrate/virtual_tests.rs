//! The calibration's view of the virtual laboratory: which test to run, what
//! it returns, and the trait the driver calls. The DEM-backed implementation
//! (`DemLab`, in `dem_backend.rs`) runs `virtual_lab`; the driver knows only this trait.

use serde::{Deserialize, Serialize};

use crate::measured::Curve;
use crate::params::MicroParams;

/// A virtual test as the calibration asks for it. Stresses in MPa.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum VirtualTest {
    /// UCS loaded only to a small axial strain (bonds made unbreakable by the
    /// caller): E and ν without paying for a failure.
    Elastic,
    /// Unconfined compression to failure.
    Ucs,
    /// Conventional triaxial, σ2 = σ3.
    Triaxial { sigma3_mpa: f64 },
    /// True triaxial, σ2 ≥ σ3 (the diagnosis re-simulates true-triaxial lab rows).
    TrueTriaxial { sigma2_mpa: f64, sigma3_mpa: f64 },
    /// Brazilian disc.
    Brazilian,
}

impl VirtualTest {
    /// Short label for tables and histories.
    pub fn label(&self) -> String {
        match self {
            VirtualTest::Elastic => "elastic".into(),
            VirtualTest::Ucs => "ucs".into(),
            VirtualTest::Triaxial { sigma3_mpa } => format!("triaxial σ3={sigma3_mpa}"),
            VirtualTest::TrueTriaxial {
                sigma2_mpa,
                sigma3_mpa,
            } => format!("true triaxial σ2={sigma2_mpa} σ3={sigma3_mpa}"),
            VirtualTest::Brazilian => "brazilian".into(),
        }
    }
    /// Confinement σ3, MPa (0 for UCS-like tests).
    pub fn sigma3_mpa(&self) -> f64 {
        match self {
            VirtualTest::Triaxial { sigma3_mpa } => *sigma3_mpa,
            VirtualTest::TrueTriaxial { sigma3_mpa, .. } => *sigma3_mpa,
            _ => 0.0,
        }
    }
}

/// What one virtual test on one sample seed gave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Peak axial stress (Brazilian: peak 2P/(πDt)), MPa.
    pub peak_mpa: f64,
    /// Tangent E at 50 % of the peak, GPa (None where the test gives none, e.g. Brazilian).
    pub youngs_modulus_gpa: Option<f64>,
    /// Tangent ν at 50 % of the peak.
    pub poisson_ratio: Option<f64>,
    pub cracks_tension: usize,
    pub cracks_shear: usize,
    /// DEM steps the test took.
    pub steps: u64,
    /// Wall time of the run, s (0 when it came from the checkpoint).
    pub wall_s: f64,
    /// Why the loading stopped (e.g. post_peak_drop, strain_limit).
    pub stop: String,
    /// The stress–strain curve, thinned to a few hundred points.
    pub curve: Curve,
}

/// Runs virtual tests. Implementations must be deterministic: same params,
/// test and seed → same outcome.
pub trait VirtualLab: Sync {
    /// Run `test` on the sample of `seed` with `params`.
    fn run(&self, params: &MicroParams, test: &VirtualTest, seed: u64) -> anyhow::Result<Outcome>;
    /// Everything besides params, test and seed that changes an outcome
    /// (resolution, sample size, loading rate...): part of the checkpoint key.
    fn fingerprint(&self) -> String;
    /// Sample resolution L/Dmin.
    fn resolution(&self) -> f64;
}

/// Keep at most `max` points of a curve, evenly by index, always keeping the peak and the ends.
pub fn thin_curve(c: &Curve, max: usize) -> Curve {
    let n = c.len();
    if n <= max || max < 3 {
        return c.clone();
    }
    let ipk = c
        .axial_stress_mpa
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |a, (i, &s)| if s > a.1 { (i, s) } else { a })
        .0;
    let mut idx: Vec<usize> = (0..max).map(|k| k * (n - 1) / (max - 1)).collect();
    idx.push(ipk);
    idx.sort_unstable();
    idx.dedup();
    Curve {
        axial_strain: idx.iter().map(|&i| c.axial_strain[i]).collect(),
        axial_stress_mpa: idx.iter().map(|&i| c.axial_stress_mpa[i]).collect(),
        lateral_strain: c
            .lateral_strain
            .as_ref()
            .map(|l| idx.iter().map(|&i| l[i]).collect()),
    }
}

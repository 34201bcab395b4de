//! What a virtual test returns: readings (peak by walls and by measurement
//! spheres, E, ν, tensile strength), the full curve, the crack log and run
//! statistics. Plain serde data; the CLI writes it as the summary JSON.

use serde::{Deserialize, Serialize};

use super::spec::{RunOptions, SampleSpec, TestSpec};

/// One recorded point of the axial-loading stage. Strains compression positive
/// (lateral extension is negative), stresses compression positive, Pa.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    pub step: u64,
    /// Axial (z) strain from the start of axial loading; Brazilian: platen displacement / D.
    pub axial_strain: f64,
    /// Strain along x (σ3 direction).
    pub strain_x: f64,
    /// Strain along y (σ2 direction).
    pub strain_y: f64,
    /// Mean lateral strain (strain_x + strain_y)/2.
    pub lateral_strain: f64,
    /// Axial stress by the wall method (mean platen force / current area);
    /// Brazilian: 2P/(πDt).
    pub axial_stress_pa: f64,
    /// Wall stress on the x walls (σ3), Pa; 0 with free faces.
    pub stress_x_pa: f64,
    /// Wall stress on the y walls (σ2), Pa.
    pub stress_y_pa: f64,
    /// Measurement sphere σzz; Brazilian: −σxx at the disc centre (tension positive).
    pub sphere_axial_pa: f64,
    pub sphere_x_pa: f64,
    pub sphere_y_pa: f64,
    /// Cumulative cracks by mode.
    pub cracks_tension: usize,
    pub cracks_shear: usize,
    /// Mean of the two platen forces, N (the Brazilian P).
    #[serde(default)]
    pub platen_force_n: f64,
    /// Strains x, y, z (compression positive) of the least-squares affine fit to the core
    /// balls' displacements (`core_strain`); 0 where not measured (Brazilian).
    #[serde(default)]
    pub core_strain: [f64; 3],
}

/// A bond break, in the form the stereonet and reports use.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrackRecord {
    pub position_m: [f64; 3],
    /// Unit crack normal (the bond axis).
    pub normal: [f64; 3],
    pub tensile: bool,
    pub radius_m: f64,
    /// Axial strain when it broke.
    pub strain: f64,
    pub step: u64,
}

/// Why the axial loading stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Stress fell below stop_fraction × peak after the peak.
    PostPeakDrop,
    /// max_axial_strain reached.
    StrainLimit,
    /// max_steps reached.
    StepLimit,
}

pub use crate::measured::curve::CurveReading;

/// Crack counts by mode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CrackCounts {
    pub tension: usize,
    pub shear: usize,
}

impl CrackCounts {
    pub fn total(&self) -> usize {
        self.tension + self.shear
    }
    /// Shear cracks over tensile cracks (∞ → f64::INFINITY, 0/0 → 0).
    pub fn shear_to_tension(&self) -> f64 {
        match (self.shear, self.tension) {
            (0, _) => 0.0,
            (s, 0) => s as f64 * f64::INFINITY,
            (s, t) => s as f64 / t as f64,
        }
    }
}

/// The prepared sample as tested.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleInfo {
    pub balls: usize,
    pub contacts: usize,
    pub bonds: usize,
    /// Box (cube) or bounding (disc) size after relaxation, m.
    pub size_m: [f64; 3],
    pub porosity: f64,
    pub rmin_m: f64,
    /// Whether the packed geometry came from the cache.
    pub from_cache: bool,
    /// Packing statistics of the core, 2 Dmin in from the faces (genesis geometry).
    #[serde(default)]
    pub core: super::genesis::CoreStats,
    /// Mean bonds per core ball as bonded for this test (the bonding gap included).
    #[serde(default)]
    pub core_bond_coordination: f64,
    /// Floaters grown into contact at genesis, and floaters left and removed.
    #[serde(default)]
    pub floaters_grown: usize,
    #[serde(default)]
    pub floaters_removed: usize,
}

/// Everything a test returns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestResult {
    pub test: TestSpec,
    pub sample: SampleSpec,
    pub options: RunOptions,
    pub sample_info: SampleInfo,
    /// Peak axial stress σ1 by the wall method, Pa (Brazilian: peak 2P/(πDt)).
    pub peak_stress_pa: f64,
    /// Peak by the measurement sphere, Pa (σzz; Brazilian: −σxx at the centre).
    pub sphere_peak_stress_pa: f64,
    /// Axial strain at the wall peak.
    pub peak_axial_strain: f64,
    /// Reported Young's modulus: the tangent at 50 % of peak, Pa.
    pub young_modulus_pa: f64,
    pub young_modulus_secant_pa: f64,
    /// Reported Poisson ratio: the tangent at 50 % of peak.
    pub poisson_ratio: f64,
    pub poisson_ratio_secant: f64,
    /// Brazilian tensile strength σt = 2P/(πDt), Pa; None for the other tests.
    pub tensile_strength_pa: Option<f64>,
    /// Mean platen force at the wall peak, N (Brazilian: the P of σt = 2P/(πDt)).
    #[serde(default)]
    pub peak_platen_force_n: f64,
    /// Cracks up to the peak and up to the end.
    pub cracks_at_peak: CrackCounts,
    pub cracks_total: CrackCounts,
    pub stop_reason: StopReason,
    pub curve: Vec<CurvePoint>,
    pub cracks: Vec<CrackRecord>,
    /// Steps of the test (confinement + axial loading; genesis and relaxation excluded).
    pub steps: u64,
    /// Steps spent installing micro-parameters, bonding and relaxing.
    pub preparation_steps: u64,
    pub dt_s: f64,
    /// Platen speed (each platen), m/s, in the (density-scaled) simulation time.
    pub platen_speed_m_s: f64,
    pub wall_time_s: f64,
    /// E and ν read the same way (tangent at 50 %) from the core-ball strain fit instead of
    /// the platens and faces; 0 where not measured.
    #[serde(default)]
    pub young_modulus_core_pa: f64,
    #[serde(default)]
    pub poisson_ratio_core: f64,
    /// How `young_modulus_pa` and `poisson_ratio` were read (the tangent; secants beside).
    #[serde(default)]
    pub moduli_method: String,
    /// VTK frames written (RunOptions::vtk_dir), in order.
    #[serde(default)]
    pub vtk_files: Vec<std::path::PathBuf>,
}

impl TestResult {
    /// The loading curve as a measured curve (axial strain, σ1 in MPa, and the lateral
    /// strain except for the Brazilian test), as a lab file would hold it.
    pub fn measured_curve(&self) -> crate::measured::Curve {
        crate::measured::Curve {
            axial_strain: self.curve.iter().map(|p| p.axial_strain).collect(),
            axial_stress_mpa: self.curve.iter().map(|p| p.axial_stress_pa / 1e6).collect(),
            lateral_strain: (!self.test.needs_disc())
                .then(|| self.curve.iter().map(|p| p.lateral_strain).collect()),
        }
    }
}

/// What `young_modulus_pa` / `poisson_ratio` are.
pub const MODULI_METHOD: &str = "tangent at 50 % of peak: least-squares slope over the pre-peak points between 40 % and 60 % of the peak stress increment (secant from the start of axial loading to 50 % also reported)";

/// Result of the quasi-static check: the same test at half the loading rate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RateCheck {
    pub peak_pa: f64,
    pub peak_half_rate_pa: f64,
    /// (peak_half − peak) / peak.
    pub relative_change: f64,
    pub passed_2_percent: bool,
}

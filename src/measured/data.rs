//! Plain data types of a laboratory file: what was measured on one rock.
//! Stresses in MPa (compression positive), lengths in mm, loads in kN, as a
//! lab sheet gives them; converted to SI only where the engine needs it.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Kind of a compression test on a prismatic specimen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CompressionKind {
    /// Unconfined: σ2 = σ3 = 0.
    Ucs,
    /// Conventional triaxial: σ2 = σ3 > 0.
    Triaxial,
    /// True triaxial: σ2 ≥ σ3, σ2 ≠ σ3 in general.
    TrueTriaxial,
}

/// A measured stress–strain curve (compression positive: axial strain is
/// shortening, lateral strain is negative when the specimen bulges).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    pub axial_strain: Vec<f64>,
    pub axial_stress_mpa: Vec<f64>,
    /// Same length as `axial_strain` when measured.
    pub lateral_strain: Option<Vec<f64>>,
}

impl Curve {
    pub fn len(&self) -> usize {
        self.axial_strain.len()
    }
    pub fn is_empty(&self) -> bool {
        self.axial_strain.is_empty()
    }
}

/// One UCS, triaxial or true-triaxial test: confinement and peak.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CompressionTest {
    pub id: String,
    pub kind: CompressionKind,
    pub sigma3_mpa: f64,
    pub sigma2_mpa: f64,
    /// Peak axial stress σ1.
    pub sigma1_peak_mpa: f64,
    pub curve: Option<Curve>,
    /// Line of the test row in its file (for messages).
    pub line: u64,
}

/// One Brazilian (indirect tension) test on a disc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BrazilianTest {
    pub id: String,
    pub diameter_mm: f64,
    pub thickness_mm: f64,
    /// Failure load Pmax.
    pub load_kn: f64,
    /// σt as reported by the lab, if given (checked against 2P/(πDt)).
    pub tensile_reported_mpa: Option<f64>,
    pub line: u64,
}

impl BrazilianTest {
    /// σt = 2P/(πDt), MPa (kN and mm in: 1 kN/mm² = 1000 MPa).
    pub fn tensile_mpa(&self) -> f64 {
        2.0 * self.load_kn * 1000.0 / (std::f64::consts::PI * self.diameter_mm * self.thickness_mm)
    }
}

/// Everything measured on one rock.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LabData {
    /// Rock name (the `name` property, else the file stem); names the report folder.
    pub name: String,
    pub source_file: PathBuf,
    /// Free-text description of the specimens (e.g. "cube").
    pub specimen: Option<String>,
    /// Edge of the cubic (or height of the prismatic) specimen, mm.
    pub sample_size_mm: Option<f64>,
    pub compression: Vec<CompressionTest>,
    pub brazilian: Vec<BrazilianTest>,
    /// Reported Young's modulus values, GPa (one per row; several give a scatter).
    pub youngs_modulus_gpa: Vec<f64>,
    /// Reported Poisson's ratio values.
    pub poisson_ratio: Vec<f64>,
    /// Reported bulk density values, kg/m³.
    pub density_kg_m3: Vec<f64>,
    /// Each `property` row in file order: (name, line), for messages.
    #[serde(default)]
    pub property_lines: Vec<(String, u64)>,
    /// Plausibility findings run with anyway (`--allow-implausible`), for the report.
    #[serde(default)]
    pub overridden: Vec<String>,
}

impl LabData {
    pub fn ucs_tests(&self) -> impl Iterator<Item = &CompressionTest> {
        self.compression
            .iter()
            .filter(|t| t.kind == CompressionKind::Ucs)
    }
    pub fn triaxial_tests(&self) -> impl Iterator<Item = &CompressionTest> {
        self.compression
            .iter()
            .filter(|t| t.kind == CompressionKind::Triaxial)
    }
    /// Distinct confinements σ3 > 0 of the conventional triaxial tests, ascending.
    pub fn triaxial_confinements_mpa(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.triaxial_tests().map(|t| t.sigma3_mpa).collect();
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        v
    }
}

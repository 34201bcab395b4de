//! What a virtual test is asked to do: the sample (shape, size, resolution,
//! seed), the loading path, and run options (loading rate, stop rule, cache).
//! Plain serde data so calibration and the campaign can store and replay runs.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// Default resolution L/Dmin for quick work: ≈ 1,500 balls in a cube, a UCS in seconds.
pub const DEFAULT_RESOLUTION: f64 = 15.0;
/// Coarsest Brazilian disc, D/Dmin. Below it the disc is a handful of balls across:
/// genesis can fail (D/Dmin 10, seed 1: the servo never reaches the isotropic stress)
/// and σt scatters from 0.19 to 1.75 MPa over six seeds at the same parameters.
pub const MIN_DISC_RESOLUTION: f64 = 15.0;
/// The paper's resolution: 160 mm cube, Dmin = 2.7 mm (≈ 103,663 balls).
pub const PAPER_RESOLUTION: f64 = 160.0 / 2.7;
/// Auto loading rate: strain per step = this / resolution (2e-7 at L/Dmin = 15). A wave
/// crosses the sample in a number of steps proportional to the resolution, so this keeps the
/// strain applied per crossing, and with it the departure from quasi-static loading, fixed.
pub const AUTO_RATE_CONSTANT: f64 = 3e-6;
/// Auto curve-recording interval, in axial strain.
pub const RECORD_STRAIN: f64 = 5e-5;
/// The paper's radius ratio Rmax/Rmin.
pub const PAPER_RADIUS_RATIO: f64 = 1.66;

/// Sample geometry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum SampleShape {
    /// Cube of side `side_m` (σ1 along z).
    Cube { side_m: f64 },
    /// Disc of diameter `diameter_m` and thickness `thickness_m`; axis along y, loaded along z.
    Disc { diameter_m: f64, thickness_m: f64 },
}

impl SampleShape {
    /// The length the resolution refers to: cube side or disc diameter.
    pub fn size_m(&self) -> f64 {
        match *self {
            SampleShape::Cube { side_m } => side_m,
            SampleShape::Disc { diameter_m, .. } => diameter_m,
        }
    }
}

/// A sample: shape, resolution = size / Dmin (Dmin = 2·Rmin), Rmax/Rmin, seed of the packing.
/// Same spec → same packed geometry (cached on disk and in memory).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleSpec {
    pub shape: SampleShape,
    /// Cube side (or disc diameter) over the smallest ball diameter Dmin.
    pub resolution: f64,
    /// Rmax / Rmin; radii are uniform in [Rmin, ratio·Rmin].
    pub radius_ratio: f64,
    pub seed: u64,
}

impl SampleSpec {
    /// The paper's 160 mm cube at a given resolution L/Dmin.
    pub fn cube(side_m: f64, resolution: f64, seed: u64) -> Self {
        Self {
            shape: SampleShape::Cube { side_m },
            resolution,
            radius_ratio: PAPER_RADIUS_RATIO,
            seed,
        }
    }
    /// A Brazilian disc of diameter D and thickness D/2.
    pub fn disc(diameter_m: f64, resolution: f64, seed: u64) -> Self {
        Self {
            shape: SampleShape::Disc {
                diameter_m,
                thickness_m: 0.5 * diameter_m,
            },
            resolution,
            radius_ratio: PAPER_RADIUS_RATIO,
            seed,
        }
    }
    /// Smallest ball radius Rmin = size / (2·resolution).
    pub fn rmin_m(&self) -> f64 {
        self.shape.size_m() / (2.0 * self.resolution)
    }
    /// Check the spec; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        match self.shape {
            SampleShape::Cube { side_m } => {
                if !(side_m.is_finite() && side_m > 0.0) {
                    return Err(format!("sample side_m must be positive, got {side_m}"));
                }
            }
            SampleShape::Disc {
                diameter_m,
                thickness_m,
            } => {
                if !(diameter_m.is_finite() && diameter_m > 0.0) {
                    return Err(format!(
                        "sample diameter_m must be positive, got {diameter_m}"
                    ));
                }
                if !(thickness_m.is_finite() && thickness_m > 0.0 && thickness_m <= diameter_m) {
                    return Err(format!(
                        "sample thickness_m must be in (0, diameter], got {thickness_m}"
                    ));
                }
            }
        }
        if !(self.resolution.is_finite() && (3.0..=200.0).contains(&self.resolution)) {
            return Err(format!(
                "sample resolution (size/Dmin) must be in [3, 200], got {}",
                self.resolution
            ));
        }
        if !(self.radius_ratio.is_finite() && (1.0..=5.0).contains(&self.radius_ratio)) {
            return Err(format!(
                "sample radius_ratio must be in [1, 5], got {}",
                self.radius_ratio
            ));
        }
        Ok(())
    }
}

/// The loading path. Stresses compression positive, Pa. σ1 is along z, σ2 along y, σ3 along x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum TestSpec {
    /// Unconfined compression: z platens at constant velocity, lateral faces free.
    Ucs,
    /// Conventional triaxial: σ2 = σ3 = `confining_pa` held by servo walls.
    Triaxial { confining_pa: f64 },
    /// True triaxial (the paper's path): hydrostatic to σ3, then σ1 = σ2 raised to σ2,
    /// then axial strain control with σ2 (y walls) and σ3 (x walls) servo-held.
    TrueTriaxial { sigma2_pa: f64, sigma3_pa: f64 },
    /// Brazilian: a disc between two z platens, σt = 2P/(πDt).
    Brazilian,
}

impl TestSpec {
    /// Short name used in file names and the CLI.
    pub fn name(&self) -> &'static str {
        match self {
            TestSpec::Ucs => "ucs",
            TestSpec::Triaxial { .. } => "triaxial",
            TestSpec::TrueTriaxial { .. } => "true-triaxial",
            TestSpec::Brazilian => "brazilian",
        }
    }
    /// (σ2, σ3) held during axial loading, Pa.
    pub fn lateral_stresses_pa(&self) -> (f64, f64) {
        match *self {
            TestSpec::Ucs | TestSpec::Brazilian => (0.0, 0.0),
            TestSpec::Triaxial { confining_pa } => (confining_pa, confining_pa),
            TestSpec::TrueTriaxial {
                sigma2_pa,
                sigma3_pa,
            } => (sigma2_pa, sigma3_pa),
        }
    }
    /// Check the spec against the sample shape.
    pub fn validate(&self, sample: &SampleSpec) -> Result<(), String> {
        let (s2, s3) = self.lateral_stresses_pa();
        if !(s2.is_finite() && s3.is_finite() && s3 >= 0.0 && s2 >= s3) {
            return Err(format!(
                "lateral stresses must satisfy σ2 ≥ σ3 ≥ 0, got σ2 = {s2} Pa, σ3 = {s3} Pa"
            ));
        }
        match (self, sample.shape) {
            (TestSpec::Brazilian, SampleShape::Cube { .. }) => {
                Err("the Brazilian test needs a disc sample (SampleShape::Disc)".into())
            }
            (TestSpec::Brazilian, _) => Ok(()),
            (_, SampleShape::Disc { .. }) => {
                Err(format!("the {} test needs a cube sample", self.name()))
            }
            _ => Ok(()),
        }
    }
}

/// Options that are not material or sample parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RunOptions {
    /// Axial strain per time step during axial loading (both platens together): the loading
    /// rate in step units, which is what quasi-static behaviour depends on (density scaling
    /// only relabels time). None = auto: AUTO_RATE_CONSTANT / resolution (2e-7 at L/Dmin = 15),
    /// so the number of wave crossings before the peak stays the same at every resolution.
    pub strain_per_step: Option<f64>,
    /// Mass (and inertia) scaling factor for quasi-static runs; reported. Default 1 = off.
    pub density_scale: f64,
    /// Record a curve point every this many steps of axial loading. None = auto: every
    /// RECORD_STRAIN of axial strain.
    pub record_every: Option<u64>,
    /// Post-peak stop: stop when the stress (above its value at the start of axial
    /// loading) falls below this fraction of its peak.
    pub stop_fraction: f64,
    /// Stop at this axial strain whatever happens (Brazilian: platen displacement / D).
    pub max_axial_strain: f64,
    /// Hard cap on the steps of a whole test (genesis excluded).
    pub max_steps: u64,
    /// Servo gain fraction χ (< 1).
    pub servo_chi: f64,
    /// Folder of the on-disk sample cache; None = memory cache only.
    pub cache_dir: Option<PathBuf>,
    /// Measurement-sphere radius as a fraction of the sample's half-size.
    pub sphere_radius_fraction: f64,
    /// Show a progress bar (on a terminal only).
    pub progress: bool,
    /// Write VTK frames (particles, pairs, cracks; `dem::vtk`) of the axial stage into this
    /// folder: one at its start, one every `vtk_every_strain`, one at the stop. None = off.
    pub vtk_dir: Option<PathBuf>,
    /// Axial strain between VTK frames.
    pub vtk_every_strain: f64,
    /// Loading-rate schedule: the platens move this many times faster while the sample is
    /// still elastic and go back to `strain_per_step` for the rest of the test at the first
    /// sign of damage (run.rs `leave_fast`). 1 = off (constant rate).
    pub fast_elastic_factor: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            strain_per_step: None,
            density_scale: 1.0,
            record_every: None,
            stop_fraction: 0.8,
            max_axial_strain: 0.03,
            max_steps: 2_000_000,
            servo_chi: 0.5,
            cache_dir: Some(PathBuf::from("cache/samples")),
            sphere_radius_fraction: 0.6,
            progress: false,
            vtk_dir: None,
            vtk_every_strain: 1e-3,
            fast_elastic_factor: 1.0,
        }
    }
}

impl RunOptions {
    /// Check the options; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(v) = self.strain_per_step {
            if !(v.is_finite() && (1e-10..=1e-3).contains(&v)) {
                return Err(format!(
                    "run option strain_per_step must be in [1e-10, 1e-3], got {v}"
                ));
            }
        }
        let checks = [
            ("density_scale", self.density_scale, 1e-6, 1e12),
            ("stop_fraction", self.stop_fraction, 0.0, 1.0),
            ("max_axial_strain", self.max_axial_strain, 1e-5, 0.5),
            ("servo_chi", self.servo_chi, 1e-6, 1.0),
            (
                "sphere_radius_fraction",
                self.sphere_radius_fraction,
                0.05,
                1.0,
            ),
            ("vtk_every_strain", self.vtk_every_strain, 1e-6, 0.5),
            ("fast_elastic_factor", self.fast_elastic_factor, 1.0, 16.0),
        ];
        for (name, v, lo, hi) in checks {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(format!(
                    "run option {name} must be in [{lo}, {hi}], got {v}"
                ));
            }
        }
        if self.record_every == Some(0) {
            return Err("run option record_every must be ≥ 1".into());
        }
        Ok(())
    }

    /// The loading rate used for a sample: the explicit one or the auto rate.
    pub fn strain_per_step_for(&self, sample: &SampleSpec) -> f64 {
        self.strain_per_step
            .unwrap_or(AUTO_RATE_CONSTANT / sample.resolution)
    }

    /// Steps between curve points for a loading rate.
    pub fn record_every_for(&self, strain_per_step: f64) -> u64 {
        self.record_every
            .unwrap_or(((RECORD_STRAIN / strain_per_step).round() as u64).max(1))
    }
}

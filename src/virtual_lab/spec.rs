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

/// The smallest resolution (size / Dmin) a command runs: below it a cube holds a few dozen
/// balls, every one touching a wall, and no core to read a modulus in.
pub const MIN_WORKING_RESOLUTION: f64 = 5.0;

/// A loading rate above this many times the automatic one (AUTO_RATE_CONSTANT / resolution)
/// is no longer quasi-static: the peak rises with the rate (at 1e-3 it doubles).
pub const QUASI_STATIC_RATE_FACTOR: f64 = 10.0;

/// Refuse a loading rate past the quasi-static limit at `resolution`, unless `allow_dynamic`.
pub fn check_quasi_static(rate: f64, resolution: f64, allow_dynamic: bool) -> Result<(), String> {
    let limit = QUASI_STATIC_RATE_FACTOR * AUTO_RATE_CONSTANT / resolution;
    if rate > limit && !allow_dynamic {
        return Err(format!(
            "--strain-per-step {rate:e} is past the quasi-static limit {limit:.2e} at resolution {resolution} ({QUASI_STATIC_RATE_FACTOR}× the automatic rate): the peak would rise with the rate; pass --allow-dynamic to run it anyway"
        ));
    }
    Ok(())
}

/// Refuse a resolution below the working minimum.
pub fn check_working_resolution(opt: &str, r: f64) -> Result<(), String> {
    if r < MIN_WORKING_RESOLUTION {
        return Err(format!(
            "{opt} {r} is below the working minimum {MIN_WORKING_RESOLUTION}: the sample would have no core of balls away from the walls, and its E, ν and peak would be the walls'"
        ));
    }
    Ok(())
}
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

/// Which test at which stresses: the one definition, used by the virtual lab, the
/// calibration and the campaign. Compression positive, Pa; σ1 is along z, σ2 along y, σ3
/// along x. Its derived serde form is in Pa (`{"kind": "triaxial", "confining_pa": 1.128e6}`,
/// the campaign's record keys); files a user writes use the MPa form ([`TestSpecMpa`]).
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

/// MPa → Pa at the edges. A plain product, as the records and the calibration's runs were
/// always keyed (a decimal shift would move some stresses by an ulp and recompute them).
pub fn mpa_to_pa(mpa: f64) -> f64 {
    mpa * 1e6
}

/// Pa → MPa, exact inverse of [`mpa_to_pa`] for every stress a person writes: of the doubles
/// that `mpa_to_pa` maps onto `pa` (×1e6 can map two neighbours onto one value) it returns
/// the one with the shortest decimal form, so 1.11 MPa comes back as 1.11 and a test's MPa
/// JSON, label and checkpoint key stay what was written.
pub fn pa_to_mpa(pa: f64) -> f64 {
    let y = pa / 1e6;
    if !y.is_finite() {
        return y;
    }
    // The preimages lie within an ulp or two of the quotient.
    let mut best = (usize::MAX, y);
    let mut c = y.next_down().next_down();
    for _ in 0..5 {
        if mpa_to_pa(c) == pa {
            let len = format!("{c}").len();
            if len < best.0 || (len == best.0 && c == y) {
                best = (len, c);
            }
        }
        c = c.next_up();
    }
    best.1
}

impl TestSpec {
    /// Every kind, with zero stresses: the list names and kinds are looked up in.
    pub const KINDS: [TestSpec; 4] = [
        TestSpec::Ucs,
        TestSpec::Triaxial { confining_pa: 0.0 },
        TestSpec::TrueTriaxial {
            sigma2_pa: 0.0,
            sigma3_pa: 0.0,
        },
        TestSpec::Brazilian,
    ];
    /// The CLI names, as `rockfit simulate` takes them.
    pub const NAMES: [&'static str; 4] = ["ucs", "triaxial", "true-triaxial", "brazilian"];

    /// Conventional triaxial at σ2 = σ3 = `sigma3_mpa`.
    pub fn triaxial_mpa(sigma3_mpa: f64) -> Self {
        TestSpec::Triaxial {
            confining_pa: mpa_to_pa(sigma3_mpa),
        }
    }
    /// True triaxial at (σ2, σ3), MPa.
    pub fn true_triaxial_mpa(sigma2_mpa: f64, sigma3_mpa: f64) -> Self {
        TestSpec::TrueTriaxial {
            sigma2_pa: mpa_to_pa(sigma2_mpa),
            sigma3_pa: mpa_to_pa(sigma3_mpa),
        }
    }
    /// Short name used in file names and the CLI (`true-triaxial`).
    pub fn name(&self) -> &'static str {
        match self {
            TestSpec::Ucs => Self::NAMES[0],
            TestSpec::Triaxial { .. } => Self::NAMES[1],
            TestSpec::TrueTriaxial { .. } => Self::NAMES[2],
            TestSpec::Brazilian => Self::NAMES[3],
        }
    }
    /// The JSON `kind` tag (`true_triaxial`), in both serde forms.
    pub fn kind(&self) -> &'static str {
        match self {
            TestSpec::Ucs => "ucs",
            TestSpec::Triaxial { .. } => "triaxial",
            TestSpec::TrueTriaxial { .. } => "true_triaxial",
            TestSpec::Brazilian => "brazilian",
        }
    }
    /// The kind of a CLI name, stresses zero (None: no such test).
    pub fn from_name(name: &str) -> Option<TestSpec> {
        Self::KINDS.into_iter().find(|t| t.name() == name)
    }
    /// The same kind at other stresses, MPa: σ3 for triaxial, σ2 (default σ3) and σ3 for
    /// true triaxial; ignored by the unconfined tests.
    pub fn at_mpa(&self, sigma2_mpa: Option<f64>, sigma3_mpa: f64) -> TestSpec {
        match self {
            TestSpec::Triaxial { .. } => Self::triaxial_mpa(sigma3_mpa),
            TestSpec::TrueTriaxial { .. } => {
                Self::true_triaxial_mpa(sigma2_mpa.unwrap_or(sigma3_mpa), sigma3_mpa)
            }
            t => *t,
        }
    }
    /// File-name-safe label with the stresses in MPa: `ucs`, `triaxial_1.128`,
    /// `true_triaxial_<σ3>_<σ2>`, `brazilian` (study rows and campaign record names).
    pub fn label(&self) -> String {
        let m = TestSpecMpa::from(*self);
        match self {
            TestSpec::Triaxial { .. } => format!("triaxial_{:.3}", m.sigma3()),
            TestSpec::TrueTriaxial { .. } => {
                format!("true_triaxial_{:.3}_{:.3}", m.sigma3(), m.sigma2())
            }
            _ => self.kind().into(),
        }
    }
    /// Label for tables and histories, stresses as written: `triaxial σ3=1.11`.
    pub fn caption(&self) -> String {
        let m = TestSpecMpa::from(*self);
        match self {
            TestSpec::Triaxial { .. } => format!("triaxial σ3={}", m.sigma3()),
            TestSpec::TrueTriaxial { .. } => {
                format!("true triaxial σ2={} σ3={}", m.sigma2(), m.sigma3())
            }
            _ => self.kind().into(),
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
    /// σ2, MPa (0 for the unconfined tests).
    pub fn sigma2_mpa(&self) -> f64 {
        pa_to_mpa(self.lateral_stresses_pa().0)
    }
    /// σ3, MPa (0 for the unconfined tests).
    pub fn sigma3_mpa(&self) -> f64 {
        pa_to_mpa(self.lateral_stresses_pa().1)
    }
    /// σ3 of a conventional test (UCS 0, triaxial), MPa: a point of a Mohr–Coulomb envelope.
    /// None for true triaxial and Brazilian tests.
    pub fn conventional_sigma3_mpa(&self) -> Option<f64> {
        matches!(self, TestSpec::Ucs | TestSpec::Triaxial { .. }).then(|| self.sigma3_mpa())
    }
    /// Whether the test runs on a disc (Brazilian) rather than a cube.
    pub fn needs_disc(&self) -> bool {
        matches!(self, TestSpec::Brazilian)
    }
    /// Check the stresses: σ2 ≥ σ3 ≥ 0, finite.
    pub fn check_stresses(&self) -> Result<(), String> {
        let (s2, s3) = self.lateral_stresses_pa();
        if !(s2.is_finite() && s3.is_finite() && s3 >= 0.0 && s2 >= s3) {
            return Err(format!(
                "test {}: stresses must satisfy σ2 ≥ σ3 ≥ 0, got σ2 = {} MPa, σ3 = {} MPa",
                self.kind(),
                pa_to_mpa(s2),
                pa_to_mpa(s3)
            ));
        }
        Ok(())
    }
    /// Check the spec against the sample shape.
    pub fn validate(&self, sample: &SampleSpec) -> Result<(), String> {
        self.check_stresses()?;
        match (self.needs_disc(), sample.shape) {
            (true, SampleShape::Cube { .. }) => Err(format!(
                "the {} test needs a disc sample (SampleShape::Disc)",
                self.name()
            )),
            (false, SampleShape::Disc { .. }) => {
                Err(format!("the {} test needs a cube sample", self.name()))
            }
            _ => Ok(()),
        }
    }
}

/// The MPa form of a [`TestSpec`], as people write it and reports keep it:
/// `{"kind": "ucs"}`, `{"kind": "triaxial", "sigma3_mpa": 1.128}`,
/// `{"kind": "true_triaxial", "sigma3_mpa": 1.128, "sigma2_mpa": 2.256}`, `{"kind": "brazilian"}`.
/// A wire struct, not a second list of kinds: it is converted to and from `TestSpec` on
/// load ([`TryFrom`], which rejects a kind's missing or foreign fields and bad stresses) and
/// on save. `confining_mpa` is the older study files' spelling of a triaxial's σ3.
/// Use it through `#[serde(with = "crate::virtual_lab::spec::mpa")]` (or `mpa::vec`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestSpecMpa {
    pub kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma3_mpa: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma2_mpa: Option<f64>,
    #[serde(default, skip_serializing)]
    pub confining_mpa: Option<f64>,
}

impl TestSpecMpa {
    fn sigma3(&self) -> f64 {
        self.sigma3_mpa.unwrap_or(0.0)
    }
    fn sigma2(&self) -> f64 {
        self.sigma2_mpa.unwrap_or(0.0)
    }
    /// The fields given, by name (for the messages).
    fn given(&self) -> Vec<&'static str> {
        [
            ("sigma3_mpa", self.sigma3_mpa),
            ("sigma2_mpa", self.sigma2_mpa),
            ("confining_mpa", self.confining_mpa),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.map(|_| n))
        .collect()
    }
}

impl From<TestSpec> for TestSpecMpa {
    fn from(t: TestSpec) -> Self {
        let (s2, s3) = t.lateral_stresses_pa();
        let (sigma3_mpa, sigma2_mpa) = match t {
            TestSpec::Ucs | TestSpec::Brazilian => (None, None),
            TestSpec::Triaxial { .. } => (Some(pa_to_mpa(s3)), None),
            TestSpec::TrueTriaxial { .. } => (Some(pa_to_mpa(s3)), Some(pa_to_mpa(s2))),
        };
        TestSpecMpa {
            kind: t.kind().into(),
            sigma3_mpa,
            sigma2_mpa,
            confining_mpa: None,
        }
    }
}

impl TryFrom<TestSpecMpa> for TestSpec {
    type Error = String;
    fn try_from(w: TestSpecMpa) -> Result<TestSpec, String> {
        let Some(kind) = TestSpec::KINDS.into_iter().find(|t| t.kind() == w.kind) else {
            let kinds: Vec<String> = TestSpec::KINDS
                .iter()
                .map(|t| format!("`{}`", t.kind()))
                .collect();
            return Err(format!(
                "unknown test kind `{}`, expected one of {}",
                w.kind,
                kinds.join(", ")
            ));
        };
        let given = w.given();
        let allowed: &[&str] = match kind {
            TestSpec::Ucs | TestSpec::Brazilian => &[],
            TestSpec::Triaxial { .. } => &["sigma3_mpa", "confining_mpa"],
            TestSpec::TrueTriaxial { .. } => &["sigma3_mpa", "sigma2_mpa"],
        };
        if let Some(f) = given.iter().find(|f| !allowed.contains(f)) {
            return Err(format!(
                "unknown field `{f}` for test `{}` (it takes {})",
                w.kind,
                if allowed.is_empty() {
                    "no stresses".to_string()
                } else {
                    allowed
                        .iter()
                        .map(|a| format!("`{a}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                }
            ));
        }
        let need = |v: Option<f64>, name: &str| {
            v.ok_or_else(|| format!("test `{}` needs field `{name}` (MPa)", w.kind))
        };
        let t = match kind {
            TestSpec::Triaxial { .. } => {
                if w.sigma3_mpa.is_some() && w.confining_mpa.is_some() {
                    return Err(format!(
                        "test `{}`: give `sigma3_mpa` or its older name `confining_mpa`, not both",
                        w.kind
                    ));
                }
                TestSpec::triaxial_mpa(need(w.sigma3_mpa.or(w.confining_mpa), "sigma3_mpa")?)
            }
            TestSpec::TrueTriaxial { .. } => TestSpec::true_triaxial_mpa(
                need(w.sigma2_mpa, "sigma2_mpa")?,
                need(w.sigma3_mpa, "sigma3_mpa")?,
            ),
            t => t,
        };
        t.check_stresses()?;
        Ok(t)
    }
}

/// Serde adapter: a [`TestSpec`] field in its MPa form (`#[serde(with = "…::spec::mpa")]`).
pub mod mpa {
    use super::{TestSpec, TestSpecMpa};
    use serde::{de::Error, Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(t: &TestSpec, s: S) -> Result<S::Ok, S::Error> {
        TestSpecMpa::from(*t).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<TestSpec, D::Error> {
        TestSpec::try_from(TestSpecMpa::deserialize(d)?).map_err(D::Error::custom)
    }

    /// The same for a list of tests.
    pub mod vec {
        use super::{TestSpec, TestSpecMpa};
        use serde::{de::Error, Deserialize, Deserializer, Serialize, Serializer};

        pub fn serialize<S: Serializer>(t: &[TestSpec], s: S) -> Result<S::Ok, S::Error> {
            let w: Vec<TestSpecMpa> = t.iter().map(|&t| t.into()).collect();
            w.serialize(s)
        }
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<TestSpec>, D::Error> {
            Vec::<Wire>::deserialize(d).map(|v| v.into_iter().map(|w| w.0).collect())
        }

        /// One element, converted as it is read, so a bad test is reported at its own line.
        struct Wire(TestSpec);
        impl<'de> Deserialize<'de> for Wire {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Wire, D::Error> {
                TestSpec::try_from(TestSpecMpa::deserialize(d)?)
                    .map(Wire)
                    .map_err(D::Error::custom)
            }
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
    /// Loading-rate schedule of the compression tests (UCS, triaxial, true-triaxial; the
    /// Brazilian test keeps its constant rate): the platens move this many times faster
    /// while the sample is still elastic and go back to `strain_per_step` for the rest of
    /// the test at the first sign of damage (run.rs `fast_end`). 1 = constant rate.
    pub fast_elastic_factor: f64,
    /// The middle stage of the three-stage schedule: when the fast stage ended on the bend
    /// of a test with σ3 > 0, the platens move this many times faster than
    /// `strain_per_step` until the chord modulus falls below `MID_TANGENT_DROP` of the fast
    /// stage's median (the peak is near), then at the set rate (run.rs). 1 = off (two
    /// stages). Never faster than the fast stage (`mid_rate`): `fast_elastic_factor` 1 is
    /// the constant rate.
    pub mid_rate_factor: f64,
    /// UCS only: before loading, the two platens are servoed to this axial stress (Pa) and
    /// the test starts from there, as a lab seats its platens under a small load
    /// (`DEFAULT_SEAT_STRESS_PA`). 0 = off: the platens start touching the outermost ball,
    /// and a face with relief (0.1–1 % of Rmin after the release in `specimen::prepare`)
    /// meets them at a few balls, which reads as a toe (docs/virtual_lab.md, genesis v5).
    pub seat_stress_pa: f64,
}

/// The default loading-rate schedule factor (RunOptions::fast_elastic_factor). On because
/// `rockfit bench --time-to-solution 15,30 --fast-elastic 4` checks it on 3 seeds of each
/// compression test: the peak moves < 2 % against the constant rate and at half the
/// schedule's rate (reports/performance).
pub const DEFAULT_FAST_ELASTIC: f64 = 4.0;

/// The default seating stress of a UCS test's platens (RunOptions::seat_stress_pa), 50 kPa
/// (1 % of the paper's UCS, the isotropic stress of genesis). On because it takes the toe
/// ratio from 0.31–0.95 (seeds 1–10 of both genesis schedules, L/Dmin 10) to 0.95–1.03
/// while the peaks move ±0.03 MPa; 200 kPa overshoots. It also closes the nearest gaps of
/// gapped contacts, so their toe reads weaker (docs/virtual_lab.md, genesis v5).
pub const DEFAULT_SEAT_STRESS_PA: f64 = 5e4;

/// The default middle-stage factor (RunOptions::mid_rate_factor). On because
/// `rockfit bench --time-to-solution 15,30` checks it on 3 seeds of each compression test
/// (reports/performance) and the true-triaxial test at L/Dmin 59.3 moves its peak −0.40 %
/// at half the rate (README, Speed).
pub const DEFAULT_MID_RATE: f64 = 4.0;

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
            fast_elastic_factor: DEFAULT_FAST_ELASTIC,
            mid_rate_factor: DEFAULT_MID_RATE,
            seat_stress_pa: DEFAULT_SEAT_STRESS_PA,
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
            ("mid_rate_factor", self.mid_rate_factor, 1.0, 16.0),
            ("seat_stress_pa", self.seat_stress_pa, 0.0, 1e8),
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

    /// A `--fast-elastic` value of a command line, checked as `validate` checks the option
    /// (the one range), the message naming the flag.
    pub fn check_fast_elastic_flag(factor: f64) -> anyhow::Result<()> {
        RunOptions {
            fast_elastic_factor: factor,
            ..RunOptions::default()
        }
        .validate()
        .map_err(|e| anyhow::anyhow!("--fast-elastic (1 = constant rate): {e}"))
    }

    /// A `--mid-rate` value of a command line, checked the same way.
    pub fn check_mid_rate_flag(factor: f64) -> anyhow::Result<()> {
        RunOptions {
            mid_rate_factor: factor,
            ..RunOptions::default()
        }
        .validate()
        .map_err(|e| anyhow::anyhow!("--mid-rate (1 = off): {e}"))
    }

    /// The middle stage's factor as run: at most the fast stage's.
    pub fn mid_rate(&self) -> f64 {
        self.mid_rate_factor.min(self.fast_elastic_factor)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The middle stage's factor is part of the options' encoding (the campaign's record
    /// keys), and a factor outside [1, 16] is refused, naming the field.
    #[test]
    fn mid_rate_is_encoded_and_checked() {
        let text = serde_json::to_string(&RunOptions::default()).unwrap();
        assert!(text.contains("\"mid_rate_factor\":4.0"), "{text}");
        let off = RunOptions {
            mid_rate_factor: 1.0,
            ..RunOptions::default()
        };
        let back: RunOptions = serde_json::from_str(&serde_json::to_string(&off).unwrap()).unwrap();
        assert_eq!(back, off);
        let bad = RunOptions {
            mid_rate_factor: 0.5,
            ..RunOptions::default()
        };
        assert!(bad.validate().unwrap_err().contains("mid_rate_factor"));
    }

    fn all() -> Vec<TestSpec> {
        vec![
            TestSpec::Ucs,
            TestSpec::triaxial_mpa(1.128),
            TestSpec::true_triaxial_mpa(2.256, 1.11),
            TestSpec::Brazilian,
        ]
    }

    #[derive(Debug, Serialize, Deserialize)]
    struct One(#[serde(with = "mpa")] TestSpec);

    /// As a study file holds its tests.
    #[derive(Debug, Deserialize)]
    struct Many {
        #[serde(with = "mpa::vec")]
        #[allow(dead_code)]
        tests: Vec<TestSpec>,
    }

    #[test]
    fn each_test_round_trips_through_its_mpa_json() {
        let texts = [
            r#"{"kind":"ucs"}"#,
            r#"{"kind":"triaxial","sigma3_mpa":1.128}"#,
            r#"{"kind":"true_triaxial","sigma3_mpa":1.11,"sigma2_mpa":2.256}"#,
            r#"{"kind":"brazilian"}"#,
        ];
        for (t, text) in all().into_iter().zip(texts) {
            assert_eq!(serde_json::to_string(&One(t)).unwrap(), text);
            assert_eq!(serde_json::from_str::<One>(text).unwrap().0, t, "{text}");
            // the Pa form (campaign record keys) round-trips too and carries the same tag
            let pa = serde_json::to_value(t).unwrap();
            assert_eq!(pa["kind"], t.kind());
            assert_eq!(serde_json::from_value::<TestSpec>(pa).unwrap(), t);
        }
        // SI inside: the MPa edge multiplies, as the stored keys always did
        assert_eq!(
            serde_json::to_string(&TestSpec::triaxial_mpa(1.128)).unwrap(),
            format!(
                r#"{{"kind":"triaxial","confining_pa":{}}}"#,
                serde_json::to_string(&(1.128f64 * 1e6)).unwrap()
            )
        );
        // the older study-file spelling of a triaxial's σ3
        let old: One =
            serde_json::from_str(r#"{"kind":"triaxial","confining_mpa":1.128}"#).unwrap();
        assert_eq!(old.0, TestSpec::triaxial_mpa(1.128));
    }

    #[test]
    fn stray_foreign_and_missing_fields_are_refused_by_name() {
        let bad = [
            (r#"{"kind":"ucs","colour":1}"#, "unknown field `colour`"),
            (
                r#"{"kind":"brazilian","colour":1}"#,
                "unknown field `colour`",
            ),
            (
                r#"{"kind":"triaxial","sigma3_mpa":1,"colour":1}"#,
                "unknown field `colour`",
            ),
            (
                r#"{"kind":"true_triaxial","sigma3_mpa":1,"sigma2_mpa":2,"colour":1}"#,
                "unknown field `colour`",
            ),
            (
                r#"{"kind":"ucs","sigma3_mpa":1}"#,
                "unknown field `sigma3_mpa` for test",
            ),
            (
                r#"{"kind":"brazilian","sigma2_mpa":1}"#,
                "unknown field `sigma2_mpa` for test",
            ),
            (
                r#"{"kind":"triaxial","sigma3_mpa":1,"sigma2_mpa":2}"#,
                "unknown field `sigma2_mpa` for test",
            ),
            (
                r#"{"kind":"true_triaxial","confining_mpa":1,"sigma2_mpa":2}"#,
                "unknown field `confining_mpa` for test",
            ),
            (
                r#"{"kind":"triaxial","sigma3_mpa":1,"confining_mpa":1}"#,
                "not both",
            ),
            (r#"{"kind":"triaxial"}"#, "needs field `sigma3_mpa`"),
            (
                r#"{"kind":"true_triaxial","sigma3_mpa":1}"#,
                "needs field `sigma2_mpa`",
            ),
            (r#"{"kind":"shear"}"#, "unknown test kind `shear`"),
            (r#"{"kind":"triaxial","sigma3_mpa":-1}"#, "σ2 ≥ σ3 ≥ 0"),
            (
                r#"{"kind":"true_triaxial","sigma3_mpa":2,"sigma2_mpa":1}"#,
                "σ2 ≥ σ3 ≥ 0",
            ),
            (r#"{"sigma3_mpa":1}"#, "missing field `kind`"),
        ];
        for (text, needle) in bad {
            let e = serde_json::from_str::<One>(text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
            // in a file, at the line of the test
            let file = format!("{{\n\"tests\": [\n{{\"kind\": \"ucs\"}},\n{text}]}}");
            let e = serde_json::from_str::<Many>(&file).unwrap_err().to_string();
            assert!(e.contains(needle) && e.contains("line 4"), "{text}: {e}");
        }
    }

    #[test]
    fn mpa_edge_is_exact_for_written_stresses() {
        // every stress with up to 4 decimals up to 30 MPa, and random 13-digit ones to 500 MPa
        for k in 0..300_000u32 {
            let x: f64 = format!("{}.{:04}", k / 10_000, k % 10_000).parse().unwrap();
            assert_eq!(pa_to_mpa(mpa_to_pa(x)), x, "{x}");
        }
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..20_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let x: f64 = format!("{:.12e}", (s >> 11) as f64 / (1u64 << 53) as f64 * 500.0)
                .parse()
                .unwrap();
            assert_eq!(pa_to_mpa(mpa_to_pa(x)), x, "{x}");
            assert_eq!(TestSpec::triaxial_mpa(x).sigma3_mpa(), x);
        }
    }

    #[test]
    fn names_kinds_and_labels() {
        for (t, n) in TestSpec::KINDS.iter().zip(TestSpec::NAMES) {
            assert_eq!(t.name(), n);
            assert_eq!(TestSpec::from_name(n), Some(*t));
            assert_eq!(serde_json::to_value(t).unwrap()["kind"], t.kind());
        }
        let labels: Vec<String> = all().iter().map(TestSpec::label).collect();
        assert_eq!(
            labels,
            [
                "ucs",
                "triaxial_1.128",
                "true_triaxial_1.110_2.256",
                "brazilian"
            ]
        );
        assert_eq!(TestSpec::triaxial_mpa(1.11).caption(), "triaxial σ3=1.11");
        assert_eq!(TestSpec::Ucs.conventional_sigma3_mpa(), Some(0.0));
        assert_eq!(
            TestSpec::triaxial_mpa(2.5).conventional_sigma3_mpa(),
            Some(2.5)
        );
        assert_eq!(
            TestSpec::true_triaxial_mpa(2.0, 1.0).conventional_sigma3_mpa(),
            None
        );
        assert_eq!(
            TestSpec::from_name("true-triaxial")
                .unwrap()
                .at_mpa(None, 3.0),
            TestSpec::true_triaxial_mpa(3.0, 3.0)
        );
    }
}

//! `rockfit simulate`'s arguments: their syntax, defaults and help; the checks are the
//! library's (`rockfit::virtual_lab::command::validate`).

use std::path::PathBuf;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use rockfit::virtual_lab::command::SimulateOptions;
use rockfit::virtual_lab::TestSpec;

/// Arguments of `rockfit simulate`.
#[derive(clap::Args, Debug, Clone)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Which test (its stresses come from --sigma3-mpa / --sigma2-mpa).
    #[arg(value_parser = PossibleValuesParser::new(TestSpec::NAMES)
        .map(|n| TestSpec::from_name(&n).expect("a listed name")))]
    pub test: TestSpec,
    /// Micro-parameters (JSON, fields of MicroParams; missing fields take the paper's Table 4).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// σ3 (x walls), MPa; for `triaxial` the confining pressure σ2 = σ3 (default 0).
    /// Triaxial and true-triaxial only.
    #[arg(long, allow_hyphen_values = true)]
    pub sigma3_mpa: Option<f64>,
    /// σ2 (y walls), MPa (true-triaxial only; default σ3).
    #[arg(long, allow_hyphen_values = true)]
    pub sigma2_mpa: Option<f64>,
    /// Resolution: cube side (disc diameter) over Dmin. Default: the one a calibrated
    /// --params file records (its provenance), else the quick 15; the paper ≈ 59.3.
    #[arg(long, allow_hyphen_values = true)]
    pub resolution: Option<f64>,
    /// Cube side or disc diameter, mm (default 160 for the cube, 50 for the disc).
    #[arg(long, allow_hyphen_values = true)]
    pub size_mm: Option<f64>,
    /// Rmax/Rmin.
    #[arg(long, allow_hyphen_values = true, default_value_t = rockfit::virtual_lab::spec::PAPER_RADIUS_RATIO)]
    pub radius_ratio: f64,
    /// Packing seed (first seed with --seeds).
    #[arg(long, allow_hyphen_values = true, default_value_t = 1)]
    pub seed: u64,
    /// Run this many seeds (seed, seed+1, …) and report the scatter.
    #[arg(long, allow_hyphen_values = true, default_value_t = 1)]
    pub seeds: u64,
    /// Axial strain per step (loading rate); default 3e-6 / resolution.
    #[arg(long, allow_hyphen_values = true)]
    pub strain_per_step: Option<f64>,
    /// Density scaling factor (reported).
    #[arg(long, allow_hyphen_values = true)]
    pub density_scale: Option<f64>,
    /// Stop at this axial strain.
    #[arg(long, allow_hyphen_values = true)]
    pub max_strain: Option<f64>,
    /// Post-peak stop fraction: stop once the stress falls below this fraction of the peak,
    /// after the peak and after a bond has broken.
    #[arg(long, allow_hyphen_values = true)]
    pub stop_fraction: Option<f64>,
    /// Loading-rate schedule of compression tests: platens this many times faster while the
    /// sample is elastic, the set rate from the first sign of damage on (1 = constant rate;
    /// the Brazilian test always runs at its constant rate). `--rate-check` halves both
    /// stages.
    #[arg(long, allow_hyphen_values = true, default_value_t = rockfit::virtual_lab::spec::DEFAULT_FAST_ELASTIC)]
    pub fast_elastic: f64,
    /// Middle stage of the schedule (1 = off, two stages): after a fast stage that ended on
    /// the bend of a test with σ3 > 0, platens this many times faster than the set rate
    /// until the chord modulus falls to 70 % of the fast stage's, then the set rate.
    /// `--rate-check` halves it too.
    #[arg(long, allow_hyphen_values = true, default_value_t = rockfit::virtual_lab::spec::DEFAULT_MID_RATE)]
    pub mid_rate: f64,
    /// UCS only: seat the platens at this axial stress (MPa) before loading, as a lab does;
    /// 0 = start at the outermost ball (a face with relief then reads as a toe).
    #[arg(long, allow_hyphen_values = true, default_value_t = rockfit::virtual_lab::spec::DEFAULT_SEAT_STRESS_PA / 1e6)]
    pub seat_mpa: f64,
    /// Also run at half the loading rate and report the change of the peak (quasi-static check).
    #[arg(long = "rate-check", alias = "check-rate")]
    pub check_rate: bool,
    /// Write VTK frames (particles, pairs, cracks) of the axial stage under OUT/<stem>_vtk/.
    #[arg(long)]
    pub vtk: bool,
    /// Axial strain between VTK frames.
    #[arg(long, allow_hyphen_values = true, default_value_t = rockfit::virtual_lab::command::DEFAULT_VTK_EVERY_STRAIN)]
    pub vtk_every_strain: f64,
    /// Output folder.
    #[arg(long, default_value = "reports/simulate")]
    pub out: PathBuf,
    /// Sample cache folder.
    #[arg(long, default_value = "cache/samples")]
    pub cache: PathBuf,
    /// Do not read or write the on-disk sample cache.
    #[arg(long)]
    pub no_cache: bool,
    /// Worker threads, at least 1 (default: all cores).
    #[arg(long, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Run a --strain-per-step past the quasi-static limit (10× the automatic rate).
    #[arg(long)]
    pub allow_dynamic: bool,
    /// Run past the caps that keep a run within about an hour of CPU (the message gives
    /// the estimate).
    #[arg(long)]
    pub yes: bool,
}

impl From<Args> for SimulateOptions {
    fn from(a: Args) -> Self {
        SimulateOptions {
            test: a.test,
            params: a.params,
            sigma3_mpa: a.sigma3_mpa,
            sigma2_mpa: a.sigma2_mpa,
            resolution: a.resolution,
            size_mm: a.size_mm,
            radius_ratio: a.radius_ratio,
            seed: a.seed,
            seeds: a.seeds,
            strain_per_step: a.strain_per_step,
            density_scale: a.density_scale,
            max_strain: a.max_strain,
            stop_fraction: a.stop_fraction,
            fast_elastic: a.fast_elastic,
            mid_rate: a.mid_rate,
            seat_mpa: a.seat_mpa,
            check_rate: a.check_rate,
            vtk: a.vtk,
            vtk_every_strain: a.vtk_every_strain,
            out: a.out,
            cache: a.cache,
            no_cache: a.no_cache,
            threads: a.threads,
            allow_dynamic: a.allow_dynamic,
            yes: a.yes,
        }
    }
}

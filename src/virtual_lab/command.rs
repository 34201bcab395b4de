//! The `simulate` command (`ucs|triaxial|true-triaxial|brazilian`): its options and their
//! checks, then one virtual test (or a few seeds of it) with micro-parameters from a JSON
//! file, writing the curve CSV, summary JSON, crack list and SVG plots. The checks' messages
//! name the command-line options, for the binary and the Python package alike.

use std::path::PathBuf;

use anyhow::Result;

use super::output::write_outputs;
use super::spec::{RunOptions, SampleSpec, TestSpec, DEFAULT_RESOLUTION, PAPER_RADIUS_RATIO};
use super::{run_test, run_with_rate_check, TestResult};
use crate::params::MicroParams;

/// Options of `rockfit simulate` (each field is the option of its name; `test` the
/// positional TEST, `check_rate` `--rate-check`).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateOptions {
    /// Which test (its stresses come from --sigma3-mpa / --sigma2-mpa).
    pub test: TestSpec,
    /// Micro-parameters (JSON, fields of MicroParams; missing fields take the paper's Table 4).
    pub params: Option<PathBuf>,
    /// σ3 (x walls), MPa; for `triaxial` the confining pressure σ2 = σ3 (default 0).
    /// Triaxial and true-triaxial only.
    pub sigma3_mpa: Option<f64>,
    /// σ2 (y walls), MPa (true-triaxial only; default σ3).
    pub sigma2_mpa: Option<f64>,
    /// Resolution: cube side (disc diameter) over Dmin. Default: the one a calibrated
    /// --params file records (its provenance), else the quick 15; the paper ≈ 59.3.
    pub resolution: Option<f64>,
    /// Cube side or disc diameter, mm (default 160 for the cube, 50 for the disc).
    pub size_mm: Option<f64>,
    /// Rmax/Rmin.
    pub radius_ratio: f64,
    /// Packing seed (first seed with --seeds).
    pub seed: u64,
    /// Run this many seeds (seed, seed+1, …) and report the scatter.
    pub seeds: u64,
    /// Axial strain per step (loading rate); default 3e-6 / resolution.
    pub strain_per_step: Option<f64>,
    /// Density scaling factor (reported).
    pub density_scale: Option<f64>,
    /// Stop at this axial strain.
    pub max_strain: Option<f64>,
    /// Post-peak stop fraction: stop once the stress falls below this fraction of the peak,
    /// after the peak and after a bond has broken.
    pub stop_fraction: Option<f64>,
    /// Loading-rate schedule of compression tests: platens this many times faster while the
    /// sample is elastic, the set rate from the first sign of damage on (1 = constant rate;
    /// the Brazilian test always runs at its constant rate). `--rate-check` halves both
    /// stages.
    pub fast_elastic: f64,
    /// Middle stage of the schedule (1 = off, two stages): after a fast stage that ended on
    /// the bend of a test with σ3 > 0, platens this many times faster than the set rate
    /// until the chord modulus falls to 70 % of the fast stage's, then the set rate.
    /// `--rate-check` halves it too.
    pub mid_rate: f64,
    /// UCS only: seat the platens at this axial stress (MPa) before loading, as a lab does;
    /// 0 = start at the outermost ball (a face with relief then reads as a toe).
    pub seat_mpa: f64,
    /// Also run at half the loading rate and report the change of the peak (quasi-static check).
    pub check_rate: bool,
    /// Write VTK frames (particles, pairs, cracks) of the axial stage under OUT/<stem>_vtk/.
    pub vtk: bool,
    /// Axial strain between VTK frames.
    pub vtk_every_strain: f64,
    /// Output folder.
    pub out: PathBuf,
    /// Sample cache folder.
    pub cache: PathBuf,
    /// Do not read or write the on-disk sample cache.
    pub no_cache: bool,
    /// Worker threads, at least 1 (default: all cores).
    pub threads: Option<usize>,
    /// Run a --strain-per-step past the quasi-static limit (10× the automatic rate).
    pub allow_dynamic: bool,
    /// Run past the caps that keep a run within about an hour of CPU (the message gives
    /// the estimate).
    pub yes: bool,
}

/// `--vtk-every-strain`'s default.
pub const DEFAULT_VTK_EVERY_STRAIN: f64 = 1e-3;

impl Default for SimulateOptions {
    /// The command's defaults, on a UCS test.
    fn default() -> Self {
        SimulateOptions {
            test: TestSpec::Ucs,
            params: None,
            sigma3_mpa: None,
            sigma2_mpa: None,
            resolution: None,
            size_mm: None,
            radius_ratio: PAPER_RADIUS_RATIO,
            seed: 1,
            seeds: 1,
            strain_per_step: None,
            density_scale: None,
            max_strain: None,
            stop_fraction: None,
            fast_elastic: super::spec::DEFAULT_FAST_ELASTIC,
            mid_rate: super::spec::DEFAULT_MID_RATE,
            seat_mpa: super::spec::DEFAULT_SEAT_STRESS_PA / 1e6,
            check_rate: false,
            vtk: false,
            vtk_every_strain: DEFAULT_VTK_EVERY_STRAIN,
            out: PathBuf::from("reports/simulate"),
            cache: PathBuf::from("cache/samples"),
            no_cache: false,
            threads: None,
            allow_dynamic: false,
            yes: false,
        }
    }
}

/// Refuse every option that is out of its range or does not apply to the chosen test,
/// before anything is read or written; the message names the option.
pub fn validate(a: &SimulateOptions) -> Result<()> {
    use anyhow::bail;
    let confined = matches!(
        a.test,
        TestSpec::Triaxial { .. } | TestSpec::TrueTriaxial { .. }
    );
    let name = a.test.name();
    if a.sigma3_mpa.is_some() && !confined {
        bail!("--sigma3-mpa does not apply to the {name} test (triaxial and true-triaxial only)");
    }
    if a.sigma2_mpa.is_some() && !matches!(a.test, TestSpec::TrueTriaxial { .. }) {
        bail!("--sigma2-mpa does not apply to the {name} test (true-triaxial only)");
    }
    let s3 = a.sigma3_mpa.unwrap_or(0.0);
    if !(s3.is_finite() && s3 >= 0.0) {
        bail!("--sigma3-mpa must be a finite number ≥ 0 (compression positive), got {s3}");
    }
    if let Some(s2) = a.sigma2_mpa {
        if !(s2.is_finite() && s2 >= s3) {
            bail!("--sigma2-mpa must be a finite number ≥ σ3 = {s3} MPa, got {s2}");
        }
    }
    if let Some(r) = a.resolution {
        if !(r.is_finite() && (3.0..=200.0).contains(&r)) {
            bail!("--resolution (size / Dmin) must be in [3, 200], got {r}");
        }
        super::spec::check_working_resolution("--resolution", r).map_err(anyhow::Error::msg)?;
    }
    use crate::virtual_lab::spec::{
        DEFAULT_FAST_ELASTIC, DEFAULT_MID_RATE, DEFAULT_SEAT_STRESS_PA,
    };
    if a.seat_mpa != DEFAULT_SEAT_STRESS_PA / 1e6 && !matches!(a.test, TestSpec::Ucs) {
        bail!("--seat-mpa does not apply to the {name} test (UCS only: the confined tests seat under their confinement)");
    }
    if a.test.needs_disc() {
        for (set, opt) in [
            (a.fast_elastic != DEFAULT_FAST_ELASTIC, "--fast-elastic"),
            (a.mid_rate != DEFAULT_MID_RATE, "--mid-rate"),
        ] {
            if set {
                bail!("{opt} does not apply to the {name} test (the Brazilian test runs at its constant rate)");
            }
        }
    }
    if a.allow_dynamic && a.strain_per_step.is_none() {
        bail!("--allow-dynamic applies only with --strain-per-step");
    }
    if let Some(v) = a.size_mm {
        if !(v.is_finite() && v > 0.0 && v <= 10_000.0) {
            bail!("--size-mm must be in (0, 10000] mm, got {v}");
        }
    }
    if !(a.radius_ratio.is_finite() && (1.0..=5.0).contains(&a.radius_ratio)) {
        bail!(
            "--radius-ratio (Rmax/Rmin) must be in [1, 5], got {}",
            a.radius_ratio
        );
    }
    crate::io::check_count("--seeds", a.seeds as usize)?;
    if let Some(t) = a.threads {
        crate::io::check_count("--threads", t)?;
    }
    if a.seed.checked_add(a.seeds).is_none() {
        bail!("--seed {} + --seeds {} overflows", a.seed, a.seeds);
    }
    // The run options' own ranges, named by their options here.
    let ranges = [
        ("--strain-per-step", a.strain_per_step, 1e-10, 1e-3),
        ("--density-scale", a.density_scale, 1e-6, 1e12),
        ("--max-strain", a.max_strain, 1e-5, 0.5),
        ("--stop-fraction", a.stop_fraction, 0.0, 1.0),
        ("--vtk-every-strain", Some(a.vtk_every_strain), 1e-6, 0.5),
        ("--mid-rate", Some(a.mid_rate), 1.0, 16.0),
        ("--seat-mpa", Some(a.seat_mpa), 0.0, 100.0),
    ];
    for (name, v, lo, hi) in ranges {
        if let Some(v) = v {
            if !(v.is_finite() && v >= lo && v <= hi) {
                bail!("{name} must be in [{lo:e}, {hi:e}], got {v}");
            }
        }
    }
    if a.vtk_every_strain != DEFAULT_VTK_EVERY_STRAIN && !a.vtk {
        bail!("--vtk-every-strain applies only with --vtk");
    }
    Ok(())
}

/// The micro-parameters of a run and where they came from.
fn load_params(path: Option<&std::path::Path>) -> Result<MicroParams> {
    match path {
        Some(p) => MicroParams::read_file(p),
        None => Ok(MicroParams::paper_table4()),
    }
}

/// A checked `simulate` run, ready for any seed: the parameters (provenance dropped), the
/// resolution, the test, the run options and the thread pool of its arguments.
pub struct Simulation {
    pub args: SimulateOptions,
    pub params: MicroParams,
    pub resolution: f64,
    pub test: TestSpec,
    pub opts: RunOptions,
    pool: rayon::ThreadPool,
}

impl Simulation {
    /// Check the arguments and read the parameters; nothing is written.
    pub fn new(args: SimulateOptions) -> Result<Simulation> {
        validate(&args)?;
        let mut params = load_params(args.params.as_deref())?;
        let source = args
            .params
            .as_ref()
            .map_or("Table 4".to_string(), |p| p.display().to_string());
        let brazilian = args.test.needs_disc();
        let (resolution, warnings) = crate::params::provenance::resolve_resolution(
            crate::virtual_lab::genesis::GENESIS_VERSION,
            args.resolution,
            params.provenance.as_ref(),
            |p| {
                if brazilian {
                    p.disc_resolution
                } else {
                    p.resolution
                }
            },
            DEFAULT_RESOLUTION,
            &source,
        );
        for w in warnings {
            eprintln!("{w}");
        }
        if let Some(r) = args.strain_per_step {
            super::spec::check_quasi_static(r, resolution, args.allow_dynamic)
                .map_err(anyhow::Error::msg)?;
        }
        if let Some(ucs) = crate::params::ucs_estimate::model_ucs(&params, args.params.as_deref()) {
            for (opt, v) in [
                ("--sigma3-mpa", args.sigma3_mpa),
                ("--sigma2-mpa", args.sigma2_mpa),
            ] {
                let w =
                    v.and_then(|v| crate::params::ucs_estimate::confinement_warning(opt, v, &ucs));
                w.into_iter().for_each(|w| eprintln!("{w}"));
            }
        }
        let tests = args
            .seeds
            .saturating_mul(if args.check_rate { 2 } else { 1 });
        let what = format!("--seeds {}", args.seeds);
        let kind = super::cost::TestKind::of(&args.test);
        let priced = super::cost::Tests::new(tests, kind, resolution, &params);
        super::cost::check_tests(&what, &[priced], args.yes)?;
        // The provenance describes the file, not the run (and stays out of the summary's
        // params and their hash).
        params.provenance = None;
        let test = args
            .test
            .at_mpa(args.sigma2_mpa, args.sigma3_mpa.unwrap_or(0.0));
        let mut opts = RunOptions {
            progress: true,
            ..RunOptions::default()
        };
        opts.cache_dir = (!args.no_cache).then(|| args.cache.clone());
        opts.strain_per_step = args.strain_per_step;
        if let Some(v) = args.density_scale {
            opts.density_scale = v;
        }
        if let Some(v) = args.max_strain {
            opts.max_axial_strain = v;
        }
        if let Some(v) = args.stop_fraction {
            opts.stop_fraction = v;
        }
        opts.fast_elastic_factor = args.fast_elastic;
        opts.mid_rate_factor = args.mid_rate;
        opts.seat_stress_pa = args.seat_mpa * 1e6;
        opts.validate().map_err(anyhow::Error::msg)?;
        let pool = crate::io::thread_pool(args.threads)?;
        Ok(Simulation {
            args,
            params,
            resolution,
            test,
            opts,
            pool,
        })
    }

    /// The sample of one seed.
    pub fn sample(&self, seed: u64) -> SampleSpec {
        let a = &self.args;
        if a.test.needs_disc() {
            SampleSpec {
                radius_ratio: a.radius_ratio,
                ..SampleSpec::disc(a.size_mm.unwrap_or(50.0) * 1e-3, self.resolution, seed)
            }
        } else {
            SampleSpec {
                radius_ratio: a.radius_ratio,
                ..SampleSpec::cube(a.size_mm.unwrap_or(160.0) * 1e-3, self.resolution, seed)
            }
        }
    }

    /// The file stem of one seed's outputs; the params hash keeps runs of different
    /// parameter sets in one folder apart.
    pub fn stem(&self, seed: u64) -> String {
        format!(
            "{}_res{}_seed{}_p{}",
            self.test.name(),
            self.resolution,
            seed,
            &self.params.hash_hex()[..8]
        )
    }

    /// The run options of one seed (its VTK folder).
    pub fn options(&self, seed: u64) -> Result<RunOptions> {
        let mut opts = self.opts.clone();
        opts.vtk_every_strain = self.args.vtk_every_strain;
        opts.vtk_dir = self
            .args
            .vtk
            .then(|| self.args.out.join(format!("{}_vtk", self.stem(seed))));
        opts.validate().map_err(anyhow::Error::msg)?;
        Ok(opts)
    }

    /// Run the test on one seed's sample in the pool (no rate check, nothing written but
    /// the sample cache and VTK frames the arguments ask for).
    pub fn run(&self, seed: u64) -> Result<TestResult> {
        let opts = self.options(seed)?;
        let sample = self.sample(seed);
        self.pool
            .install(|| run_test(&self.params, &sample, &self.test, &opts))
    }
}

/// Run `rockfit simulate`.
pub fn run(args: &SimulateOptions) -> Result<()> {
    let sim = Simulation::new(args.clone())?;
    let (args, params) = (&sim.args, &sim.params);
    for k in 0..args.seeds {
        let names = super::output::output_names(&sim.stem(args.seed + k));
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        crate::io::check_out_files(&args.out, &names)?;
    }
    let mut peaks = vec![];
    let mut half_peaks = vec![];
    for k in 0..args.seeds {
        let seed = args.seed + k;
        let stem = sim.stem(seed);
        let r = if args.check_rate {
            let (opts, sample) = (sim.options(seed)?, sim.sample(seed));
            let (full, half, check) = sim
                .pool
                .install(|| run_with_rate_check(params, &sample, &sim.test, &opts))?;
            write_outputs(&args.out, &format!("{stem}_halfrate"), &half, params)?;
            crate::io::write_json(&args.out.join(format!("{stem}_ratecheck.json")), &check)?;
            println!(
                "quasi-static check: peak {:.4} MPa at the rate, {:.4} MPa at half: change {:+.2} % ({})",
                check.peak_pa * 1e-6,
                check.peak_half_rate_pa * 1e-6,
                100.0 * check.relative_change,
                if check.passed_2_percent { "< 2 %, ok" } else { "≥ 2 %: lower the rate" }
            );
            half_peaks.push(check.peak_half_rate_pa);
            full
        } else {
            sim.run(seed)?
        };
        let files = write_outputs(&args.out, &stem, &r, params)?;
        print_summary(&r);
        println!(
            "  wrote {}",
            files
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        peaks.push(r.peak_stress_pa);
    }
    if peaks.len() > 1 {
        let n = peaks.len() as f64;
        let mean = peaks.iter().sum::<f64>() / n;
        let sd = (peaks.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        println!(
            "{} seeds: peak {:.3} ± {:.3} MPa (mean ± sd, cv {:.1} %)",
            peaks.len(),
            mean * 1e-6,
            sd * 1e-6,
            100.0 * sd / mean
        );
        if half_peaks.len() == peaks.len() {
            // One seed's change mixes the rate effect with the sample's sensitivity to any
            // perturbation (which bonds break first); the change of the mean isolates the
            // systematic rate effect.
            let half_mean = half_peaks.iter().sum::<f64>() / n;
            println!(
                "quasi-static check over {} seeds: mean peak {:.4} MPa at the rate, {:.4} MPa at half: change {:+.2} %",
                peaks.len(),
                mean * 1e-6,
                half_mean * 1e-6,
                100.0 * (half_mean - mean) / mean
            );
        }
    }
    Ok(())
}

fn print_summary(r: &TestResult) {
    let i = &r.sample_info;
    println!(
        "{} seed {}: {} balls, {} bonds, porosity {:.3}, Rmin {:.2} mm{}",
        r.test.name(),
        r.sample.seed,
        i.balls,
        i.bonds,
        i.porosity,
        i.rmin_m * 1e3,
        if i.from_cache {
            " (cached packing)"
        } else {
            ""
        }
    );
    println!(
        "  core (2 Dmin in): {} balls, porosity {:.3}, contacts/ball {:.2}, bonds/ball {:.2}, floaters {}; genesis grew {} floaters, removed {}",
        i.core.balls,
        i.core.porosity,
        i.core.coordination,
        i.core_bond_coordination,
        i.core.floaters,
        i.floaters_grown,
        i.floaters_removed
    );
    if let Some(t) = r.tensile_strength_pa {
        println!(
            "  tensile strength 2P/(πDt) {:.3} MPa (sphere {:.3} MPa)",
            t * 1e-6,
            r.sphere_peak_stress_pa * 1e-6
        );
    } else {
        println!(
            "  peak σ1 {:.3} MPa (wall), {:.3} MPa (sphere) at strain {:.3} %; E {:.3} GPa (tangent at 50 %, secant {:.3}); ν {:.3} (tangent, secant {:.3})",
            r.peak_stress_pa * 1e-6,
            r.sphere_peak_stress_pa * 1e-6,
            100.0 * r.peak_axial_strain,
            r.young_modulus_pa * 1e-9,
            r.young_modulus_secant_pa * 1e-9,
            r.poisson_ratio,
            r.poisson_ratio_secant
        );
        println!(
            "  core-ball strain fit: E {:.3} GPa, ν {:.3} (tangent at 50 %)",
            r.young_modulus_core_pa * 1e-9,
            r.poisson_ratio_core
        );
    }
    println!(
        "  cracks at peak: {} tensile, {} shear; at end: {} tensile, {} shear; stop: {:?}",
        r.cracks_at_peak.tension,
        r.cracks_at_peak.shear,
        r.cracks_total.tension,
        r.cracks_total.shear,
        r.stop_reason
    );
    println!(
        "  {} steps (+{} preparation), dt {:.3e} s, platen speed {:.3e} m/s, density scale {}, {:.2} s wall time",
        r.steps, r.preparation_steps, r.dt_s, r.platen_speed_m_s, r.options.density_scale, r.wall_time_s
    );
}

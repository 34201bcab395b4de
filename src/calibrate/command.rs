//! The `calibrate` command: its options and their checks, then read a lab file, derive the
//! targets, run the Yang sequence on the DEM virtual lab (resumable from the checkpoint in
//! the output folder) and write the report to reports/calibration/<rock>/. Front ends (the
//! binary's `src/cli/`, the Python package) fill [`CalibrateOptions`]; the checks and
//! their messages, which name the command-line options, are the same for all of them.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};

use super::dem_backend::DemLab;
use super::driver::{calibrate, DriverConfig, Targets};
use super::evaluate::Evaluator;
use super::observer::History;
use super::report::{write_report, RunInfo};
use super::store::Store;
use super::virtual_tests::VirtualLab;
use crate::measured::{read_checked, LabChecks, MacroProps};
use crate::params::MicroParams;

/// Default resolution (cube side / Dmin) of `rockfit calibrate`: coarse enough to
/// finish in minutes on 2 cores; `--resolution 59.3` is the paper's.
pub const DEFAULT_RESOLUTION: f64 = 10.0;

/// Options of `rockfit calibrate` (each field is the option of its name).
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrateOptions {
    /// Lab data file (format: lab_data/README.md).
    pub lab: PathBuf,
    /// Output folder [default: reports/calibration/<rock name>].
    pub out: Option<PathBuf>,
    /// Virtual sample resolution: cube side / Dmin (disc: diameter / Dmin). The paper: 59.3.
    pub resolution: f64,
    /// Above this resolution the sequence runs here and is then corrected to `resolution`
    /// (multires.rs); at or above `resolution`, the sequence runs at `resolution` itself.
    pub coarse_resolution: f64,
    /// Newton/Broyden steps of the correction at `resolution`, at most.
    pub corrections: usize,
    /// Sample seeds per evaluation (averaged; their scatter is the model noise).
    pub seeds: usize,
    /// First sample seed.
    pub seed: u64,
    /// Relative tolerance of each match (widened to the model noise where larger).
    pub tolerance: f64,
    /// Solver iterations per 1-D stage.
    pub max_iters: u64,
    /// Nelder–Mead iterations of the joint (σ̄c, τ̄c, μ) polish; 0 switches it off.
    /// (2 by default: each iteration costs 1–3 evaluations of UCS, one triaxial and a
    /// Brazilian test on every seed; 4 gave the previous, slower report.)
    pub polish_iters: u64,
    /// Read φ in stage 5 and the polish from every lab confinement, not only UCS and the
    /// highest confinement (slower; the check stages use every confinement either way).
    pub friction_all_confinements: bool,
    /// Starting micro-parameters (JSON MicroParams; default the paper's Table 4).
    pub start: Option<PathBuf>,
    /// Model family to calibrate, with the same stages [default: the start's bond kind,
    /// parallel_bond for Table 4]. flat_joint: Potyondy's flat joints; rolling_resistance:
    /// parallel bonds whose stage 5 fits φ with μr, μ held at the start's; crack_closure:
    /// closing bonds whose closure gap fits the lab UCS curves' toe (needs the curves).
    pub model: Option<super::model::Model>,
    /// Axial strain per DEM step (loading rate) of the virtual tests.
    pub strain_per_step: Option<f64>,
    /// Threads, at least 1 (default: all cores).
    pub threads: Option<usize>,
    /// Ignore (and overwrite) an existing checkpoint.
    pub fresh: bool,
    /// Sample cache folder (packed geometries).
    pub sample_cache: PathBuf,
    /// Stop with an error after this many newly computed tests (to exercise resuming).
    pub max_runs: Option<usize>,
    /// Run a --strain-per-step past the quasi-static limit (10× the automatic rate).
    pub allow_dynamic: bool,
    /// Run past the caps that keep a run within about an hour of CPU (the message gives
    /// the estimate).
    pub yes: bool,
    pub checks: LabChecks,
    /// A corrected calibration on a cluster: its steps at the target resolution and the
    /// verification as waves of Slurm array tasks (waves.rs).
    pub slurm: super::waves::SlurmOptions,
}

/// Correction steps at the target resolution, at most (each costs one measurement of the
/// stages' tests there; GAA at L/Dmin 30 needs one or two).
pub const DEFAULT_CORRECTIONS: usize = 3;

/// Seeds a calibration or diagnosis averages over before it asks for `--yes`.
pub const MAX_SEEDS: usize = 20;
/// What one seed more costs, for the cap's message.
pub const SEEDS_COST: &str = "every evaluation runs each virtual test once per seed";

impl Default for CalibrateOptions {
    /// The command's defaults (`lab` empty: every run names one).
    fn default() -> Self {
        CalibrateOptions {
            lab: PathBuf::new(),
            out: None,
            resolution: DEFAULT_RESOLUTION,
            coarse_resolution: DEFAULT_RESOLUTION,
            corrections: DEFAULT_CORRECTIONS,
            seeds: 3,
            seed: 1,
            tolerance: 0.02,
            max_iters: 10,
            polish_iters: 2,
            friction_all_confinements: false,
            start: None,
            model: None,
            strain_per_step: None,
            threads: None,
            fresh: false,
            sample_cache: PathBuf::from("cache/samples"),
            max_runs: None,
            allow_dynamic: false,
            yes: false,
            checks: LabChecks::default(),
            slurm: Default::default(),
        }
    }
}

/// Refuse out-of-range options before anything is read or written; messages name the option.
pub fn validate(a: &CalibrateOptions) -> Result<()> {
    use anyhow::bail;
    if !(a.resolution.is_finite() && (3.0..=200.0).contains(&a.resolution)) {
        bail!(
            "--resolution (cube side / Dmin) must be in [3, 200], got {}",
            a.resolution
        );
    }
    if !(a.coarse_resolution.is_finite() && (3.0..=200.0).contains(&a.coarse_resolution)) {
        bail!(
            "--coarse-resolution (cube side / Dmin) must be in [3, 200], got {}",
            a.coarse_resolution
        );
    }
    crate::io::check_count("--seeds", a.seeds)?;
    crate::io::check_cap("--seeds", a.seeds, MAX_SEEDS, SEEDS_COST, a.yes)?;
    if let Some(t) = a.threads {
        crate::io::check_count("--threads", t)?;
    }
    if !(a.tolerance > 0.0 && a.tolerance < 0.5) {
        bail!("--tolerance must be in (0, 0.5), got {}", a.tolerance);
    }
    crate::io::check_count("--max-iters", a.max_iters as usize)?;
    crate::virtual_lab::spec::check_working_resolution("--resolution", a.resolution)
        .map_err(anyhow::Error::msg)?;
    if a.corrected() {
        crate::virtual_lab::spec::check_working_resolution(
            "--coarse-resolution",
            a.coarse_resolution,
        )
        .map_err(anyhow::Error::msg)?;
    }
    if let Some(r) = a.strain_per_step {
        if !(r.is_finite() && (1e-10..=1e-3).contains(&r)) {
            bail!("--strain-per-step must be in [1e-10, 1e-3], got {r}");
        }
        crate::virtual_lab::spec::check_quasi_static(r, a.resolution, a.allow_dynamic)
            .map_err(anyhow::Error::msg)?;
    } else if a.allow_dynamic {
        bail!("--allow-dynamic applies only with --strain-per-step");
    }
    // a correction verifies on the next `seeds` seeds
    a.slurm.validate()?;
    if a.slurm.active() && !a.corrected() {
        bail!(
            "the cluster options (--emit-slurm, --wave) run a corrected calibration's steps at --resolution as waves of tests, the sequence at --coarse-resolution in the driver: --resolution {} must be above --coarse-resolution {}",
            a.resolution, a.coarse_resolution
        );
    }
    if a.seed.checked_add(2 * a.seeds as u64).is_none() {
        bail!("--seed {} + --seeds {} overflows", a.seed, a.seeds);
    }
    Ok(())
}

/// The report already in `out` when it was made from exactly these results: a rerun
/// that computed nothing keeps it (and the timings of the run that computed it).
fn previous_run(out: &std::path::Path, cal: &super::driver::Calibration) -> Option<RunInfo> {
    let v: serde_json::Value = crate::io::read_json(&out.join("summary.json")).ok()?;
    let same =
        crate::io::same_up_to_new_defaults(v.get("calibration")?, &serde_json::to_value(cal).ok()?);
    same.then(|| serde_json::from_value(v.get("run")?.clone()).ok())?
}

/// What a calibration of these options works on, read and checked before anything is
/// written.
struct Setup {
    lab: crate::measured::LabData,
    mac: MacroProps,
    targets: Targets,
    out: PathBuf,
    dem: DemLab,
    cfg: DriverConfig,
    /// The coarse lab and its driver settings (no polish) of a corrected calibration.
    coarse: Option<(DemLab, DriverConfig)>,
}

impl CalibrateOptions {
    /// Whether the sequence runs at `coarse_resolution` and is corrected to `resolution`.
    pub fn corrected(&self) -> bool {
        self.resolution > self.coarse_resolution
    }
}

fn setup(args: &CalibrateOptions) -> Result<Setup> {
    validate(args)?;
    let lab = read_checked(&args.lab, args.checks)?;
    let mac = MacroProps::from_lab(&lab);
    let targets = Targets::from_macro(&mac).with_context(|| format!("{}", args.lab.display()))?;
    // another resolution's calibration of the same rock keeps its own folder
    let out = args.out.clone().unwrap_or_else(|| {
        let name = if args.resolution == DEFAULT_RESOLUTION {
            lab.name.clone()
        } else {
            format!("{}_ldmin{}", lab.name, args.resolution)
        };
        PathBuf::from("reports/calibration").join(name)
    });
    let start: MicroParams = match &args.start {
        Some(p) => MicroParams::read_file(p).context("--start")?,
        None => MicroParams::paper_table4(),
    };
    let model = args
        .model
        .unwrap_or_else(|| super::model::Model::of(&start));
    let start = model.start(&start);
    let mut targets = targets;
    if model.fits_toe() {
        let toes: Vec<f64> = lab
            .ucs_tests()
            .filter_map(|t| t.curve.as_ref().and_then(crate::measured::curve::toe_ratio))
            .collect();
        targets.toe_ratio = crate::stats::mean_std(&toes).map(|m| m.0);
    }
    let cube_m = lab.sample_size_mm.unwrap_or(160.0) / 1000.0;
    let disc_m = if lab.brazilian.is_empty() {
        0.05
    } else {
        lab.brazilian.iter().map(|b| b.diameter_mm).sum::<f64>()
            / lab.brazilian.len() as f64
            / 1000.0
    };
    let mut dem = DemLab::new(
        cube_m,
        disc_m,
        args.resolution,
        Some(args.sample_cache.clone()),
    );
    if let Some(r) = args.strain_per_step {
        dem.options.strain_per_step = Some(r);
    }
    let cfg = DriverConfig {
        start,
        rel_tol: args.tolerance,
        max_iters: args.max_iters,
        polish_iters: args.polish_iters,
        friction_all_confinements: args.friction_all_confinements,
        model,
        ..DriverConfig::default()
    };
    let coarse = args.corrected().then(|| {
        let mut d = DemLab::new(
            cube_m,
            disc_m,
            args.coarse_resolution,
            Some(args.sample_cache.clone()),
        );
        d.options = dem.options.clone();
        let c = DriverConfig {
            polish_iters: 0,
            ..cfg.clone()
        };
        (d, c)
    });
    Ok(Setup {
        lab,
        mac,
        targets,
        out,
        dem,
        cfg,
        coarse,
    })
}

/// The options that set a calibration's size, as the run-size cap names them.
fn size_options(a: &CalibrateOptions) -> String {
    let res = if a.corrected() {
        format!(
            "--resolution {} through --coarse-resolution {}, --corrections {}",
            a.resolution, a.coarse_resolution, a.corrections
        )
    } else {
        format!("--resolution {}", a.resolution)
    };
    format!(
        "--max-iters {}, --polish-iters {}, --seeds {}, {res}",
        a.max_iters, a.polish_iters, a.seeds
    )
}

/// What a calibration of `plan` on `seeds` seeds at `dem`'s resolutions, under `start`'s
/// law, costs: its usual virtual tests (`Plan::typical_tests`) and their CPU seconds, the
/// most tests it can run (`Plan::max_tests`), and where they run.
pub fn cost(
    plan: &super::plan::Plan,
    seeds: usize,
    dem: &DemLab,
    start: &MicroParams,
) -> CalibrationCost {
    let price = |n: super::plan::TestCount| n.cpu_s(dem.resolution(), dem.disc_resolution, start);
    let n = plan.typical_tests().times(seeds as u64);
    let max = plan.max_tests().times(seeds as u64);
    // a plan whose limits are far past its usual run (--max-iters 1000) is priced by them
    let cpu_s = price(n).max(price(max) / BOUND_OVER_USUAL);
    let at = if n.discs() == 0 {
        format!("L/Dmin {}", dem.resolution())
    } else {
        format!(
            "L/Dmin {} (discs {})",
            dem.resolution(),
            dem.disc_resolution
        )
    };
    CalibrationCost {
        tests: n.total(),
        cpu_s,
        max_tests: max.total(),
        at,
    }
}

/// How many times its usual cost a calibration's bound may be before the bound prices it
/// (the committed calibrations' bounds are about 6× their usual cost).
const BOUND_OVER_USUAL: f64 = 10.0;

/// A calibration's price before it runs (`cost`).
pub struct CalibrationCost {
    pub tests: u64,
    pub cpu_s: f64,
    pub max_tests: u64,
    pub at: String,
}

/// What a corrected calibration costs: the sequence at the coarse resolution, the coarse
/// Jacobian (a measurement per knob and one at the result), then at the target resolution
/// a measurement per step (usually two: the coarse result and one step) and the check
/// tests on the verification seeds.
pub fn corrected_cost(
    plan: &super::plan::Plan,
    seeds: usize,
    coarse: &DemLab,
    fine: &DemLab,
    start: &MicroParams,
    max_steps: usize,
) -> CalibrationCost {
    let c = cost(plan, seeds, coarse, start);
    let one = super::multires::measure_tests(plan).times(seeds as u64);
    let knobs = plan.fitted_stages().len() as u64;
    let check = super::plan::TestCount::of(&plan.check_tests).times(seeds as u64);
    let jac = one.times(knobs + 1);
    let typical = one.times(2).plus(check);
    let max = one.times(max_steps as u64 + 1).plus(check);
    let at_coarse =
        |n: super::plan::TestCount| n.cpu_s(coarse.resolution(), coarse.disc_resolution, start);
    let at_fine =
        |n: super::plan::TestCount| n.cpu_s(fine.resolution(), fine.disc_resolution, start);
    CalibrationCost {
        tests: c.tests + jac.total() + typical.total(),
        cpu_s: c.cpu_s + at_coarse(jac) + at_fine(typical).max(at_fine(max) / BOUND_OVER_USUAL),
        max_tests: c.max_tests + jac.total() + max.total(),
        at: format!("{}, then L/Dmin {}", c.at, fine.resolution()),
    }
}

/// What a calibration with these options usually costs (`cost`, `corrected_cost`), its lab
/// file read; what the diagnosis sums over its candidates before it calibrates them.
pub fn usual_cost(args: &CalibrateOptions) -> Result<CalibrationCost> {
    price(&setup(args)?, args)
}

fn price(s: &Setup, args: &CalibrateOptions) -> Result<CalibrationCost> {
    Ok(match &s.coarse {
        Some((dem, cfg)) => corrected_cost(
            &super::driver::plan(&s.targets, cfg)?,
            args.seeds,
            dem,
            &s.dem,
            &cfg.start,
            args.corrections,
        ),
        None => cost(
            &super::driver::plan(&s.targets, &s.cfg)?,
            args.seeds,
            &s.dem,
            &s.cfg.start,
        ),
    })
}

/// Run `rockfit calibrate`: here, or as Slurm jobs (`--emit-slurm`), or one of their steps
/// (`--wave`: a driver step, with `--task` one test of its wave).
pub fn run(args: &CalibrateOptions) -> Result<()> {
    let waves = &args.slurm;
    if let Some(dir) = &waves.emit_slurm {
        let s = setup(args)?;
        crate::io::check_out_files(&s.out, super::report::REPORT_FILES)?;
        let _lock = crate::lock::FolderLock::acquire(&s.out, crate::lock::Wait::Yes)?;
        if args.fresh {
            super::waves::forget(dir, &s.out.join("checkpoint.json"))?;
        }
        super::waves::emit(waves, dir, &s.out, "calibrate")?;
        eprintln!(
            "wrote the calibration as Slurm jobs into {0}: the driver runs the sequence at L/Dmin {1} and sends each step at L/Dmin {2} and the verification out as a wave of one test per task; start it with {0}/submit.sh",
            dir.display(),
            args.coarse_resolution,
            args.resolution
        );
        return Ok(());
    }
    if let (Some(dir), Some(i)) = (&waves.wave, waves.task) {
        let s = setup(args)?;
        let pool = crate::io::thread_pool(args.threads)?;
        return pool.install(|| super::waves::run_task(dir, i, &s.dem));
    }
    match run_calibration(args, true) {
        // a driver step that planned its wave (written and printed) is done
        Err(e) if waves.wave.is_some() && super::evaluate::NotYetRun::is(&e) => Ok(()),
        r => r.map(|_| ()),
    }
}

/// Calibrate into the output folder (report written, checkpointed, resumable); returns the
/// calibration and the run that computed it (its wall time). `print`: the table on stdout,
/// as the command does.
pub fn run_calibration(
    args: &CalibrateOptions,
    print: bool,
) -> Result<(super::driver::Calibration, RunInfo)> {
    let args = args.clone();
    let t0 = Instant::now();
    // --fresh starts over: report files edited since rockfit wrote them are replaced too
    crate::manifest::set_replace_edited(args.fresh);
    let setup = setup(&args)?;
    let c = price(&setup, &args)?;
    let Setup {
        lab,
        mac,
        targets,
        out,
        dem,
        cfg,
        coarse,
    } = setup;
    eprintln!(
        "lab {} ({}):\n{}",
        lab.name,
        args.lab.display(),
        mac.summary()
    );
    for c in mac.tensile_mismatches() {
        eprintln!(
            "warning: {}: reported σt {:.3} MPa differs from 2P/(πDt) = {:.3} MPa; using the recomputed value",
            c.id,
            c.reported_mpa.unwrap(),
            c.recomputed_mpa
        );
    }
    // a cluster's jobs were priced when they were written
    crate::virtual_lab::cost::check_estimate(
        &size_options(&args),
        &format!(
            "about {} virtual tests at {} (at most {} with every stage at its iteration limit)",
            c.tests, c.at, c.max_tests
        ),
        c.cpu_s,
        args.yes || args.slurm.active(),
    )?;
    crate::io::check_out_files(&out, super::report::REPORT_FILES)?;
    // Held to the end: a second calibration of this folder waits, then resumes from
    // everything this one stored instead of computing it again.
    let _lock = crate::lock::FolderLock::acquire(&out, crate::lock::Wait::Yes)?;
    let ckpt = out.join("checkpoint.json");
    // the scripts rerun the user's arguments less --fresh: a driver step never starts over
    let store = Store::resume(&ckpt, args.fresh && args.slurm.wave.is_none())?;
    if let Some(dir) = &args.slurm.wave {
        let n = super::waves::gather(dir, &store)?;
        eprintln!("gathered {n} new test record(s) from {}", dir.display());
    }
    let seeds: Vec<u64> = (0..args.seeds as u64).map(|i| args.seed + i).collect();
    let history = History::default();
    let pool = crate::io::thread_pool(args.threads)?;
    let threads = pool.current_num_threads();
    let mut waves_run = None;
    let first_lab: &dyn super::virtual_tests::VirtualLab = match &coarse {
        Some((d, _)) => d,
        None => &dem,
    };
    let mut eval = Evaluator::new(first_lab, &store, seeds.clone());
    eval.add_observer(&history);
    eval.max_computed = args.max_runs;
    let cal = match &coarse {
        None => pool.install(|| calibrate(&eval, &targets, &cfg))?,
        Some((coarse_dem, coarse_cfg)) => {
            let plan = super::driver::plan(&targets, coarse_cfg)?;
            let cal = pool.install(|| calibrate(&eval, &targets, coarse_cfg))?;
            let fresh: Vec<u64> = seeds.iter().map(|s| s + args.seeds as u64).collect();
            let cal = pool.install(|| {
                super::multires::correct(
                    &mut eval,
                    coarse_dem.disc_resolution,
                    &dem,
                    &plan,
                    cal,
                    args.corrections,
                    fresh,
                    args.slurm.wave.is_some(),
                )
            });
            match (&args.slurm.wave, cal) {
                (Some(dir), Err(e)) if super::evaluate::NotYetRun::is(&e) => {
                    let planned = eval.planned();
                    let n = planned.len();
                    let wave = super::waves::write_wave(dir, planned)?;
                    println!(
                        "wave {}: {n} test(s) to run at L/Dmin {}, listed in {}",
                        wave.unwrap_or(0),
                        args.resolution,
                        dir.join("wave.json").display()
                    );
                    return Err(e);
                }
                (Some(dir), Ok(cal)) => {
                    waves_run = super::waves::pending(dir)?.map(|w| w.wave);
                    super::waves::write_wave(dir, Vec::new())?;
                    cal
                }
                (_, cal) => cal?,
            }
        }
    };
    let this = RunInfo {
        lab_file: args.lab.display().to_string(),
        resolution: dem.resolution(),
        disc_resolution: dem.disc_resolution,
        seeds,
        cube_side_m: dem.cube_side_m,
        disc_diameter_m: dem.disc_diameter_m,
        lab_fingerprint: dem.fingerprint(),
        wall_time_s: t0.elapsed().as_secs_f64(),
        tests_computed: eval.computed.load(std::sync::atomic::Ordering::SeqCst),
        tests_reused: eval.reused.load(std::sync::atomic::Ordering::SeqCst),
        tests_repeated: eval.repeated.load(std::sync::atomic::Ordering::SeqCst),
        threads,
        command: crate::io::regenerate_command(),
        cluster_waves: waves_run,
    };
    // Results files change only when results do: a run that computed nothing and reached
    // the calibration already reported leaves the report (and its timings) as it is.
    let kept = (this.tests_computed == 0)
        .then(|| previous_run(&out, &cal))
        .flatten();
    let run = match kept {
        Some(prev) => {
            eprintln!(
                "results unchanged: all {} tests came from {}; the report keeps the run that computed them ({:.0} s); this run took {:.1} s (in last_run.json)",
                this.tests_reused + this.tests_repeated,
                ckpt.display(),
                prev.wall_time_s,
                this.wall_time_s
            );
            prev
        }
        None => {
            write_report(&out, &lab, &mac, &cal, &history.snapshot(), &this)?;
            this.clone()
        }
    };
    crate::io::write_json(&out.join("last_run.json"), &this)?;
    eprintln!(
        "calibrate: this run computed {} tests, took {} from the checkpoint an earlier run left and served {} repeats, in {:.1} s",
        this.tests_computed, this.tests_reused, this.tests_repeated, this.wall_time_s
    );
    if print {
        println!("{}", super::report::table_md(&lab, &mac, &cal, &run));
        println!("wrote {}", out.display());
    }
    Ok((cal, run))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::Model;
    use crate::virtual_lab::cost::MAX_CPU_S_WITHOUT_YES;

    fn usual(lab: &str, model: Option<Model>, a: impl Fn(&mut CalibrateOptions)) -> (u64, f64) {
        let mut o = CalibrateOptions {
            lab: PathBuf::from(lab),
            model,
            ..Default::default()
        };
        a(&mut o);
        let c = usual_cost(&o).unwrap();
        eprintln!(
            "{lab} {model:?}: about {} tests ({} at most), {:.0} CPU s",
            c.tests, c.max_tests, c.cpu_s
        );
        (c.tests, c.cpu_s)
    }

    /// A committed calibration's measured size from its table.md: its evaluations of a
    /// test on a seed (computed, and repeats served from their result) and CPU seconds
    /// (wall time × threads).
    fn measured(dir: &str) -> (u64, f64) {
        let t = std::fs::read_to_string(format!("reports/calibration/{dir}/table.md")).unwrap();
        let line = t.lines().find(|l| l.contains(" tests run, ")).unwrap();
        // "177 tests run, 81 repeats of a test already run served from its result; wall
        // time 619 s on 2 threads"
        let num = |after: &str, before: &str| -> f64 {
            let i = line.find(before).unwrap();
            let head = &line[..i];
            let j = head.rfind(after).unwrap() + after.len();
            head[j..].trim().parse().unwrap()
        };
        let tests = num("; ", " tests run") + num(" tests run, ", " repeats");
        let wall_s = num("wall time ", " s on ");
        let threads = num(" s on ", " threads");
        (tests as u64, wall_s * threads)
    }

    #[test]
    fn the_committed_calibrations_are_priced_near_what_they_took() {
        // the three committed calibrations (L/Dmin 10, 3 seeds): the usual count within
        // 25 % of the evaluations they made (computed and repeated), the CPU estimate within
        // 3× of what they took, or, for the granite's cheap parallel bonds, at most 10×
        // over (its tests fail in a quarter of GAA's steps; an estimate too high by that
        // much is still minutes)
        for (dir, model) in [
            ("gaa", None),
            ("ldb_granite", None),
            ("ldb_granite_slit_flat_joint", Some(Model::SlitFlatJoint)),
        ] {
            let lab = if dir == "gaa" {
                "lab_data/gaa.csv"
            } else {
                "lab_data/ldb_granite.csv"
            };
            let (n, s) = usual(lab, model, |_| {});
            let (n_run, s_run) = measured(dir);
            eprintln!(
                "{dir}: estimated {n} tests {s:.0} CPU s, ran {n_run} tests {s_run:.0} CPU s"
            );
            let r = n as f64 / n_run as f64;
            assert!(
                (0.75..=1.25).contains(&r),
                "{dir}: {n} against {n_run} tests"
            );
            let r = s / s_run;
            let hi = if dir == "ldb_granite" { 10.0 } else { 3.0 };
            assert!(
                (1.0 / 3.0..=hi).contains(&r),
                "{dir}: {s:.0} against {s_run:.0} CPU s"
            );
        }
    }

    #[test]
    fn the_committed_calibrations_run_without_yes_and_a_huge_one_asks() {
        // the README's calibrate commands and the diagnoses' candidate refits (L/Dmin 10,
        // 3 seeds); those past the cap carry --yes in their report's command
        let gaa = usual("lab_data/gaa.csv", None, |_| {}).1;
        let ldb = usual("lab_data/ldb_granite.csv", None, |_| {}).1;
        let slit = usual(
            "lab_data/ldb_granite.csv",
            Some(Model::SlitFlatJoint),
            |_| {},
        )
        .1;
        let gaa_diagnosis = usual("lab_data/gaa.csv", Some(Model::FlatJoint), |_| {}).1;
        let ldb_diagnosis: f64 = [Model::FlatJoint, Model::RollingResistance]
            .map(|m| usual("lab_data/ldb_granite.csv", Some(m), |_| {}).1)
            .iter()
            .sum();
        // docs/calibrate.md: "close to the previous default"
        let docs = usual("lab_data/gaa.csv", None, |o| {
            o.polish_iters = 4;
            o.friction_all_confinements = true;
        })
        .1;
        eprintln!("gaa {gaa:.0}, ldb {ldb:.0}, slit {slit:.0}, gaa diagnosis {gaa_diagnosis:.0}, ldb diagnosis {ldb_diagnosis:.0}, docs {docs:.0} CPU s");
        for s in [gaa, ldb, docs] {
            assert!(s <= MAX_CPU_S_WITHOUT_YES, "{s} CPU s");
        }
        // reports/calibration/ldb_granite_slit_flat_joint (57 min 49 s on 2 threads) and
        // the diagnoses (reports/diagnosis/gaa 53 min 25 s, ldb_granite 30 min 53 s beside
        // its slit flat joints' calibration): their commands carry --yes
        for s in [slit, gaa_diagnosis, ldb_diagnosis] {
            assert!(s > MAX_CPU_S_WITHOUT_YES, "{s} CPU s");
        }
        let (_, s10) = usual("lab_data/gaa.csv", None, |_| {});
        let (_, s) = usual("lab_data/gaa.csv", None, |o| o.max_iters = 1000);
        assert!(s > MAX_CPU_S_WITHOUT_YES, "{s}");
        let (_, s) = usual("lab_data/gaa.csv", None, |o| o.polish_iters = 1000);
        assert!(s > MAX_CPU_S_WITHOUT_YES, "{s}");
        // the estimate grows with the cube's resolution as (L/Dmin)^4 run directly there;
        // corrected from 10 it is the coarse sequence and a few evaluations at 20
        let direct = |o: &mut CalibrateOptions| {
            o.resolution = 20.0;
            o.coarse_resolution = 20.0;
        };
        let (_, s20) = usual("lab_data/gaa.csv", None, direct);
        assert!(s20 > 5.0 * s10, "{s10} {s20}");
        let (_, c20) = usual("lab_data/gaa.csv", None, |o| o.resolution = 20.0);
        assert!(c20 < s20 / 3.0 && c20 > s10 / 2.0, "{s10} {c20} {s20}");
    }
}

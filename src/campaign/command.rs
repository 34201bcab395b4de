//! The `campaign` command: its options and their checks, then a true-triaxial schedule
//! (`--schedule`) run end to end into a report, one of the paper's parameter studies
//! (`--study`) or a model-extension reach spec (`--reach`).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use super::runner::RunnerOptions;
use super::schedule::Schedule;
use super::slurm;
use super::sweeps::{run_and_report, StudySpec};
use super::{run_pipeline, CampaignOptions, PipelineOptions};
use crate::criteria::FitOptions;
use crate::params::MicroParams;
use crate::stability::StudyOptions;
use crate::virtual_lab::cost::Tests;
use crate::virtual_lab::{RunOptions, DEFAULT_RESOLUTION, PAPER_RESOLUTION};

use super::CALIBRATED_PARAMS;

/// Options of `rockfit campaign` (each field is the option of its name).
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignCommandOptions {
    /// Micro-parameters (MicroParams JSON), or `table4` for the paper's Table 4. Default:
    /// reports/calibration/gaa/params.json when it exists, else Table 4 (said in the report).
    pub params: Option<String>,
    /// Schedule of (σ3, σ2) states (JSON).
    pub schedule: PathBuf,
    /// Run a parameter study spec instead of a schedule (JSON).
    pub study: Option<PathBuf>,
    /// Run a model-extension reach spec instead of a schedule (JSON, campaign/reach.rs).
    pub reach: Option<PathBuf>,
    /// Output folder (report, strengths.csv, checkpoint in runs/).
    pub out: PathBuf,
    /// Sample resolution L/Dmin (default: the schedule's, else 15; the paper's is 59.26).
    pub resolution: Option<f64>,
    /// Use the paper's resolution (L/Dmin = 160/2.7).
    pub paper_resolution: bool,
    /// Seeds per state (default: the schedule's).
    pub seeds: Option<u64>,
    /// UCS (MPa) for schedules given as fractions of the UCS (default: measured by virtual UCS tests).
    pub ucs_mpa: Option<f64>,
    /// Worker threads, at least 1 (default: all cores).
    pub threads: Option<usize>,
    /// Sample cache folder.
    pub cache: PathBuf,
    /// Skip the stability studies.
    pub no_stability: bool,
    /// Bootstrap resamples of the stability study.
    pub bootstrap: usize,
    /// Points per axis of the (c, φ) grid of the report fits.
    pub grid: usize,
    /// Step cap of one test (confinement stages get a quarter). Default 20,000 × L/Dmin: a
    /// state beyond the sample's strength (its servo walls cannot settle) fails in minutes,
    /// not hours; a normal test takes about 2,000 × L/Dmin steps.
    pub max_steps: Option<u64>,
    /// Loading-rate schedule of every compression test: platens this many times faster
    /// while the sample is elastic, the set rate from the first sign of damage (1 =
    /// constant rate; reports/performance checks the default). Part of each record's key.
    pub fast_elastic: f64,
    /// Middle stage of the schedule (1 = off; `simulate --mid-rate`). Part of each record's
    /// key.
    pub mid_rate: f64,
    pub cluster: super::slurm::ClusterOptions,
    /// A `rockfit posterior` output folder (samples.csv, posterior.json): run the schedule
    /// on the posterior's base point and on thinned posterior draws, and give every strength
    /// and criterion a band (campaign/posterior.rs).
    pub posterior: Option<PathBuf>,
    /// Posterior draws to run (default 8, at most 32; only with `posterior`).
    pub posterior_draws: Option<usize>,
    /// Run past the caps that keep a run within about an hour of CPU (the message gives
    /// the estimate).
    pub yes: bool,
}

impl Default for CampaignCommandOptions {
    /// The command's defaults (`out` empty: every run names one).
    fn default() -> Self {
        CampaignCommandOptions {
            params: None,
            schedule: PathBuf::from("experiments/paper_true_triaxial.json"),
            study: None,
            reach: None,
            out: PathBuf::new(),
            resolution: None,
            paper_resolution: false,
            seeds: None,
            ucs_mpa: None,
            threads: None,
            cache: PathBuf::from("cache/samples"),
            no_stability: false,
            bootstrap: 100,
            grid: 100,
            max_steps: None,
            fast_elastic: crate::virtual_lab::spec::DEFAULT_FAST_ELASTIC,
            mid_rate: crate::virtual_lab::spec::DEFAULT_MID_RATE,
            cluster: Default::default(),
            posterior: None,
            posterior_draws: None,
            yes: false,
        }
    }
}

/// The micro-parameters and a description of where they came from.
pub fn load_params(arg: Option<&str>) -> Result<(MicroParams, String)> {
    let read = |p: &Path| -> Result<MicroParams> { MicroParams::read_file(p) };
    match arg {
        Some("table4") => Ok((
            MicroParams::paper_table4(),
            "the paper's Table 4 (`--params table4`)".into(),
        )),
        // The calibration's own output path falls back like the default, so the documented
        // command works before `calibrate` has written it; any other missing file is an error.
        Some(p) if p != CALIBRATED_PARAMS => {
            let path = Path::new(p);
            if !path.exists() {
                bail!("--params {p}: no such file (omit --params to use {CALIBRATED_PARAMS} or, while it does not exist, the paper's Table 4; or pass `--params table4`)");
            }
            Ok((read(path)?, format!("`{p}`")))
        }
        _ => {
            let path = Path::new(CALIBRATED_PARAMS);
            if path.exists() {
                Ok((read(path)?, format!("`{CALIBRATED_PARAMS}`")))
            } else {
                eprintln!("note: {CALIBRATED_PARAMS} not found; using the paper's Table 4");
                Ok((
                    MicroParams::paper_table4(),
                    format!(
                        "the paper's Table 4 ({CALIBRATED_PARAMS} did not exist when this ran)"
                    ),
                ))
            }
        }
    }
}

/// Refuse out-of-range options before anything is read or written (the schedule and the
/// params are read, not written, before the run starts); messages name the option.
pub fn validate(a: &CampaignCommandOptions) -> Result<()> {
    // what the command line refuses as syntax first, for front ends without its parser
    if a.study.is_some() && a.reach.is_some() {
        bail!("--reach cannot be used with --study");
    }
    if a.paper_resolution && a.resolution.is_some() {
        bail!("--paper-resolution cannot be used with --resolution");
    }
    a.cluster.validate()?;
    validate_posterior(a)?;
    crate::io::check_out_files(&a.out, super::REPORT_FILES)?;
    if let Some(r) = a.resolution {
        if !(r.is_finite() && (3.0..=200.0).contains(&r)) {
            bail!("--resolution (L/Dmin) must be in [3, 200], got {r}");
        }
        crate::virtual_lab::spec::check_working_resolution("--resolution", r)
            .map_err(anyhow::Error::msg)?;
    }
    if let Some(s) = a.seeds {
        crate::io::check_count("--seeds", s as usize)?;
    }
    if let Some(t) = a.threads {
        crate::io::check_count("--threads", t)?;
    }
    if let Some(u) = a.ucs_mpa {
        if !(u.is_finite() && u > 0.0) {
            bail!("--ucs-mpa must be a positive number, got {u}");
        }
    }
    if a.grid < 2 {
        bail!("--grid must be at least 2, got {}", a.grid);
    }
    if let Some(m) = a.max_steps {
        crate::io::check_count("--max-steps", m as usize)?;
    }
    RunOptions::check_fast_elastic_flag(a.fast_elastic)?;
    RunOptions::check_mid_rate_flag(a.mid_rate)?;
    if a.study.is_some() {
        for (set, name) in [
            (a.seeds.is_some(), "--seeds"),
            (a.ucs_mpa.is_some(), "--ucs-mpa"),
            (a.no_stability, "--no-stability"),
        ] {
            if set {
                bail!("{name} does not apply to --study (a study spec sets its own seeds and runs no criteria)");
            }
        }
    }
    if a.grid > crate::criteria::command::MAX_GRID {
        bail!(
            "--grid {} is above {}: the criteria fits would run for hours",
            a.grid,
            crate::criteria::command::MAX_GRID
        );
    }
    let mode = if a.study.is_some() {
        Some("--study")
    } else if a.reach.is_some() {
        Some("--reach")
    } else {
        None
    };
    if let Some(mode) = mode {
        for (set, name) in [
            (a.grid != 100, "--grid"),
            (a.bootstrap != 100, "--bootstrap"),
            (a.reach.is_some() && a.seeds.is_some(), "--seeds"),
            (a.reach.is_some() && a.ucs_mpa.is_some(), "--ucs-mpa"),
            (a.reach.is_some() && a.no_stability, "--no-stability"),
            (
                a.reach.is_some() && a.cluster.active(),
                "the cluster options (--emit-slurm, --task, --collect, --list-missing)",
            ),
        ] {
            if set {
                bail!("{name} does not apply to {mode} (it fits no criteria; its spec sets its own seeds and runs here)");
            }
        }
    }
    if a.yes && a.cluster.active() {
        bail!("--yes does not apply to the cluster options (--emit-slurm, --task, --collect, --list-missing): nothing runs on this machine past the run-size cap (a task is one test, a collect reads the cluster's records)");
    }
    Ok(())
}

/// The posterior options: a draw count in range and only with `--posterior`, which runs
/// a schedule here on the posterior's own base point.
fn validate_posterior(a: &CampaignCommandOptions) -> Result<()> {
    use super::posterior::MAX_DRAWS;
    let Some(dir) = &a.posterior else {
        if a.posterior_draws.is_some() {
            bail!("--posterior-draws needs --posterior (the folder of `rockfit posterior`)");
        }
        return Ok(());
    };
    if let Some(n) = a.posterior_draws {
        if !(1..=MAX_DRAWS).contains(&n) {
            bail!("--posterior-draws must be in [1, {MAX_DRAWS}] (each draw is a whole campaign), got {n}");
        }
    }
    for (set, name) in [
        (a.study.is_some(), "--study"),
        (a.reach.is_some(), "--reach"),
        (
            a.cluster.active(),
            "the cluster options (--emit-slurm, --task, --collect, --list-missing)",
        ),
        (a.params.is_some(), "--params"),
    ] {
        if set {
            bail!("--posterior cannot be used with {name} (it runs a schedule here, on the base params of {})", dir.join("posterior.json").display());
        }
    }
    Ok(())
}

/// Run `rockfit campaign`.
pub fn run(args: &CampaignCommandOptions) -> Result<()> {
    validate(args)?;
    let threads = args.threads.unwrap_or_else(rayon::current_num_threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("building the thread pool")?;
    pool.install(|| run_inner(args, threads))
}

fn run_inner(args: &CampaignCommandOptions, threads: usize) -> Result<()> {
    // The posterior's draws are read and checked before anything is written.
    let posterior = match &args.posterior {
        Some(dir) => Some(super::posterior::read_draws(
            dir,
            args.posterior_draws
                .unwrap_or(super::posterior::DEFAULT_DRAWS),
        )?),
        None => None,
    };
    let (mut params, params_source) = match &posterior {
        Some(p) => (
            p.base.clone(),
            format!("the posterior's base point, {}", p.base_source),
        ),
        None => load_params(args.params.as_deref())?,
    };
    let explicit = if args.paper_resolution {
        Some(PAPER_RESOLUTION)
    } else {
        args.resolution
    };
    // A calibrated params file runs at its own resolution unless told otherwise (warned).
    let provenance = params.provenance.take();
    let resolution = match (&provenance, explicit) {
        (None, r) => r,
        (Some(p), r) => {
            let (r, warnings) = crate::params::provenance::resolve_resolution(
                crate::virtual_lab::genesis::GENESIS_VERSION,
                r,
                Some(p),
                |p| p.resolution,
                DEFAULT_RESOLUTION,
                &params_source,
            );
            for w in warnings {
                eprintln!("{w}");
            }
            Some(r)
        }
    };
    // The step cap scales with the resolution of the run (the loading rate per step does).
    let res_for_cap = resolution
        .unwrap_or(DEFAULT_RESOLUTION)
        .max(DEFAULT_RESOLUTION);
    let mut runner = RunnerOptions {
        checkpoint_dir: Some(args.out.join("runs")),
        run: RunOptions {
            cache_dir: Some(args.cache.clone()),
            max_steps: args
                .max_steps
                .unwrap_or((20_000.0 * res_for_cap).round() as u64),
            fast_elastic_factor: args.fast_elastic,
            mid_rate_factor: args.mid_rate,
            ..Default::default()
        },
        max_computed: None,
        progress: crate::progress::enabled(),
        stored_only: false,
    };
    let command = crate::io::regenerate_command();
    if let Some(path) = &args.reach {
        let spec = super::reach::ReachSpec::read(path)?;
        let groups = super::reach::reach_test_groups(&spec, &params)?;
        let what = format!(
            "{}: {} settings × their resolutions × {} tests × {} seeds",
            path.display(),
            spec.settings.len(),
            2 + spec.confining_mpa.len(),
            spec.seeds
        );
        crate::virtual_lab::cost::check_tests(&what, &groups, args.yes)?;
        let r = super::reach::run_and_report(
            &spec,
            &params,
            &params_source,
            &runner,
            &args.out,
            &command,
        )?;
        eprintln!(
            "reach {}: {} rows, {} tests computed, {} reused, {:.0} s; report in {}",
            spec.name,
            r.rows.len(),
            r.counts.computed,
            r.counts.reused,
            r.wall_time_s,
            args.out.join("README.md").display()
        );
        return Ok(());
    }
    if let Some(study) = &args.study {
        let spec = StudySpec::read(study)?;
        let tasks = |r: &RunnerOptions| slurm::study_tasks(&spec, &params, resolution, r);
        if slurm::intercept(&args.cluster, tasks, &mut runner, &args.out)? {
            return Ok(());
        }
        if !runner.stored_only {
            let groups = super::sweeps::study_test_groups(&spec, &params, resolution)?;
            let what = format!(
                "{}: {} values × {} tests × {} seeds",
                study.display(),
                spec.values.len(),
                spec.tests.len(),
                spec.seeds
            );
            crate::virtual_lab::cost::check_tests(&what, &groups, args.yes)?;
        }
        // Task and collect modes take no folder lock: array tasks run concurrently.
        let _lock = crate::lock::FolderLock::acquire(&args.out, crate::lock::Wait::Yes)?;
        let r = run_and_report(
            &spec,
            &params,
            &params_source,
            resolution,
            &runner,
            &args.out,
            &command,
        )?;
        eprintln!(
            "study {}: {} rows, {} tests computed, {} reused, {:.0} s; report in {}",
            spec.name,
            r.rows.len(),
            r.counts.computed,
            r.counts.reused,
            r.wall_time_s,
            args.out.join("README.md").display()
        );
        return Ok(());
    }
    let schedule = Schedule::read(&args.schedule)?;
    let params_path = Path::new(args.params.as_deref().unwrap_or(CALIBRATED_PARAMS));
    // the calibration's measured UCS belongs to its params file, not to a posterior's base
    let params_path = posterior.is_none().then_some(params_path);
    let ucs = crate::params::ucs_estimate::model_ucs(&params, params_path);
    for w in schedule.confinement_warnings(ucs.as_ref()) {
        eprintln!("{w}");
    }
    let mut copts = CampaignOptions {
        resolution: resolution
            .or(schedule.resolution)
            .unwrap_or(DEFAULT_RESOLUTION),
        seeds: args.seeds.unwrap_or(schedule.seeds),
        seed_base: schedule.seed_base,
        side_m: schedule.side_mm * 1e-3,
        ucs_mpa: args.ucs_mpa,
        runner,
    };
    if copts.seed_base.checked_add(copts.seeds).is_none() {
        bail!(
            "{}: seed_base {} + --seeds {} overflows (the seeds would wrap to 0)",
            args.schedule.display(),
            copts.seed_base,
            copts.seeds
        );
    }
    let fit = FitOptions {
        grid_n: args.grid.max(2),
        ..Default::default()
    };
    let stability = (!args.no_stability).then(|| StudyOptions {
        bootstrap: args.bootstrap,
        progress: crate::progress::enabled(),
        ..Default::default()
    });
    let popts = PipelineOptions {
        fit,
        stability,
        commands: vec![command],
        params_source,
        threads,
    };
    let c0 = copts.clone();
    let tasks = |r: &RunnerOptions| slurm::campaign_tasks(&params, &schedule, &c0, r);
    if slurm::intercept(&args.cluster, tasks, &mut copts.runner, &args.out)? {
        return Ok(());
    }
    if posterior.is_some() && schedule.needs_ucs() && copts.ucs_mpa.is_none() {
        bail!(
            "{}: --posterior needs a schedule in MPa, or --ucs-mpa: with the UCS measured per draw, each draw would run other states",
            args.schedule.display()
        );
    }
    // the point campaign and every draw
    let runs = 1 + posterior.as_ref().map_or(0, |p| p.draws.len() as u64);
    let n = schedule.states(1.0).len() as u64 * copts.seeds * runs;
    let what = format!(
        "{}: {} states × {} seeds{}",
        args.schedule.display(),
        n / copts.seeds / runs,
        copts.seeds,
        if runs > 1 {
            format!(
                " × {runs} parameter sets (the base point and {} posterior draws)",
                runs - 1
            )
        } else {
            String::new()
        }
    );
    // a collect computes nothing: its tests are the cluster's
    if !copts.runner.stored_only {
        // every state runs the true-triaxial path (hydrostatic, then σ2, then σ1)
        let groups = [Tests::new(
            n,
            crate::virtual_lab::cost::TestKind::TrueTriaxial,
            copts.resolution,
            &params,
        )];
        crate::virtual_lab::cost::check_tests(&what, &groups, args.yes)?;
    }
    eprintln!(
        "campaign {}: {} tests at L/Dmin = {} on {threads} threads",
        schedule.name, n, copts.resolution
    );
    crate::virtual_lab::SampleSpec::cube(copts.side_m, copts.resolution, copts.seed_base)
        .validate()
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.schedule.display()))?;
    // The whole campaign owns the folder (see crate::lock): a second campaign on it waits,
    // then reuses every record this one stored.
    let _lock = crate::lock::FolderLock::acquire(&args.out, crate::lock::Wait::Yes)?;
    if let Some(post) = &posterior {
        let (out, pc) =
            super::posterior::run_and_report(post, &params, &schedule, &copts, &popts, &args.out)?;
        eprintln!(
            "campaign {} with {} posterior draws: {} tests computed, {} reused (the base point: {} computed, {} reused); report in {}",
            schedule.name,
            post.draws.len(),
            pc.counts.computed + out.run_counts.computed,
            pc.counts.reused + out.run_counts.reused,
            out.run_counts.computed,
            out.run_counts.reused,
            args.out.join("README.md").display()
        );
        return Ok(());
    }
    let out = run_pipeline(&params, &schedule, &copts, &popts, &args.out)?;
    for f in &out.result.failures {
        eprintln!("warning: test failed (left out of its state's mean): {f}");
    }
    eprintln!(
        "campaign {}: {} tests computed, {} reused; tests {:.0} s, fit {:.1} s, stability {:.1} s; report in {}",
        schedule.name,
        out.run_counts.computed,
        out.run_counts.reused,
        out.timing.tests_s,
        out.timing.fit_s,
        out.timing.stability_s,
        args.out.join("README.md").display()
    );
    Ok(())
}

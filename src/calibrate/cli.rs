//! `rockfit calibrate`: read a lab file, derive the targets, run the Yang
//! sequence on the DEM virtual lab (resumable from the checkpoint in the output
//! folder) and write the report to reports/calibration/<rock>/.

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
use crate::measured::{read_lab_file, MacroProps};
use crate::params::MicroParams;

/// Default resolution (cube side / Dmin) of `rockfit calibrate`: coarse enough to
/// finish in minutes on 2 cores; `--resolution 59.3` is the paper's.
pub const DEFAULT_RESOLUTION: f64 = 10.0;

/// Arguments of `rockfit calibrate`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Lab data file (format: lab_data/README.md).
    #[arg(long)]
    pub lab: PathBuf,
    /// Output folder [default: reports/calibration/<rock name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Virtual sample resolution: cube side / Dmin (disc: diameter / Dmin). The paper: 59.3.
    #[arg(long, default_value_t = DEFAULT_RESOLUTION)]
    pub resolution: f64,
    /// Sample seeds per evaluation (averaged; their scatter is the model noise).
    #[arg(long, default_value_t = 3)]
    pub seeds: usize,
    /// First sample seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Relative tolerance of each match (widened to the model noise where larger).
    #[arg(long, default_value_t = 0.02)]
    pub tolerance: f64,
    /// Solver iterations per 1-D stage.
    #[arg(long, default_value_t = 10)]
    pub max_iters: u64,
    /// Nelder–Mead iterations of the joint (σ̄c, τ̄c, μ) polish; 0 switches it off.
    /// (2 by default: each iteration costs 1–3 evaluations of UCS, one triaxial and a
    /// Brazilian test on every seed; 4 gave the previous, slower report.)
    #[arg(long, default_value_t = 2)]
    pub polish_iters: u64,
    /// Read φ in stage 5 and the polish from every lab confinement, not only UCS and the
    /// highest confinement (slower; the check stages use every confinement either way).
    #[arg(long)]
    pub friction_all_confinements: bool,
    /// Starting micro-parameters (JSON MicroParams; default the paper's Table 4).
    #[arg(long)]
    pub start: Option<PathBuf>,
    /// Axial strain per DEM step (loading rate) of the virtual tests.
    #[arg(long)]
    pub strain_per_step: Option<f64>,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Ignore (and overwrite) an existing checkpoint.
    #[arg(long)]
    pub fresh: bool,
    /// Sample cache folder (packed geometries).
    #[arg(long, default_value = "cache/samples")]
    pub sample_cache: PathBuf,
    /// Stop with an error after this many newly computed tests (to exercise resuming).
    #[arg(long, hide = true)]
    pub max_runs: Option<usize>,
}

/// Run `rockfit calibrate`.
pub fn run(args: Args) -> Result<()> {
    let t0 = Instant::now();
    let lab = read_lab_file(&args.lab)?;
    let mac = MacroProps::from_lab(&lab);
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
    let targets = Targets::from_macro(&mac).with_context(|| format!("{}", args.lab.display()))?;
    anyhow::ensure!(args.seeds >= 1, "--seeds must be at least 1");
    anyhow::ensure!(
        args.tolerance > 0.0 && args.tolerance < 0.5,
        "--tolerance must be in (0, 0.5)"
    );
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports/calibration").join(&lab.name));
    let start: MicroParams = match &args.start {
        Some(p) => crate::io::read_json(p)?,
        None => MicroParams::paper_table4(),
    };
    start
        .validate()
        .map_err(|e| anyhow::anyhow!("--start: {e}"))?;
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
    let ckpt = out.join("checkpoint.json");
    if args.fresh && ckpt.exists() {
        std::fs::remove_file(&ckpt).with_context(|| format!("removing {}", ckpt.display()))?;
    }
    let store = Store::open(Some(&ckpt))?;
    if !store.is_empty() {
        eprintln!(
            "resuming: {} finished tests in {}",
            store.len(),
            ckpt.display()
        );
    }
    let seeds: Vec<u64> = (0..args.seeds as u64).map(|i| args.seed + i).collect();
    let history = History::default();
    let mut eval = Evaluator::new(&dem, &store, seeds.clone());
    eval.add_observer(&history);
    eval.max_computed = args.max_runs;
    let cfg = DriverConfig {
        start,
        rel_tol: args.tolerance,
        max_iters: args.max_iters,
        polish_iters: args.polish_iters,
        friction_all_confinements: args.friction_all_confinements,
        ..DriverConfig::default()
    };
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = args.threads {
            b = b.num_threads(n);
        }
        b.build()?
    };
    let threads = pool.current_num_threads();
    let cal = pool.install(|| calibrate(&eval, &targets, &cfg))?;
    let run = RunInfo {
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
        threads,
        command: std::env::args().collect::<Vec<_>>().join(" "),
    };
    write_report(&out, &lab, &mac, &cal, &history.snapshot(), &run)?;
    println!("{}", super::report::table_md(&lab, &mac, &cal, &run));
    println!("wrote {}", out.display());
    Ok(())
}

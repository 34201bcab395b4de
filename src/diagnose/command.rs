//! The `diagnose` command: its options and their checks, then read a lab file, take (or
//! make) the base calibration, compare, flag, name causes, extend and report into
//! reports/diagnosis/<rock>/, every virtual test through the checkpoint there so a killed
//! run resumes with nothing recomputed.

use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Instant;

use anyhow::{bail, Context, Result};

use super::causes::name_causes;
use super::compare::{observe, LabView};
use super::report::{verdict, write_all, Diagnosis, RunInfo};
use super::select::{self, nominate, refit, score, CandidateResult, RefitSetup, Select};
use crate::calibrate::dem_backend::DemLab;
use crate::calibrate::{Evaluator, Store, VirtualLab};
use crate::measured::{read_checked, LabChecks};
use crate::params::MicroParams;

/// Options of `rockfit diagnose` (each field is the option of its name).
#[derive(Debug, Clone, PartialEq)]
pub struct DiagnoseOptions {
    /// Lab data file (format: lab_data/README.md).
    pub lab: PathBuf,
    /// Folder of the base calibration (its params.json) [default: reports/calibration/<rock>
    /// when it has one, else OUT/base, calibrated there when missing].
    pub calibration: Option<PathBuf>,
    /// Virtual sample resolution L/Dmin [default: the calibration's (its provenance), else 10].
    pub resolution: Option<f64>,
    /// Sample seeds per evaluation [default: as many as the calibration used, else 3].
    pub seeds: Option<usize>,
    /// Sample seeds of each calibration the diagnosis runs (the base when there is none, and
    /// every candidate) [default: as many as the base calibration used, else --seeds].
    pub calibration_seeds: Option<usize>,
    /// First sample seed (other seeds than the calibration's: the comparison is not scored
    /// on the samples the parameters were fitted to).
    pub seed: u64,
    /// Output folder [default: reports/diagnosis/<rock>].
    pub out: Option<PathBuf>,
    /// Which candidate models to calibrate in full and score: auto (those the named causes
    /// and the base calibration's limits nominate), all (every one that can apply, flagged or
    /// not), none (name the causes only).
    pub select: Select,
    /// Only these candidates (comma-separated ids: strength_ratio, flat_joint,
    /// rolling_resistance, crack_closure, slit_flat_joint) [default: every one the selection
    /// nominates].
    pub candidates: Option<Vec<String>>,
    /// Solver iterations per 1-D stage of each candidate's calibration.
    pub max_iters: u64,
    /// Nelder–Mead iterations of each candidate's polish.
    pub polish_iters: u64,
    /// Threads, at least 1 (default: all cores).
    pub threads: Option<usize>,
    /// Sample cache folder (packed geometries).
    pub sample_cache: PathBuf,
    /// Stop with an error after this many newly computed tests (to exercise resuming).
    pub max_runs: Option<usize>,
    /// Run past the caps that keep a run within about an hour of CPU (the message gives
    /// the estimate).
    pub yes: bool,
    pub slurm: super::slurm::SlurmOptions,
    /// The lab file's plausibility checks (`--allow-implausible` lifts them).
    pub checks: LabChecks,
}

impl Default for DiagnoseOptions {
    /// The command's defaults (`lab` empty: every run names one).
    fn default() -> Self {
        DiagnoseOptions {
            lab: PathBuf::new(),
            calibration: None,
            resolution: None,
            seeds: None,
            calibration_seeds: None,
            seed: 101,
            out: None,
            select: Select::Auto,
            candidates: None,
            max_iters: 10,
            polish_iters: 2,
            threads: None,
            sample_cache: PathBuf::from("cache/samples"),
            max_runs: None,
            yes: false,
            slurm: Default::default(),
            checks: LabChecks::default(),
        }
    }
}

/// Refuse out-of-range options before anything is read or written; messages name the option.
pub fn validate(a: &DiagnoseOptions) -> Result<()> {
    a.slurm.validate()?;
    if let Some(r) = a.resolution {
        if !(r.is_finite() && (3.0..=200.0).contains(&r)) {
            bail!("--resolution (cube side / Dmin) must be in [3, 200], got {r}");
        }
        crate::virtual_lab::spec::check_working_resolution("--resolution", r)
            .map_err(anyhow::Error::msg)?;
    }
    use crate::calibrate::command::{MAX_SEEDS, SEEDS_COST};
    if let Some(n) = a.seeds {
        crate::io::check_count("--seeds", n)?;
        crate::io::check_cap("--seeds", n, MAX_SEEDS, SEEDS_COST, a.yes)?;
    }
    if let Some(n) = a.calibration_seeds {
        crate::io::check_count("--calibration-seeds", n)?;
        crate::io::check_cap("--calibration-seeds", n, MAX_SEEDS, SEEDS_COST, a.yes)?;
    }
    if let Some(t) = a.threads {
        crate::io::check_count("--threads", t)?;
    }
    if let Some(c) = &a.candidates {
        crate::io::check_distinct("--candidates", c, String::clone).map_err(anyhow::Error::msg)?;
        let known: Vec<String> = select::catalogue(crate::calibrate::Model::ParallelBond)
            .into_iter()
            .map(|c| c.id)
            .collect();
        for id in c {
            if !known.contains(id) {
                bail!(
                    "--candidates: no candidate `{id}` (the catalogue: {})",
                    known.join(", ")
                );
            }
        }
    }
    crate::io::check_count("--max-iters", a.max_iters as usize)?;
    if a.max_iters > 100 || a.polish_iters > 100 {
        bail!(
            "--max-iters and --polish-iters must be at most 100, got {} and {}",
            a.max_iters,
            a.polish_iters
        );
    }
    Ok(())
}

/// The base parameters and the file they came from (calibrating into OUT/base when none).
fn base_params(
    a: &DiagnoseOptions,
    rock: &str,
    out: &std::path::Path,
) -> Result<(MicroParams, PathBuf)> {
    if let Some(dir) = &a.calibration {
        let p = dir.join("params.json");
        if !p.exists() {
            bail!("--calibration {}: no params.json in it", dir.display());
        }
        return Ok((MicroParams::read_file(&p).context("--calibration")?, p));
    }
    for dir in [
        PathBuf::from("reports/calibration").join(rock),
        out.join("base"),
    ] {
        let p = dir.join("params.json");
        if p.exists() {
            return Ok((MicroParams::read_file(&p)?, p));
        }
    }
    eprintln!(
        "no base calibration found: calibrating into {}",
        out.join("base").display()
    );
    let cal = crate::calibrate::CalibrateOptions {
        lab: a.lab.clone(),
        out: Some(out.join("base")),
        resolution: a
            .resolution
            .unwrap_or(crate::calibrate::command::DEFAULT_RESOLUTION),
        seeds: a.calibration_seeds.or(a.seeds).unwrap_or(3),
        seed: 1,
        tolerance: 0.02,
        coarse_resolution: crate::calibrate::command::DEFAULT_RESOLUTION,
        corrections: crate::calibrate::command::DEFAULT_CORRECTIONS,
        slurm: Default::default(),
        max_iters: a.max_iters,
        polish_iters: a.polish_iters,
        friction_all_confinements: false,
        start: None,
        model: None,
        strain_per_step: None,
        allow_dynamic: false,
        // the calibration's own run-size cap, lifted by the diagnosis's --yes
        yes: a.yes,
        threads: a.threads,
        fresh: false,
        sample_cache: a.sample_cache.clone(),
        max_runs: a.max_runs,
        checks: a.checks,
    };
    crate::calibrate::command::run(&cal)?;
    let p = out.join("base").join("params.json");
    Ok((MicroParams::read_file(&p)?, p))
}

/// Refuse, unless --yes, candidate calibrations estimated past the run-size cap (each
/// calibration's usual cost, `calibrate::command::usual_cost`), before any of them starts:
/// `--candidates` before the comparison, the nominated ones after it (`compared_in`: the
/// comparison is checkpointed there, so the rerun with --yes resumes after it).
fn check_candidates_size(
    a: &DiagnoseOptions,
    cands: &[select::Candidate],
    setup: &RefitSetup,
    compared_in: Option<&std::path::Path>,
) -> Result<()> {
    let mut ids = Vec::new();
    let (mut tests, mut cpu_s) = (0u64, 0.0);
    for cand in cands {
        // one that cannot be set up (crack closure without curves) is not nominated, or
        // its refit says why
        let cost = select::calibrate_args(cand, setup)
            .and_then(|c| crate::calibrate::command::usual_cost(&c).ok());
        if let Some(c) = cost {
            tests = tests.saturating_add(c.tests);
            cpu_s += c.cpu_s;
            ids.push(cand.id.clone());
        }
    }
    if ids.is_empty() {
        return Ok(());
    }
    let what = format!(
        "{} candidate calibration(s) ({}; --candidates narrows them) at --max-iters {}, --polish-iters {}, --calibration-seeds {}, --resolution {}",
        ids.len(),
        ids.join(", "),
        a.max_iters,
        a.polish_iters,
        setup.seeds,
        setup.resolution
    );
    crate::virtual_lab::cost::check_estimate(
        &what,
        &format!("about {tests} virtual tests"),
        cpu_s,
        a.yes,
    )
    .map_err(|e| match compared_in {
        Some(out) => anyhow::anyhow!(
            "{e} (the comparison is checkpointed in {}: the rerun resumes after it)",
            out.display()
        ),
        None => e,
    })
}

/// Run `rockfit diagnose`; returns the diagnosis (tests read it directly).
pub fn run_diagnosis(a: &DiagnoseOptions) -> Result<Diagnosis> {
    let checks = a.checks;
    let t0 = Instant::now();
    validate(a)?;
    let lab = read_checked(&a.lab, checks)?;
    let view = LabView::new(&lab);
    for u in &view.unchecked {
        eprintln!("diagnose: {u}");
    }
    for s in &view.assumptions {
        eprintln!("diagnose: assumption: {s}");
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports/diagnosis").join(&lab.name));
    crate::io::check_out_files(&out, &["README.md", "diagnosis.json", "details.json"])?;
    // the inputs first: a refused --calibration leaves no empty output folder behind
    let (base, base_file) = base_params(a, &lab.name, &out)?;
    let prov = base.provenance.as_ref();
    let resolution = a
        .resolution
        .or(prov.map(|p| p.resolution))
        .unwrap_or(crate::calibrate::command::DEFAULT_RESOLUTION);
    let n_seeds = a.seeds.or(prov.map(|p| p.seeds.len())).unwrap_or(3).max(1);
    if a.seed.checked_add(n_seeds as u64).is_none() {
        bail!("--seed {} + {n_seeds} seeds overflows", a.seed);
    }
    let seeds: Vec<u64> = (0..n_seeds as u64).map(|i| a.seed + i).collect();
    let cube_m = lab.sample_size_mm.unwrap_or(160.0) / 1000.0;
    let disc_m = if lab.brazilian.is_empty() {
        0.05
    } else {
        lab.brazilian.iter().map(|b| b.diameter_mm).sum::<f64>()
            / lab.brazilian.len() as f64
            / 1000.0
    };
    let dem = DemLab::new(cube_m, disc_m, resolution, Some(a.sample_cache.clone()));
    let base_summary = base_file
        .parent()
        .and_then(|d| select::read_summary(d).map(|(cal, res)| (d.to_path_buf(), cal, res)));
    let setup = RefitSetup {
        lab: a.lab.clone(),
        dir: out.join("candidates"),
        resolution,
        seeds: a
            .calibration_seeds
            .or(prov.map(|p| p.seeds.len().max(1)))
            .unwrap_or(n_seeds),
        first_seed: prov.and_then(|p| p.seeds.first().copied()).unwrap_or(1),
        max_iters: a.max_iters,
        polish_iters: a.polish_iters,
        threads: a.threads,
        sample_cache: a.sample_cache.clone(),
        max_runs: a.max_runs,
        checks,
        base: base_summary,
    };
    // named candidates are known before the comparison: their cost is asked for first
    if let (Some(only), None) = (&a.candidates, &a.slurm.emit_slurm) {
        let named: Vec<select::Candidate> = select::catalogue(crate::calibrate::Model::of(&base))
            .into_iter()
            .filter(|c| only.contains(&c.id))
            .collect();
        check_candidates_size(a, &named, &setup, None)?;
    }
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let _lock = crate::lock::FolderLock::acquire(&out, crate::lock::Wait::Yes)?;
    let ckpt = out.join("checkpoint.json");
    let store = Store::resume(&ckpt, false)?;
    let mut eval = Evaluator::new(&dem, &store, seeds.clone());
    eval.max_computed = a.max_runs;
    let pool = crate::io::thread_pool(a.threads)?;
    let threads = pool.current_num_threads();
    let mut phases = Vec::new();
    let mut emitted = false;
    let d = pool.install(
        || -> Result<(Diagnosis, Option<Vec<crate::calibrate::TestStats>>)> {
            let t = Instant::now();
            eval.set_stage("compare");
            let bar = crate::progress::spinner("compare: every lab observation on the base model");
            let base_stats = eval.evaluate(&base, &view.tests)?;
            bar.finish_and_clear();
            let obs = observe(&view, &base_stats);
            phases.push(("compare".to_string(), t.elapsed().as_secs_f64()));
            let causes = name_causes(&obs, &base);
            // the calibration's own record of its limits, and what the parameters show where
            // it has none (a params file alone, or a summary older than the record)
            let mut limits = setup
                .base
                .as_ref()
                .map_or(Vec::new(), |(_, cal, _)| cal.limits.clone());
            for l in select::limits_of_params(&base) {
                if !limits.iter().any(|m| m.knob == l.knob && m.kind == l.kind) {
                    limits.push(l);
                }
            }
            let (mut noms, mut skipped) = nominate(&causes, &limits, &base, &view, a.select);
            if let Some(only) = &a.candidates {
                noms.retain(|n| {
                    let keep = only.contains(&n.candidate.id);
                    if !keep {
                        skipped.push(format!(
                            "{} ({}): not tried: not among --candidates",
                            n.candidate.id,
                            n.reasons.join("; ")
                        ));
                    }
                    keep
                });
            }
            if a.slurm.emit_slurm.is_none() {
                let cands: Vec<select::Candidate> =
                    noms.iter().map(|n| n.candidate.clone()).collect();
                check_candidates_size(a, &cands, &setup, Some(&out))?;
            }
            if let Some(dir) = &a.slurm.emit_slurm {
                let jobs: Vec<(String, Vec<String>)> = noms
                    .iter()
                    .filter_map(|n| {
                        select::calibrate_args(&n.candidate, &setup)
                            .map(|c| (n.candidate.id.clone(), select::calibrate_argv(&c)))
                    })
                    .collect();
                super::slurm::emit(&a.slurm, dir, &out, &jobs)?;
                eprintln!(
                    "wrote {} candidate calibration(s) ({}) as a Slurm job array into {}: submit with {}/submit.sh; the diagnosis job after them writes the report",
                    jobs.len(),
                    jobs.iter().map(|j| j.0.as_str()).collect::<Vec<_>>().join(", "),
                    dir.display(),
                    dir.display()
                );
                emitted = true;
                noms.clear();
            }
            // the candidates' calibrations side by side on the cores (each its own folder,
            // checkpoint and lock), then each scored on the diagnosis's seeds
            let t = Instant::now();
            use rayon::prelude::*;
            let refits: Vec<Result<select::Refit>> = noms
                .par_iter()
                .map(|n| refit(&n.candidate, &setup))
                .collect();
            if !noms.is_empty() {
                phases.push((
                    "calibrate candidates".to_string(),
                    t.elapsed().as_secs_f64(),
                ));
            }
            let k_base = select::fitted_parameters(&base);
            let mut results = Vec::new();
            let mut cand_stats = Vec::new();
            for (n, r) in noms.iter().zip(refits) {
                let r = r?;
                let t = Instant::now();
                eval.set_stage(&format!("score {}", n.candidate.id));
                let stats = eval.evaluate(&r.params, &view.tests)?;
                let after = observe(&view, &stats);
                let sc = score(&obs, &after, k_base, select::fitted_parameters(&r.params));
                phases.push((
                    format!("score {}", n.candidate.id),
                    t.elapsed().as_secs_f64(),
                ));
                results.push(CandidateResult {
                    candidate: n.candidate.clone(),
                    reasons: n.reasons.clone(),
                    refit: r,
                    score: sc,
                    rank: 0,
                    accepted: false,
                    observations: after,
                });
                cand_stats.push((n.candidate.id.clone(), stats));
            }
            select::rank(&mut results);
            let shown = results.first().map(|r| r.candidate.id.clone());
            let ext_stats = shown.and_then(|id| {
                cand_stats
                    .into_iter()
                    .find(|(c, _)| *c == id)
                    .map(|(_, s)| s)
            });
            let verdict = verdict(&obs, &causes, &results);
            Ok((
                Diagnosis {
                    rock: lab.name.clone(),
                    base_params: base.clone(),
                    observations: obs,
                    causes,
                    base_limits: limits,
                    candidates: results,
                    not_tried: skipped,
                    unchecked: view.unchecked.clone(),
                    assumptions: view.assumptions.clone(),
                    verdict,
                    base_stats,
                },
                ext_stats,
            ))
        },
    )?;
    let (diag, ext_stats) = d;
    if emitted {
        // the report comes from the diagnosis job, once the candidates are calibrated
        return Ok(diag);
    }
    let run = RunInfo {
        command: crate::io::regenerate_command(),
        lab_file: a.lab.display().to_string(),
        base_params_file: base_file.display().to_string(),
        resolution: dem.resolution(),
        disc_resolution: dem.disc_resolution,
        seeds,
        select: a.select,
        tests_computed: eval.computed.load(Ordering::SeqCst),
        tests_reused: eval.reused.load(Ordering::SeqCst),
        wall_time_s: t0.elapsed().as_secs_f64(),
        phases,
        threads,
    };
    // a rerun that computed nothing and reached the same diagnosis keeps the report (and
    // the timings of the run that computed it)
    let prev: Option<serde_json::Value> = crate::io::read_json(&out.join("diagnosis.json")).ok();
    let same = prev
        .as_ref()
        .is_some_and(|p| crate::io::same_up_to_new_defaults(p, &super::report::schema_json(&diag)));
    if run.tests_computed == 0 && same {
        eprintln!(
            "results unchanged: all tests came from {}; the report is kept ({:.1} s)",
            ckpt.display(),
            run.wall_time_s
        );
    } else {
        write_all(&out, &view, &diag, &run, ext_stats.as_deref())?;
    }
    crate::io::write_json(&out.join("last_run.json"), &run)?;
    eprintln!(
        "diagnose: computed {} tests, {} from the checkpoint, in {:.1} s",
        run.tests_computed, run.tests_reused, run.wall_time_s
    );
    println!("{}", diag.verdict);
    println!("causes: {}", diag.cause_ids().join(", "));
    println!("wrote {}", out.display());
    Ok(diag)
}

/// Run `rockfit diagnose`.
pub fn run(a: &DiagnoseOptions) -> Result<()> {
    run_diagnosis(a).map(|_| ())
}

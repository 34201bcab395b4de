//! `rockfit posterior`'s work, apart from its parsing (cli.rs): read the lab file and the
//! calibrated point, set the DEM lab up as the calibration does, run the posterior through
//! the checkpoint in the output folder, and write the report.

use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Instant;

use anyhow::{bail, Context, Result};

use super::design::prior_box;
use super::pipeline::{run, Settings};
use super::report::{write, RunInfo};
use super::summary::summarize;
use crate::calibrate::config::{full_tests, DriverConfig, Targets};
use crate::calibrate::dem_backend::DemLab;
use crate::calibrate::evaluate::NotYetRun;
use crate::calibrate::knob::Knob;
use crate::calibrate::{Evaluator, Store, VirtualLab};
use crate::diagnose::compare::LabView;
use crate::measured::{read_checked, LabChecks, LabData, MacroProps};
use crate::params::MicroParams;

/// Everything one posterior run is asked for.
#[derive(Clone, Debug)]
pub struct Request {
    pub lab: PathBuf,
    pub params: PathBuf,
    /// [default: reports/posterior/<rock name>]
    pub out: Option<PathBuf>,
    pub resolution: f64,
    pub seeds: usize,
    pub seed: u64,
    /// Each knob's prior: ×/÷ this factor around its calibrated value.
    pub span: f64,
    pub settings: Settings,
    pub threads: Option<usize>,
    pub sample_cache: PathBuf,
    pub fresh: bool,
    /// Run past the run-size cap (about an hour of CPU; the message gives the estimate).
    pub yes: bool,
    pub checks: LabChecks,
    /// Instead of the lab file's posterior, the recovery study: this many synthetic lab
    /// files made at known knobs around the calibrated point, a posterior on each.
    pub recovery: Option<usize>,
    /// The cluster path (emitted Slurm scripts, and the steps they run).
    pub slurm: super::slurm::SlurmOptions,
}

/// The knobs of a posterior around `base`: the five stage knobs, and the knob of the
/// extension `base` was calibrated with (rolling resistance μr, the closure gap), each
/// with the calibration's search range.
pub fn posterior_knobs(base: &MicroParams) -> Vec<(Knob, (f64, f64))> {
    let mut k = stage_knobs();
    if base.rolling_resistance > 0.0 {
        k.push((
            Knob::field("rolling_resistance").expect("rolling_resistance is a field"),
            crate::calibrate::model::ROLLING_RESISTANCE_RANGE,
        ));
    }
    if base.closure_gap_ratio > 0.0 {
        k.push((
            Knob::field("closure_gap_ratio").expect("closure_gap_ratio is a field"),
            crate::calibrate::model::CLOSURE_GAP_RANGE,
        ));
    }
    k
}

/// The five stage knobs and the calibration's search ranges of each.
pub fn stage_knobs() -> Vec<(Knob, (f64, f64))> {
    let c = DriverConfig::default();
    vec![
        (Knob::modulus(), c.modulus_range_gpa),
        (Knob::stiffness_ratio(), c.ratio_range),
        (Knob::tensile_strength(), c.strength_range_mpa),
        (Knob::shear_strength(), c.strength_range_mpa),
        (Knob::friction(), c.friction_range),
    ]
}

/// The DEM lab of a lab file, as `rockfit calibrate` sets it up (cube edge, disc diameter).
pub fn dem_lab_for(lab: &LabData, resolution: f64, cache: Option<PathBuf>) -> DemLab {
    let cube_m = lab.sample_size_mm.unwrap_or(160.0) / 1000.0;
    let disc_m = if lab.brazilian.is_empty() {
        0.05
    } else {
        lab.brazilian.iter().map(|b| b.diameter_mm).sum::<f64>()
            / lab.brazilian.len() as f64
            / 1000.0
    };
    DemLab::new(cube_m, disc_m, resolution, cache)
}

fn validate(r: &Request) -> Result<()> {
    if !(r.resolution.is_finite() && (3.0..=200.0).contains(&r.resolution)) {
        bail!(
            "--resolution (cube side / Dmin) must be in [3, 200], got {}",
            r.resolution
        );
    }
    crate::virtual_lab::spec::check_working_resolution("--resolution", r.resolution)
        .map_err(anyhow::Error::msg)?;
    crate::io::check_count("--seeds", r.seeds)?;
    if let Some(t) = r.threads {
        crate::io::check_count("--threads", t)?;
    }
    let s = &r.settings;
    if s.burn >= s.steps {
        bail!("--burn {} must be below --steps {}", s.burn, s.steps);
    }
    if !(r.span > 1.0 && r.span <= 100.0) {
        bail!("--span must be a factor in (1, 100], got {}", r.span);
    }
    if let Some(n) = r.recovery {
        crate::io::check_count("--recovery", n)?;
    }
    r.slurm.validate()?;
    if r.slurm.active() && r.recovery.is_some() {
        bail!("--recovery runs on this machine only: the cluster options (--emit-slurm, --wave) are for a lab file's posterior");
    }
    if r.seed.checked_add(r.seeds as u64).is_none() {
        bail!("--seed {} + --seeds {} overflows", r.seed, r.seeds);
    }
    Ok(())
}

/// The design and the walkers against the number of knobs `d`.
fn validate_for_knobs(s: &Settings, d: usize) -> Result<()> {
    if s.design < d + 2 {
        bail!(
            "--design must be at least {} (knobs + 2), got {}",
            d + 2,
            s.design
        );
    }
    if s.walkers < 2 * d {
        bail!(
            "--walkers must be at least {} (twice the knobs), got {}",
            2 * d,
            s.walkers
        );
    }
    Ok(())
}

/// CPU seconds of one emulator prediction per response and squared training point (the
/// variance's triangular solve, about n² multiply-adds at 1 GFLOP/s): an operation count.
const EMULATOR_S_PER_POINT2: f64 = 1e-9;
/// The lab properties the emulators stand for (UCS, T, c, E).
const RESPONSES: usize = 4;

/// Refuse, unless --yes, a posterior estimated past the run-size cap: its DEM evaluations
/// (the calibrated point, the design, the refinement and the verification, each of `tests`
/// on every seed) and its samplings (walkers × steps emulator predictions, twice with a
/// refinement).
fn check_run_size(
    r: &Request,
    tests: &[crate::calibrate::VirtualTest],
    dem: &DemLab,
    base: &MicroParams,
) -> Result<()> {
    let s = &r.settings;
    // the calibrated point and the design once; per lab file its refinement and
    // verification (and, in the recovery study, the truth's own evaluation)
    let (labs, per_lab) = match r.recovery {
        Some(n) => (n as u64, 1 + s.refine as u64 + s.verify as u64),
        None => (1, s.refine as u64 + s.verify as u64),
    };
    let points = (1 + s.design as u64).saturating_add(labs.saturating_mul(per_lab));
    let per_point = crate::calibrate::plan::TestCount::of(tests).cpu_s(
        dem.resolution(),
        dem.disc_resolution,
        base,
    );
    let n_tests = points
        .saturating_mul(tests.len() as u64)
        .saturating_mul(r.seeds as u64);
    let dem_s = points as f64 * per_point * r.seeds as f64;
    let trained = 1.0 + s.design as f64 + s.refine as f64;
    let samplings = labs as f64 * if s.refine > 0 { 2.0 } else { 1.0 };
    let mcmc_s = samplings
        * s.walkers as f64
        * s.steps as f64
        * RESPONSES as f64
        * trained
        * trained
        * EMULATOR_S_PER_POINT2;
    let what = format!(
        "{}--design {} + --refine {} + --verify {} DEM evaluations on --seeds {} at --resolution {}, --walkers {} × --steps {}",
        r.recovery.map_or(String::new(), |n| format!("--recovery {n}: ")),
        s.design, s.refine, s.verify, r.seeds, r.resolution, s.walkers, s.steps
    );
    crate::virtual_lab::cost::check_estimate(
        &what,
        &format!(
            "{n_tests} virtual tests and {} of emulator sampling",
            crate::io::duration_text(mcmc_s)
        ),
        dem_s + mcmc_s,
        r.yes,
    )
}

/// Where the run differs from the calibration that made `params` (its provenance block):
/// a posterior at another resolution or seed count is not that calibration's.
fn provenance_notes(params: &std::path::Path, resolution: f64, seeds: usize) -> Vec<String> {
    let v: serde_json::Value = match crate::io::read_json(params) {
        Ok(v) => v,
        Err(_) => return Vec::new(),
    };
    let mut out = Vec::new();
    if let Some(cal) = v["provenance"]["resolution"].as_f64() {
        if cal != resolution {
            out.push(format!(
                "Reduced settings: the calibration ran at L/Dmin {cal}, this posterior at L/Dmin {resolution}; the model differs with resolution, so the intervals are this resolution's, not the calibration's."
            ));
        }
    }
    if let Some(n) = v["provenance"]["seeds"].as_array().map(|a| a.len()) {
        if n != seeds {
            out.push(format!(
                "The calibration averaged {n} seed(s), this posterior {seeds}: the seed scatter of the mean differs."
            ));
        }
    }
    out
}

/// Run `rockfit posterior`.
pub fn run_request(r: &Request) -> Result<()> {
    let t0 = Instant::now();
    validate(r)?;
    // --fresh starts over: report files edited since rockfit wrote them are replaced too
    crate::manifest::set_replace_edited(r.fresh);
    let lab = read_checked(&r.lab, r.checks)?;
    let mac = MacroProps::from_lab(&lab);
    let targets = Targets::from_macro(&mac).with_context(|| format!("{}", r.lab.display()))?;
    let base = MicroParams::read_file(&r.params).context("--params")?;
    let notes = provenance_notes(&r.params, r.resolution, r.seeds);
    let knobs = posterior_knobs(&base);
    validate_for_knobs(&r.settings, knobs.len())?;
    let axes = prior_box(&base, &knobs, r.span).context("--params")?;
    let out = r.out.clone().unwrap_or_else(|| {
        PathBuf::from("reports/posterior").join(match r.recovery {
            Some(_) => format!("{}_recovery", lab.name),
            None => lab.name.clone(),
        })
    });
    crate::io::check_out_folder(&out)?;
    let dem = dem_lab_for(&lab, r.resolution, Some(r.sample_cache.clone()));
    let tests = full_tests(&targets);
    let ckpt = out.join("checkpoint.json");
    let pool = crate::io::thread_pool(r.threads)?;
    if let Some(dir) = &r.slurm.emit_slurm {
        let _lock = crate::lock::FolderLock::acquire(&out, crate::lock::Wait::Yes)?;
        if r.fresh {
            super::slurm::forget(dir, &ckpt)?;
        }
        super::slurm::emit(&r.slurm, dir, &out, "posterior")?;
        eprintln!(
            "wrote the posterior as Slurm jobs into {0} (driver steps and waves of one test per task: the calibrated point and the design, the refinement, the verification); start it with {0}/submit.sh",
            dir.display()
        );
        return Ok(());
    }
    if let (Some(dir), Some(i)) = (&r.slurm.wave, r.slurm.task) {
        return pool.install(|| super::slurm::run_task(dir, i, &dem));
    }
    if !r.slurm.active() {
        check_run_size(r, &tests, &dem, &base)?;
    }
    let _lock = crate::lock::FolderLock::acquire(&out, crate::lock::Wait::Yes)?;
    // the scripts rerun the user's arguments less --fresh: a driver step never starts over
    let store = Store::resume(&ckpt, r.fresh && r.slurm.wave.is_none())?;
    if let Some(dir) = &r.slurm.wave {
        let n = super::slurm::gather(dir, &store)?;
        eprintln!("gathered {n} new test record(s) from {}", dir.display());
    }
    let seeds: Vec<u64> = (0..r.seeds as u64).map(|i| r.seed + i).collect();
    let calibration_intervals = crate::io::read_json(&r.params.with_file_name("summary.json"))
        .map(|v| super::report::calibration_intervals(&v, &axes))
        .unwrap_or_default();
    let threads = pool.current_num_threads();
    let info = |computed, reused, more: &[String]| RunInfo {
        command: crate::io::regenerate_command(),
        wall_time_s: t0.elapsed().as_secs_f64(),
        lab_file: r.lab.display().to_string(),
        params_file: r.params.display().to_string(),
        resolution: dem.resolution(),
        seeds: seeds.clone(),
        tests_computed: computed,
        tests_reused: reused,
        threads,
        notes: notes.iter().chain(more).cloned().collect(),
        calibration_intervals: calibration_intervals.clone(),
    };
    if let Some(n) = r.recovery {
        let (study, tests) = pool.install(|| {
            super::recovery::recover(
                &dem,
                &store,
                seeds.clone(),
                &lab,
                &base,
                &axes,
                n,
                &r.settings,
            )
        })?;
        let info = info(tests.computed, tests.reused, &[]);
        super::recovery_report::write(&out, &study, &r.settings, r.span, &info)?;
        for k in &study.knobs {
            println!(
                "{:<16} identified in {:>2} of {n}  truth inside 90 % in {:>2} of {n}",
                k.label, k.identified_in, k.covered_in
            );
        }
        println!(
            "{} wrote {} ({:.0} s)",
            if study.accepted() {
                "recovered:"
            } else {
                "not recovered:"
            },
            out.display(),
            info.wall_time_s
        );
        return Ok(());
    }
    let mut eval = Evaluator::new(&dem, &store, seeds.clone());
    if r.slurm.wave.is_some() {
        eval = eval.plan_only();
    }
    let view = LabView::new(&lab);
    let post = pool.install(|| run(&eval, &view, &base, axes, &tests, &r.settings));
    let mut cluster_note = Vec::new();
    if let Some(dir) = &r.slurm.wave {
        match &post {
            Err(e) if NotYetRun::is(e) => {
                let planned = eval.planned();
                let n = planned.len();
                let wave = super::slurm::write_wave(dir, planned)?;
                let stage = e.chain().next().map(|c| c.to_string()).unwrap_or_default();
                println!(
                    "wave {}: {n} test(s) to run ({stage}), listed in {}",
                    wave.unwrap_or(0),
                    dir.join("wave.json").display()
                );
                return Ok(());
            }
            _ => {
                let waves = super::slurm::pending(dir)?.map_or(0, |w| w.wave);
                super::slurm::write_wave(dir, Vec::new())?;
                cluster_note.push(format!(
                    "The DEM tests ran on a cluster (`--emit-slurm`) as Slurm array tasks, in {waves} wave(s); the wall time is the last driver step's."
                ));
            }
        }
    }
    let post = post?;
    let sum = summarize(&post);
    let info = info(
        eval.computed.load(Ordering::SeqCst),
        eval.reused.load(Ordering::SeqCst),
        &cluster_note,
    );
    write(&out, &post, &sum, &info)?;
    for m in &sum.marginals {
        println!(
            "{:<16} calibrated {:>10.4}  median {:>10.4}  90 % [{:.4}, {:.4}]{}",
            m.label,
            m.point,
            m.median,
            m.q05,
            m.q95,
            if m.identified { "" } else { "  not identified" }
        );
    }
    println!("wrote {} ({:.0} s)", out.display(), info.wall_time_s);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_extension_adds_its_knob_to_the_five() {
        let p = MicroParams::paper_table4();
        let ids = |p: &MicroParams| -> Vec<String> {
            posterior_knobs(p).into_iter().map(|(k, _)| k.id).collect()
        };
        assert_eq!(
            ids(&p),
            stage_knobs()
                .into_iter()
                .map(|(k, _)| k.id)
                .collect::<Vec<_>>()
        );
        let rr = crate::calibrate::Model::RollingResistance.start(&p);
        assert_eq!(
            ids(&rr).last().map(String::as_str),
            Some("rolling_resistance")
        );
        let cc = crate::calibrate::Model::CrackClosure.start(&p);
        assert_eq!(
            ids(&cc).last().map(String::as_str),
            Some("closure_gap_ratio")
        );
        for q in [rr, cc] {
            let axes = prior_box(&q, &posterior_knobs(&q), 2.0).unwrap();
            assert_eq!(axes.len(), 6);
            let a = axes.last().unwrap();
            assert!(a.lo < a.point && a.point < a.hi, "{a:?}");
        }
    }
}

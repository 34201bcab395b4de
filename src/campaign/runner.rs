//! Running many independent virtual tests in parallel (rayon across tests) with a
//! checkpoint: one small JSON record per finished test under `<out>/runs/`, written
//! atomically and keyed by everything that determines its outcome, so a killed run
//! resumes with only the missing tests.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{anyhow, Context, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::interrupt::Interrupted;
use crate::params::MicroParams;
use crate::virtual_lab::curve::analyse;
use crate::virtual_lab::{run_test, CrackCounts, RunOptions, SampleSpec, StopReason, TestSpec};

/// Bumped when the meaning of a stored record changes; older records are recomputed.
/// 2: specimens renumber their balls along a Morton curve after bonding (the same sample,
/// sums in another order). 3: a post-peak drop stops a test only once a bond has broken.
/// 4: the three-stage schedule (`mid_rate_factor` > 1) ends the fast stage against the median
/// chord and runs its middle stage only after a bend under σ3 > 0. 5: every schedule ends
/// its fast stage against the median chord, and the middle stage ×4 is the default.
pub const RECORD_VERSION: u32 = 5;

/// One virtual test to run.
#[derive(Clone, Debug)]
pub struct Job {
    /// File-name-safe label, unique within a run (e.g. `s3_1.128_s2_2.256_seed1`).
    pub label: String,
    pub params: MicroParams,
    pub sample: SampleSpec,
    pub test: TestSpec,
    /// Keep the crack normals (for stereonets).
    pub keep_cracks: bool,
    /// Keep a decimated stress–strain curve (for curve plots).
    pub keep_curve: bool,
}

/// A crack normal with its mode, rounded to 1e-3 (enough for a stereonet, small on disk).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrackNormal {
    pub n: [f32; 3],
    pub tensile: bool,
}

/// What a campaign keeps of one test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestRecord {
    pub version: u32,
    /// Exact JSON of (params, sample, test, run options): a stored record is reused only
    /// when this matches.
    pub key: String,
    pub label: String,
    pub seed: u64,
    pub balls: usize,
    pub bonds: usize,
    /// Peak σ1 by the wall method, MPa.
    #[serde(deserialize_with = "crate::io::f64_or_nan")]
    pub peak_mpa: f64,
    /// Peak σ1 by the measurement sphere, MPa.
    #[serde(deserialize_with = "crate::io::f64_or_nan")]
    pub sphere_peak_mpa: f64,
    #[serde(deserialize_with = "crate::io::f64_or_nan")]
    pub peak_axial_strain: f64,
    /// Tangent E at 50 % of the peak, wall stress against wall strain, GPa.
    #[serde(deserialize_with = "crate::io::f64_or_nan")]
    pub young_modulus_gpa: f64,
    /// Tangent E at 50 % of the sphere peak, sphere stress against wall strain, GPa.
    #[serde(deserialize_with = "crate::io::f64_or_nan")]
    pub sphere_young_modulus_gpa: f64,
    #[serde(deserialize_with = "crate::io::f64_or_nan")]
    pub poisson_ratio: f64,
    /// Brazilian tensile strength, MPa (Brazilian tests only).
    pub tensile_strength_mpa: Option<f64>,
    pub cracks_at_peak: CrackCounts,
    pub cracks_total: CrackCounts,
    pub stop_reason: StopReason,
    pub steps: u64,
    pub wall_time_s: f64,
    /// All cracks to the end of the test (only when the job asked for them).
    #[serde(default)]
    pub cracks: Vec<CrackNormal>,
    /// (axial strain, wall σ1 MPa), at most 200 points (only when asked for).
    #[serde(default)]
    pub curve: Vec<[f64; 2]>,
    /// Secant ν from the start of axial loading to 50 % of the peak (steadier across seeds
    /// than the tangent). NaN in records written before it was kept.
    #[serde(default = "nan", deserialize_with = "crate::io::f64_or_nan")]
    pub poisson_ratio_secant: f64,
    /// Tangent ν at 50 % from the core balls' displacement fit (0 where not measured).
    #[serde(default = "nan", deserialize_with = "crate::io::f64_or_nan")]
    pub poisson_ratio_core: f64,
    /// Bonds per core ball (centre 2 Dmin in from every face), the bonding gap included.
    #[serde(default = "nan", deserialize_with = "crate::io::f64_or_nan")]
    pub core_bonds_per_ball: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// Counts of a run: how many tests were computed and how many came from the checkpoint.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunCounts {
    pub computed: usize,
    pub reused: usize,
}

/// Options of [`run_jobs`].
#[derive(Clone, Debug, Default)]
pub struct RunnerOptions {
    /// Checkpoint folder (None: nothing stored or reused).
    pub checkpoint_dir: Option<PathBuf>,
    pub run: RunOptions,
    /// Stop with an error after this many computed tests (simulates a kill, for tests).
    pub max_computed: Option<usize>,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
    /// Compute nothing: a job without a stored record comes back as its stored failure, or as
    /// "no stored record" (`--collect` builds the report from the store only).
    pub stored_only: bool,
}

/// The checkpoint key of a job under given run options (cache folder, progress and VTK output
/// excluded: they do not change the outcome; the grain fields while off, as before they were).
pub fn job_key(job: &Job, run: &RunOptions) -> String {
    let mut o = run.clone();
    o.cache_dir = None;
    o.progress = false;
    o.vtk_dir = None;
    let text = serde_json::to_string(&(
        RECORD_VERSION,
        // A new genesis packs other samples from the same spec.
        crate::virtual_lab::genesis::GENESIS_VERSION,
        &job.params,
        &job.sample,
        &job.test,
        &o,
        job.keep_cracks,
        job.keep_curve,
    ))
    .expect("job serializes");
    // Results above the genesis modulus changed with the prestress relief: their keys change.
    crate::params::MicroParams::key_without_off_grains(text)
        + crate::virtual_lab::specimen::relief_key_marker(&job.params)
}

/// Path of a job's record in the checkpoint folder.
pub fn record_path(dir: &Path, label: &str) -> PathBuf {
    dir.join(format!("{label}.json"))
}

/// The stored record of a job, if there is one with this key.
pub fn load(dir: &Path, job: &Job, key: &str) -> Option<TestRecord> {
    let text = std::fs::read_to_string(record_path(dir, &job.label)).ok()?;
    let r: TestRecord = serde_json::from_str(&text).ok()?;
    (r.version == RECORD_VERSION && r.key == key).then_some(r)
}

/// A test that failed (e.g. its servo walls could not settle), stored beside the records so
/// that `--collect` can tell a failed test from one that never ran. Failures are still
/// retried by a whole-campaign rerun.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailedRecord {
    pub key: String,
    pub label: String,
    pub error: String,
}

/// Path of a job's failure record (not `.json`: it is not a result).
pub fn failure_path(dir: &Path, label: &str) -> PathBuf {
    dir.join(format!("{label}.failed"))
}

/// The stored failure of a job, if there is one with this key.
pub fn load_failure(dir: &Path, job: &Job, key: &str) -> Option<String> {
    let f: FailedRecord = crate::io::read_json(&failure_path(dir, &job.label)).ok()?;
    (f.key == key).then_some(f.error)
}

/// Names of the parts of a [`job_key`], in its order.
const KEY_PARTS: [&str; 8] = [
    "record version",
    "genesis version",
    "params",
    "sample",
    "test",
    "run options",
    "keep_cracks",
    "keep_curve",
];

/// A key as named inputs (the JSON written to a cluster task list).
pub fn key_inputs(key: &str) -> Option<serde_json::Value> {
    let v: Vec<serde_json::Value> = serde_json::from_str(key).ok()?;
    (v.len() == KEY_PARTS.len()).then(|| {
        serde_json::Value::Object(
            KEY_PARTS
                .iter()
                .map(|n| n.replace(' ', "_"))
                .zip(v)
                .collect(),
        )
    })
}

/// Where a stored key differs from the current one, as `part.field: stored → now` lines
/// (e.g. `params.friction: 0.5 → 0.6`, `genesis version: 2 → 3`).
pub fn key_diff(stored: &str, now: &str) -> Vec<String> {
    fn walk(path: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
        use serde_json::Value::Object;
        match (a, b) {
            (Object(x), Object(y)) => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    let null = serde_json::Value::Null;
                    let (p, q) = (x.get(k).unwrap_or(&null), y.get(k).unwrap_or(&null));
                    walk(&format!("{path}.{k}"), p, q, out);
                }
            }
            _ if a != b => out.push(format!("{path}: {a} → {b}")),
            _ => {}
        }
    }
    let (Some(a), Some(b)) = (key_inputs(stored), key_inputs(now)) else {
        return vec!["the stored key is not a rockfit record key of this version".into()];
    };
    let mut out = Vec::new();
    for n in KEY_PARTS {
        let f = n.replace(' ', "_");
        walk(n, &a[&f], &b[&f], &mut out);
    }
    out
}

fn round3(v: f64) -> f32 {
    ((v * 1000.0).round() / 1000.0) as f32
}

/// Run one job now (no checkpoint).
pub fn run_job(job: &Job, run: &RunOptions) -> Result<TestRecord> {
    let r = run_test(&job.params, &job.sample, &job.test, run)
        .with_context(|| format!("virtual test {}", job.label))?;
    let strain: Vec<f64> = r.curve.iter().map(|p| p.axial_strain).collect();
    let sphere: Vec<f64> = r.curve.iter().map(|p| p.sphere_axial_pa).collect();
    let lateral: Vec<f64> = r.curve.iter().map(|p| p.lateral_strain).collect();
    let sphere_e = analyse(&strain, &sphere, &lateral)
        .map(|c| c.e_tangent_pa * 1e-9)
        .unwrap_or(f64::NAN);
    let cracks = if job.keep_cracks {
        r.cracks
            .iter()
            .map(|c| CrackNormal {
                n: c.normal.map(round3),
                tensile: c.tensile,
            })
            .collect()
    } else {
        Vec::new()
    };
    let curve = if job.keep_curve {
        let stride = r.curve.len().div_ceil(200).max(1);
        r.curve
            .iter()
            .step_by(stride)
            .map(|p| [p.axial_strain, p.axial_stress_pa * 1e-6])
            .collect()
    } else {
        Vec::new()
    };
    Ok(TestRecord {
        version: RECORD_VERSION,
        key: job_key(job, run),
        label: job.label.clone(),
        seed: job.sample.seed,
        balls: r.sample_info.balls,
        bonds: r.sample_info.bonds,
        peak_mpa: r.peak_stress_pa * 1e-6,
        sphere_peak_mpa: r.sphere_peak_stress_pa * 1e-6,
        peak_axial_strain: r.peak_axial_strain,
        young_modulus_gpa: r.young_modulus_pa * 1e-9,
        sphere_young_modulus_gpa: sphere_e,
        poisson_ratio: r.poisson_ratio,
        tensile_strength_mpa: r.tensile_strength_pa.map(|t| t * 1e-6),
        cracks_at_peak: r.cracks_at_peak,
        cracks_total: r.cracks_total,
        stop_reason: r.stop_reason,
        steps: r.steps,
        wall_time_s: r.wall_time_s,
        cracks,
        curve,
        poisson_ratio_secant: r.poisson_ratio_secant,
        poisson_ratio_core: r.poisson_ratio_core,
        core_bonds_per_ball: r.sample_info.core_bond_coordination,
    })
}

/// Run every job (in parallel on the current rayon pool), reusing checkpointed records.
/// Results come back in job order whatever the thread count. Any failed test is an error.
pub fn run_jobs(jobs: &[Job], opts: &RunnerOptions) -> Result<(Vec<TestRecord>, RunCounts)> {
    let (res, counts) = run_jobs_soft(jobs, opts)?;
    let recs = res
        .into_iter()
        .collect::<Result<Vec<_>, String>>()
        .map_err(anyhow::Error::msg)?;
    Ok((recs, counts))
}

/// As [`run_jobs`], but a test that fails (e.g. a servo that does not converge) is returned
/// as its error message and the others still run; failures are not checkpointed, so a rerun
/// tries them again. An interruption (`max_computed`) is still an error.
pub fn run_jobs_soft(
    jobs: &[Job],
    opts: &RunnerOptions,
) -> Result<(Vec<Result<TestRecord, String>>, RunCounts)> {
    for (i, j) in jobs.iter().enumerate() {
        if jobs[..i].iter().any(|k| k.label == j.label) {
            return Err(anyhow!("two jobs share the label {}", j.label));
        }
    }
    if let Some(d) = &opts.checkpoint_dir {
        std::fs::create_dir_all(d)
            .with_context(|| format!("creating checkpoint folder {}", d.display()))?;
        // The records are a cache of this run, not a report: keep them out of git.
        let gi = d.join(".gitignore");
        if !gi.exists() {
            crate::io::write_atomic(&gi, b"*\n")?;
        }
    }
    let computed = AtomicUsize::new(0);
    let reused = AtomicUsize::new(0);
    let interrupted = AtomicUsize::new(0);
    let started = AtomicUsize::new(0);
    let pb = if opts.progress {
        crate::progress::bar(jobs.len() as u64, "tests")
    } else {
        indicatif::ProgressBar::hidden()
    };
    let results: Vec<Result<TestRecord, String>> = jobs
        .par_iter()
        .map(|job| {
            let key = job_key(job, &opts.run);
            if let Some(d) = &opts.checkpoint_dir {
                if let Some(r) = load(d, job, &key) {
                    reused.fetch_add(1, Ordering::SeqCst);
                    pb.inc(1);
                    return Ok(r);
                }
                if opts.stored_only {
                    return Err(load_failure(d, job, &key)
                        .unwrap_or_else(|| "no stored record (collect computes nothing)".into()));
                }
            }
            // Claim a slot atomically, so exactly `max` tests start under a budget.
            let n = started.fetch_add(1, Ordering::SeqCst);
            if let Some(max) = opts.max_computed {
                if n >= max {
                    interrupted.fetch_add(1, Ordering::SeqCst);
                    return Err(Interrupted { max_computed: max }.to_string());
                }
            }
            computed.fetch_add(1, Ordering::SeqCst);
            let r = run_job(job, &opts.run).map_err(|e| format!("{e:#}"));
            if let Some(d) = &opts.checkpoint_dir {
                let failed = failure_path(d, &job.label);
                match &r {
                    Ok(r) => {
                        crate::io::write_store_json(&record_path(d, &job.label), r)
                            .map_err(|e| format!("{e:#}"))?;
                        std::fs::remove_file(failed).ok();
                    }
                    Err(e) => {
                        let f = FailedRecord {
                            key: key.clone(),
                            label: job.label.clone(),
                            error: e.clone(),
                        };
                        crate::io::write_store_json(&failed, &f).map_err(|e| format!("{e:#}"))?;
                    }
                }
            }
            let r = r?;
            pb.inc(1);
            Ok(r)
        })
        .collect();
    pb.finish_and_clear();
    let counts = RunCounts {
        computed: computed.load(Ordering::SeqCst),
        reused: reused.load(Ordering::SeqCst),
    };
    if let (true, Some(max)) = (interrupted.load(Ordering::SeqCst) > 0, opts.max_computed) {
        return Err(
            anyhow::Error::new(Interrupted { max_computed: max }).context(format!(
                "stopped after {} computed tests ({} reused); rerun to resume",
                counts.computed, counts.reused
            )),
        );
    }
    Ok((results, counts))
}

/// Mean, sample standard deviation, min and max of a list (NaN-free input assumed).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    pub mean: f64,
    pub std: f64,
    pub min: f64,
    pub max: f64,
    pub n: usize,
}

impl Stats {
    pub fn of(v: &[f64]) -> Stats {
        let n = v.len();
        if n == 0 {
            return Stats {
                mean: f64::NAN,
                std: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
                n,
            };
        }
        let (mean, std) = crate::stats::mean_std(v).unwrap_or((f64::NAN, None));
        Stats {
            mean,
            // one seed: no scatter known, shown as 0 (`crate::stats::mean_std`)
            std: std.unwrap_or(0.0),
            min: v.iter().cloned().fold(f64::INFINITY, f64::min),
            max: v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            n,
        }
    }
    /// Standard error of the mean.
    pub fn sem(&self) -> f64 {
        self.std / (self.n.max(1) as f64).sqrt()
    }
}

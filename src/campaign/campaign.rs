//! A true-triaxial campaign: every (σ3, σ2) state of a schedule on every seed as
//! independent virtual tests (through the checkpointed runner), aggregated into the
//! strengths table (σ1 peak mean and scatter, crack counts by mode) that `rockfit fit` reads.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use super::runner::{run_jobs, run_jobs_soft, Job, RunCounts, RunnerOptions, Stats, TestRecord};
use super::schedule::{check_ucs, Schedule, State};
use crate::params::MicroParams;
use crate::virtual_lab::{SampleSpec, TestSpec};

/// How the campaign is run (sample, seeds, runner).
#[derive(Clone, Debug)]
pub struct CampaignOptions {
    pub resolution: f64,
    pub seeds: u64,
    pub seed_base: u64,
    pub side_m: f64,
    /// UCS for a fractional schedule; None: measured by virtual UCS tests on the same samples.
    pub ucs_mpa: Option<f64>,
    pub runner: RunnerOptions,
}

/// One state over its seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StateResult {
    pub state: State,
    pub sigma1_mpa: Stats,
    pub sphere_sigma1_mpa: Stats,
    pub young_modulus_gpa: Stats,
    pub peak_axial_strain: Stats,
    pub cracks_tension_at_peak: Stats,
    pub cracks_shear_at_peak: Stats,
    pub cracks_tension_total: Stats,
    pub cracks_shear_total: Stats,
    /// The per-seed records (crack normals only for stereonet states).
    pub records: Vec<TestRecord>,
}

/// Where the UCS of a fractional schedule came from.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct UcsUsed {
    pub ucs_mpa: f64,
    /// "given" or "virtual UCS tests".
    pub source: String,
    pub per_seed_mpa: Vec<f64>,
}

/// Everything a campaign produced.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CampaignResult {
    pub name: String,
    pub resolution: f64,
    pub seeds: Vec<u64>,
    pub side_m: f64,
    pub balls_per_sample: Vec<usize>,
    pub ucs: Option<UcsUsed>,
    pub states: Vec<StateResult>,
    /// States whose crack normals were kept.
    pub stereonet_states: Vec<State>,
    pub counts: RunCounts,
    /// Sum of the tests' own wall times (CPU-ish cost), s.
    pub test_time_s: f64,
    /// Tests that failed (label: error); their states use the remaining seeds.
    pub failures: Vec<String>,
    /// States left out because every seed failed.
    pub dropped: Vec<State>,
}

fn same(a: &State, b: &State) -> bool {
    (a.sigma3_mpa - b.sigma3_mpa).abs() < 1e-6 && (a.sigma2_mpa - b.sigma2_mpa).abs() < 1e-6
}

/// Run a campaign.
pub fn run_campaign(
    params: &MicroParams,
    schedule: &Schedule,
    opts: &CampaignOptions,
) -> Result<CampaignResult> {
    params
        .validate()
        .map_err(|e| anyhow::anyhow!("micro-parameters: {e}"))?;
    let seeds: Vec<u64> = (0..opts.seeds).map(|k| opts.seed_base + k).collect();
    let sample = |seed| SampleSpec::cube(opts.side_m, opts.resolution, seed);
    let mut counts = RunCounts::default();
    let mut test_time = 0.0;
    let ucs = if schedule.needs_ucs() {
        let u = match opts.ucs_mpa {
            Some(u) => UcsUsed {
                ucs_mpa: u,
                source: "given".into(),
                per_seed_mpa: vec![],
            },
            None => {
                let jobs: Vec<Job> = seeds
                    .iter()
                    .map(|&s| Job {
                        label: format!("ucs_seed{s}"),
                        params: params.clone(),
                        sample: sample(s),
                        test: TestSpec::Ucs,
                        keep_cracks: false,
                        keep_curve: false,
                    })
                    .collect();
                let (recs, c) = run_jobs(&jobs, &opts.runner)?;
                counts.computed += c.computed;
                counts.reused += c.reused;
                test_time += recs.iter().map(|r| r.wall_time_s).sum::<f64>();
                let v: Vec<f64> = recs.iter().map(|r| r.peak_mpa).collect();
                UcsUsed {
                    ucs_mpa: Stats::of(&v).mean,
                    source: "virtual UCS tests".into(),
                    per_seed_mpa: v,
                }
            }
        };
        check_ucs(u.ucs_mpa)?;
        Some(u)
    } else {
        None
    };
    let k = ucs.as_ref().map_or(1.0, |u| u.ucs_mpa);
    let states = schedule.states(k);
    // fractions of the UCS may meet in one label only once scaled to MPa
    let tagged: Vec<(usize, State)> = states.iter().map(|s| (0, *s)).collect();
    crate::campaign::schedule::check_labels(&tagged)
        .map_err(|e| anyhow::anyhow!("schedule {} at UCS {k} MPa: {e}", schedule.name))?;
    let nets = schedule.stereonet_states(k);
    let jobs = state_jobs(params, schedule, opts, k);
    let (results, c) = run_jobs_soft(&jobs, &opts.runner)?;
    counts.computed += c.computed;
    counts.reused += c.reused;
    let mut failures = Vec::new();
    let mut dropped = Vec::new();
    for (j, r) in jobs.iter().zip(&results) {
        if let Err(e) = r {
            failures.push(format!("{}: {e}", j.label));
        }
    }
    test_time += results.iter().flatten().map(|r| r.wall_time_s).sum::<f64>();
    let n = seeds.len();
    let mut out = Vec::new();
    let mut balls_per_sample = vec![0; n];
    for (i, st) in states.iter().enumerate() {
        let rs: Vec<TestRecord> = results[i * n..(i + 1) * n]
            .iter()
            .flatten()
            .cloned()
            .collect();
        for (k, r) in results[i * n..(i + 1) * n].iter().enumerate() {
            if let Ok(r) = r {
                balls_per_sample[k] = r.balls;
            }
        }
        if rs.is_empty() {
            dropped.push(*st);
            continue;
        }
        let stat = |f: fn(&TestRecord) -> f64| Stats::of(&rs.iter().map(f).collect::<Vec<_>>());
        out.push(StateResult {
            state: *st,
            sigma1_mpa: stat(|r| r.peak_mpa),
            sphere_sigma1_mpa: stat(|r| r.sphere_peak_mpa),
            young_modulus_gpa: stat(|r| r.young_modulus_gpa),
            peak_axial_strain: stat(|r| r.peak_axial_strain),
            cracks_tension_at_peak: stat(|r| r.cracks_at_peak.tension as f64),
            cracks_shear_at_peak: stat(|r| r.cracks_at_peak.shear as f64),
            cracks_tension_total: stat(|r| r.cracks_total.tension as f64),
            cracks_shear_total: stat(|r| r.cracks_total.shear as f64),
            records: rs,
        });
    }
    Ok(CampaignResult {
        name: schedule.name.clone(),
        resolution: opts.resolution,
        seeds,
        side_m: opts.side_m,
        balls_per_sample,
        ucs,
        states: out,
        stereonet_states: nets,
        counts,
        test_time_s: test_time,
        failures,
        dropped,
    })
}

/// The true-triaxial tests of a campaign, state by state and seed by seed (the order of the
/// cluster task list); `ucs_mpa` scales a fractional schedule (ignored for MPa).
pub fn state_jobs(
    params: &MicroParams,
    schedule: &Schedule,
    opts: &CampaignOptions,
    ucs_mpa: f64,
) -> Vec<Job> {
    let nets = schedule.stereonet_states(ucs_mpa);
    let mut jobs = Vec::new();
    for st in &schedule.states(ucs_mpa) {
        let keep = nets.iter().any(|n| same(n, st));
        for k in 0..opts.seeds {
            let s = opts.seed_base + k;
            jobs.push(Job {
                label: format!("{}_seed{s}", st.label()),
                params: params.clone(),
                sample: SampleSpec::cube(opts.side_m, opts.resolution, s),
                test: TestSpec::true_triaxial_mpa(st.sigma2_mpa, st.sigma3_mpa),
                keep_cracks: keep,
                keep_curve: false,
            });
        }
    }
    jobs
}

fn g(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "nan".into()
    }
}

/// The strengths table as CSV: the columns `rockfit fit` / `rockfit stability` need
/// (sigma3_mpa, sigma2_mpa, sigma1_mpa = the seed mean of the wall peak) plus scatter and
/// crack counts; `#` lines describe the run.
pub fn strengths_csv(res: &CampaignResult, comments: &[String]) -> String {
    let mut s = String::new();
    for c in comments {
        let _ = writeln!(s, "# {c}");
    }
    s.push_str("id,sigma3_mpa,sigma2_mpa,sigma1_mpa,sigma1_std_mpa,sigma1_min_mpa,sigma1_max_mpa,n_seeds,sigma1_sphere_mpa,young_modulus_gpa,peak_axial_strain,cracks_tension_at_peak,cracks_shear_at_peak,cracks_tension_total,cracks_shear_total\n");
    for r in &res.states {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{:.6},{:.1},{:.1},{:.1},{:.1}",
            r.state.label(),
            r.state.sigma3_mpa,
            r.state.sigma2_mpa,
            g(r.sigma1_mpa.mean),
            g(r.sigma1_mpa.std),
            g(r.sigma1_mpa.min),
            g(r.sigma1_mpa.max),
            r.sigma1_mpa.n,
            g(r.sphere_sigma1_mpa.mean),
            g(r.young_modulus_gpa.mean),
            r.peak_axial_strain.mean,
            r.cracks_tension_at_peak.mean,
            r.cracks_shear_at_peak.mean,
            r.cracks_tension_total.mean,
            r.cracks_shear_total.mean,
        );
    }
    s
}

/// Write strengths.csv atomically.
pub fn write_strengths(path: &Path, res: &CampaignResult, comments: &[String]) -> Result<()> {
    crate::io::write_atomic(path, strengths_csv(res, comments).as_bytes())
}

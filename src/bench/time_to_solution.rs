//! Time to solution behind `rockfit bench --time-to-solution`: whole virtual tests (genesis,
//! bonding, loading to the post-peak stop) timed in wall and CPU time, the loading-rate
//! schedule's check, YADE's test, and the projection to the paper's resolution and to a
//! 29-state campaign. performance.rs writes them as reports/performance/README.md.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use crate::params::MicroParams;
use crate::virtual_lab::spec::PAPER_RESOLUTION;
use crate::virtual_lab::{cache, run_test, RunOptions, SampleSpec, TestSpec};

/// True-triaxial states of the paper's campaign.
pub const CAMPAIGN_STATES: usize = 29;
/// The state timed for the campaign projection: a mid-range one of
/// experiments/paper_true_triaxial.json, MPa.
pub const TT_SIGMA3_MPA: f64 = 2.256;
pub const TT_SIGMA2_MPA: f64 = 5.64;

/// CPU time of the whole process (every thread), s: utime + stime of /proc/self/stat in
/// USER_HZ = 100 ticks (Linux). None elsewhere.
pub fn process_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which may hold spaces) start at state (field 3).
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: u64 = f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?;
    Some(ticks as f64 / 100.0)
}

/// One whole virtual test, timed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TtsLine {
    pub test: String,
    pub resolution: f64,
    pub balls: usize,
    pub bonds: usize,
    /// Loading steps of the test (to the post-peak stop).
    pub steps: u64,
    /// Bonding and relaxation steps before loading.
    pub preparation_steps: u64,
    pub genesis_wall_s: f64,
    pub genesis_cpu_s: f64,
    /// Bonding, relaxation, confinement and loading (genesis excluded).
    pub test_wall_s: f64,
    pub test_cpu_s: f64,
    pub peak_mpa: f64,
    pub threads: usize,
}

impl TtsLine {
    pub fn total_wall_s(&self) -> f64 {
        self.genesis_wall_s + self.test_wall_s
    }
    pub fn total_cpu_s(&self) -> f64 {
        self.genesis_cpu_s + self.test_cpu_s
    }
    /// Loading and preparation steps.
    pub fn all_steps(&self) -> u64 {
        self.steps + self.preparation_steps
    }
    /// The line `rockfit bench --time-to-solution` prints.
    pub fn text(&self) -> String {
        format!(
            "time-to-solution: {} L/Dmin={} balls={} bonds={} steps={} (+{} preparation) peak={:.2} MPa genesis wall_s={:.1} cpu_s={:.1}, test wall_s={:.1} cpu_s={:.1}, threads={}",
            self.test,
            self.resolution,
            self.balls,
            self.bonds,
            self.steps,
            self.preparation_steps,
            self.peak_mpa,
            self.genesis_wall_s,
            self.genesis_cpu_s,
            self.test_wall_s,
            self.test_cpu_s,
            self.threads
        )
    }
}

/// Run one test on a 160 mm cube of Table 4 at `resolution` with a fresh packing (genesis
/// timed apart from the test), on the current rayon pool.
pub fn time_test(test: &TestSpec, resolution: f64, seed: u64, scratch: &Path) -> Result<TtsLine> {
    let mut one = time_campaign_slice(std::slice::from_ref(test), resolution, seed, scratch)?;
    Ok(one.tests.remove(0))
}

/// The second state of the campaign slice (beside TT_SIGMA3_MPA, TT_SIGMA2_MPA): the two
/// mean σ1 about 10.5 MPa at L/Dmin 10, near the 29 states' 10.0 (reports/true_triaxial).
pub const SLICE_SIGMA3_MPA: f64 = 1.128;
pub const SLICE_SIGMA2_MPA: f64 = 4.512;

/// The timed true-triaxial state (TT_SIGMA3_MPA, TT_SIGMA2_MPA).
pub fn timed_state() -> TestSpec {
    TestSpec::true_triaxial_mpa(TT_SIGMA2_MPA, TT_SIGMA3_MPA)
}

/// The second state of the campaign slice (SLICE_SIGMA3_MPA, SLICE_SIGMA2_MPA).
pub fn slice_state() -> TestSpec {
    TestSpec::true_triaxial_mpa(SLICE_SIGMA2_MPA, SLICE_SIGMA3_MPA)
}

/// Tests run side by side as `rockfit campaign` runs them, on one packing.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CampaignSlice {
    /// One line per test: its own wall time (from its start), and the slice's CPU time
    /// shared evenly (threads steal each other's work, so CPU time is not per test); the
    /// genesis on the first line only.
    pub tests: Vec<TtsLine>,
    /// The tests, in the order of `tests`.
    pub specs: Vec<TestSpec>,
    /// From the first test's start to the last one's end.
    pub wall_s: f64,
    pub cpu_s: f64,
    pub threads: usize,
}

impl CampaignSlice {
    /// Loading and preparation steps of every test.
    pub fn total_steps(&self) -> u64 {
        self.tests.iter().map(TtsLine::all_steps).sum()
    }

    /// Steps (loading and preparation) of the test of `spec`, if the slice ran it.
    pub fn steps_of(&self, spec: &TestSpec) -> Option<u64> {
        self.specs
            .iter()
            .position(|t| t == spec)
            .map(|k| self.tests[k].all_steps())
    }

    /// The mean test's steps over the steps of the test of `spec` (how much cheaper the
    /// campaign's mix of states is than that one state, step for step).
    pub fn mix_factor(&self, spec: &TestSpec) -> Option<f64> {
        let n = self.tests.len() as f64;
        Some(self.total_steps() as f64 / n / self.steps_of(spec)? as f64)
    }
}

/// The whole campaign at the slice's resolution, from the slice (CPU time per step, the
/// campaign's way) and the campaign measured whole at a low resolution (which states take
/// how many steps): the mix's steps scaled by the slice's steps over the same states' steps
/// in the mix.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CampaignEstimate {
    /// Σ slice steps / Σ the same states' steps in the mix.
    pub step_scale: f64,
    pub steps: f64,
    /// Genesis + the tests.
    pub cpu_s: f64,
    /// Genesis wall + the tests' CPU time over the slice's CPU per wall second.
    pub wall_s: f64,
    /// Genesis + 29 copies of the first slice test at the slice's CPU time per step (this
    /// report's estimate before the mix was measured).
    pub copies_cpu_s: f64,
}

/// The campaign from `slice` (measured high) and `mix` (the whole campaign, measured low); None
/// when the mix lacks a state of the slice.
pub fn estimate_campaign(slice: &CampaignSlice, mix: &CampaignSlice) -> Option<CampaignEstimate> {
    let mut in_mix = 0u64;
    for t in &slice.specs {
        in_mix += mix.steps_of(t)?;
    }
    let first = slice.tests.first()?;
    let step_scale = slice.total_steps() as f64 / in_mix as f64;
    let steps = step_scale * mix.total_steps() as f64;
    let cpu_per_step = slice.cpu_s / slice.total_steps() as f64;
    let tests_cpu_s = cpu_per_step * steps;
    Some(CampaignEstimate {
        step_scale,
        steps,
        cpu_s: first.genesis_cpu_s + tests_cpu_s,
        wall_s: first.genesis_wall_s + tests_cpu_s * slice.wall_s / slice.cpu_s,
        copies_cpu_s: first.genesis_cpu_s
            + CAMPAIGN_STATES as f64 * cpu_per_step * first.all_steps() as f64,
    })
}

/// Time `tests` on one fresh 160 mm cube of Table 4 at `resolution` as `rockfit campaign`
/// runs them: the genesis once, then rayon across the tests on the current pool (one test
/// per thread while there are as many tests as threads).
pub fn time_campaign_slice(
    tests: &[TestSpec],
    resolution: f64,
    seed: u64,
    scratch: &Path,
) -> Result<CampaignSlice> {
    use rayon::prelude::*;
    let params = MicroParams::paper_table4();
    let sample = SampleSpec::cube(0.160, resolution, seed);
    // A folder of its own, emptied: the genesis is timed, never loaded from a cache.
    let dir = scratch.join(format!("slice_{resolution}_{seed}"));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let c0 = process_cpu_s().unwrap_or(f64::NAN);
    let t0 = Instant::now();
    cache::packed_sample(&sample, Some(&dir))?;
    let genesis_wall_s = t0.elapsed().as_secs_f64();
    let c1 = process_cpu_s().unwrap_or(f64::NAN);
    let opts = RunOptions {
        cache_dir: Some(dir.clone()),
        ..RunOptions::default()
    };
    let t1 = Instant::now();
    let runs: Vec<Result<(crate::virtual_lab::TestResult, f64)>> = tests
        .par_iter()
        .map(|t| {
            let t2 = Instant::now();
            let r = run_test(&params, &sample, t, &opts)?;
            Ok((r, t2.elapsed().as_secs_f64()))
        })
        .collect();
    let wall_s = t1.elapsed().as_secs_f64();
    let cpu_s = process_cpu_s().unwrap_or(f64::NAN) - c1;
    std::fs::remove_dir_all(&dir).ok();
    let threads = rayon::current_num_threads();
    let mut lines = Vec::new();
    for (k, (t, run)) in tests.iter().zip(runs).enumerate() {
        // A state beyond the sample's strength fails its test; the bench needs every one.
        let (r, test_wall_s) =
            run.with_context(|| format!("{} at L/Dmin {resolution}, seed {seed}", t.caption()))?;
        let first = k == 0;
        lines.push(TtsLine {
            test: t.name().to_string(),
            resolution,
            balls: r.sample_info.balls,
            bonds: r.sample_info.bonds,
            steps: r.steps,
            preparation_steps: r.preparation_steps,
            genesis_wall_s: if first { genesis_wall_s } else { 0.0 },
            genesis_cpu_s: if first { c1 - c0 } else { 0.0 },
            test_wall_s,
            test_cpu_s: cpu_s / tests.len() as f64,
            peak_mpa: r.peak_stress_pa * 1e-6,
            threads,
        });
    }
    Ok(CampaignSlice {
        tests: lines,
        specs: tests.to_vec(),
        wall_s,
        cpu_s,
        threads,
    })
}

/// A loading-rate schedule checked by `schedule_check`: the fast stage's factor
/// (RunOptions::fast_elastic_factor) and the middle stage's (RunOptions::mid_rate_factor;
/// 1 = the two-stage schedule).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateSchedule {
    pub fast: f64,
    pub mid: f64,
}

impl RateSchedule {
    /// The schedule that `--fast-elastic fast --mid-rate mid` runs: the middle stage as run
    /// (`RunOptions::mid_rate`, never faster than the fast stage), so labels name the rates
    /// the platens really move at.
    pub fn of(fast: f64, mid: f64) -> RateSchedule {
        let o = RunOptions {
            fast_elastic_factor: fast,
            mid_rate_factor: mid,
            ..RunOptions::default()
        };
        RateSchedule {
            fast,
            mid: o.mid_rate(),
        }
    }

    /// The schedule of `simulate`, `campaign` and `calibrate` without flags.
    pub fn default_run() -> RateSchedule {
        let o = RunOptions::default();
        RateSchedule::of(o.fast_elastic_factor, o.mid_rate_factor)
    }

    /// "×4", or "×4, middle ×4" for the three-stage schedule.
    pub fn label(&self) -> String {
        if self.mid > 1.0 {
            format!("×{}, middle ×{}", self.fast, self.mid)
        } else {
            format!("×{}", self.fast)
        }
    }

    /// Its flags, as `rockfit simulate` takes them.
    pub fn flags(&self) -> String {
        if self.mid > 1.0 {
            format!("--fast-elastic {} --mid-rate {}", self.fast, self.mid)
        } else {
            format!("--fast-elastic {}", self.fast)
        }
    }
}

/// Seeds of the loading-rate schedule check (the quasi-static check is on their mean).
pub const SCHEDULE_SEEDS: [u64; 3] = [1, 2, 3];

/// One seed of the loading-rate schedule check: a UCS test at the constant rate, with the
/// schedule, and with the schedule at half the rate (both of its stages halved).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScheduleRow {
    pub test: String,
    pub seed: u64,
    pub constant_steps: u64,
    pub constant_peak_mpa: f64,
    pub constant_cpu_s: f64,
    /// Young's modulus (tangent at 50 % of the peak), GPa: the schedule reads it in its
    /// fast stage, so it is checked beside the peak.
    pub constant_e_gpa: f64,
    /// Poisson's ratio (tangent at 50 % of the peak), read like E.
    pub constant_nu: f64,
    pub fast_steps: u64,
    pub fast_peak_mpa: f64,
    pub fast_cpu_s: f64,
    pub fast_e_gpa: f64,
    pub fast_nu: f64,
    pub half_steps: u64,
    pub half_peak_mpa: f64,
}

/// Time `test` on Table 4's 160 mm cube at `resolution` at the constant rate and with the
/// loading-rate schedule `schedule`, one row per seed.
pub fn schedule_check(
    test: &TestSpec,
    resolution: f64,
    schedule: RateSchedule,
    seeds: &[u64],
    scratch: &Path,
) -> Result<Vec<ScheduleRow>> {
    let params = MicroParams::paper_table4();
    let dir = scratch.join(format!("schedule_{resolution}"));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let opts = RunOptions {
        cache_dir: Some(dir.clone()),
        fast_elastic_factor: 1.0,
        mid_rate_factor: 1.0,
        ..RunOptions::default()
    };
    let fast_opts = RunOptions {
        fast_elastic_factor: schedule.fast,
        mid_rate_factor: schedule.mid,
        ..opts.clone()
    };
    let mut rows = Vec::new();
    for &seed in seeds {
        let sample = SampleSpec::cube(0.160, resolution, seed);
        cache::packed_sample(&sample, Some(&dir))?;
        let c0 = process_cpu_s().unwrap_or(f64::NAN);
        let constant = run_test(&params, &sample, test, &opts)?;
        let c1 = process_cpu_s().unwrap_or(f64::NAN);
        let fast = run_test(&params, &sample, test, &fast_opts)?;
        let c2 = process_cpu_s().unwrap_or(f64::NAN);
        let half_opts = crate::virtual_lab::run::half_rate(&fast_opts, &sample);
        let half = run_test(&params, &sample, test, &half_opts)?;
        rows.push(ScheduleRow {
            test: test.name().to_string(),
            seed,
            constant_steps: constant.steps,
            constant_peak_mpa: constant.peak_stress_pa * 1e-6,
            constant_cpu_s: c1 - c0,
            constant_e_gpa: constant.young_modulus_pa * 1e-9,
            constant_nu: constant.poisson_ratio,
            fast_steps: fast.steps,
            fast_peak_mpa: fast.peak_stress_pa * 1e-6,
            fast_cpu_s: c2 - c1,
            fast_e_gpa: fast.young_modulus_pa * 1e-9,
            fast_nu: fast.poisson_ratio,
            half_steps: half.steps,
            half_peak_mpa: half.peak_stress_pa * 1e-6,
        });
    }
    std::fs::remove_dir_all(&dir).ok();
    Ok(rows)
}

/// The schedule check's verdict on the 3-seed means: (steps saved as constant/fast,
/// peak change of the schedule against the constant rate, peak change at half the
/// schedule's rate), the changes relative.
pub fn schedule_verdict(rows: &[ScheduleRow]) -> Option<(f64, f64, f64)> {
    let mean = |f: &dyn Fn(&ScheduleRow) -> f64| {
        crate::stats::mean_std(&rows.iter().map(f).collect::<Vec<_>>()).map(|m| m.0)
    };
    let c = mean(&|r| r.constant_peak_mpa)?;
    let f = mean(&|r| r.fast_peak_mpa)?;
    let h = mean(&|r| r.half_peak_mpa)?;
    let steps = mean(&|r| r.constant_steps as f64)? / mean(&|r| r.fast_steps as f64)?;
    Some((steps, (f - c) / c, (h - f) / f))
}

/// The schedule's change of E against the constant rate on the seed mean, relative, and
/// of ν, absolute.
pub fn schedule_elastic_change(rows: &[ScheduleRow]) -> Option<(f64, f64)> {
    let mean = |f: &dyn Fn(&ScheduleRow) -> f64| {
        crate::stats::mean_std(&rows.iter().map(f).collect::<Vec<_>>()).map(|m| m.0)
    };
    let c = mean(&|r| r.constant_e_gpa)?;
    let d_nu = mean(&|r| r.fast_nu)? - mean(&|r| r.constant_nu)?;
    Some(((mean(&|r| r.fast_e_gpa)? - c) / c, d_nu))
}

/// The lines `--fast-elastic` prints.
pub fn schedule_lines(rows: &[ScheduleRow], schedule: RateSchedule) -> Vec<String> {
    let label = schedule.label();
    let mut out: Vec<String> = rows
        .iter()
        .map(|r| {
            format!(
                "schedule: {} seed={} constant steps={} peak={:.3} MPa cpu_s={:.1}; {label} steps={} peak={:.3} MPa cpu_s={:.1}; {label} at half rate steps={} peak={:.3} MPa",
                r.test, r.seed, r.constant_steps, r.constant_peak_mpa, r.constant_cpu_s, r.fast_steps,
                r.fast_peak_mpa, r.fast_cpu_s, r.half_steps, r.half_peak_mpa
            )
        })
        .collect();
    if let Some((steps, d_fast, d_half)) = schedule_verdict(rows) {
        out.push(format!(
            "schedule {label} {} on the {}-seed mean: {steps:.2}× fewer steps, peak {:+.2} % against the constant rate, {:+.2} % at half its rate (quasi-static check: {}); E {:+.2} % against the constant rate",
            rows.first().map_or("", |r| r.test.as_str()),
            rows.len(),
            100.0 * d_fast,
            100.0 * d_half,
            if d_half.abs() < 0.02 { "passed, < 2 %" } else { "FAILED, ≥ 2 %" },
            100.0 * schedule_elastic_change(rows).map_or(f64::NAN, |d| d.0)
        ));
    }
    out
}

/// Run YADE's bonded UCS script on one core (`yade -n -x -j1 SCRIPT 10000 0.1`); its
/// YADE_UCS line and the command.
pub fn run_yade_ucs(yade: &Path, script: &Path) -> Result<(YadeUcs, String)> {
    if !script.is_file() {
        anyhow::bail!("YADE UCS script {} not found", script.display());
    }
    let args = ["-n", "-x", "-j1"]
        .map(String::from)
        .into_iter()
        .chain([script.display().to_string(), "10000".into(), "0.1".into()])
        .collect::<Vec<_>>();
    let command = format!("yade {}", args.join(" "));
    let text = crate::bench::run_yade_script(yade, &args, &command, "YADE_UCS")?;
    match parse_yade_ucs(&text) {
        Some(y) => Ok((y, command)),
        None => {
            anyhow::bail!("{command}: its YADE_UCS line lacks bodies, steps, wall_s or peak_mpa")
        }
    }
}

/// Projections to the paper's resolution from the measured lines.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Projection {
    /// The L/Dmin projected to.
    pub resolution: f64,
    /// Genesis CPU time grows as balls^p; p fitted to the two largest UCS samples.
    pub genesis_exponent: f64,
    pub balls: f64,
    pub genesis_cpu_s: f64,
    /// Ball-steps grow as L/Dmin⁴ (balls ∝ L/Dmin³, steps ∝ L/Dmin at the default rate).
    pub ucs_test_cpu_s: f64,
    pub tt_test_cpu_s: f64,
    /// The campaign's mean test over the timed true-triaxial test, step for step.
    pub state_mix: f64,
    /// One genesis (the campaign's states share the packed sample) + 29 true-triaxial tests
    /// of `state_mix` × the timed one's CPU time.
    /// CPU time, not wall: on a shared machine the wall time says more about the other
    /// users than about rockfit; on 2 cores of its own the wall time is at least half this.
    pub campaign_cpu_s: f64,
}

/// Project from the UCS lines (sorted by resolution) and a true-triaxial line to the paper's
/// resolution.
pub fn project(ucs: &[TtsLine], tt: &TtsLine, state_mix: f64) -> Option<Projection> {
    project_to(ucs, tt, PAPER_RESOLUTION, state_mix)
}

/// The same projection to L/Dmin `resolution` (to check it against a measured test there).
/// `state_mix`: the campaign's mean test over `tt`, step for step ([`CampaignSlice::mix_factor`];
/// 1 = 29 copies of `tt`).
pub fn project_to(
    ucs: &[TtsLine],
    tt: &TtsLine,
    resolution: f64,
    state_mix: f64,
) -> Option<Projection> {
    let top = ucs.last()?;
    let prev = ucs.get(ucs.len().checked_sub(2)?)?;
    let p =
        (top.genesis_cpu_s / prev.genesis_cpu_s).ln() / (top.balls as f64 / prev.balls as f64).ln();
    let s = resolution / top.resolution;
    let balls = top.balls as f64 * s.powi(3);
    let genesis = top.genesis_cpu_s * (balls / top.balls as f64).powf(p);
    let ucs_test = top.test_cpu_s * s.powi(4);
    // The same ball-steps per second as the UCS line at tt's resolution, and its step ratio.
    let same_res = ucs.iter().find(|l| l.resolution == tt.resolution)?;
    let tt_test = ucs_test * tt.test_cpu_s / same_res.test_cpu_s;
    Some(Projection {
        resolution,
        genesis_exponent: p,
        balls,
        genesis_cpu_s: genesis,
        ucs_test_cpu_s: ucs_test,
        tt_test_cpu_s: tt_test,
        state_mix,
        campaign_cpu_s: genesis + CAMPAIGN_STATES as f64 * state_mix * tt_test,
    })
}

/// YADE's bonded UCS test (../shared/peers/yade_bonded_ucs.py) as its `YADE_UCS` line gives it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct YadeUcs {
    pub bodies: usize,
    pub steps: u64,
    pub wall_s: f64,
    pub peak_mpa: f64,
}

/// YADE's bonded UCS test as ../shared/peers/README.md quotes it (same machine, December
/// 2026): used, labelled, when no `--yade-ucs-log` is given.
pub const YADE_UCS_QUOTED: YadeUcs = YadeUcs {
    bodies: 7127,
    steps: 77_000,
    wall_s: 835.0,
    peak_mpa: 6.39,
};

pub fn parse_yade_ucs(text: &str) -> Option<YadeUcs> {
    let line = text.lines().find(|l| l.starts_with("YADE_UCS"))?;
    let field = |k: &str| -> Option<&str> {
        line.split_whitespace()
            .find_map(|t| t.strip_prefix(k).and_then(|r| r.strip_prefix('=')))
    };
    Some(YadeUcs {
        bodies: field("bodies")?.parse().ok()?,
        steps: field("steps")?.parse().ok()?,
        wall_s: field("wall_s")?.parse().ok()?,
        peak_mpa: field("peak_mpa")?.parse().ok()?,
    })
}

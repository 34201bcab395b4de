//! Time to solution behind `rockfit bench --time-to-solution`: whole virtual tests (genesis,
//! bonding, loading to the post-peak stop) timed in wall and CPU time, their projection to
//! the paper's resolution and to a 29-state campaign, and reports/performance/README.md.

use std::fmt::Write as _;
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

/// Everything reports/performance/README.md says.
pub struct PerfReport<'a> {
    pub command: String,
    pub wall_s: f64,
    pub bench_lines: &'a [String],
    pub ucs: &'a [TtsLine],
    pub tt: &'a TtsLine,
    pub projection: Option<Projection>,
    pub yade: Option<(YadeUcs, String)>,
    /// rockfit's UCS test on a sample of YADE's ball count.
    pub same_size: Option<&'a TtsLine>,
    /// The loading-rate schedule checks (one list of seeds per test) and the schedule.
    pub schedule: Option<(&'a [Vec<ScheduleRow>], RateSchedule)>,
    /// Bytes per ball and the ball count of the world measured.
    pub bytes_per_ball: Option<(f64, usize)>,
    /// True-triaxial tests measured at a high resolution side by side (the campaign's way),
    /// with the projection to it.
    pub measured: Option<(
        &'a CampaignSlice,
        Option<Projection>,
        Option<CampaignEstimate>,
    )>,
    /// A UCS test on the same sample as `measured` (its genesis already done).
    pub measured_ucs: Option<&'a TtsLine>,
    /// The whole campaign at the first resolution (one seed), the campaign's way.
    pub mix: &'a CampaignSlice,
    /// `rockfit bench --genesis`'s table and goal lines (`bench::genesis::text`).
    pub genesis: Option<&'a str>,
}

/// A measured UCS test against the projection's.
pub fn ucs_check_text(u: &TtsLine, p: &Projection) -> String {
    format!(
        "UCS test {} CPU (projected {}, {:.2}×), {} steps, peak {:.2} MPa",
        h(u.test_cpu_s),
        h(p.ucs_test_cpu_s),
        u.test_cpu_s / p.ucs_test_cpu_s,
        u.steps,
        u.peak_mpa
    )
}

/// How a measured test compares with its projection: balls, genesis and test CPU time.
pub fn check_text(m: &TtsLine, p: &Projection) -> String {
    format!(
        "{} balls (projected {:.0}, {:.2}×); genesis {} CPU (projected {}, {:.2}×); test {} CPU \
         (projected {}, {:.2}×)",
        m.balls,
        p.balls,
        m.balls as f64 / p.balls,
        h(m.genesis_cpu_s),
        h(p.genesis_cpu_s),
        m.genesis_cpu_s / p.genesis_cpu_s,
        h(m.test_cpu_s),
        h(p.tt_test_cpu_s),
        m.test_cpu_s / p.tt_test_cpu_s
    )
}

fn h(s: f64) -> String {
    crate::io::duration_text(s)
}

pub fn render(r: &PerfReport) -> String {
    let mut s = crate::io::report_header(&r.command, r.wall_s);
    s += "# Performance: time to solution\n\n";
    s += "Whole virtual tests on Table 4's 160 mm cube at the default loading rate and \
          schedule, run to the post-peak stop; genesis (packing) timed apart from the test (bonding, relaxation, \
          confinement, loading). Wall time on a shared 2-core machine includes waiting for a \
          core; CPU time is the process's, summed over its threads.\n\n";
    s += "## Engine bench (`rockfit bench`)\n\n```\n";
    for l in r.bench_lines {
        s += l;
        s += "\n";
    }
    s += "```\n\n";
    if let Some(g) = r.genesis {
        s += "## Genesis (`rockfit bench --genesis`)\n\n";
        s += "The packing alone, as every sample is made (placement, growth, equilibrium, \
              isotropic stress, floaters), then bonded with Table 4; one genesis per ball \
              count, never cached.\n\n```\n";
        s += g;
        s += "```\n\n";
    }
    s += "## Whole tests\n\n";
    s += "| test | L/Dmin | balls | bonds | steps | genesis wall / CPU | test wall / CPU | total wall | peak, MPa |\n";
    s += "|---|---|---|---|---|---|---|---|---|\n";
    let measured = r.measured.iter().flat_map(|(m, _, _)| m.tests.iter());
    for l in r
        .ucs
        .iter()
        .chain(std::iter::once(r.tt))
        .chain(measured)
        .chain(r.measured_ucs)
    {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} / {} | {} / {} | {} | {:.2} |",
            l.test,
            l.resolution,
            l.balls,
            l.bonds,
            l.steps,
            h(l.genesis_wall_s),
            h(l.genesis_cpu_s),
            h(l.test_wall_s),
            h(l.test_cpu_s),
            h(l.total_wall_s()),
            l.peak_mpa
        );
    }
    let _ = writeln!(
        s,
        "\nThe first true-triaxial line is σ3 = {TT_SIGMA3_MPA} MPa, σ2 = {TT_SIGMA2_MPA} MPa.{}\n",
        match &r.measured {
            Some((m, _, _)) => format!(
                " The {} at L/Dmin {} are that state and σ3 = {SLICE_SIGMA3_MPA} MPa, σ2 = \
                 {SLICE_SIGMA2_MPA} MPa run side by side on one packing, as `rockfit campaign` \
                 runs its states (rayon across the tests, one per thread): each test's wall \
                 time is its own, its CPU time the pair's {} shared evenly ({} wall for the \
                 pair).",
                m.tests.len(),
                m.tests.first().map_or(0.0, |l| l.resolution),
                h(m.cpu_s),
                h(m.wall_s)
            ),
            None => String::new(),
        }
    );
    let mix_steps: Vec<u64> = r.mix.tests.iter().map(|l| l.steps).collect();
    let state_mix = r.mix.mix_factor(&timed_state()).unwrap_or(f64::NAN);
    let _ = writeln!(
        s,
        "The whole campaign at L/Dmin {} (`rockfit campaign`'s way: the {} states side by side \
         on {} threads, one seed, one packing): {} wall, {} CPU for the tests; from {} to {} \
         loading steps per test, the mean test {state_mix:.3}× the timed state's steps.\n",
        r.tt.resolution,
        r.mix.tests.len(),
        r.mix.threads,
        h(r.mix.wall_s),
        h(r.mix.cpu_s),
        mix_steps.iter().min().copied().unwrap_or(0),
        mix_steps.iter().max().copied().unwrap_or(0),
    );
    if let Some(p) = &r.projection {
        s += "## Projected to the paper's resolution\n\n";
        let _ = writeln!(
            s,
            "CPU time (wall time on a shared machine measures the other users). At L/Dmin \
             {PAPER_RESOLUTION:.1}: about {:.0} balls; genesis {} (CPU time ∝ balls^{:.2}, fitted \
             to the two largest UCS samples above); one UCS test {} and one true-triaxial test \
             {} after genesis (ball-steps ∝ (L/Dmin)⁴ at the measured rate of the largest \
             sample). The {CAMPAIGN_STATES}-state true-triaxial campaign with one seed: one \
             genesis + {CAMPAIGN_STATES} tests of {:.3}× the timed one (the campaign's mix of \
             states above) = **{} CPU**, at best {} on 2 cores of its own (goal ≤ 6 h). {}\n",
            p.balls,
            h(p.genesis_cpu_s),
            p.genesis_exponent,
            h(p.ucs_test_cpu_s),
            h(p.tt_test_cpu_s),
            p.state_mix,
            h(p.campaign_cpu_s),
            h(0.5 * p.campaign_cpu_s),
            match &r.measured {
                Some((m, Some(mp), e)) => {
                    let mut t = match m.tests.first() {
                        Some(l) => format!(
                            "Checked by the first true-triaxial test measured at L/Dmin {} (in \
                             the table above; the projection is from tests that each had {} \
                             threads, where a campaign runs one test per thread): {}.",
                            mp.resolution,
                            r.tt.threads,
                            check_text(l, mp)
                        ),
                        None => String::new(),
                    };
                    if let Some(u) = r.measured_ucs {
                        let _ = write!(t, " On the same sample, the {}.", ucs_check_text(u, mp));
                    }
                    if let Some(e) = e {
                        let _ = write!(
                            t,
                            " From the measured tests, the campaign at L/Dmin {}: the two took \
                             {:.3}× their steps at L/Dmin {}; the {} states' steps there scaled \
                             so ({:.0} steps) at the pair's CPU time per step, with the genesis: \
                             **{} CPU**, at best {} on {} cores of its own; in wall time, at the \
                             pair's CPU per wall second: **{}** (goal ≤ 6 h). As {CAMPAIGN_STATES} \
                             copies of the timed state, as this report estimated before the \
                             mix was measured: {} CPU, {} on {} cores.",
                            mp.resolution,
                            e.step_scale,
                            r.tt.resolution,
                            r.mix.tests.len(),
                            e.steps,
                            h(e.cpu_s),
                            h(e.cpu_s / m.threads as f64),
                            m.threads,
                            h(e.wall_s),
                            h(e.copies_cpu_s),
                            h(e.copies_cpu_s / m.threads as f64),
                            m.threads
                        );
                    }
                    t
                }
                _ => "Projected, not measured: no paper-resolution test was run for this report."
                    .to_string(),
            }
        );
        let tt_check = r.schedule.and_then(|(c, f)| {
            c.iter()
                .find(|rows| rows.iter().any(|x| x.test == r.tt.test))
                .map(|rows| (rows, f))
        });
        if let Some((rows, schedule)) = tt_check {
            let cpu = |g: &dyn Fn(&ScheduleRow) -> f64| rows.iter().map(g).sum::<f64>();
            let gain = cpu(&|x| x.constant_cpu_s) / cpu(&|x| x.fast_cpu_s);
            if gain.is_finite() && gain > 0.0 && schedule == RateSchedule::default_run() {
                // The tests above ran with the default schedule: undo it for the constant rate.
                // The mix was measured with the schedule only, so the timed state stands for all.
                let without = p.genesis_cpu_s + CAMPAIGN_STATES as f64 * p.tt_test_cpu_s * gain;
                let _ = writeln!(
                    s,
                    "At the constant rate (`--fast-elastic 1`; below, the true-triaxial tests \
                     took {gain:.2}× more CPU time at L/Dmin {} than with the default schedule \
                     {}, assumed to carry over), one genesis + {CAMPAIGN_STATES} copies of the \
                     timed state's projected test: **{} CPU**, at best {} on 2 cores.\n",
                    r.tt.resolution,
                    schedule.label(),
                    h(without),
                    h(0.5 * without),
                );
            }
        }
    }
    if let Some((checks, schedule)) = r.schedule {
        let factor = schedule.fast;
        s += "## Steps per test: the loading-rate schedule\n\n";
        let middle = if schedule.mid > 1.0 {
            format!(
                " The fast stage ends against the median chord; after it, in the tests with \
                 σ3 > 0 whose curve bent, the platens move {}× the set rate until the chord is \
                 down to {:.0} % of the fast stage's, near the peak.",
                schedule.mid,
                100.0 * crate::virtual_lab::run::MID_TANGENT_DROP
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "At L/Dmin {}, {} seeds per test: the constant rate (`--fast-elastic 1`) against \
             the schedule `{}` (platens {factor}× faster while the sample is elastic, \
             the set rate from the first sign of damage), and the schedule at half its rate \
             (every stage halved: the quasi-static check).{middle} CPU time of each run.\n",
            r.tt.resolution,
            SCHEDULE_SEEDS.len(),
            schedule.flags()
        );
        s += "| test | seed | constant: steps | peak, MPa | E, GPa | ν | CPU | schedule: steps | peak, MPa | E, GPa | ν | CPU | at half rate: steps | peak, MPa |\n";
        s += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for row in checks.iter().flatten() {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {} | {} | {:.3} | {:.3} | {:.3} | {} | {} | {:.3} |",
                row.test,
                row.seed,
                row.constant_steps,
                row.constant_peak_mpa,
                row.constant_e_gpa,
                row.constant_nu,
                h(row.constant_cpu_s),
                row.fast_steps,
                row.fast_peak_mpa,
                row.fast_e_gpa,
                row.fast_nu,
                h(row.fast_cpu_s),
                row.half_steps,
                row.half_peak_mpa
            );
        }
        s += "\n";
        let mut all_hold = true;
        for rows in checks.iter() {
            let Some((steps, d_fast, d_half)) = schedule_verdict(rows) else {
                continue;
            };
            let (d_e, d_nu) = schedule_elastic_change(rows).unwrap_or((f64::NAN, f64::NAN));
            let holds = d_half.abs() < 0.02 && d_fast.abs() < 0.02 && d_e.abs() < 0.02;
            all_hold &= holds;
            let _ = writeln!(
                s,
                "- {}: on the {}-seed mean the schedule takes {steps:.2}× fewer steps; its peak \
                 differs by {:+.2} % and its E by {:+.2} % from the constant rate's (ν by \
                 {d_nu:+.3}), and its peak moves {:+.2} % at half its rate: {}.",
                rows.first().map_or("", |r| r.test.as_str()),
                rows.len(),
                100.0 * d_fast,
                100.0 * d_e,
                100.0 * d_half,
                if holds {
                    "all within 2 %"
                } else {
                    "not all within 2 %"
                }
            );
        }
        let default = schedule == RateSchedule::default_run();
        s += &match (all_hold, default) {
            (true, true) => {
                "\nThe schedule holds for every compression test here: it is the default of \
                 `simulate`, `campaign` and `calibrate` (the Brazilian test keeps its constant \
                 rate; `--fast-elastic 1` restores the constant rate for the others).\n\n"
                    .to_string()
            }
            (false, true) => {
                "\n**The default schedule fails its check here**: run with `--fast-elastic 1` \
                 until it is mended.\n\n"
                    .to_string()
            }
            (_, false) => format!(
                "\nThis is a check of {}; the default schedule is {} (`{}` checks it).\n\n",
                schedule.label(),
                RateSchedule::default_run().label(),
                RateSchedule::default_run().flags()
            ),
        };
    }
    s += "## YADE's bonded UCS test\n\n";
    if let Some((y, how)) = &r.yade {
        let similar = r.same_size.or_else(|| {
            r.ucs.iter().min_by(|a, b| {
                (a.balls as f64 - y.bodies as f64)
                    .abs()
                    .total_cmp(&(b.balls as f64 - y.bodies as f64).abs())
            })
        });
        let _ = writeln!(
            s,
            "YADE 2023.02a, `yade -n -x -j1 ../shared/peers/yade_bonded_ucs.py 10000 0.1` \
                 ({how}): {} bodies, {} steps, {} wall (its loading loop), peak {:.2} MPa \
                 (its JCFpm material, not Table 4).",
            y.bodies,
            y.steps,
            h(y.wall_s),
            y.peak_mpa
        );
        if let Some(l) = similar {
            let _ = writeln!(
                s,
                "\nrockfit on {} (L/Dmin {}, {} balls, Table 4, its own genesis; {} threads, \
                     at its own quasi-static default rate): {} steps, test {} CPU ({} with \
                     genesis), test wall {}, peak {:.2} MPa: YADE's one-core loading time / \
                     rockfit's test CPU time = **{:.1}×** ({:.1}× with rockfit's genesis; \
                     {:.1}× in wall time). The packings are not the same spheres: each code \
                     packs its own cube of this size.\n",
                if r.same_size.is_some() {
                    "a sample of YADE's ball count"
                } else {
                    "the most similar sample above"
                },
                l.resolution,
                l.balls,
                l.threads,
                l.steps,
                h(l.test_cpu_s),
                h(l.total_cpu_s()),
                h(l.test_wall_s),
                l.peak_mpa,
                y.wall_s / l.test_cpu_s,
                y.wall_s / l.total_cpu_s(),
                y.wall_s / l.test_wall_s
            );
        }
    }
    s += "## Memory\n\n";
    match r.bytes_per_ball {
        Some((b, n)) => {
            let _ = writeln!(
                s,
                "{b:.0} bytes per ball including bonds, pairs, outputs and adjacency \
                 (`World::memory_bytes` of a {n}-ball bonded world; goal ≤ 2048)."
            );
        }
        None => s += "Not measured (`--memory-balls 0`).\n",
    }
    s
}

/// Write the report atomically.
pub fn write(dir: &Path, text: &str) -> Result<()> {
    let path = dir.join("README.md");
    crate::io::write_atomic(&path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(res: f64, balls: usize, gen: f64, test: f64) -> TtsLine {
        TtsLine {
            test: "ucs".into(),
            resolution: res,
            balls,
            bonds: 3 * balls,
            steps: 100,
            preparation_steps: 10,
            genesis_wall_s: gen,
            genesis_cpu_s: gen,
            test_wall_s: test,
            test_cpu_s: test,
            peak_mpa: 1.0,
            threads: 1,
        }
    }

    /// UCS lines at L/Dmin 15 and 30 whose genesis grows as balls^1.5 and test as L/Dmin⁴,
    /// and a true-triaxial line at 15 taking 3× the UCS test's CPU time.
    fn power_law_lines() -> ([TtsLine; 2], TtsLine) {
        let a = line(15.0, 1000, 2.0, 1.0);
        let b = line(30.0, 8000, 2.0 * 8f64.powf(1.5), 16.0);
        let mut tt = line(15.0, 1000, 2.0, 3.0);
        tt.test = "true_triaxial".into();
        ([a, b], tt)
    }

    /// Power laws recovered: genesis ∝ balls^1.5, test ∝ L/Dmin⁴, the campaign from both.
    #[test]
    fn projection_recovers_power_laws() {
        let (ucs, tt) = power_law_lines();
        let p = project(&ucs, &tt, 1.0).unwrap();
        assert!((p.genesis_exponent - 1.5).abs() < 1e-12);
        let s = PAPER_RESOLUTION / 30.0;
        assert!((p.balls - 8000.0 * s.powi(3)).abs() < 1e-6);
        assert!((p.ucs_test_cpu_s - 16.0 * s.powi(4)).abs() < 1e-9);
        assert!((p.tt_test_cpu_s - 3.0 * p.ucs_test_cpu_s).abs() < 1e-9);
        let g = 2.0 * (p.balls / 1000.0).powf(1.5);
        assert!((p.campaign_cpu_s - (g + 29.0 * p.tt_test_cpu_s)).abs() < 1e-6 * g);
        // A mix of states 0.8× the timed one, step for step: 0.8× the tests' time.
        let q = project(&ucs, &tt, 0.8).unwrap();
        assert!((q.campaign_cpu_s - (g + 0.8 * 29.0 * p.tt_test_cpu_s)).abs() < 1e-6 * g);
    }

    /// A test measured where the projection points: the report checks it line by line, and
    /// says so instead of "projected, not measured".
    #[test]
    fn measured_test_checks_the_projection() {
        let (ucs, tt) = power_law_lines();
        let p = project_to(&ucs, &tt, 60.0, 1.0).unwrap();
        assert!((p.balls - 64_000.0).abs() < 1e-6 && p.resolution == 60.0);
        assert!((p.tt_test_cpu_s - 3.0 * 16.0 * 16.0).abs() < 1e-9);
        // Measured: as many balls, genesis 2× and test 1.5× the projection.
        let mut m = line(60.0, 64_000, 2.0 * p.genesis_cpu_s, 1.5 * p.tt_test_cpu_s);
        m.test = "true_triaxial".into();
        let text = check_text(&m, &p);
        assert!(text.contains("1.00×") && text.contains("2.00×") && text.contains("1.50×"));
        // Its UCS test on the same sample: no genesis of its own, 1.25× the projection.
        let mut u = line(60.0, 64_000, 0.0, 1.25 * p.ucs_test_cpu_s);
        u.test = "ucs".into();
        // The campaign at a low resolution: the timed state a, the slice's second b, two more.
        let (a, b) = (timed_state(), slice_state());
        let specs = [a, b, TestSpec::Ucs, TestSpec::triaxial_mpa(1.0)];
        let with_steps = |l: &TtsLine, steps: u64, prep: u64| TtsLine {
            steps,
            preparation_steps: prep,
            ..l.clone()
        };
        let mix = CampaignSlice {
            tests: [100, 50, 80, 30]
                .iter()
                .map(|&n| with_steps(&tt, n, 10))
                .collect(),
            specs: specs.to_vec(),
            wall_s: 1.0,
            cpu_s: 2.0,
            threads: 2,
        };
        assert!((mix.mix_factor(&a).unwrap() - 300.0 / 4.0 / 110.0).abs() < 1e-12);
        assert_eq!(mix.steps_of(&TestSpec::Brazilian), None);
        let report = |measured, measured_ucs| {
            render(&PerfReport {
                command: "cmd".into(),
                wall_s: 1.0,
                bench_lines: &[],
                ucs: &ucs,
                tt: &tt,
                projection: project(&ucs, &tt, 1.0),
                yade: None,
                same_size: None,
                schedule: None,
                bytes_per_ball: None,
                measured,
                measured_ucs,
                mix: &mix,
                genesis: Some(
                    "goal: 12100 balls in <= 15 s: 12017 balls in 13 s wall (25 s CPU), met\n",
                ),
            })
        };
        // The slice at the high resolution: a and b at twice their steps, 1 s CPU per step,
        // both cores busy.
        let mut m2 = with_steps(&m, 100, 20);
        m2.genesis_cpu_s = 0.0;
        m2.genesis_wall_s = 0.0;
        let slice = CampaignSlice {
            tests: vec![with_steps(&m, 200, 20), m2],
            specs: vec![a, b],
            wall_s: 170.0,
            cpu_s: 340.0,
            threads: 2,
        };
        let e = estimate_campaign(&slice, &mix).unwrap();
        assert!((e.step_scale - 2.0).abs() < 1e-12 && (e.steps - 600.0).abs() < 1e-9);
        let c = m.genesis_cpu_s + 600.0;
        assert!((e.cpu_s - c).abs() < 1e-9 * c);
        let w = m.genesis_wall_s + 300.0;
        assert!((e.wall_s - w).abs() < 1e-9 * w);
        assert!((e.copies_cpu_s - (m.genesis_cpu_s + 29.0 * 220.0)).abs() < 1e-9 * c);
        // A state the mix did not run: no estimate.
        let mut other = slice.clone();
        other.specs[1] = TestSpec::Brazilian;
        assert!(estimate_campaign(&other, &mix).is_none());
        let with = report(Some((&slice, Some(p.clone()), Some(e))), Some(&u));
        assert!(with.contains("| true_triaxial | 60 | 64000 |"), "{with}");
        assert!(with.contains("| ucs | 60 | 64000 |"), "{with}");
        assert!(with.contains("Checked by the first true-triaxial test measured at L/Dmin 60"));
        assert!(with.contains("On the same sample, the UCS test"), "{with}");
        assert!(
            with.contains("## Genesis (`rockfit bench --genesis`)")
                && with.contains("```\ngoal: 12100 balls in <= 15 s: 12017 balls in 13 s wall (25 s CPU), met\n```"),
            "{with}"
        );
        assert!(
            with.contains("the mean test 0.682× the timed state's steps"),
            "{with}"
        );
        assert!(ucs_check_text(&u, &p).contains("1.25×"));
        assert!(
            with.contains(&format!("with the genesis: **{} CPU**", h(c))),
            "{with}"
        );
        assert!(with.contains(&format!("CPU per wall second: **{}**", h(w))));
        assert!(!with.contains("Projected, not measured"));
        let without = report(None, None);
        assert!(without.contains("Projected, not measured"));
        assert!(!without.contains("| true_triaxial | 60 |"));
    }

    #[test]
    fn schedule_verdict_is_on_the_seed_means() {
        let row = |c: f64, f: f64, h: f64, cs: u64, fs: u64| ScheduleRow {
            test: "ucs".into(),
            seed: 1,
            constant_steps: cs,
            constant_peak_mpa: c,
            constant_cpu_s: 1.0,
            constant_e_gpa: 1.0,
            constant_nu: 0.25,
            fast_steps: fs,
            fast_peak_mpa: f,
            fast_cpu_s: 1.0,
            fast_e_gpa: 1.0 + 0.01 * f64::from(cs == 200),
            fast_nu: 0.26,
            half_steps: 2 * fs,
            half_peak_mpa: h,
        };
        // Means: constant 10, schedule 10.5, half 10.29; steps 300 / 100.
        let rows = [
            row(9.0, 10.0, 10.3, 200, 50),
            row(11.0, 11.0, 10.28, 400, 150),
        ];
        let (steps, d_fast, d_half) = schedule_verdict(&rows).unwrap();
        assert!((steps - 3.0).abs() < 1e-12);
        assert!((d_fast - 0.05).abs() < 1e-12);
        assert!((d_half - (10.29 - 10.5) / 10.5).abs() < 1e-12);
        let (d_e, d_nu) = schedule_elastic_change(&rows).unwrap();
        assert!((d_e - 0.005).abs() < 1e-12 && (d_nu - 0.01).abs() < 1e-12);
        let two = RateSchedule {
            fast: 4.0,
            mid: 1.0,
        };
        let lines = schedule_lines(&rows, two);
        assert!(lines.last().unwrap().contains("quasi-static check: FAILED"));
        assert!(
            lines[0].contains("×4 steps=") && !lines[0].contains("middle"),
            "{}",
            lines[0]
        );
        // The three-stage schedule names its middle stage and the flags that run it.
        let three = RateSchedule {
            fast: 4.0,
            mid: 2.0,
        };
        assert!(schedule_lines(&rows, three)[0].contains("×4, middle ×2 steps="));
        assert_eq!(three.flags(), "--fast-elastic 4 --mid-rate 2");
        assert_eq!(two.flags(), "--fast-elastic 4");
        // A middle stage asked faster than the fast one runs at the fast one's rate.
        assert_eq!(
            RateSchedule::of(2.0, 4.0),
            RateSchedule {
                fast: 2.0,
                mid: 2.0
            }
        );
        assert_eq!(RateSchedule::of(4.0, 4.0).label(), "×4, middle ×4");
    }

    #[test]
    fn parses_yade_ucs_line() {
        let y = parse_yade_ucs(
            "noise\nYADE_UCS bodies=7127 steps=77000 wall_s=835.10 peak_mpa=6.390 strain_at_stop=0.01440 dt=1e-7\n",
        )
        .unwrap();
        assert_eq!((y.bodies, y.steps), (7127, 77000));
        assert!((y.wall_s - 835.1).abs() < 1e-9 && (y.peak_mpa - 6.39).abs() < 1e-12);
        assert!(parse_yade_ucs("YADE_UCS bodies=x").is_none());
    }

    /// The process's CPU clock moves with work done (the /proc/self/stat fields are parsed).
    #[test]
    fn process_cpu_time_grows() {
        let Some(a) = process_cpu_s() else { return };
        let t = Instant::now();
        let mut x = 0u64;
        while process_cpu_s().unwrap() < a + 0.03 {
            x = x.wrapping_add(std::hint::black_box(1));
            assert!(t.elapsed().as_secs_f64() < 30.0, "CPU time did not advance");
        }
        assert!(x > 0);
    }
}

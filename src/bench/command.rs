//! The `bench` command: its options and their checks, then build or load the bench sample,
//! time uniaxial loading on each thread count, compare with YADE, and report the memory of
//! a 100,000-ball state; text lines or `--json`.

use std::path::PathBuf;

use anyhow::{bail, Context as _, Result};

use crate::bench::performance as perf;
use crate::bench::{self as bench, BenchReport, BenchSpec};
use crate::virtual_lab::RunOptions;

/// Options of `rockfit bench` (each field is the option of its name).
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    /// About this many balls in the 160 mm bench cube (sets the resolution L/Dmin of
    /// virtual_lab's genesis; the packing decides the exact count).
    pub balls: usize,
    /// Timed loading steps per thread count.
    pub steps: u64,
    /// Untimed loading steps before the timed ones.
    pub warmup: u64,
    /// Thread counts to time, comma separated.
    pub threads: Vec<usize>,
    /// Seed of the sample (packing and bond strengths).
    pub seed: u64,
    /// Bonding range: pairs with a gap below this × their mean radius are bonded.
    /// Default 0.4 = YADE's JCFpm sample (bonds within 1.2 × (R1 + R2)).
    pub bond_gap_ratio: f64,
    /// Bond installed at genesis: parallel, contact or flat-joint (flat_joint also works).
    pub bond_kind: crate::params::LawKind,
    /// Fraction of genesis contacts made gapped contacts (0 = none).
    pub gapped_contact_fraction: f64,
    /// Fraction of flat-joint elements installed slit (0 = none; flat joints only).
    pub fj_slit_fraction: f64,
    /// Platen speed of the uniaxial loading, m/s (YADE's script moves its top layer at 0.05).
    pub platen_speed: f64,
    /// Also run YADE's peer benchmark (`yade -n -x -jT SCRIPT 10000 STEPS`) on each thread
    /// count after the timings and take the ratios to those figures, measured in this run.
    /// Without YADE on PATH the bench says so and uses the quoted anchor.
    pub yade: bool,
    /// The YADE peer script.
    pub yade_script: PathBuf,
    /// Target ball count passed to the YADE script (it packs about 7,000 for 10000).
    pub yade_balls: usize,
    /// Alternate the timings this many times (rockfit on every thread count, then YADE with
    /// `--yade`, then again) and print each round's lines and the median and spread of the
    /// ratios over the rounds: one round on a shared machine says more about its neighbours.
    pub rounds: usize,
    /// Loading steps of each YADE run.
    pub yade_steps: u64,
    /// YADE's one-thread particle-steps/s measured earlier, to take the ratios to (labelled
    /// "given"). Default without `--yade`: 1.25e6, quoted from the engine issue.
    pub yade_particle_steps_per_s: Option<f64>,
    /// Cache folder: packed geometry in DIR/samples (virtual_lab's), bonded bench samples as
    /// snapshots in DIR/bench, both keyed by the sample spec.
    pub cache: PathBuf,
    /// Build the sample afresh and do not cache it.
    pub no_cache: bool,
    /// Balls of the world whose memory is measured; 0 skips the measurement.
    pub memory_balls: usize,
    /// Also write the loaded sample as VTK (ParaView) files into this folder.
    pub vtk: Option<PathBuf>,
    /// Print the report as JSON instead of text lines.
    pub json: bool,
    pub genesis: crate::bench::genesis::GenesisBenchOptions,
    /// After the bench, time whole UCS tests (genesis, bonding, loading to the post-peak
    /// stop) on Table 4's 160 mm cube at these L/Dmin (comma separated, ascending), and one
    /// true-triaxial test at the first; print them and project to L/Dmin 59.3 and the
    /// 29-state campaign.
    pub time_to_solution: Vec<f64>,
    /// With --time-to-solution: also run the timed true-triaxial state and a second one at
    /// this L/Dmin side by side, as `rockfit campaign` runs its states (59.3 is the paper's:
    /// half an hour on 2 cores), check the projection against the first (balls, genesis and
    /// test CPU time) and estimate the campaign from the pair, then a UCS test on the sample.
    pub measured_true_triaxial: Option<f64>,
    /// Output of YADE's bonded UCS test (`yade -n -x -j1 ../shared/peers/yade_bonded_ucs.py
    /// 10000 0.1 > FILE`), compared with rockfit's test on the most similar sample.
    pub yade_ucs_log: Option<PathBuf>,
    /// With --time-to-solution: also run YADE's bonded UCS test (`yade -n -x -j1 SCRIPT
    /// 10000 0.1`, after rockfit's tests, never beside them). With it or --report, YADE's
    /// figure is compared with a rockfit UCS test on a sample of the same ball count.
    pub yade_ucs: bool,
    /// YADE's bonded UCS script.
    pub yade_ucs_script: PathBuf,
    /// With --time-to-solution: also check the loading-rate schedule (`simulate
    /// --fast-elastic F`; the default is 4) on a UCS, a triaxial (σ3 2.256 MPa) and the timed
    /// true-triaxial test at the first L/Dmin, 3 seeds each: steps and peaks at the constant
    /// rate, with the schedule, and with the schedule at half the rate. 1 = skip.
    pub fast_elastic: f64,
    /// With --fast-elastic: the schedule checked has this middle stage (`simulate
    /// --mid-rate F`; the default is 4; 1 = the two-stage schedule).
    pub mid_rate: f64,
    /// With --time-to-solution: the campaign run whole at the first L/Dmin (one seed) for
    /// its mix of states (MPa states only).
    pub campaign_schedule: PathBuf,
    /// Write the bench and time-to-solution figures as DIR/README.md (with
    /// --time-to-solution; reports/performance is the committed one).
    pub report: Option<PathBuf>,
    /// A multi-resolution calibration folder to project to `to_resolution` (no test runs).
    pub project_calibration: Option<PathBuf>,
    pub to_resolution: f64,
}

impl Default for BenchOptions {
    /// The command's defaults.
    fn default() -> Self {
        BenchOptions {
            balls: 7000,
            steps: 1000,
            warmup: 50,
            threads: vec![1, 2],
            seed: 1,
            bond_gap_ratio: bench::YADE_BOND_GAP_RATIO,
            bond_kind: crate::params::LawKind::Parallel,
            gapped_contact_fraction: 0.0,
            fj_slit_fraction: 0.0,
            platen_speed: 0.05,
            yade: false,
            yade_script: PathBuf::from("../shared/peers/yade_bonded_uniax.py"),
            yade_balls: 10_000,
            rounds: 1,
            yade_steps: 1000,
            yade_particle_steps_per_s: None,
            cache: PathBuf::from("cache"),
            no_cache: false,
            memory_balls: 100_000,
            vtk: None,
            json: false,
            genesis: Default::default(),
            time_to_solution: Vec::new(),
            measured_true_triaxial: None,
            yade_ucs_log: None,
            yade_ucs: false,
            yade_ucs_script: PathBuf::from("../shared/peers/yade_bonded_ucs.py"),
            fast_elastic: 1.0,
            mid_rate: crate::virtual_lab::spec::DEFAULT_MID_RATE,
            campaign_schedule: PathBuf::from("experiments/paper_true_triaxial.json"),
            report: None,
            project_calibration: None,
            to_resolution: 59.26,
        }
    }
}

/// Memory of one bonded ball, bytes (reports/performance: 1947 with bonds, pairs,
/// outputs and adjacency), with a margin for the measurement's own copies.
const BYTES_PER_BALL_ESTIMATE: f64 = 2.0 * 2048.0;

/// The memory world's estimate against the machine's available memory, before allocating it.
fn check_memory_balls(n: usize) -> Result<()> {
    let need = n as f64 * BYTES_PER_BALL_ESTIMATE;
    let avail = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("MemAvailable:"))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
            .map(|kb| kb * 1024.0)
    });
    // without /proc/meminfo, 64 GB is the most asked of any machine
    let avail = avail.unwrap_or(64e9);
    if need > avail {
        bail!(
            "--memory-balls {n}: a world of that many balls needs about {:.1} GB ({:.0} bytes per ball), more than the {:.1} GB available",
            need / 1e9,
            BYTES_PER_BALL_ESTIMATE,
            avail / 1e9
        );
    }
    Ok(())
}

fn mb(bytes: usize) -> f64 {
    bytes as f64 / 1e6
}

/// Run `rockfit bench`.
pub fn run(args: &BenchOptions) -> Result<()> {
    let t_start = std::time::Instant::now();
    if let Some(dir) = &args.project_calibration {
        let Some(out) = &args.report else {
            bail!("--project-calibration needs --report DIR (the projection's folder)");
        };
        return crate::bench::calibration_projection::run(dir, args.to_resolution, out);
    }
    if args.threads.is_empty() {
        bail!("--threads needs at least one thread count");
    }
    if args.threads.contains(&0) {
        bail!("--threads: a thread count must be at least 1");
    }
    crate::io::check_distinct("--threads", &args.threads, usize::to_string)
        .map_err(anyhow::Error::msg)?;
    crate::io::check_distinct("--time-to-solution", &args.time_to_solution, f64::to_string)
        .map_err(anyhow::Error::msg)?;
    if args.genesis.genesis {
        args.genesis.validate()?;
    }
    if args.genesis.genesis && args.time_to_solution.is_empty() {
        return crate::bench::genesis::run(&args.genesis, &args.threads, args.seed);
    }
    crate::io::check_count("--steps", args.steps as usize)?;
    let mut last = 0.0;
    for &r in &args.time_to_solution {
        if !(r.is_finite() && r >= 5.0 && r <= 200.0 && r > last) {
            bail!("--time-to-solution: L/Dmin values must be ascending, in [5, 200], got {r}");
        }
        last = r;
    }
    if let Some(r) = args.measured_true_triaxial {
        if args.time_to_solution.len() < 2 {
            bail!("--measured-true-triaxial needs --time-to-solution with two L/Dmin at least (the projection fits the two largest)");
        }
        if !(r.is_finite() && r > last && r <= 200.0) {
            bail!("--measured-true-triaxial: L/Dmin must be above the largest of --time-to-solution ({last}) and at most 200, got {r}");
        }
    }
    if args.report.is_some() && args.time_to_solution.is_empty() {
        bail!("--report needs --time-to-solution");
    }
    if args.json && !args.time_to_solution.is_empty() {
        bail!("--time-to-solution prints text lines; drop --json");
    }
    if let Some(p) = &args.yade_ucs_log {
        let text = std::fs::read_to_string(p)
            .map_err(|e| anyhow::anyhow!("--yade-ucs-log {}: {e}", p.display()))?;
        if perf::parse_yade_ucs(&text).is_none() {
            bail!(
                "--yade-ucs-log {}: no YADE_UCS line with bodies, steps, wall_s and peak_mpa",
                p.display()
            );
        }
    }
    crate::io::check_count("--rounds", args.rounds)?;
    if args.time_to_solution.is_empty() {
        for (set, opt) in [
            (args.fast_elastic != 1.0, "--fast-elastic"),
            (
                args.mid_rate != crate::virtual_lab::spec::DEFAULT_MID_RATE,
                "--mid-rate",
            ),
            (args.yade_ucs, "--yade-ucs"),
            (
                args.measured_true_triaxial.is_some(),
                "--measured-true-triaxial",
            ),
        ] {
            if set {
                bail!("{opt} applies only with --time-to-solution");
            }
        }
    }
    check_memory_balls(args.memory_balls)?;
    RunOptions::check_fast_elastic_flag(args.fast_elastic)?;
    RunOptions::check_mid_rate_flag(args.mid_rate)?;
    if args.balls < 20 {
        bail!("--balls must be at least 20, got {}", args.balls);
    }
    if !(args.platen_speed.is_finite() && args.platen_speed > 0.0) {
        bail!(
            "--platen-speed must be a positive number (m/s), got {}",
            args.platen_speed
        );
    }
    if !(args.bond_gap_ratio.is_finite() && (0.0..=1.0).contains(&args.bond_gap_ratio)) {
        bail!(
            "--bond-gap-ratio must be in [0, 1], got {}",
            args.bond_gap_ratio
        );
    }
    if let Some(y) = args.yade_particle_steps_per_s {
        if !(y.is_finite() && y > 0.0) {
            bail!("--yade-particle-steps-per-s must be a positive number, got {y}");
        }
    }
    let spec = BenchSpec {
        bond_gap_ratio: args.bond_gap_ratio,
        bond_kind: args.bond_kind,
        gapped_contact_fraction: args.gapped_contact_fraction,
        fj_slit_fraction: args.fj_slit_fraction,
        ..BenchSpec::yade_like(args.balls, args.seed)
    };
    spec.validate()?;
    let cache = (!args.no_cache).then_some(args.cache.as_path());
    let (sample, source) = bench::cached_sample(&spec, cache)?;
    if !args.json {
        println!(
            "sample: 160 mm cube, L/Dmin={}, {} balls, {} contacts, {} bonds, dt={:.3e} s, bond_gap_ratio={} ({}); {source}",
            spec.sample.resolution,
            sample.balls().len(),
            sample.num_contacts(),
            sample.num_bonds(),
            sample.dt_s(),
            spec.bond_gap_ratio,
            if spec.bond_gap_ratio == bench::YADE_BOND_GAP_RATIO {
                "YADE's 1.2× contact range"
            } else {
                "not YADE's range"
            },
        );
    }
    if let Some(dir) = &args.vtk {
        let paths = crate::dem::vtk::write_world(dir, "bench_sample", &sample)?;
        if !args.json {
            for p in paths {
                println!("wrote {}", p.display());
            }
        }
    }
    // What is printed is also kept for the performance report.
    let mut said: Vec<String> = Vec::new();
    macro_rules! say {
        ($($t:tt)*) => {{
            let l = format!($($t)*);
            println!("{l}");
            said.push(l);
        }};
    }
    let yade_exe = if args.yade { bench::find_yade() } else { None };
    let mut rounds: Vec<bench::BenchRound> = Vec::new();
    for round in 1..=args.rounds {
        if args.rounds > 1 && !args.json {
            say!("round {round} of {}:", args.rounds);
        }
        let r = bench_round(&args, &sample, yade_exe.as_deref())?;
        if round < args.rounds && !args.json {
            // The last round's lines are printed below with the rest of the figures.
            for l in &r.lines {
                say!("{}", l.text());
            }
            for y in &r.yade_runs {
                say!("{}", y.text());
            }
        }
        rounds.push(r);
    }
    let bench::BenchRound {
        lines,
        yade_runs,
        mut yade_note,
        ..
    } = rounds.last().cloned().expect("at least one round");
    let identical = rounds.iter().all(|r| r.identical);
    if args.yade && yade_exe.is_none() {
        yade_note = Some("yade not found on PATH: not measured".to_string());
    }
    let measured_1t = yade_runs.iter().find(|r| r.threads == 1);
    let (yade_ref, yade_source) = match (measured_1t, args.yade_particle_steps_per_s) {
        (Some(r), _) => (r.particle_steps_per_s, "measured in this run".to_string()),
        (None, Some(y)) => (y, "given on the command line".to_string()),
        (None, None) => (
            bench::YADE_QUOTED_PARTICLE_STEPS_PER_S,
            "quoted from the engine issue, not measured here".to_string(),
        ),
    };
    let ratio: Vec<f64> = lines
        .iter()
        .map(|l| l.particle_steps_per_s / yade_ref)
        .collect();
    let ratio_same: Vec<Option<f64>> = lines
        .iter()
        .map(|l| {
            yade_runs
                .iter()
                .find(|r| r.threads == l.threads)
                .map(|r| l.particle_steps_per_s / r.particle_steps_per_s)
        })
        .collect();
    let one = lines.iter().find(|l| l.threads == 1);
    let two = lines.iter().find(|l| l.threads == 2);
    let speedup = match (one, two) {
        (Some(a), Some(b)) => Some(b.particle_steps_per_s / a.particle_steps_per_s),
        _ => None,
    };
    if !args.json {
        for l in &lines {
            say!("{}", l.text());
        }
        for l in &lines {
            if let (Some(c), Some(r)) = (l.cpu_s, l.cpu_particle_steps_per_s) {
                say!(
                    "cpu-time: threads={} cpu_s={c:.3} wall_s={:.3} particle-steps per CPU-second={r:.2e} (wall time includes waiting for a core on a shared machine; CPU time does not)",
                    l.threads, l.wall_s
                );
            }
        }
        if let Some(n) = &yade_note {
            say!("{n}");
        }
        for r in &yade_runs {
            say!("{}", r.text());
        }
        for ((l, r), same) in lines.iter().zip(&ratio).zip(&ratio_same) {
            let same = same
                .map(|s| {
                    format!(
                        ", {s:.2}× YADE on {} thread(s) measured in this run",
                        l.threads
                    )
                })
                .unwrap_or_default();
            say!(
                "ratio to YADE: threads={} {r:.2}× YADE -j1 ({yade_ref:.3e} particle-steps/s, {yade_source}){same}",
                l.threads
            );
        }
        if let Some(s) = speedup {
            say!("speed-up on 2 threads: {s:.2}×");
        }
        say!(
            "bit-identical final state across thread counts: {}",
            if identical { "yes" } else { "NO" }
        );
        if rounds.len() > 1 {
            for l in bench::round_summary(&rounds) {
                say!("{l}");
            }
        }
    }
    let memory = if args.memory_balls > 0 {
        let m = bench::measure_memory(&sample, args.memory_balls)?;
        if !args.json {
            say!(
                "memory for {} balls and {} bonds ({} contacts): state {:.1} MB (array capacities), snapshot {:.1} MB, resident growth {} ({})",
                m.balls,
                m.bonds,
                m.contacts,
                mb(m.state_bytes),
                mb(m.snapshot_bytes),
                m.rss_growth_bytes
                    .map(|b| format!("{:.1} MB", mb(b)))
                    .unwrap_or_else(|| "n/a".into()),
                m.method
            );
            say!(
                "memory per ball: {:.0} bytes including bonds ({} balls, {:.2} bonds per ball; goal <= 2048)",
                m.state_bytes as f64 / m.balls as f64,
                m.balls,
                m.bonds as f64 / m.balls as f64
            );
        }
        Some(m)
    } else {
        None
    };
    if !args.time_to_solution.is_empty() {
        // With --genesis: the genesis table too, timed after the engine bench (alone on
        // the machine, like every timing here) and kept for the report.
        let genesis = if args.genesis.genesis {
            eprintln!("time to solution: the genesis table ...");
            let (rows, threads) =
                crate::bench::genesis::measure(&args.genesis, &args.threads, args.seed)?;
            let text = crate::bench::genesis::text(&rows, args.genesis.genesis_schedule, threads);
            print!("{text}");
            Some(text)
        } else {
            None
        };
        time_to_solution(&args, &said, t_start, memory.as_ref(), genesis.as_deref())?;
    }
    if args.json {
        let report = BenchReport {
            spec,
            sample_source: source,
            balls: sample.balls().len(),
            contacts: sample.num_contacts(),
            bonds: sample.num_bonds(),
            dt_s: sample.dt_s(),
            warmup_steps: args.warmup,
            platen_speed_m_s: args.platen_speed,
            lines,
            identical_across_threads: identical,
            yade_particle_steps_per_s: yade_ref,
            yade_source,
            yade_runs,
            ratio_to_yade: ratio,
            ratio_to_yade_same_threads: ratio_same,
            speedup_2_threads: speedup,
            rounds,
            memory,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
    }
    Ok(())
}

/// One round of the bench: rockfit on every thread count, then YADE on each (after our
/// timings, never beside them: the machine has few cores).
fn bench_round(
    args: &BenchOptions,
    sample: &crate::dem::World,
    yade: Option<&std::path::Path>,
) -> Result<bench::BenchRound> {
    let (lines, identical) = bench::time_threads(
        sample,
        &args.threads,
        args.warmup,
        args.steps,
        args.platen_speed,
    )?;
    let mut yade_runs = Vec::new();
    let mut yade_note = None;
    if let Some(exe) = yade {
        for &t in &args.threads {
            if !args.json {
                eprintln!("running YADE on {t} thread(s) ...");
            }
            match bench::run_yade(exe, &args.yade_script, args.yade_balls, args.yade_steps, t) {
                Ok(r) => yade_runs.push(r),
                Err(e) => {
                    yade_note = Some(format!("YADE run failed: {e:#}"));
                    break;
                }
            }
        }
    }
    Ok(bench::BenchRound {
        lines,
        identical,
        yade_runs,
        yade_note,
    })
}

/// `--time-to-solution`: whole tests timed, projected, and the report written.
fn time_to_solution(
    args: &BenchOptions,
    said: &[String],
    t_start: std::time::Instant,
    memory: Option<&bench::MemoryFigure>,
    genesis: Option<&str>,
) -> Result<()> {
    use crate::virtual_lab::TestSpec;
    let scratch = args.cache.join("time_to_solution");
    let mut ucs = Vec::new();
    for &r in &args.time_to_solution {
        eprintln!("time to solution: UCS at L/Dmin {r} ...");
        let l = perf::time_test(&TestSpec::Ucs, r, args.seed, &scratch)?;
        println!("{}", l.text());
        ucs.push(l);
    }
    let tt_spec = perf::timed_state();
    let r0 = args.time_to_solution[0];
    eprintln!("time to solution: true triaxial at L/Dmin {r0} ...");
    let tt = perf::time_test(&tt_spec, r0, args.seed, &scratch)?;
    println!("{}", tt.text());
    // The whole campaign at the first L/Dmin, the campaign's way: which states take how many
    // steps (the projection's mix, the measured slice's scale).
    let campaign_schedule = crate::campaign::Schedule::read(&args.campaign_schedule)?;
    if campaign_schedule.needs_ucs() {
        bail!(
            "{}: the bench's campaign needs a schedule in MPa (its states are not scaled by a UCS)",
            args.campaign_schedule.display()
        );
    }
    let specs: Vec<TestSpec> = campaign_schedule
        .states(f64::NAN)
        .iter()
        .map(|st| TestSpec::true_triaxial_mpa(st.sigma2_mpa, st.sigma3_mpa))
        .collect();
    eprintln!(
        "time to solution: the {} states of {} at L/Dmin {r0}, as `rockfit campaign` runs them ...",
        specs.len(),
        args.campaign_schedule.display()
    );
    let mix = perf::time_campaign_slice(&specs, r0, args.seed, &scratch)?;
    let state_mix = mix.mix_factor(&tt_spec).with_context(|| {
        format!(
            "{} has no state σ3 = {} MPa, σ2 = {} MPa (the timed one)",
            args.campaign_schedule.display(),
            perf::TT_SIGMA3_MPA,
            perf::TT_SIGMA2_MPA
        )
    })?;
    println!(
        "campaign at L/Dmin {r0}: {} states side by side on {} threads in {:.1} s wall, {:.1} s CPU; {} steps in all, the mean test {state_mix:.3}x the timed state's",
        mix.tests.len(),
        mix.threads,
        mix.wall_s,
        mix.cpu_s,
        mix.total_steps()
    );
    let projection = perf::project(&ucs, &tt, state_mix);
    let measured = match args.measured_true_triaxial {
        Some(res) => {
            eprintln!(
                "time to solution: two true-triaxial tests at L/Dmin {res} side by side, as `rockfit campaign` runs them (the projection's check) ..."
            );
            let m = perf::time_campaign_slice(
                &[tt_spec, perf::slice_state()],
                res,
                args.seed,
                &scratch,
            )?;
            for l in &m.tests {
                println!("{} (campaign slice)", l.text());
            }
            // The same sample (in memory: no second genesis), so the UCS line's genesis is 0.
            eprintln!("time to solution: UCS at L/Dmin {res} on the same sample ...");
            let u = perf::time_test(&TestSpec::Ucs, res, args.seed, &scratch)?;
            println!("{}", u.text());
            let p = perf::project_to(&ucs, &tt, res, state_mix);
            if let Some(p) = &p {
                if let Some(l) = m.tests.first() {
                    println!(
                        "projection check at L/Dmin {res}: {}",
                        perf::check_text(l, p)
                    );
                }
                println!(
                    "projection check at L/Dmin {res}: {}",
                    perf::ucs_check_text(&u, p)
                );
            }
            let e = perf::estimate_campaign(&m, &mix);
            if let Some(e) = &e {
                println!(
                    "campaign slice at L/Dmin {res}: {} tests side by side on {} threads in {:.0} s wall, {:.0} s CPU, {:.3}x their steps at L/Dmin {r0}; the campaign {:.1} h CPU, {:.1} h wall on {} cores of its own (goal <= 6 h; {:.1} h CPU as 29 copies of the timed state)",
                    m.tests.len(),
                    m.threads,
                    m.wall_s,
                    m.cpu_s,
                    e.step_scale,
                    e.cpu_s / 3600.0,
                    e.wall_s / 3600.0,
                    m.threads,
                    e.copies_cpu_s / 3600.0
                );
            }
            Some((m, u, p, e))
        }
        None => None,
    };
    if let Some(p) = &projection {
        println!(
            "projected at L/Dmin {:.1}: {:.0} balls, CPU time: genesis {:.0} s, UCS test {:.0} s, true-triaxial test {:.0} s, {}-state campaign {:.1} h CPU, at best {:.1} h on 2 cores (goal <= 6 h)",
            crate::virtual_lab::spec::PAPER_RESOLUTION,
            p.balls,
            p.genesis_cpu_s,
            p.ucs_test_cpu_s,
            p.tt_test_cpu_s,
            perf::CAMPAIGN_STATES,
            p.campaign_cpu_s / 3600.0,
            0.5 * p.campaign_cpu_s / 3600.0
        );
    }
    let checked = perf::RateSchedule::of(args.fast_elastic, args.mid_rate);
    let schedule = if args.fast_elastic > 1.0 {
        eprintln!(
            "time to solution: loading-rate schedule {} at L/Dmin {r0} ...",
            checked.label()
        );
        let mut checks = Vec::new();
        // Every compression test the schedule is the default of.
        let triaxial = TestSpec::triaxial_mpa(perf::TT_SIGMA3_MPA);
        for test in [&TestSpec::Ucs, &triaxial, &tt_spec] {
            let rows = perf::schedule_check(test, r0, checked, &perf::SCHEDULE_SEEDS, &scratch)?;
            for l in perf::schedule_lines(&rows, checked) {
                println!("{l}");
            }
            checks.push(rows);
        }
        Some(checks)
    } else {
        None
    };
    let yade = if args.yade_ucs {
        match bench::find_yade() {
            Some(exe) => {
                eprintln!("time to solution: YADE's bonded UCS test ...");
                // The report names the command; here it says where the figure comes from.
                let (y, _command) = perf::run_yade_ucs(&exe, &args.yade_ucs_script)?;
                Some((y, "measured in this run".to_string()))
            }
            None => {
                println!("yade not found on PATH: YADE's UCS test not measured");
                None
            }
        }
    } else {
        match &args.yade_ucs_log {
            Some(p) => {
                let text = std::fs::read_to_string(p)?;
                perf::parse_yade_ucs(&text).map(|y| (y, format!("its output in {}", p.display())))
            }
            // The figure of ../shared/peers/README.md, labelled as quoted.
            None => Some((
                perf::YADE_UCS_QUOTED,
                "quoted from ../shared/peers/README.md, not measured in this run".to_string(),
            )),
        }
    };
    // rockfit's UCS test on a sample of YADE's ball count (each its own packing).
    let same_size = match &yade {
        Some((y, _)) if args.report.is_some() || args.yade_ucs => {
            let ratio = crate::virtual_lab::spec::PAPER_RADIUS_RATIO;
            let res = (bench::resolution_for(y.bodies, 0.160, ratio) * 100.0).round() / 100.0;
            eprintln!("time to solution: UCS at L/Dmin {res} (YADE's ball count) ...");
            let l = perf::time_test(&TestSpec::Ucs, res, args.seed, &scratch)?;
            println!("{}", l.text());
            Some(l)
        }
        _ => None,
    };
    if let Some(dir) = &args.report {
        let text = perf::render(&perf::PerfReport {
            command: crate::io::regenerate_command(),
            wall_s: t_start.elapsed().as_secs_f64(),
            bench_lines: said,
            ucs: &ucs,
            tt: &tt,
            projection,
            yade,
            same_size: same_size.as_ref(),
            schedule: schedule.as_deref().map(|r| (r, checked)),
            bytes_per_ball: memory.map(|m| (m.state_bytes as f64 / m.balls as f64, m.balls)),
            measured: measured
                .as_ref()
                .map(|(m, _, p, e)| (m, p.clone(), e.clone())),
            measured_ucs: measured.as_ref().map(|(_, u, _, _)| u),
            mix: &mix,
            genesis,
        });
        perf::write(dir, &text)?;
        println!("wrote {}", dir.join("README.md").display());
    }
    Ok(())
}

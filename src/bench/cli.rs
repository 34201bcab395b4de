//! `rockfit bench`: command-line arguments and entry point. Builds or loads the
//! bench sample, times uniaxial loading on each thread count, compares with YADE,
//! and reports the memory of a 100,000-ball state; text lines or `--json`.

use std::path::PathBuf;

use anyhow::{bail, Result};

use crate::bench::{self as bench, BenchReport, BenchSpec};

/// Arguments of `rockfit bench`.
#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// About this many balls in the 160 mm bench cube (sets the resolution L/Dmin of
    /// virtual_lab's genesis; the packing decides the exact count).
    #[arg(long, default_value_t = 7000)]
    pub balls: usize,
    /// Timed loading steps per thread count.
    #[arg(long, default_value_t = 1000)]
    pub steps: u64,
    /// Untimed loading steps before the timed ones.
    #[arg(long, default_value_t = 50)]
    pub warmup: u64,
    /// Thread counts to time, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Seed of the sample (packing and bond strengths).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Bonding range: pairs with a gap below this × their mean radius are bonded.
    /// Default 0.4 = YADE's JCFpm sample (bonds within 1.2 × (R1 + R2)).
    #[arg(long, default_value_t = bench::YADE_BOND_GAP_RATIO)]
    pub bond_gap_ratio: f64,
    /// Bond installed at genesis: parallel, contact or flat-joint (flat_joint also works).
    #[arg(long, default_value = "parallel", value_parser = parse_bond_kind)]
    pub bond_kind: crate::params::BondKind,
    /// Fraction of genesis contacts made gapped contacts (0 = none).
    #[arg(long, default_value_t = 0.0)]
    pub gapped_contact_fraction: f64,
    /// Platen speed of the uniaxial loading, m/s (YADE's script moves its top layer at 0.05).
    #[arg(long, default_value_t = 0.05)]
    pub platen_speed: f64,
    /// Also run YADE's peer benchmark (`yade -n -x -jT SCRIPT 10000 STEPS`) on each thread
    /// count after the timings and take the ratios to those figures, measured in this run.
    /// Without YADE on PATH the bench says so and uses the quoted anchor.
    #[arg(long)]
    pub yade: bool,
    /// The YADE peer script.
    #[arg(long, default_value = "../shared/peers/yade_bonded_uniax.py")]
    pub yade_script: PathBuf,
    /// Target ball count passed to the YADE script (it packs about 7,000 for 10000).
    #[arg(long, default_value_t = 10_000)]
    pub yade_balls: usize,
    /// Loading steps of each YADE run.
    #[arg(long, default_value_t = 1000)]
    pub yade_steps: u64,
    /// YADE's one-thread particle-steps/s measured earlier, to take the ratios to (labelled
    /// "given"). Default without `--yade`: 1.25e6, quoted from the engine issue.
    #[arg(long)]
    pub yade_particle_steps_per_s: Option<f64>,
    /// Cache folder: packed geometry in DIR/samples (virtual_lab's), bonded bench samples as
    /// snapshots in DIR/bench, both keyed by the sample spec.
    #[arg(long, default_value = "cache")]
    pub cache: PathBuf,
    /// Build the sample afresh and do not cache it.
    #[arg(long)]
    pub no_cache: bool,
    /// Balls of the world whose memory is measured; 0 skips the measurement.
    #[arg(long, default_value_t = 100_000)]
    pub memory_balls: usize,
    /// Also write the loaded sample as VTK (ParaView) files into this folder.
    #[arg(long)]
    pub vtk: Option<PathBuf>,
    /// Print the report as JSON instead of text lines.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub genesis: crate::bench::genesis::GenesisArgs,
}

fn parse_bond_kind(s: &str) -> Result<crate::params::BondKind, String> {
    serde_json::from_value(serde_json::Value::String(s.replace('-', "_")))
        .map_err(|_| format!("unknown bond kind {s:?} (parallel, contact, flat-joint)"))
}

fn mb(bytes: usize) -> f64 {
    bytes as f64 / 1e6
}

/// Run `rockfit bench`.
pub fn run(args: Args) -> Result<()> {
    if args.threads.is_empty() {
        bail!("--threads needs at least one thread count");
    }
    if args.threads.contains(&0) {
        bail!("--threads: a thread count must be at least 1");
    }
    if args.genesis.genesis {
        return crate::bench::genesis::run(&args.genesis, &args.threads, args.seed);
    }
    crate::io::check_count("--steps", args.steps as usize)?;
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
    let (lines, identical) = bench::time_threads(
        &sample,
        &args.threads,
        args.warmup,
        args.steps,
        args.platen_speed,
    )?;
    // YADE after our timings, never beside them: the machine has few cores.
    let mut yade_runs = Vec::new();
    let mut yade_note = None;
    if args.yade {
        match bench::find_yade() {
            None => {
                yade_note = Some("yade not found on PATH: not measured".to_string());
            }
            Some(exe) => {
                for &t in &args.threads {
                    if !args.json {
                        eprintln!("running YADE on {t} thread(s) ...");
                    }
                    match bench::run_yade(
                        &exe,
                        &args.yade_script,
                        args.yade_balls,
                        args.yade_steps,
                        t,
                    ) {
                        Ok(r) => yade_runs.push(r),
                        Err(e) => {
                            yade_note = Some(format!("YADE run failed: {e:#}"));
                            break;
                        }
                    }
                }
            }
        }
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
            println!("{}", l.text());
        }
        for l in &lines {
            if let (Some(c), Some(r)) = (l.cpu_s, l.cpu_particle_steps_per_s) {
                println!(
                    "cpu-time: threads={} cpu_s={c:.3} wall_s={:.3} particle-steps per CPU-second={r:.2e} (wall time includes waiting for a core on a shared machine; CPU time does not)",
                    l.threads, l.wall_s
                );
            }
        }
        if let Some(n) = &yade_note {
            println!("{n}");
        }
        for r in &yade_runs {
            println!(
                "yade: threads={} bodies={} interactions={} particle-steps/s={:.2e} contact-steps/s={:.2e} ({})",
                r.threads, r.bodies, r.interactions, r.particle_steps_per_s, r.contact_steps_per_s, r.command
            );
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
            println!(
                "ratio to YADE: threads={} {r:.2}× YADE -j1 ({yade_ref:.3e} particle-steps/s, {yade_source}){same}",
                l.threads
            );
        }
        if let Some(s) = speedup {
            println!("speed-up on 2 threads: {s:.2}×");
        }
        println!(
            "bit-identical final state across thread counts: {}",
            if identical { "yes" } else { "NO" }
        );
    }
    let memory = if args.memory_balls > 0 {
        let m = bench::measure_memory(&sample, args.memory_balls)?;
        if !args.json {
            println!(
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
        }
        Some(m)
    } else {
        None
    };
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
            memory,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
    }
    Ok(())
}

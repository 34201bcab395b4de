//! `rockfit bench --genesis`: time virtual_lab's sample genesis (packing, floaters, bonding)
//! of the 160 mm cube at several ball counts and print balls, bonds, wall and CPU time,
//! steps, time per 1,000 balls, the fitted growth exponent, memory per ball and the phases.

use std::time::Instant;

use anyhow::{bail, Context, Result};

use crate::dem::{SimSettings, Vec3, World};
use crate::params::MicroParams;
use crate::virtual_lab::genesis::{pack_with, GenesisOptions, GenesisSchedule};
use crate::virtual_lab::SampleSpec;

/// Options of the genesis bench (part of `rockfit bench`'s).
#[derive(Debug, Clone, PartialEq)]
pub struct GenesisBenchOptions {
    /// Time the sample genesis instead of the loading steps: one genesis per ball count
    /// of `--genesis-balls`, on a pool of the largest `--threads`, never cached. With
    /// --time-to-solution: after the engine bench, and written into the --report.
    pub genesis: bool,
    /// About this many balls per genesis (the 160 mm cube's L/Dmin is chosen to give them).
    pub genesis_balls: Vec<usize>,
    /// Genesis schedule: fast (the default of every cached sample and report since genesis
    /// v5: Morton-ordered balls, the frictionless contacts' longer time step and a settled
    /// isotropic stress) or standard (v4's, the same procedure in simulated time).
    pub genesis_schedule: GenesisSchedule,
}

impl Default for GenesisBenchOptions {
    fn default() -> Self {
        GenesisBenchOptions {
            genesis: false,
            genesis_balls: vec![1000, 10000, 100000],
            genesis_schedule: GenesisSchedule::Fast,
        }
    }
}

impl GenesisBenchOptions {
    /// Refuse an empty or too small `--genesis-balls` (checked before any timing starts).
    pub fn validate(&self) -> Result<()> {
        if self.genesis_balls.is_empty() {
            bail!("--genesis-balls needs at least one ball count");
        }
        if let Some(&b) = self.genesis_balls.iter().find(|&&b| b < 100) {
            bail!("--genesis-balls: a ball count must be at least 100, got {b}");
        }
        Ok(())
    }
}

/// A `--genesis-schedule` name.
pub fn parse_schedule(s: &str) -> Result<GenesisSchedule, String> {
    match s {
        "standard" => Ok(GenesisSchedule::Standard),
        "fast" => Ok(GenesisSchedule::Fast),
        _ => Err(format!("unknown genesis schedule {s:?} (standard, fast)")),
    }
}

/// One timed genesis.
#[derive(Clone, Debug)]
pub struct GenesisRow {
    pub resolution: f64,
    pub balls: usize,
    pub bonds: usize,
    pub wall_s: f64,
    pub cpu_s: f64,
    pub steps: u64,
    /// World arrays (balls, pairs, bonds, outputs, adjacency) after bonding, bytes per ball.
    pub bytes_per_ball: f64,
    /// (phase, steps, wall s) of the packing.
    pub phases: Vec<(&'static str, u64, f64)>,
    /// Wall time of bonding (candidate search and bond records), s; included in `wall_s`.
    pub bond_s: f64,
    /// Core statistics of the packing, and floaters grown / removed (its fidelity).
    pub core: crate::virtual_lab::genesis::CoreStats,
    pub floaters_grown: usize,
    pub floaters_removed: usize,
    /// FNV-1a over the bits of every centre and radius: equal digests, the same packing bit
    /// for bit (across engine versions and thread counts).
    pub digest: u64,
}

/// FNV-1a (64-bit) over the bit patterns of the packing's centres and radii, in ball order.
pub fn packing_digest(pos: &[[f64; 3]], radius: &[f64]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in pos.iter().flatten().chain(radius) {
        for b in v.to_bits().to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// CPU time of the whole process (all threads), s: utime + stime of `/proc/self/stat`.
fn process_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Pack the cube for about `balls` balls and bond it with Table 4 (bonding gap included),
/// as `specimen::prepare` does before it relaxes.
pub fn time_genesis(balls: usize, seed: u64, opts: &GenesisOptions) -> Result<GenesisRow> {
    let ratio = crate::virtual_lab::spec::PAPER_RADIUS_RATIO;
    let resolution = super::resolution_for(balls, 0.16, ratio);
    let spec = SampleSpec::cube(0.16, resolution, seed);
    let (t0, c0) = (Instant::now(), process_cpu_s());
    let (packed, prof) = pack_with(&spec, opts)
        .with_context(|| format!("genesis of {balls} balls (L/Dmin {resolution})"))?;
    let tb = Instant::now();
    let mut world = World::new(MicroParams::paper_table4(), SimSettings::default());
    for (p, &r) in packed.pos.iter().zip(&packed.radius) {
        world.add_ball(Vec3::new(p[0], p[1], p[2]), r);
    }
    let bonds = world.install_records(seed);
    let bond_s = tb.elapsed().as_secs_f64();
    let wall_s = t0.elapsed().as_secs_f64();
    let cpu_s = match (c0, process_cpu_s()) {
        (Some(a), Some(b)) => b - a,
        _ => f64::NAN,
    };
    let n = packed.pos.len();
    Ok(GenesisRow {
        resolution,
        balls: n,
        bonds,
        wall_s,
        cpu_s,
        steps: packed.genesis_steps,
        bytes_per_ball: world.memory_bytes() as f64 / n.max(1) as f64,
        phases: prof.phases,
        bond_s,
        core: packed.core,
        floaters_grown: packed.floaters_grown,
        floaters_removed: packed.floaters_removed,
        digest: packing_digest(&packed.pos, &packed.radius),
    })
}

/// Least-squares slope of ln(wall s) on ln(balls).
pub fn fitted_exponent(rows: &[GenesisRow]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.balls > 0 && r.wall_s > 0.0)
        .map(|r| ((r.balls as f64).ln(), r.wall_s.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let m = pts.len() as f64;
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / m, b + y / m));
    let sxx: f64 = pts.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    let sxy: f64 = pts.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The table: one line per genesis, the exponent to the previous line, the fitted one.
pub fn table(rows: &[GenesisRow], schedule: GenesisSchedule, threads: usize) -> String {
    let mut s = format!(
        "genesis ({schedule:?} schedule, {threads} thread(s), 160 mm cube, Rmax/Rmin 1.66, \
         bonds of Table 4):\n"
    );
    s += &format!(
        "{:>8} {:>8} {:>9} {:>9} {:>9} {:>8} {:>10} {:>6} {:>9}\n",
        "L/Dmin", "balls", "bonds", "wall s", "CPU s", "steps", "s/1e3 ball", "exp", "B/ball"
    );
    for (k, r) in rows.iter().enumerate() {
        let exp = (k > 0)
            .then(|| {
                let p = &rows[k - 1];
                (r.wall_s / p.wall_s).ln() / (r.balls as f64 / p.balls as f64).ln()
            })
            .filter(|e| e.is_finite())
            .map_or("-".to_string(), |e| format!("{e:.2}"));
        s += &format!(
            "{:>8.2} {:>8} {:>9} {:>9.2} {:>9.2} {:>8} {:>10.3} {:>6} {:>9.0}\n",
            r.resolution,
            r.balls,
            r.bonds,
            r.wall_s,
            r.cpu_s,
            r.steps,
            r.wall_s / (r.balls as f64 / 1e3),
            exp,
            r.bytes_per_ball
        );
    }
    if let Some(e) = fitted_exponent(rows) {
        s += &format!("fitted exponent (wall s ∝ balls^e): e = {e:.2}\n");
    }
    s += "packing (core: centres more than 2 Dmin inside every face):\n";
    s += &format!(
        "{:>8} {:>10} {:>14} {:>13} {:>14} {:>16} {:>18}\n",
        "balls",
        "core balls",
        "core porosity",
        "contacts/ball",
        "floaters grown",
        "floaters removed",
        "packing digest"
    );
    for r in rows {
        s += &format!(
            "{:>8} {:>10} {:>14.4} {:>13.3} {:>14} {:>16} {:>18}\n",
            r.balls,
            r.core.balls,
            r.core.porosity,
            r.core.coordination,
            r.floaters_grown,
            r.floaters_removed,
            format!("{:016x}", r.digest)
        );
    }
    s += "phases (steps, wall s):\n";
    for r in rows {
        let ph: Vec<String> = r
            .phases
            .iter()
            .map(|(n, st, w)| format!("{n} {st} {w:.2}"))
            .chain(std::iter::once(format!("bonding {:.2}", r.bond_s)))
            .collect();
        s += &format!("{:>8} balls: {}\n", r.balls, ph.join(" | "));
    }
    s
}

/// The genesis goals of the speed issue: (balls, wall s at most).
pub const GOALS: [(usize, f64); 2] = [(12_100, 15.0), (95_000, 180.0)];

/// The genesis goals, computed from the table's rows: the row nearest each goal's ball
/// count (within 10 %) against its wall time, and the fitted exponent against n log n's
/// over the same span.
pub fn goal_lines(rows: &[GenesisRow]) -> Vec<String> {
    let mut out = Vec::new();
    for (goal_balls, goal_s) in GOALS {
        let near = rows
            .iter()
            .filter(|r| (r.balls as f64 / goal_balls as f64 - 1.0).abs() <= 0.1)
            .min_by_key(|r| r.balls.abs_diff(goal_balls));
        if let Some(r) = near {
            out.push(format!(
                "goal: {goal_balls} balls in <= {}: {} balls in {} wall ({} CPU), {}",
                crate::io::duration_text(goal_s),
                r.balls,
                crate::io::duration_text(r.wall_s),
                crate::io::duration_text(r.cpu_s),
                if r.wall_s <= goal_s { "met" } else { "NOT met" }
            ));
        }
    }
    let (lo, hi) = match (
        rows.iter().map(|r| r.balls).min(),
        rows.iter().map(|r| r.balls).max(),
    ) {
        (Some(a), Some(b)) if a > 1 && b > a => (a as f64, b as f64),
        _ => return out,
    };
    if let Some(e) = fitted_exponent(rows) {
        // n log n, as a power law over the table's span.
        let nlogn = ((hi * hi.ln()) / (lo * lo.ln())).ln() / (hi / lo).ln();
        out.push(format!(
            "goal: cost no faster than n log n: wall s ∝ balls^{e:.2} over {lo:.0}-{hi:.0} balls, n log n's exponent over that span {nlogn:.2}: {}",
            if e <= nlogn { "met" } else { "NOT met" }
        ));
    }
    out
}

/// Time one genesis per ball count of `args` on a pool of the largest of `threads`; the
/// rows and the pool's thread count.
pub fn measure(
    args: &GenesisBenchOptions,
    threads: &[usize],
    seed: u64,
) -> Result<(Vec<GenesisRow>, usize)> {
    args.validate()?;
    let threads = threads.iter().copied().max().unwrap_or(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("building the thread pool")?;
    let opts = GenesisOptions {
        schedule: args.genesis_schedule,
    };
    let mut rows = Vec::new();
    for &b in &args.genesis_balls {
        let row = pool.install(|| time_genesis(b, seed, &opts))?;
        eprintln!(
            "genesis {} balls: {:.1} s wall, {} steps",
            row.balls, row.wall_s, row.steps
        );
        rows.push(row);
    }
    Ok((rows, threads))
}

/// The table and the goal lines, as `rockfit bench --genesis` prints them.
pub fn text(rows: &[GenesisRow], schedule: GenesisSchedule, threads: usize) -> String {
    let mut s = table(rows, schedule, threads);
    for l in goal_lines(rows) {
        s += &l;
        s += "\n";
    }
    s
}

/// Run the genesis bench and print its table.
pub fn run(args: &GenesisBenchOptions, threads: &[usize], seed: u64) -> Result<()> {
    let (rows, threads) = measure(args, threads, seed)?;
    print!("{}", text(&rows, args.genesis_schedule, threads));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(balls: usize, wall_s: f64) -> GenesisRow {
        GenesisRow {
            resolution: 10.0,
            balls,
            bonds: 0,
            wall_s,
            cpu_s: wall_s,
            steps: 1,
            bytes_per_ball: 1.0,
            phases: vec![],
            bond_s: 0.0,
            core: Default::default(),
            floaters_grown: 0,
            floaters_removed: 0,
            digest: 0,
        }
    }

    #[test]
    fn fitted_exponent_recovers_a_power_law() {
        let rows: Vec<GenesisRow> = [1e3f64, 1e4, 1e5]
            .iter()
            .map(|&n| row(n as usize, 2e-3 * n.powf(1.3)))
            .collect();
        let e = fitted_exponent(&rows).unwrap();
        assert!((e - 1.3).abs() < 1e-9, "{e}");
        assert!(table(&rows, GenesisSchedule::Standard, 1).contains("e = 1.30"));
        assert!(fitted_exponent(&rows[..1]).is_none());
        // 1e5 balls stand for the 95,000 goal (within 10 %), 1e4 for none; 1.3 grows faster
        // than n log n (1.11 over 1e3-1e5).
        let goals = goal_lines(&rows);
        assert_eq!(goals.len(), 2, "{goals:?}");
        assert!(goals[0].contains(": 100000 balls in"), "{goals:?}");
        assert!(goals[1].contains("balls^1.30 over 1000-100000 balls, n log n's exponent over that span 1.11: NOT met"), "{goals:?}");
    }

    #[test]
    fn goal_lines_judge_the_rows_nearest_the_goals() {
        // Linear cost, 1.1 s per 1,000 balls: 12,017 balls in 13.2 s, 94,000 in 103 s.
        let rows: Vec<GenesisRow> = [998, 12_017, 94_000]
            .iter()
            .map(|&n| row(n, 1.1e-3 * n as f64))
            .collect();
        let goals = goal_lines(&rows);
        assert_eq!(goals.len(), 3, "{goals:?}");
        assert!(goals[0].starts_with("goal: 12100 balls in <= 15 s: 12017 balls in 13 s wall"));
        assert!(goals[0].ends_with(", met"), "{goals:?}");
        assert!(
            goals[1].starts_with("goal: 95000 balls in <= 3 min 0 s: 94000 balls in 1 min 43 s")
        );
        assert!(
            goals[2].contains("balls^1.00") && goals[2].ends_with(": met"),
            "{goals:?}"
        );
        // Slower than the goal: not met; no row within 10 % of a goal: no line for it.
        let slow = [row(12_500, 16.0), row(50_000, 70.0)];
        let goals = goal_lines(&slow);
        assert!(goals[0].ends_with("NOT met"), "{goals:?}");
        assert!(!goals.iter().any(|l| l.contains("95000")), "{goals:?}");
    }

    #[test]
    fn small_genesis_is_timed_and_bonded() {
        let r = time_genesis(300, 1, &GenesisOptions::default()).unwrap();
        assert!(r.balls > 150 && r.bonds > r.balls, "{r:?}");
        assert!(r.steps > 0 && r.wall_s > 0.0);
        assert!(
            r.bytes_per_ball > 100.0 && r.bytes_per_ball < 2000.0,
            "{r:?}"
        );
        assert_eq!(r.phases.first().map(|p| p.0), Some("placement"));
    }
}

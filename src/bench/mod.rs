//! The engine benchmark behind `rockfit bench`: a bonded cube like YADE's peer
//! sample (built once, then loaded from a snapshot cache), timed under uniaxial
//! loading on 1..n rayon threads, plus the memory a 100,000-ball state takes.

pub mod calibration_projection;
pub mod command;
pub mod genesis;
pub mod performance;
pub mod time_to_solution;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

use crate::dem::{snapshot, SimSettings, Vec3, WallControl, World};
use crate::params::{LawKind, MicroParams};
use crate::virtual_lab::SampleSpec;

/// YADE 2023.02a's figure quoted in the engine issue (7,127 balls, 26,955 interactions, one
/// core, `yade -n -x -j1 ../shared/peers/yade_bonded_uniax.py 10000 1000`). Used, labelled
/// "quoted", when YADE is not measured in the same run (`rockfit bench --yade`).
pub const YADE_QUOTED_PARTICLE_STEPS_PER_S: f64 = 1.25e6;
/// The same anchor on two threads (`-j2`), as quoted.
pub const YADE_QUOTED_2T_PARTICLE_STEPS_PER_S: f64 = 1.5e6;

/// YADE's JCFpm sample bonds every pair closer than 1.2 × (R1 + R2), i.e. a gap below
/// 0.2 · (R1 + R2) = 0.4 × the pair's mean radius, which is what `bond_gap_ratio` measures.
pub const YADE_BOND_GAP_RATIO: f64 = 0.4;

/// How the bench sample is made; part of the cache key.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchSpec {
    /// Packed geometry (virtual_lab genesis): cube side, L/Dmin, Rmax/Rmin, seed.
    pub sample: SampleSpec,
    /// Pairs bonded at genesis: in contact or with gap below this × the pair's mean radius.
    pub bond_gap_ratio: f64,
    /// Bond installed at genesis (the laws' relative speed: `rockfit bench --bond-kind`).
    #[serde(default)]
    pub bond_kind: LawKind,
    /// Fraction of genesis contacts made gapped contacts (gaps uniform in [0, 0.05·R̃]).
    #[serde(default)]
    pub gapped_contact_fraction: f64,
    /// Fraction of flat-joint elements installed slit (unbonded, closed), as
    /// `calibrate --model slit_flat_joint` does; flat joints only.
    #[serde(default)]
    pub fj_slit_fraction: f64,
}

/// Largest gap of the bench's gapped contacts over R̃.
pub const BENCH_GAP_MAX_RATIO: f64 = 0.05;

/// Porosity virtual_lab's genesis grows the balls to; used to pick the resolution for a ball count.
const GENESIS_POROSITY: f64 = crate::virtual_lab::genesis::GROWTH_POROSITY;

impl BenchSpec {
    /// A 160 mm cube (YADE's and the paper's) with about `balls` balls, radii uniform in
    /// [Rmin, 1.66·Rmin], bonded like YADE's JCFpm sample.
    pub fn yade_like(balls: usize, seed: u64) -> BenchSpec {
        BenchSpec {
            sample: SampleSpec::cube(0.160, resolution_for(balls, 0.160, 1.66), seed),
            bond_gap_ratio: YADE_BOND_GAP_RATIO,
            bond_kind: LawKind::Parallel,
            gapped_contact_fraction: 0.0,
            fj_slit_fraction: 0.0,
        }
    }

    /// File name of the cached bonded sample: every field is in it, so a changed spec rebuilds.
    pub fn cache_name(&self) -> String {
        let mut law = String::new();
        if self.bond_kind != LawKind::Parallel {
            law += &format!("_{:?}", self.bond_kind).to_lowercase();
        }
        if self.gapped_contact_fraction > 0.0 {
            law += &format!("_gc{}", (self.gapped_contact_fraction * 1e4).round() as i64);
        }
        if self.fj_slit_fraction > 0.0 {
            law += &format!("_slit{}", (self.fj_slit_fraction * 1e4).round() as i64);
        }
        format!(
            "bench_{}_gap{}{law}_v{}.snap",
            crate::virtual_lab::cache::cache_key(&self.sample),
            (self.bond_gap_ratio * 1e4).round() as i64,
            snapshot::FORMAT_VERSION
        )
    }

    pub fn validate(&self) -> Result<()> {
        self.sample.validate().map_err(anyhow::Error::msg)?;
        if !(self.bond_gap_ratio.is_finite() && self.bond_gap_ratio >= 0.0) {
            bail!(
                "bench: bond_gap_ratio must be >= 0, got {}",
                self.bond_gap_ratio
            );
        }
        if !(0.0..=1.0).contains(&self.gapped_contact_fraction) {
            bail!(
                "bench: gapped_contact_fraction must be in [0, 1], got {}",
                self.gapped_contact_fraction
            );
        }
        if !(0.0..=1.0).contains(&self.fj_slit_fraction) {
            bail!(
                "bench: --fj-slit-fraction must be in [0, 1], got {}",
                self.fj_slit_fraction
            );
        }
        if self.fj_slit_fraction > 0.0 && self.bond_kind != LawKind::FlatJoint {
            bail!("bench: --fj-slit-fraction slits flat-joint elements: give --bond-kind flat_joint too");
        }
        Ok(())
    }
}

/// L/Dmin that gives about `balls` balls of radius ratio `ratio` in a cube of side `side_m`
/// at the genesis porosity.
pub fn resolution_for(balls: usize, side_m: f64, ratio: f64) -> f64 {
    let unit = crate::virtual_lab::genesis::mean_ball_volume(1.0, ratio);
    let rmin = ((1.0 - GENESIS_POROSITY) * side_m.powi(3) / (balls.max(1) as f64 * unit)).cbrt();
    // Rounded so the virtual_lab cache key (resolution to 1e-4) is stable.
    (side_m / (2.0 * rmin) * 1e4).round() / 1e4
}

/// Micro-parameters of the bench: the paper's Table 4 with the sample's bonding range.
pub fn bench_params(spec: &BenchSpec) -> MicroParams {
    MicroParams {
        bond_gap_ratio: spec.bond_gap_ratio,
        bond_kind: spec.bond_kind,
        gapped_contact_fraction: spec.gapped_contact_fraction,
        gapped_contact_max_ratio: BENCH_GAP_MAX_RATIO,
        fj_slit_fraction: spec.fj_slit_fraction,
        ..MicroParams::paper_table4()
    }
}

/// Build the bench sample with virtual_lab's genesis (packed geometry cached under
/// `samples_dir`): bond every pair within the bonding range, release the walls, relax.
pub fn build_sample(spec: &BenchSpec, samples_dir: Option<&Path>) -> Result<World> {
    spec.validate()?;
    let (packed, _) = crate::virtual_lab::cache::packed_sample(&spec.sample, samples_dir)?;
    let opts = crate::virtual_lab::RunOptions {
        cache_dir: samples_dir.map(Path::to_path_buf),
        ..Default::default()
    };
    // The specimen comes Morton-ordered (specimen::prepare), as every virtual test's does.
    let specimen = crate::virtual_lab::specimen::prepare(&bench_params(spec), &packed, &opts)
        .context("bonding and relaxing the bench sample")?;
    Ok(specimen.world)
}

/// The bench sample for `spec`: from `cache_root/bench` when it holds one, else built
/// (packed geometry under `cache_root/samples`) and cached. Returns the world and where
/// it came from.
pub fn cached_sample(spec: &BenchSpec, cache_root: Option<&Path>) -> Result<(World, String)> {
    let Some(root) = cache_root else {
        return Ok((build_sample(spec, None)?, "built (no cache)".into()));
    };
    let path: PathBuf = root.join("bench").join(spec.cache_name());
    if path.exists() {
        match snapshot::load(&path) {
            Ok(w) => return Ok((w, format!("loaded from {}", path.display()))),
            Err(e) => eprintln!("warning: rebuilding the bench sample: {e:#}"),
        }
    }
    let w = build_sample(spec, Some(&root.join("samples")))?;
    snapshot::save(&path, &w)?;
    Ok((w, format!("built and cached in {}", path.display())))
}

/// Turn a box sample into a uniaxial test: lateral walls off, z platens moving in.
pub fn set_uniaxial_loading(world: &mut World, platen_speed_m_s: f64) -> Result<()> {
    let Some(walls) = world.box_walls() else {
        bail!("the bench sample has no box walls");
    };
    for &w in &walls[..4] {
        world.disable_wall(w);
    }
    for &w in &walls[4..] {
        world.walls_mut()[w].control = WallControl::Velocity {
            speed_m_s: platen_speed_m_s,
        };
    }
    Ok(())
}

/// One timed run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BenchLine {
    pub threads: usize,
    pub balls: usize,
    pub bonds: usize,
    /// Ball–ball pairs touching or bonded at the start of the timed steps.
    pub contacts: usize,
    pub steps: u64,
    pub wall_s: f64,
    pub particle_steps_per_s: f64,
    pub contact_steps_per_s: f64,
    /// CPU time the pool's threads spent in the timed steps, s (Linux schedstat; None
    /// elsewhere). On a shared machine wall time includes waiting for a core; this does not.
    pub cpu_s: Option<f64>,
    /// balls · steps / cpu_s: particle-steps per CPU-second. On one thread, the rate the
    /// bench would show with a core to itself; on more, equal to it when the parallel work
    /// costs nothing extra (it cannot show the wall-time speed-up on a shared machine).
    pub cpu_particle_steps_per_s: Option<f64>,
}

impl BenchLine {
    /// The line `rockfit bench` prints.
    pub fn text(&self) -> String {
        format!(
            "threads={} balls={} bonds={} particle-steps/s={:.2e} contact-steps/s={:.2e}",
            self.threads,
            self.balls,
            self.bonds,
            self.particle_steps_per_s,
            self.contact_steps_per_s
        )
    }
}

/// CPU time of the calling thread, ns (`/proc/thread-self/schedstat`, Linux).
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// CPU time summed over every thread of `pool`, ns.
fn pool_cpu_ns(pool: &rayon::ThreadPool) -> Option<u64> {
    pool.broadcast(|_| thread_cpu_ns())
        .into_iter()
        .sum::<Option<u64>>()
}

/// Run `warmup + steps` loading steps of `start` on a pool of each thread count, timing the
/// last `steps`. Every run starts from the same bytes, so final states are comparable;
/// returns the lines and whether every thread count ended in bit-identical states.
pub fn time_threads(
    start: &World,
    threads: &[usize],
    warmup: u64,
    steps: u64,
    platen_speed_m_s: f64,
) -> Result<(Vec<BenchLine>, bool)> {
    let bytes = snapshot::to_bytes(snapshot::KIND_WORLD, start)?;
    let mut lines = Vec::new();
    let mut finals: Vec<Vec<u8>> = Vec::new();
    for &t in threads {
        if t == 0 {
            bail!("thread count must be at least 1");
        }
        let mut w: World = snapshot::from_bytes(snapshot::KIND_WORLD, &bytes)?;
        set_uniaxial_loading(&mut w, platen_speed_m_s)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .context("building the rayon pool")?;
        pool.install(|| w.cycle(warmup))
            .context("bench warm-up steps")?;
        let contacts = w.num_contacts();
        let cpu0 = pool_cpu_ns(&pool);
        let t0 = Instant::now();
        pool.install(|| w.cycle(steps))
            .context("bench timed steps")?;
        let wall_s = t0.elapsed().as_secs_f64().max(1e-9);
        let cpu_s = match (cpu0, pool_cpu_ns(&pool)) {
            (Some(a), Some(b)) if b > a => Some((b - a) as f64 * 1e-9),
            _ => None,
        };
        let balls = w.balls().len();
        lines.push(BenchLine {
            threads: t,
            balls,
            bonds: w.num_bonds(),
            contacts,
            steps,
            wall_s,
            particle_steps_per_s: (balls as f64 * steps as f64) / wall_s,
            contact_steps_per_s: (contacts as f64 * steps as f64) / wall_s,
            cpu_s,
            cpu_particle_steps_per_s: cpu_s.map(|c| balls as f64 * steps as f64 / c),
        });
        finals.push(snapshot::to_bytes(snapshot::KIND_WORLD, &w)?);
    }
    // Engine work checks that a change keeps the results bit for bit: compare the files
    // two builds write here.
    if let (Some(dir), Some(last)) = (std::env::var_os("ROCKFIT_BENCH_STATE_DIR"), finals.last()) {
        let path = Path::new(&dir).join("bench_final_state.bin");
        crate::io::write_atomic(&path, last)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let identical = finals.windows(2).all(|p| p[0] == p[1]);
    Ok((lines, identical))
}

/// Memory of a world's state, measured on a world of `balls` balls.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MemoryFigure {
    pub balls: usize,
    pub bonds: usize,
    pub contacts: usize,
    /// `World::memory_bytes()`: capacity × element size of every array the world holds
    /// (balls, candidate pairs, bonds, per-interaction outputs, adjacency, wall lists, cracks).
    pub state_bytes: usize,
    /// Bytes of the bincode snapshot: every stored number once, no capacity slack.
    pub snapshot_bytes: usize,
    /// Growth of the process's resident set while building and stepping that world,
    /// bytes (includes allocator slack and temporaries; None off Linux).
    pub rss_growth_bytes: Option<usize>,
    /// How the world was made.
    pub method: String,
}

/// Resident set size of this process, bytes (Linux `/proc/self/statm`).
fn rss_bytes() -> Option<usize> {
    let s = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: usize = s.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

/// Build a world of exactly `target` balls by tiling copies of `sample`'s balls (bonded
/// anew with the sample's bonding range, so the coordination matches the sample's
/// interior), step it twice so every per-step array is allocated, and measure it.
pub fn measure_memory(sample: &World, target: usize) -> Result<MemoryFigure> {
    let rss0 = rss_bytes();
    let b = sample.balls();
    if b.is_empty() {
        bail!("memory measurement needs a non-empty sample");
    }
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for (p, r) in b.pos.iter().zip(&b.radius) {
        lo = lo.inf(&p.add_scalar(-r));
        hi = hi.sup(&p.add_scalar(*r));
    }
    let size = hi - lo;
    let copies = target.div_ceil(b.len());
    let k = (copies as f64).cbrt().ceil() as usize;
    let mut world = World::new(sample.params().clone(), SimSettings::default());
    let mut placed = 0;
    'tiles: for iz in 0..k {
        for iy in 0..k {
            for ix in 0..k {
                let off = Vec3::new(ix as f64 * size.x, iy as f64 * size.y, iz as f64 * size.z);
                for i in 0..b.len() {
                    if placed == target {
                        break 'tiles;
                    }
                    world.add_ball(b.pos[i] + off, b.radius[i]);
                    placed += 1;
                }
            }
        }
    }
    let span = Vec3::new(size.x * k as f64, size.y * k as f64, size.z * k as f64);
    world.add_box_walls(lo, lo + span);
    world.bond_contacts(1);
    world
        .cycle(2)
        .context("stepping the memory-measurement world")?;
    let rss1 = rss_bytes();
    let snapshot_bytes = snapshot::to_bytes(snapshot::KIND_WORLD, &world)?.len();
    Ok(MemoryFigure {
        balls: world.balls().len(),
        bonds: world.num_bonds(),
        contacts: world.num_contacts(),
        state_bytes: world.memory_bytes(),
        snapshot_bytes,
        rss_growth_bytes: match (rss0, rss1) {
            (Some(a), Some(b)) => Some(b.saturating_sub(a)),
            _ => None,
        },
        method: format!(
            "measured on a built world: {copies} tiled copies of the bench sample's balls, bonded anew, stepped twice"
        ),
    })
}

/// Everything `rockfit bench` reports.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BenchReport {
    pub spec: BenchSpec,
    pub sample_source: String,
    pub balls: usize,
    pub contacts: usize,
    pub bonds: usize,
    pub dt_s: f64,
    pub warmup_steps: u64,
    pub platen_speed_m_s: f64,
    pub lines: Vec<BenchLine>,
    pub identical_across_threads: bool,
    /// YADE's particle-steps/s on one thread, the anchor of `ratio_to_yade`.
    pub yade_particle_steps_per_s: f64,
    /// Where the anchor comes from: "measured in this run", "given on the command line" or
    /// "quoted from the issue (not measured here)".
    pub yade_source: String,
    /// YADE runs made by this bench (`--yade`), one per thread count.
    pub yade_runs: Vec<YadeRun>,
    /// particle-steps/s of each line divided by YADE's one-thread figure, in line order.
    pub ratio_to_yade: Vec<f64>,
    /// Each line over YADE measured on the same thread count (only with `--yade`).
    pub ratio_to_yade_same_threads: Vec<Option<f64>>,
    /// particle-steps/s at 2 threads over 1 thread, when both were run.
    pub speedup_2_threads: Option<f64>,
    /// Every round of `--rounds` (the lines above are the last one's).
    pub rounds: Vec<BenchRound>,
    pub memory: Option<MemoryFigure>,
}

/// One round of an alternated bench: rockfit on every thread count, then YADE.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BenchRound {
    pub lines: Vec<BenchLine>,
    pub identical: bool,
    pub yade_runs: Vec<YadeRun>,
    pub yade_note: Option<String>,
}

impl BenchRound {
    fn rate(&self, threads: usize) -> Option<f64> {
        self.lines
            .iter()
            .find(|l| l.threads == threads)
            .map(|l| l.particle_steps_per_s)
    }
    fn yade_rate(&self, threads: usize) -> Option<f64> {
        self.yade_runs
            .iter()
            .find(|r| r.threads == threads)
            .map(|r| r.particle_steps_per_s)
    }
}

/// The summary lines of alternated rounds: median and spread (min–max) of rockfit's
/// one-thread rate, YADE's, their ratio within each round and the 2-thread speed-up.
pub fn round_summary(rounds: &[BenchRound]) -> Vec<String> {
    let n = rounds.len();
    let of = |f: &dyn Fn(&BenchRound) -> Option<f64>| -> Option<(f64, f64, f64)> {
        let v: Vec<f64> = rounds.iter().filter_map(f).collect();
        (v.len() == n)
            .then(|| crate::stats::median_range(&v))
            .flatten()
    };
    let mut out = Vec::new();
    if let Some((m, lo, hi)) = of(&|r| r.rate(1)) {
        out.push(format!(
            "over {n} alternated rounds: rockfit 1 thread median {m:.2e} particle-steps/s (spread {lo:.2e}–{hi:.2e})"
        ));
    }
    if let Some((m, lo, hi)) = of(&|r| r.yade_rate(1)) {
        out.push(format!(
            "over {n} alternated rounds: YADE -j1 median {m:.2e} particle-steps/s (spread {lo:.2e}–{hi:.2e})"
        ));
    }
    for t in [1, 2] {
        if let Some((m, lo, hi)) = of(&|r| Some(r.rate(t)? / r.yade_rate(1)?)) {
            out.push(format!(
                "over {n} alternated rounds: ratio to YADE -j1 (same round), rockfit {t} thread(s): median {m:.2}× (spread {lo:.2}–{hi:.2}×)"
            ));
        }
    }
    if let Some((m, lo, hi)) = of(&|r| Some(r.rate(2)? / r.rate(1)?)) {
        out.push(format!(
            "over {n} alternated rounds: speed-up on 2 threads median {m:.2}× (spread {lo:.2}–{hi:.2}×)"
        ));
    }
    out
}

/// One run of YADE's peer benchmark (`../shared/peers/yade_bonded_uniax.py`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct YadeRun {
    pub threads: usize,
    pub bodies: usize,
    pub interactions: usize,
    pub steps: u64,
    pub wall_s: f64,
    pub particle_steps_per_s: f64,
    pub contact_steps_per_s: f64,
    /// The command that was run.
    pub command: String,
}

impl YadeRun {
    /// The line `rockfit bench --yade` prints.
    pub fn text(&self) -> String {
        format!(
            "yade: threads={} bodies={} interactions={} particle-steps/s={:.2e} contact-steps/s={:.2e} ({})",
            self.threads,
            self.bodies,
            self.interactions,
            self.particle_steps_per_s,
            self.contact_steps_per_s,
            self.command
        )
    }
}

/// Run YADE with `args` (`command` names it in errors) and return its standard output; an
/// error with its exit status and the tail of its standard error when no line of the output
/// starts with `marker`.
pub fn run_yade_script(
    yade: &Path,
    args: &[String],
    command: &str,
    marker: &str,
) -> Result<String> {
    let out = std::process::Command::new(yade)
        .args(args)
        .output()
        .with_context(|| format!("running {command}"))?;
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    if !text.lines().any(|l| l.starts_with(marker)) {
        bail!(
            "{command} printed no {marker} line (exit {}); stderr tail: {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .rev()
                .take(5)
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
    Ok(text)
}

/// The YADE executable on PATH, if any.
pub fn find_yade() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("yade"))
        .find(|p| p.is_file())
}

/// Parse the `YADE_RESULT` line the peer script prints.
pub fn parse_yade_result(text: &str) -> Option<(usize, usize, u64, f64)> {
    let line = text.lines().find(|l| l.starts_with("YADE_RESULT"))?;
    let field = |k: &str| -> Option<&str> {
        line.split_whitespace()
            .find_map(|t| t.strip_prefix(k).and_then(|r| r.strip_prefix('=')))
    };
    let bodies = field("bodies")?.parse().ok()?;
    // "interactions=26246->26240": the count at the start of the timed steps.
    let interactions = field("interactions")?.split("->").next()?.parse().ok()?;
    let steps = field("steps")?.parse().ok()?;
    let wall_s = field("wall_s")?.parse().ok()?;
    Some((bodies, interactions, steps, wall_s))
}

/// Run YADE's peer benchmark on `threads` threads: `yade -n -x -jT script target steps`.
pub fn run_yade(
    yade: &Path,
    script: &Path,
    target_balls: usize,
    steps: u64,
    threads: usize,
) -> Result<YadeRun> {
    if !script.is_file() {
        bail!("YADE peer script {} not found", script.display());
    }
    let args = [
        "-n".to_string(),
        "-x".to_string(),
        format!("-j{threads}"),
        script.display().to_string(),
        target_balls.to_string(),
        steps.to_string(),
    ];
    let command = format!("{} {}", yade.display(), args.join(" "));
    let text = run_yade_script(yade, &args, &command, "YADE_RESULT")?;
    let Some((bodies, interactions, steps, wall_s)) = parse_yade_result(&text) else {
        bail!("{command}: its YADE_RESULT line lacks bodies, interactions, steps or wall_s");
    };
    let wall_s = wall_s.max(1e-9);
    Ok(YadeRun {
        threads,
        bodies,
        interactions,
        steps,
        wall_s,
        particle_steps_per_s: bodies as f64 * steps as f64 / wall_s,
        contact_steps_per_s: interactions as f64 * steps as f64 / wall_s,
        command,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round(r1: f64, r2: f64, yade1: f64) -> BenchRound {
        let line = |threads, rate| BenchLine {
            threads,
            balls: 100,
            bonds: 0,
            contacts: 0,
            steps: 10,
            wall_s: 1.0,
            particle_steps_per_s: rate,
            contact_steps_per_s: rate,
            cpu_s: None,
            cpu_particle_steps_per_s: None,
        };
        BenchRound {
            lines: vec![line(1, r1), line(2, r2)],
            identical: true,
            yade_runs: vec![YadeRun {
                threads: 1,
                bodies: 100,
                interactions: 0,
                steps: 10,
                wall_s: 1.0,
                particle_steps_per_s: yade1,
                contact_steps_per_s: 0.0,
                command: "yade".into(),
            }],
            yade_note: None,
        }
    }

    #[test]
    fn a_yade_run_without_its_marker_line_is_an_error_with_its_stderr() {
        let sh = Path::new("/bin/sh");
        if !sh.exists() {
            eprintln!("skipped: no /bin/sh");
            return;
        }
        let args = |script: &str| vec!["-c".to_string(), script.to_string()];
        let ok = run_yade_script(
            sh,
            &args("echo x; echo 'YADE_UCS bodies=1'"),
            "sh",
            "YADE_UCS",
        );
        assert!(ok.unwrap().contains("YADE_UCS bodies=1"));
        let err = run_yade_script(sh, &args("echo x; echo oops >&2; exit 3"), "sh", "YADE_UCS")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("printed no YADE_UCS line") && err.contains("oops"),
            "{err}"
        );
    }

    #[test]
    fn round_summary_takes_ratios_within_each_round() {
        // Round ratios 4, 5 and 8 to YADE (median 5), whatever the medians of the rates.
        let rounds = [
            round(4.0, 6.0, 1.0),
            round(10.0, 19.0, 2.0),
            round(8.0, 12.0, 1.0),
        ];
        let lines = round_summary(&rounds);
        let find = |k: &str| lines.iter().find(|l| l.contains(k)).cloned().unwrap();
        assert!(find("rockfit 1 thread(s)").contains("median 5.00× (spread 4.00–8.00×)"));
        assert!(find("speed-up").contains("median 1.50× (spread 1.50–1.90×)"));
        assert!(find("YADE -j1 median").contains("median 1.00e0"));
    }
}

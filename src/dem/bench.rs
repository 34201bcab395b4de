//! The engine benchmark behind `rockfit bench`: a bonded cube like YADE's peer
//! sample (built once, then loaded from a snapshot cache), timed under uniaxial
//! loading on 1..n rayon threads, plus the memory a 100,000-ball state takes.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{snapshot, SimSettings, Vec3, Wall, WallControl, World};
use crate::params::MicroParams;

/// YADE 2023.02a, `yade -n -x -j1 ../shared/peers/yade_bonded_uniax.py 10000 1000`, best of
/// the runs on this machine on 2026-12-12 (7,032 bodies, 26,246 interactions); see the
/// bench helper's notes. Override with `--yade-particle-steps-per-s` when you measure anew.
pub const YADE_PARTICLE_STEPS_PER_S: f64 = 6.924e5;

/// YADE's JCFpm sample bonds every pair closer than 1.2 × (R1 + R2), i.e. a gap below
/// 0.2 · (R1 + R2) = 0.4 × the pair's mean radius, which is what `bond_gap_ratio` measures.
pub const YADE_BOND_GAP_RATIO: f64 = 0.4;

/// How the bench sample is made; part of the cache key.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleSpec {
    /// Number of balls placed (floaters are removed afterwards, so a few less remain).
    pub balls: usize,
    /// Cube edge, m (YADE's and the paper's 160 mm).
    pub box_m: f64,
    /// Rmax / Rmin (the paper's 1.66; YADE's rRelFuzz 0.25 gives the same).
    pub radius_ratio: f64,
    /// Target porosity after growth.
    pub porosity: f64,
    /// Pairs bonded at genesis: in contact or with gap below this × mean radius.
    pub bond_gap_ratio: f64,
    pub seed: u64,
}

impl SampleSpec {
    /// The default bench sample: about 7,000 balls in a 160 mm cube bonded like YADE's.
    pub fn yade_like(balls: usize, seed: u64) -> SampleSpec {
        SampleSpec {
            balls,
            box_m: 0.160,
            radius_ratio: 1.66,
            porosity: 0.37,
            bond_gap_ratio: YADE_BOND_GAP_RATIO,
            seed,
        }
    }

    /// File name of the cached sample: every field is in it, so a changed spec rebuilds.
    pub fn cache_name(&self) -> String {
        format!(
            "bench_n{}_L{}_rr{}_p{}_g{}_s{}_v{}.snap",
            self.balls,
            self.box_m,
            self.radius_ratio,
            self.porosity,
            self.bond_gap_ratio,
            self.seed,
            snapshot::FORMAT_VERSION
        )
    }

    pub fn validate(&self) -> Result<()> {
        if self.balls < 8 {
            bail!("bench sample needs at least 8 balls, got {}", self.balls);
        }
        if !(self.box_m > 0.0) || !(self.radius_ratio >= 1.0) || !(0.3..0.9).contains(&self.porosity) {
            bail!("bench sample: box_m > 0, radius_ratio >= 1 and porosity in [0.3, 0.9) required, got {self:?}");
        }
        if !(self.bond_gap_ratio >= 0.0) {
            bail!("bench sample: bond_gap_ratio must be >= 0, got {}", self.bond_gap_ratio);
        }
        Ok(())
    }
}

/// Micro-parameters of the bench: the paper's Table 4 with the sample's bonding range.
pub fn bench_params(spec: &SampleSpec) -> MicroParams {
    MicroParams {
        bond_gap_ratio: spec.bond_gap_ratio,
        ..MicroParams::paper_table4()
    }
}

/// Six walls enclosing [0, L]³, order x−, x+, y−, y+, z−, z+.
fn add_box(world: &mut World, l: f64) {
    let mut ids = [0usize; 6];
    for axis in 0..3 {
        let mut n = Vec3::zeros();
        n[axis] = 1.0;
        ids[2 * axis] = world.add_wall(Wall::new(Vec3::zeros(), n));
        ids[2 * axis + 1] = world.add_wall(Wall::new(Vec3::repeat(l), -n));
    }
    world.set_box_walls(ids);
}

/// Random non-overlapping placement of `radii` in [0, l]³ (cell-list rejection sampling).
fn place_random(radii: &[f64], l: f64, rng: &mut ChaCha8Rng) -> Result<Vec<Vec3>> {
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
    let cell = 2.0 * rmax;
    let nc = ((l / cell).floor() as usize).max(1);
    let cell = l / nc as f64;
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); nc * nc * nc];
    let mut pos: Vec<Vec3> = Vec::with_capacity(radii.len());
    let idx = |c: [usize; 3]| (c[2] * nc + c[1]) * nc + c[0];
    for (i, &r) in radii.iter().enumerate() {
        let mut placed = false;
        for _ in 0..10_000 {
            let p = Vec3::new(
                rng.gen_range(r..l - r),
                rng.gen_range(r..l - r),
                rng.gen_range(r..l - r),
            );
            let c: [usize; 3] = std::array::from_fn(|k| ((p[k] / cell) as usize).min(nc - 1));
            let mut free = true;
            'search: for dz in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let q = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                        if q.iter().any(|&v| v < 0 || v >= nc as i64) {
                            continue;
                        }
                        for &j in &grid[idx([q[0] as usize, q[1] as usize, q[2] as usize])] {
                            if (pos[j] - p).norm() < r + radii[j] {
                                free = false;
                                break 'search;
                            }
                        }
                    }
                }
            }
            if free {
                grid[idx(c)].push(i);
                pos.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            bail!("could not place ball {i} of {} without overlap: initial packing too dense", radii.len());
        }
    }
    Ok(pos)
}

/// Build the bench sample: place balls at 60 % of their final size, grow them in steps
/// to the target porosity with the walls fixed, settle, remove floaters (fewer than 3
/// contacts), bond every pair within the bonding range, then zero the velocities.
pub fn build_sample(spec: &SampleSpec) -> Result<World> {
    spec.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let l = spec.box_m;
    // Final radii: uniform in [Rmin, ratio·Rmin], scaled so the solids fill (1 − porosity)·L³.
    let mut radii: Vec<f64> = (0..spec.balls).map(|_| rng.gen_range(1.0..spec.radius_ratio)).collect();
    let vol: f64 = radii.iter().map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)).sum();
    let scale = ((1.0 - spec.porosity) * l.powi(3) / vol).cbrt();
    let start = 0.6;
    for r in &mut radii {
        *r *= scale * start;
    }
    let pos = place_random(&radii, l, &mut rng)?;
    let mut world = World::new(bench_params(spec), SimSettings::default());
    for (p, r) in pos.iter().zip(&radii) {
        world.add_ball(*p, *r);
    }
    add_box(&mut world, l);
    // Growth: 12 equal factors from 0.6 to 1, with settling between them.
    let stages = 12;
    let f = (1.0 / start).powf(1.0 / stages as f64);
    for _ in 0..stages {
        world.scale_radii(f);
        world.cycle(300).context("bench genesis: growing the balls")?;
    }
    for _ in 0..40 {
        world.cycle(250).context("bench genesis: settling")?;
        if world.unbalanced_force_ratio() < 0.01 {
            break;
        }
    }
    let coord = world.ball_coordination();
    let keep: Vec<bool> = coord.iter().map(|&c| c >= 3).collect();
    world.retain_balls(&keep);
    world.bond_contacts(spec.seed ^ 0x5eed_b0d5);
    world.zero_velocities();
    world.reorder_spatially();
    Ok(world)
}

/// The sample for `spec`, from `cache_dir` when it holds one, else built and cached.
/// Returns the world and where it came from.
pub fn cached_sample(spec: &SampleSpec, cache_dir: Option<&Path>) -> Result<(World, String)> {
    let Some(dir) = cache_dir else {
        return Ok((build_sample(spec)?, "built (no cache)".into()));
    };
    let path: PathBuf = dir.join(spec.cache_name());
    if path.exists() {
        match snapshot::load(&path) {
            Ok(w) => return Ok((w, format!("loaded from {}", path.display()))),
            Err(e) => eprintln!("warning: rebuilding the bench sample: {e:#}"),
        }
    }
    let w = build_sample(spec)?;
    snapshot::save(&path, &w)?;
    Ok((w, format!("built and cached in {}", path.display())))
}

/// Turn the sample into a uniaxial test: lateral walls off, z platens moving in.
pub fn set_uniaxial_loading(world: &mut World, platen_speed_m_s: f64) {
    let n = world.walls().len();
    for w in 0..n.min(4) {
        world.disable_wall(w);
    }
    for w in 4..n.min(6) {
        world.walls_mut()[w].control = WallControl::Velocity {
            speed_m_s: platen_speed_m_s,
        };
    }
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
}

impl BenchLine {
    /// The line `rockfit bench` prints.
    pub fn text(&self) -> String {
        format!(
            "threads={} balls={} bonds={} particle-steps/s={:.2e} contact-steps/s={:.2e}",
            self.threads, self.balls, self.bonds, self.particle_steps_per_s, self.contact_steps_per_s
        )
    }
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
        set_uniaxial_loading(&mut w, platen_speed_m_s);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .context("building the rayon pool")?;
        pool.install(|| w.cycle(warmup)).context("bench warm-up steps")?;
        let contacts = w.num_contacts();
        let t0 = Instant::now();
        pool.install(|| w.cycle(steps)).context("bench timed steps")?;
        let wall_s = t0.elapsed().as_secs_f64().max(1e-9);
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
        });
        finals.push(snapshot::to_bytes(snapshot::KIND_WORLD, &w)?);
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
    /// Bytes of the bincode snapshot: every stored number once, no capacity slack.
    pub snapshot_bytes: usize,
    /// Growth of the process's resident set while building and stepping that world,
    /// bytes (includes capacity slack and the neighbour grid; None off Linux).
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

/// Build a world of about `target` balls by tiling copies of `sample`'s balls (bonded anew
/// with the sample's bonding range, so the coordination matches the sample's interior),
/// step it a few times so every contact array is allocated, and measure it.
pub fn measure_memory(sample: &World, target: usize) -> Result<MemoryFigure> {
    let rss0 = rss_bytes();
    let b = sample.balls();
    let n0 = b.len().max(1);
    let size = sample.box_size_m();
    let copies = target.div_ceil(n0);
    // Tile along x, y, z in a near-cubic arrangement, then keep exactly `target` balls.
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
    add_box(&mut world, size.x.max(size.y).max(size.z) * k as f64);
    world.bond_contacts(1);
    world.cycle(2).context("stepping the 100k-ball memory world")?;
    let rss1 = rss_bytes();
    let snapshot_bytes = snapshot::to_bytes(snapshot::KIND_WORLD, &world)?.len();
    Ok(MemoryFigure {
        balls: world.balls().len(),
        bonds: world.num_bonds(),
        contacts: world.num_contacts(),
        snapshot_bytes,
        rss_growth_bytes: match (rss0, rss1) {
            (Some(a), Some(b)) => Some(b.saturating_sub(a)),
            _ => None,
        },
        method: format!(
            "measured: {} tiled copies of the bench sample's balls, bonded anew, stepped twice",
            copies
        ),
    })
}

/// Everything `rockfit bench` reports.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BenchReport {
    pub spec: SampleSpec,
    pub sample_source: String,
    pub balls: usize,
    pub contacts: usize,
    pub bonds: usize,
    pub dt_s: f64,
    pub warmup_steps: u64,
    pub platen_speed_m_s: f64,
    pub lines: Vec<BenchLine>,
    pub identical_across_threads: bool,
    /// YADE's particle-steps/s the ratios are taken to.
    pub yade_particle_steps_per_s: f64,
    /// particle-steps/s of each line divided by YADE's figure, in line order.
    pub ratio_to_yade: Vec<f64>,
    /// particle-steps/s at 2 threads over 1 thread, when both were run.
    pub speedup_2_threads: Option<f64>,
    pub memory: Option<MemoryFigure>,
}

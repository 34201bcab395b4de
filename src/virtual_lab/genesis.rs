//! Sample genesis, PFC style: balls placed without overlap at reduced radius in a
//! walled box (cube) or a 36-face prism mould (disc), grown to a dense packing,
//! equilibrated (frictionless), a small isotropic stress installed by servo walls,
//! floaters grown into contact within the radius bounds (Potyondy & Cundall 2004), the
//! few that cannot be removed; core porosity and coordination recorded. The result is the
//! unbonded geometry only, independent of the micro-parameters, so it is cached
//! (see `cache`) and reused by every calibration trial.

use anyhow::{bail, Context, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::dem::{SimSettings, Vec3, Wall, WallControl, World};
use crate::params::MicroParams;

use super::spec::{SampleShape, SampleSpec};

/// Bumped whenever the genesis procedure changes, so stale cache files are ignored.
/// 4: floaters grown into contact instead of deleted; core statistics recorded.
/// 5: the `Fast` schedule by default (Morton order, longer time step, settled stress).
pub const GENESIS_VERSION: u32 = 5;
/// Porosity the balls are grown to before the isotropic stress is installed.
pub const GROWTH_POROSITY: f64 = 0.37;
/// Isotropic stress installed at genesis, as a fraction of the genesis contact modulus
/// (1.25 GPa × 4e-5 = 50 kPa, ≈ 1 % of the paper's UCS). Small so that it barely
/// depends on the micro-parameters installed later.
pub const ISOTROPIC_STRAIN: f64 = 4e-5;
/// Balls with fewer contacts than this are floaters: grown into contact, else removed.
pub const MIN_COORDINATION: u32 = 3;
/// Rounds of floater growth (grow, re-equilibrate, recount) before the rest are removed.
pub const FLOATER_ROUNDS: usize = 6;
/// Depth of the faces' layer left out of the core statistics, in Dmin (the 2 Dmin).
pub const CORE_DEPTH_DMIN: f64 = 2.0;

/// Packing statistics of the core (balls whose centre lies more than CORE_DEPTH_DMIN·Dmin
/// inside every face), free of the loose layer along the walls.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CoreStats {
    pub balls: usize,
    /// 1 − (volume of the core balls) / (core volume); balls counted by centre, so the
    /// balls crossing the core's boundary cancel on average.
    pub porosity: f64,
    /// Mean ball–ball contacts (gap ≤ 1e-6 × the pair's mean radius) of a core ball.
    pub coordination: f64,
    /// Core balls with fewer than MIN_COORDINATION contacts.
    pub floaters: usize,
}

/// The packed, unbonded geometry of a sample. Positions in m; the cube occupies the box
/// [box_lo, box_hi] (the servo walls' final positions); a disc is centred at `centre`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackedSample {
    pub version: u32,
    pub spec: SampleSpec,
    pub pos: Vec<[f64; 3]>,
    pub radius: Vec<f64>,
    pub box_lo: [f64; 3],
    pub box_hi: [f64; 3],
    pub centre: [f64; 3],
    /// Steps the genesis took (for reporting).
    pub genesis_steps: u64,
    /// Floaters removed.
    pub floaters_removed: usize,
    /// Floaters grown into contact (radius raised within [Rmin, ratio·Rmin]).
    pub floaters_grown: usize,
    /// Core statistics of the packed geometry.
    pub core: CoreStats,
}

impl PackedSample {
    /// Porosity of the sample volume (cube box or disc cylinder).
    /// Includes the loose layer along the walls, which is thick at coarse resolution.
    pub fn porosity(&self) -> f64 {
        let vs: f64 = self
            .radius
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum();
        let v = match self.spec.shape {
            SampleShape::Cube { .. } => (0..3)
                .map(|k| self.box_hi[k] - self.box_lo[k])
                .product::<f64>(),
            SampleShape::Disc {
                diameter_m,
                thickness_m,
            } => 0.25 * std::f64::consts::PI * diameter_m * diameter_m * thickness_m,
        };
        1.0 - vs / v
    }

    /// Whether a centre lies in the core: more than CORE_DEPTH_DMIN·Dmin inside every face
    /// (cube box; disc rim and faces).
    pub fn in_core(&self, p: &[f64; 3]) -> bool {
        let d = CORE_DEPTH_DMIN * self.spec.rmin_m() * 2.0;
        let (lo, hi, c) = (self.box_lo, self.box_hi, self.centre);
        match self.spec.shape {
            SampleShape::Cube { .. } => (0..3).all(|k| p[k] > lo[k] + d && p[k] < hi[k] - d),
            SampleShape::Disc { .. } => {
                (p[0] - c[0]).hypot(p[2] - c[2]) < 0.5 * (hi[0] - lo[0]) - d
                    && (p[1] - c[1]).abs() < 0.5 * (hi[1] - lo[1]) - d
            }
        }
    }

    /// Porosity, coordination and floaters of the core (see `in_core`).
    pub fn core_stats(&self) -> CoreStats {
        let d = CORE_DEPTH_DMIN * self.spec.rmin_m() * 2.0;
        let (lo, hi) = (self.box_lo, self.box_hi);
        let volume = match self.spec.shape {
            SampleShape::Cube { .. } => {
                (0..3).map(|k| (hi[k] - lo[k] - 2.0 * d).max(0.0)).product()
            }
            SampleShape::Disc { .. } => {
                let r = (0.5 * (hi[0] - lo[0]) - d).max(0.0);
                std::f64::consts::PI * r * r * (hi[1] - lo[1] - 2.0 * d).max(0.0)
            }
        };
        let coord = geometric_coordination(&self.pos, &self.radius, 1e-6);
        let (mut n, mut vs, mut z, mut floaters) = (0usize, 0.0, 0usize, 0usize);
        for (i, p) in self.pos.iter().enumerate() {
            if self.in_core(p) {
                n += 1;
                vs += 4.0 / 3.0 * std::f64::consts::PI * self.radius[i].powi(3);
                z += coord[i];
                floaters += usize::from(coord[i] < MIN_COORDINATION as usize);
            }
        }
        CoreStats {
            balls: n,
            porosity: if volume > 0.0 { 1.0 - vs / volume } else { 0.0 },
            coordination: z as f64 / n.max(1) as f64,
            floaters,
        }
    }
}

/// Micro-parameters used while packing: frictionless (dense packing), unbonded, paper
/// stiffness. The packing does not depend on the parameters installed later.
pub fn genesis_params() -> MicroParams {
    let mut p = MicroParams::paper_table4();
    p.friction = 0.0;
    p
}

/// Run settings of a genesis: the Fast schedule takes the longer time step that its
/// frictionless contacts allow (`SimSettings::shear_free_dt`).
fn genesis_settings(opts: &GenesisOptions) -> SimSettings {
    SimSettings {
        shear_free_dt: opts.schedule == GenesisSchedule::Fast,
        ..SimSettings::default()
    }
}

/// Mean ball volume for radii uniform in [rmin, ratio·rmin].
pub fn mean_ball_volume(rmin: f64, ratio: f64) -> f64 {
    let rmax = ratio * rmin;
    let mean_r3 = if rmax > rmin {
        (rmax.powi(4) - rmin.powi(4)) / (4.0 * (rmax - rmin))
    } else {
        rmin.powi(3)
    };
    4.0 / 3.0 * std::f64::consts::PI * mean_r3
}

/// How a genesis spends its steps. Both run the same procedure in simulated time (the
/// fixed step counts and the servo's step travel scaled by `step_ratio`); they differ in
/// the time step and the ball order, so their packings differ bit for bit.
/// `Fast` is the default since genesis v5 (every cached sample and committed report);
/// `Standard` is v4's procedure, kept to compare against (not part of the cache key: use
/// it through `pack_with`, not through `cache`). Only `Fast` settles its isotropic stress.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GenesisSchedule {
    /// The time step of the general contact law, balls in placement order. Its steps grow
    /// with the resolution (wave crossings to the walls). Genesis v4's default.
    Standard,
    /// Balls renumbered along a Morton curve before the first step (memory locality: the
    /// placement order is spatially random, so every pair and gather touches a random
    /// cache line) and the time step of frictionless contacts
    /// (`SimSettings::shear_free_dt`, 1.55× longer at Table 4's kr). Its packings, UCS, E
    /// and ν agree with `Standard`'s within the seed scatter at L/Dmin 15 (12 seeds) and 30
    /// (3 seeds), and at 94,000 balls; its isotropic stress settles (`SETTLE_GAIN`), which
    /// at L/Dmin 10 removes the looser outliers of both schedules (docs/virtual_lab.md,
    /// genesis v5). 32 % cheaper at L/Dmin 15, ∝ balls^1.13.
    #[default]
    Fast,
}

/// Options of a genesis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct GenesisOptions {
    pub schedule: GenesisSchedule,
}

/// Where a genesis spent its steps and time, phase by phase (for `rockfit bench --genesis`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GenesisProfile {
    /// (phase, steps, wall s), in the order run.
    pub phases: Vec<(&'static str, u64, f64)>,
}

impl GenesisProfile {
    /// Record the phase that ran since `since` (steps and clock of its start).
    fn mark(&mut self, name: &'static str, world: &World, since: &mut (u64, std::time::Instant)) {
        let now = std::time::Instant::now();
        self.phases.push((
            name,
            world.steps() - since.0,
            now.duration_since(since.1).as_secs_f64(),
        ));
        *since = (world.steps(), now);
    }
}

/// Generate the packed geometry of a sample spec (cube directly, disc carved from a block).
pub fn pack(spec: &SampleSpec) -> Result<PackedSample> {
    pack_profiled(spec).map(|(s, _)| s)
}

/// `pack`, also returning where the time went.
pub fn pack_profiled(spec: &SampleSpec) -> Result<(PackedSample, GenesisProfile)> {
    pack_with(spec, &GenesisOptions::default())
}

/// `pack_profiled` with genesis options.
pub fn pack_with(
    spec: &SampleSpec,
    opts: &GenesisOptions,
) -> Result<(PackedSample, GenesisProfile)> {
    spec.validate().map_err(anyhow::Error::msg)?;
    let mut prof = GenesisProfile::default();
    let rmin = spec.rmin_m();
    match spec.shape {
        SampleShape::Cube { side_m } => {
            // Floaters were removed in the box (wall contacts count, as in PFC).
            let block = pack_box(
                [side_m; 3],
                rmin,
                spec.radius_ratio,
                spec.seed,
                opts,
                &mut prof,
            )?;
            let mut centre = [0.0; 3];
            for k in 0..3 {
                centre[k] = 0.5 * (block.lo[k] + block.hi[k]);
            }
            let mut s = PackedSample {
                version: GENESIS_VERSION,
                spec: *spec,
                pos: block.pos,
                radius: block.radius,
                box_lo: block.lo,
                box_hi: block.hi,
                centre,
                genesis_steps: block.steps,
                floaters_removed: block.floaters,
                floaters_grown: block.grown,
                core: CoreStats::default(),
            };
            let t = std::time::Instant::now();
            s.core = s.core_stats();
            prof.phases
                .push(("core statistics", 0, t.elapsed().as_secs_f64()));
            Ok((s, prof))
        }
        SampleShape::Disc {
            diameter_m,
            thickness_m,
        } => {
            // Generated directly in a cylindrical container (a many-sided prism of planar
            // walls), as PFC does: the rim is then as smooth as the packing allows, so the
            // platens bear on several balls instead of one protruding ball, which a disc
            // carved from a block offers at coarse resolution.
            let d = pack_disc(
                diameter_m,
                thickness_m,
                rmin,
                spec.radius_ratio,
                spec.seed,
                opts,
                &mut prof,
            )?;
            if d.pos.len() < 20 {
                bail!(
                    "disc sample has only {} balls: raise the resolution",
                    d.pos.len()
                );
            }
            let mut s = PackedSample {
                version: GENESIS_VERSION,
                spec: *spec,
                pos: d.pos,
                radius: d.radius,
                box_lo: d.lo,
                box_hi: d.hi,
                centre: [
                    0.5 * (d.lo[0] + d.hi[0]),
                    0.5 * (d.lo[1] + d.hi[1]),
                    0.5 * (d.lo[2] + d.hi[2]),
                ],
                genesis_steps: d.steps,
                floaters_removed: d.floaters,
                floaters_grown: d.grown,
                core: CoreStats::default(),
            };
            let t = std::time::Instant::now();
            s.core = s.core_stats();
            prof.phases
                .push(("core statistics", 0, t.elapsed().as_secs_f64()));
            Ok((s, prof))
        }
    }
}

/// Number of planar faces of the prism that stands in for the disc's cylindrical mould.
pub const DISC_FACES: usize = 36;

/// Pack a disc (axis y, diameter in the x–z plane) inside a DISC_FACES-sided prism
/// circumscribing the circle, with two y walls; same growth, equilibrium, isotropic
/// stress and floater removal as the cube. `lo`/`hi` of the result bound the final
/// mould (circle of the mean wall distance).
fn pack_disc(
    diameter: f64,
    thickness: f64,
    rmin: f64,
    ratio: f64,
    seed: u64,
    opts: &GenesisOptions,
    prof: &mut GenesisProfile,
) -> Result<Block> {
    let mut since = (0, std::time::Instant::now());
    let r_disc = 0.5 * diameter;
    let vol = std::f64::consts::PI * r_disc * r_disc * thickness;
    let n = ((1.0 - GROWTH_POROSITY) * vol / mean_ball_volume(rmin, ratio)).round() as usize;
    if n < 8 {
        bail!("disc sample would have only {n} balls: raise the resolution");
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xD15C_6E4E_5151);
    let radii: Vec<f64> = (0..n).map(|_| rmin * rng.gen_range(1.0..=ratio)).collect();
    let f0 = 0.5;
    // Place in the bounding box, rejecting centres outside the circle of radius R − r.
    let size = [diameter, thickness, diameter];
    let c = [r_disc, 0.5 * thickness, r_disc];
    let placed = place_without_overlap_where(&radii, f0, size, &mut rng, |p, r| {
        let (dx, dz) = (p[0] - c[0], p[2] - c[2]);
        (dx * dx + dz * dz).sqrt() <= r_disc - r
    })?;

    let params = genesis_params();
    let mut world = World::new(params.clone(), genesis_settings(opts));
    for (p, r) in placed.iter().zip(&radii) {
        world.add_ball(Vec3::new(p[0], p[1], p[2]), r * f0);
    }
    let fast = opts.schedule == GenesisSchedule::Fast;
    if fast {
        world.reorder_spatially();
    }
    let centre = Vec3::new(c[0], c[1], c[2]);
    let face_width = 2.0 * r_disc * (std::f64::consts::PI / DISC_FACES as f64).tan();
    let mut ids = Vec::with_capacity(DISC_FACES + 2);
    for k in 0..DISC_FACES {
        let th = 2.0 * std::f64::consts::PI * k as f64 / DISC_FACES as f64;
        let u = Vec3::new(th.cos(), 0.0, th.sin());
        let w = world.add_wall(Wall::new(centre + u * r_disc, -u));
        world.set_wall_area_m2(w, face_width * thickness);
        ids.push(w);
    }
    for (y, ny) in [(0.0, 1.0), (thickness, -1.0)] {
        let w = world.add_wall(Wall::new(Vec3::new(c[0], y, c[2]), Vec3::new(0.0, ny, 0.0)));
        world.set_wall_area_m2(w, std::f64::consts::PI * r_disc * r_disc);
        ids.push(w);
    }
    prof.mark("placement", &world, &mut since);
    grow(&mut world, f0, steps_for(opts, GROWTH_STAGE_STEPS))
        .context("genesis (disc): growing the balls")?;
    prof.mark("growth", &world, &mut since);
    equilibrate(&mut world, 1e-2, steps_for(opts, GROWN_EQUILIBRIUM_STEPS))
        .context("genesis (disc): equilibrating the grown packing")?;
    prof.mark("equilibrium", &world, &mut since);
    let groups: [&[usize]; 3] = [
        &ids[..DISC_FACES],
        &ids[DISC_FACES..DISC_FACES + 1],
        &ids[DISC_FACES + 1..],
    ];
    install_isotropic_stress(&mut world, &groups, thickness.min(diameter), &params, opts)
        .context("genesis (disc)")?;
    prof.mark("isotropic stress", &world, &mut since);
    let (grown, floaters) = treat_floaters(
        &mut world,
        rmin * ratio,
        steps_for(opts, FLOATER_ROUND_STEPS),
    )?;
    prof.mark("floaters", &world, &mut since);
    // Final mould: mean distance of the faces from the centre, y walls as they are.
    let r_final = (0..DISC_FACES)
        .map(|k| -(world.walls()[ids[k]].point - centre).dot(&world.walls()[ids[k]].normal))
        .sum::<f64>()
        / DISC_FACES as f64;
    let y_lo = world.walls()[ids[DISC_FACES]].point[1];
    let y_hi = world.walls()[ids[DISC_FACES + 1]].point[1];
    let b = world.balls();
    Ok(Block {
        pos: b.pos.iter().map(|p| [p[0], p[1], p[2]]).collect(),
        radius: b.radius.clone(),
        lo: [c[0] - r_final, y_lo, c[2] - r_final],
        hi: [c[0] + r_final, y_hi, c[2] + r_final],
        steps: world.steps(),
        floaters,
        grown,
    })
}

/// Steps between the ten growth stages (Standard steps).
const GROWTH_STAGE_STEPS: u64 = 150;

/// Grow the balls from fraction `f0` of their radii to full size in ten stages, cycling
/// in between so overlaps stay small.
fn grow(world: &mut World, f0: f64, steps_per_stage: u64) -> Result<()> {
    let stages = 10;
    let mut f = f0;
    for s in 1..=stages {
        let target = f0 + (1.0 - f0) * s as f64 / stages as f64;
        world.scale_radii(target / f);
        f = target;
        world.cycle(steps_per_stage)?;
    }
    Ok(())
}

/// Servo every listed wall to the small isotropic genesis stress, then fix them. On the
/// Fast schedule the servo then settles (`SETTLE_GAIN`): at the first match of the stress
/// a small packing is often still a gas, its wall stress carried by rattling balls, and
/// with the walls fixed it loses its contacts (docs/virtual_lab.md, genesis v5).
fn install_isotropic_stress(
    world: &mut World,
    groups: &[&[usize]],
    side_min: f64,
    params: &MicroParams,
    opts: &GenesisOptions,
) -> Result<()> {
    let sigma0 = ISOTROPIC_STRAIN * params.contact_modulus_pa;
    let ratio = step_ratio(opts);
    // Gain and speed cap in simulated time: a Standard step's travel times step_ratio.
    let max_speed = 1e-4 * side_min * ratio / world.dt_s();
    let ids: Vec<usize> = groups.iter().flat_map(|g| g.iter().copied()).collect();
    let servo = |world: &mut World, gain: f64, ratio_tol: f64, hold: u32| {
        for &w in &ids {
            world.walls_mut()[w].control = WallControl::Servo {
                target_stress_pa: sigma0,
                chi: 0.5 * ratio * gain,
                max_speed_m_s: max_speed * gain,
            };
        }
        // A guard, not a length of the procedure: the same step count on every schedule (on
        // ≈ 100 balls the Fast schedule's servo once needed more than 40,000 / step_ratio).
        let (mut done, mut held) = (0, 0);
        while done < ISOTROPIC_STEPS {
            world
                .cycle(100)
                .context("installing the isotropic stress")?;
            done += 100;
            // Judged per group (total force over total area): a rim face carries only one or
            // two balls, so its own stress flickers even when the rim as a whole is on target.
            let err = groups
                .iter()
                .map(|g| {
                    let f: f64 = g.iter().map(|&w| world.wall_force_n(w)).sum();
                    let a: f64 = g.iter().map(|&w| world.wall_area_m2(w)).sum();
                    (f / a - sigma0).abs() / sigma0
                })
                .fold(0.0, f64::max);
            if err < 0.03 && world.unbalanced_force_ratio() < ratio_tol {
                held += 1;
                if held >= hold {
                    return Ok::<_, anyhow::Error>((true, done));
                }
            } else {
                held = 0;
            }
        }
        Ok((false, done))
    };
    let (ok, done) = servo(world, 1.0, 5e-2, 1)?;
    if !ok {
        bail!("the servo walls did not reach the isotropic stress {sigma0:.0} Pa in {done} steps");
    }
    if opts.schedule == GenesisSchedule::Fast {
        // Not reaching it is accepted: a settling that runs into the guard goes on from there.
        let (settled, steps) = servo(world, SETTLE_GAIN, SETTLE_RATIO, SETTLE_CHECKS)?;
        if std::env::var_os("RF_DEBUG").is_some() {
            eprintln!(
                "isotropic stress: {done} steps, then settled {settled} in {steps} steps; \
                 ratio {:.3e}, kinetic energy {:.3e} J",
                world.unbalanced_force_ratio(),
                world.kinetic_energy_j()
            );
        }
    }
    for &w in &ids {
        world.walls_mut()[w].control = WallControl::Fixed;
    }
    Ok(())
}

/// The Fast schedule's settling of the isotropic stress: the servo's gain and speed cap
/// times this, until the stress is within 3 % and the unbalanced force ratio below
/// `SETTLE_RATIO` at `SETTLE_CHECKS` checks in a row (100 steps apart). At L/Dmin 10, 8
/// seeds, gains 0.2 and 0.05 both stopped the loss of contacts; 0.2 settles in fewer steps.
const SETTLE_GAIN: f64 = 0.2;
const SETTLE_RATIO: f64 = 2e-2;
const SETTLE_CHECKS: u32 = 3;

/// Simulated time of one step of the schedule over that of a Standard step. The Fast
/// schedule's step is √(1 + 3.5/kr) longer (`SimSettings::shear_free_dt`, checked in
/// tests/dem_timestep.rs), so its fixed step counts (growth stages, the caps of the grown
/// state's equilibrium and of the floater rounds) shrink and its servo walls' step travel
/// grows by this factor: the same procedure in simulated time. Counted in steps instead,
/// at L/Dmin 30 the packings came out denser by 0.7 % and less coordinated by 0.6 %
/// (docs/virtual_lab.md).
fn step_ratio(opts: &GenesisOptions) -> f64 {
    match opts.schedule {
        GenesisSchedule::Standard => 1.0,
        GenesisSchedule::Fast => (1.0 + 3.5 / genesis_params().contact_stiffness_ratio).sqrt(),
    }
}

/// Steps that run the simulated time of `standard_steps` Standard steps.
fn steps_for(opts: &GenesisOptions, standard_steps: u64) -> u64 {
    (standard_steps as f64 / step_ratio(opts)).round() as u64
}

/// Most steps of the equilibrium at the grown state (Standard steps).
const GROWN_EQUILIBRIUM_STEPS: u64 = 20_000;

/// Most steps of the servo walls' approach to the isotropic stress.
const ISOTROPIC_STEPS: u64 = 40_000;

/// Most steps of one floater round's re-equilibration (Standard steps).
const FLOATER_ROUND_STEPS: u64 = 4_000;

/// Floater treatment of Potyondy & Cundall (2004): a ball with fewer than MIN_COORDINATION
/// contacts (walls included) is grown until it touches its MIN_COORDINATION-th nearest
/// neighbour surface, at most to `r_max` (the radius bounds stay [Rmin, ratio·Rmin]); the
/// packing re-equilibrates with the walls fixed and the count repeats. Deleting floaters
/// instead leaves a hole per floater (8 % of the balls at L/Dmin 15) and no bonds there.
/// Returns (balls grown at least once, floaters left and removed).
fn treat_floaters(world: &mut World, r_max: f64, max_steps: u64) -> Result<(usize, usize)> {
    let mut grown = vec![false; world.balls().len()];
    for _ in 0..FLOATER_ROUNDS {
        let coord = world.ball_coordination();
        let floaters: Vec<usize> = (0..coord.len())
            .filter(|&i| coord[i] < MIN_COORDINATION)
            .collect();
        if floaters.is_empty() {
            break;
        }
        let targets = floater_radii(world, &floaters, r_max);
        let b = world.balls_mut();
        let mut changed = false;
        for (&i, r_new) in floaters.iter().zip(targets) {
            let f = r_new / b.radius[i];
            if f > 1.0 + 1e-9 {
                // Mass ∝ r³, inertia ∝ r⁵ (density scaling included in both).
                b.radius[i] = r_new;
                b.mass[i] *= f.powi(3);
                b.inertia[i] *= f.powi(5);
                grown[i] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
        world.zero_velocities();
        let n = equilibrate(world, 1e-2, max_steps)
            .context("genesis: re-equilibrating grown floaters")?;
        if std::env::var_os("RF_DEBUG").is_some() {
            eprintln!(
                "floater round: {} floaters, {n} steps, ratio {:.3e}",
                floaters.len(),
                world.unbalanced_force_ratio()
            );
        }
    }
    let n_grown = grown.iter().filter(|g| **g).count();
    Ok((n_grown, remove_floaters(world)))
}

/// Radius at which each listed ball touches its MIN_COORDINATION-th nearest ball or wall
/// surface (slightly overlapping), capped at `r_max` and never below its radius.
fn floater_radii(world: &World, list: &[usize], r_max: f64) -> Vec<f64> {
    let b = world.balls();
    let reach = 4.0 * r_max;
    let key = |p: &Vec3| [0, 1, 2].map(|k| (p[k] / reach).floor() as i64);
    let mut grid: std::collections::HashMap<[i64; 3], Vec<usize>> =
        std::collections::HashMap::new();
    for (i, p) in b.pos.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    let walls: Vec<&Wall> = world
        .walls()
        .iter()
        .enumerate()
        .filter(|(w, _)| world.wall_enabled(*w))
        .map(|(_, w)| w)
        .collect();
    let need = MIN_COORDINATION as usize;
    list.iter()
        .map(|&i| {
            let p = b.pos[i];
            let c = key(&p);
            // Radius needed to touch each neighbour: centre distance − its radius.
            let mut d: Vec<f64> = walls.iter().map(|w| w.distance(&p)).collect();
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(l) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                            d.extend(
                                l.iter()
                                    .filter(|&&j| j != i)
                                    .map(|&j| (b.pos[j] - p).norm() - b.radius[j]),
                            );
                        }
                    }
                }
            }
            d.sort_by(f64::total_cmp);
            let touch = d.get(need - 1).copied().unwrap_or(f64::INFINITY) * (1.0 + 1e-3);
            touch.min(r_max).max(b.radius[i])
        })
        .collect()
}

/// Remove balls with fewer than MIN_COORDINATION contacts (walls included, as in PFC).
fn remove_floaters(world: &mut World) -> usize {
    let coord = world.ball_coordination();
    let keep: Vec<bool> = coord.iter().map(|&c| c >= MIN_COORDINATION).collect();
    let floaters = keep.iter().filter(|k| !**k).count();
    if floaters > 0 {
        world.retain_balls(&keep);
    }
    floaters
}

struct Block {
    pos: Vec<[f64; 3]>,
    radius: Vec<f64>,
    lo: [f64; 3],
    hi: [f64; 3],
    steps: u64,
    floaters: usize,
    grown: usize,
}

/// Pack a walled box of sides `size` with radii uniform in [rmin, ratio·rmin].
fn pack_box(
    size: [f64; 3],
    rmin: f64,
    ratio: f64,
    seed: u64,
    opts: &GenesisOptions,
    prof: &mut GenesisProfile,
) -> Result<Block> {
    let mut since = (0, std::time::Instant::now());
    let vol: f64 = size.iter().product();
    let n = ((1.0 - GROWTH_POROSITY) * vol / mean_ball_volume(rmin, ratio)).round() as usize;
    if n < 8 {
        bail!("sample would have only {n} balls: raise the resolution");
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED_6E4E_5151);
    let radii: Vec<f64> = (0..n).map(|_| rmin * rng.gen_range(1.0..=ratio)).collect();
    // Place at half radius without overlap (solid fraction ≈ 8 %: rejection is quick).
    let f0 = 0.5;
    let placed = place_without_overlap(&radii, f0, size, &mut rng)?;

    let params = genesis_params();
    let mut world = World::new(params.clone(), genesis_settings(opts));
    for (p, r) in placed.iter().zip(&radii) {
        world.add_ball(Vec3::new(p[0], p[1], p[2]), r * f0);
    }
    let mut ids = [0usize; 6];
    for (k, id) in ids.iter_mut().enumerate() {
        let axis = k / 2;
        let mut point = Vec3::zeros();
        let mut normal = Vec3::zeros();
        if k % 2 == 0 {
            normal[axis] = 1.0;
        } else {
            point[axis] = size[axis];
            normal[axis] = -1.0;
        }
        *id = world.add_wall(Wall::new(point, normal));
    }
    world.set_box_walls(ids);
    let fast = opts.schedule == GenesisSchedule::Fast;
    if fast {
        world.reorder_spatially();
    }

    prof.mark("placement", &world, &mut since);
    grow(&mut world, f0, steps_for(opts, GROWTH_STAGE_STEPS))
        .context("genesis: growing the balls")?;
    prof.mark("growth", &world, &mut since);
    equilibrate(&mut world, 1e-2, steps_for(opts, GROWN_EQUILIBRIUM_STEPS))
        .context("genesis: equilibrating the grown packing")?;
    prof.mark("equilibrium", &world, &mut since);
    // Small isotropic stress by the six servo walls, each judged on its own.
    let side_min = size.iter().cloned().fold(f64::INFINITY, f64::min);
    let groups: Vec<&[usize]> = ids.iter().map(std::slice::from_ref).collect();
    install_isotropic_stress(&mut world, &groups, side_min, &params, opts).context("genesis")?;
    prof.mark("isotropic stress", &world, &mut since);
    // Floaters: fewer than MIN_COORDINATION contacts (walls included).
    let (grown, floaters) = treat_floaters(
        &mut world,
        rmin * ratio,
        steps_for(opts, FLOATER_ROUND_STEPS),
    )?;
    prof.mark("floaters", &world, &mut since);
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for k in 0..3 {
        lo[k] = world.walls()[ids[2 * k]].point[k];
        hi[k] = world.walls()[ids[2 * k + 1]].point[k];
    }
    let b = world.balls();
    if std::env::var_os("RF_DEBUG").is_some() {
        eprintln!(
            "block: n {n}, kept {}, floaters {floaters}, lo {lo:?}, hi {hi:?}",
            b.len()
        );
    }
    Ok(Block {
        pos: b.pos.iter().map(|p| [p[0], p[1], p[2]]).collect(),
        radius: b.radius.clone(),
        lo,
        hi,
        steps: world.steps(),
        floaters,
        grown,
    })
}

/// Cycle until the unbalanced force ratio is below `tol` (checked every 100 steps).
pub fn equilibrate(world: &mut World, tol: f64, max_steps: u64) -> Result<u64> {
    let mut done = 0;
    while done < max_steps {
        world.cycle(100)?;
        done += 100;
        if world.unbalanced_force_ratio() < tol {
            break;
        }
    }
    Ok(done)
}

/// Random sequential placement inside the box (ball fully inside), no overlaps, with a
/// cell grid for the overlap check.
fn place_without_overlap(
    radii: &[f64],
    f: f64,
    size: [f64; 3],
    rng: &mut ChaCha8Rng,
) -> Result<Vec<[f64; 3]>> {
    place_without_overlap_where(radii, f, size, rng, |_, _| true)
}

/// As `place_without_overlap`, also rejecting centres where `inside(p, r)` is false.
fn place_without_overlap_where(
    radii: &[f64],
    f: f64,
    size: [f64; 3],
    rng: &mut ChaCha8Rng,
    inside: impl Fn(&[f64; 3], f64) -> bool,
) -> Result<Vec<[f64; 3]>> {
    let rmax = radii.iter().cloned().fold(0.0, f64::max) * f;
    let cell = 2.0 * rmax;
    let dims: Vec<usize> = size
        .iter()
        .map(|s| ((s / cell).floor() as usize).max(1))
        .collect();
    let cell_of = |p: &[f64; 3]| -> [usize; 3] {
        let mut c = [0; 3];
        for k in 0..3 {
            c[k] = ((p[k] / size[k] * dims[k] as f64) as usize).min(dims[k] - 1);
        }
        c
    };
    let mut grid: Vec<Vec<usize>> = vec![vec![]; dims[0] * dims[1] * dims[2]];
    let mut pos: Vec<[f64; 3]> = Vec::with_capacity(radii.len());
    for (i, &r0) in radii.iter().enumerate() {
        let r = r0 * f;
        let mut tries = 0;
        loop {
            tries += 1;
            if tries > 100_000 {
                bail!("genesis: could not place ball {i} without overlap");
            }
            let p = [0, 1, 2].map(|k| rng.gen_range(r..(size[k] - r).max(r + 1e-12)));
            if !inside(&p, r) {
                continue;
            }
            let c = cell_of(&p);
            let mut free = true;
            'search: for dx in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dz in -1i64..=1 {
                        let (x, y, z) = (c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz);
                        if x < 0
                            || y < 0
                            || z < 0
                            || x >= dims[0] as i64
                            || y >= dims[1] as i64
                            || z >= dims[2] as i64
                        {
                            continue;
                        }
                        for &j in &grid[(x as usize * dims[1] + y as usize) * dims[2] + z as usize]
                        {
                            let q = pos[j];
                            let d2 = (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>();
                            let rr = r + radii[j] * f;
                            if d2 < rr * rr {
                                free = false;
                                break 'search;
                            }
                        }
                    }
                }
            }
            if free {
                grid[(c[0] * dims[1] + c[1]) * dims[2] + c[2]].push(i);
                pos.push(p);
                break;
            }
        }
    }
    Ok(pos)
}

/// Remove balls that touch fewer than `min_contacts` others (purely geometric: overlap
/// or contact within a tiny tolerance), repeated until none is left. Used after carving a
/// disc from a block whose floaters were already removed: a surface ball that touches at
/// least one ball gets bonded to it, so only loose balls (min_contacts = 1) are dropped.
pub fn remove_floaters_geometric(
    pos: Vec<[f64; 3]>,
    radius: Vec<f64>,
    min_contacts: usize,
) -> (Vec<[f64; 3]>, Vec<f64>, usize) {
    let (mut pos, mut radius) = (pos, radius);
    let mut removed = 0;
    loop {
        let coord = geometric_coordination(&pos, &radius, 1e-6);
        let keep: Vec<bool> = coord.iter().map(|&c| c >= min_contacts).collect();
        let gone = keep.iter().filter(|k| !**k).count();
        if gone == 0 {
            return (pos, radius, removed);
        }
        removed += gone;
        let mut it = keep.iter();
        pos.retain(|_| *it.next().unwrap());
        let mut it = keep.iter();
        radius.retain(|_| *it.next().unwrap());
    }
}

/// Ball–ball contacts per ball with gap below `rel_tol` × the pair's mean radius.
pub fn geometric_coordination(pos: &[[f64; 3]], radius: &[f64], rel_tol: f64) -> Vec<usize> {
    let n = pos.len();
    let mut coord = vec![0usize; n];
    if n == 0 {
        return coord;
    }
    let rmax = radius.iter().cloned().fold(0.0, f64::max);
    let cell = 2.0 * rmax * (1.0 + rel_tol) + 1e-12;
    let lo: Vec<f64> = (0..3)
        .map(|k| pos.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min))
        .collect();
    let key = |p: &[f64; 3]| [0, 1, 2].map(|k| ((p[k] - lo[k]) / cell).floor() as i64);
    let mut grid: std::collections::HashMap<[i64; 3], Vec<usize>> =
        std::collections::HashMap::new();
    for (i, p) in pos.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    for i in 0..n {
        let c = key(&pos[i]);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        for &j in list {
                            if j <= i {
                                continue;
                            }
                            let d = (0..3)
                                .map(|k| (pos[i][k] - pos[j][k]).powi(2))
                                .sum::<f64>()
                                .sqrt();
                            let rr = radius[i] + radius[j];
                            if d < rr + rel_tol * 0.5 * rr {
                                coord[i] += 1;
                                coord[j] += 1;
                            }
                        }
                    }
                }
            }
        }
    }
    coord
}

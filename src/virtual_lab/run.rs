//! The test drivers: confinement stages with servo walls, axial loading at a
//! constant platen velocity with the post-peak stop rule, readings by the wall
//! method and by a measurement sphere, and the quasi-static (half-rate) check.

use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};

use crate::dem::{WallControl, World};
use crate::params::MicroParams;

use super::cache;
use super::core_strain::CoreStrain;
use super::curve::{analyse, StopRule, StopVerdict};
use super::genesis::CORE_DEPTH_DMIN;
use super::result::{
    CrackCounts, CrackRecord, CurvePoint, RateCheck, SampleInfo, StopReason, TestResult,
};
use super::spec::{RunOptions, SampleShape, SampleSpec, TestSpec};
use super::specimen::{self, ball_extent, Specimen};

/// Run one virtual test. Thread-safe: every call builds its own world; the packed
/// geometry is shared through the sample cache.
pub fn run_test(
    params: &MicroParams,
    sample: &SampleSpec,
    test: &TestSpec,
    opts: &RunOptions,
) -> Result<TestResult> {
    params
        .validate()
        .map_err(|e| anyhow::anyhow!("micro-parameters: {e}"))?;
    sample.validate().map_err(anyhow::Error::msg)?;
    test.validate(sample).map_err(anyhow::Error::msg)?;
    opts.validate().map_err(anyhow::Error::msg)?;
    let t0 = Instant::now();
    let (packed, from_cache) = cache::packed_sample(sample, opts.cache_dir.as_deref())?;
    let t_pack = t0.elapsed().as_secs_f64();
    let mut sp = specimen::prepare(params, &packed, opts)?;
    if std::env::var_os("RF_DEBUG").is_some() {
        eprintln!(
            "timing: packed {t_pack:.3} s, prepared {:.3} s",
            t0.elapsed().as_secs_f64()
        );
    }
    let info = SampleInfo {
        balls: sp.world.balls().len(),
        contacts: sp.world.num_contacts(),
        bonds: sp.bonds,
        size_m: [0, 1, 2].map(|k| packed.box_hi[k] - packed.box_lo[k]),
        porosity: packed.porosity(),
        rmin_m: sample.rmin_m(),
        from_cache,
        core: packed.core,
        core_bond_coordination: sp.core_bond_coordination,
        floaters_grown: packed.floaters_grown,
        floaters_removed: packed.floaters_removed,
    };
    let expect = expected_end_strain(params, test);
    let run = match test {
        TestSpec::Brazilian => brazilian(&mut sp, sample, opts, expect),
        _ => compression(&mut sp, sample, test, opts, expect),
    }
    .with_context(|| format!("{} test on {}", test.name(), cache::cache_key(sample)))?;
    finish(
        run,
        info,
        sp.preparation_steps,
        *sample,
        *test,
        opts.clone(),
        t0,
    )
}

/// Run the test at the given rate and at half of it; report the change of the peak.
pub fn run_with_rate_check(
    params: &MicroParams,
    sample: &SampleSpec,
    test: &TestSpec,
    opts: &RunOptions,
) -> Result<(TestResult, TestResult, RateCheck)> {
    let full = run_test(params, sample, test, opts)?;
    let half = run_test(params, sample, test, &half_rate(opts, sample))?;
    let rel = (half.peak_stress_pa - full.peak_stress_pa) / full.peak_stress_pa;
    let check = RateCheck {
        peak_pa: full.peak_stress_pa,
        peak_half_rate_pa: half.peak_stress_pa,
        relative_change: rel,
        passed_2_percent: rel.abs() < 0.02,
    };
    Ok((full, half, check))
}

/// The options of the quasi-static check: every stage of the loading at half the rate,
/// curve points at the same strain spacing, no VTK frames (the same names would overwrite
/// the reference run's).
pub fn half_rate(opts: &RunOptions, sample: &SampleSpec) -> RunOptions {
    let rate = opts.strain_per_step_for(sample);
    RunOptions {
        strain_per_step: Some(0.5 * rate),
        record_every: Some(2 * opts.record_every_for(rate)),
        vtk_dir: None,
        ..opts.clone()
    }
}

/// Raw output of a driver.
struct Run {
    curve: Vec<CurvePoint>,
    cracks: Vec<CrackRecord>,
    stop: StopReason,
    steps: u64,
    dt_s: f64,
    platen_speed_m_s: f64,
    brazilian: bool,
    vtk_files: Vec<std::path::PathBuf>,
}

/// VTK frames of the axial stage, every `every` of axial strain (plus first and last).
struct VtkFrames {
    dir: Option<std::path::PathBuf>,
    stem: &'static str,
    every: f64,
    next: f64,
    files: Vec<std::path::PathBuf>,
}

impl VtkFrames {
    fn new(opts: &RunOptions, test: &TestSpec) -> Self {
        Self {
            dir: opts.vtk_dir.clone(),
            stem: test.name(),
            every: opts.vtk_every_strain,
            next: 0.0,
            files: vec![],
        }
    }
    /// Write a frame if one is due at `strain` (or `force`d, for the last one).
    fn maybe(&mut self, world: &World, strain: f64, force: bool) -> Result<()> {
        let Some(dir) = &self.dir else { return Ok(()) };
        if !(force || strain >= self.next) {
            return Ok(());
        }
        let stem = format!("{}_{:04}", self.stem, self.files.len() / 3);
        let paths = crate::dem::vtk::write_world(dir, &stem, world)
            .with_context(|| format!("writing VTK frame {stem} into {}", dir.display()))?;
        self.files.extend(paths);
        while self.next <= strain {
            self.next += self.every;
        }
        Ok(())
    }
}

fn finish(
    run: Run,
    sample_info: SampleInfo,
    preparation_steps: u64,
    sample: SampleSpec,
    test: TestSpec,
    options: RunOptions,
    t0: Instant,
) -> Result<TestResult> {
    let c = &run.curve;
    let strain: Vec<f64> = c.iter().map(|p| p.axial_strain).collect();
    let stress: Vec<f64> = c.iter().map(|p| p.axial_stress_pa).collect();
    let lateral: Vec<f64> = c.iter().map(|p| p.lateral_strain).collect();
    let Some(reading) = analyse(&strain, &stress, &lateral) else {
        bail!("the {} test produced no usable stress–strain curve ({} points): the sample carried no load", test.name(), c.len());
    };
    let sphere_peak = c
        .iter()
        .map(|p| p.sphere_axial_pa)
        .fold(f64::NEG_INFINITY, f64::max);
    let peak_strain_abs = c[reading.peak_index].axial_strain;
    let count = |upto: f64| {
        let mut n = CrackCounts::default();
        for k in run.cracks.iter().filter(|k| k.strain <= upto) {
            if k.tensile {
                n.tension += 1
            } else {
                n.shear += 1
            }
        }
        n
    };
    let cracks_at_peak = count(peak_strain_abs);
    let cracks_total = count(f64::INFINITY);
    // The same reading on the core-ball strains (none on a Brazilian disc).
    let core_z: Vec<f64> = c.iter().map(|p| p.core_strain[2]).collect();
    let core_lat: Vec<f64> = c
        .iter()
        .map(|p| 0.5 * (p.core_strain[0] + p.core_strain[1]))
        .collect();
    let (e_core, nu_core) = match analyse(&core_z, &stress, &core_lat) {
        // A core too thin to fit (a few balls at L/Dmin ≲ 6) reads non-finite: not measured.
        Some(r)
            if !run.brazilian
                && core_z.iter().any(|&e| e != 0.0)
                && r.e_tangent_pa.is_finite()
                && r.nu_tangent.is_finite() =>
        {
            (r.e_tangent_pa, r.nu_tangent)
        }
        _ => (0.0, 0.0),
    };
    let (e, es, nu, nus, ts) = if run.brazilian {
        (0.0, 0.0, 0.0, 0.0, Some(reading.peak_pa))
    } else {
        (
            reading.e_tangent_pa,
            reading.e_secant_pa,
            reading.nu_tangent,
            reading.nu_secant,
            None,
        )
    };
    Ok(TestResult {
        test,
        sample,
        options,
        sample_info,
        peak_stress_pa: reading.peak_pa,
        sphere_peak_stress_pa: sphere_peak,
        peak_axial_strain: reading.peak_strain,
        young_modulus_pa: e,
        young_modulus_secant_pa: es,
        poisson_ratio: nu,
        poisson_ratio_secant: nus,
        young_modulus_core_pa: e_core,
        poisson_ratio_core: nu_core,
        tensile_strength_pa: ts,
        peak_platen_force_n: c[reading.peak_index].platen_force_n,
        cracks_at_peak,
        cracks_total,
        stop_reason: run.stop,
        curve: run.curve,
        cracks: run.cracks,
        steps: run.steps,
        preparation_steps,
        dt_s: run.dt_s,
        platen_speed_m_s: run.platen_speed_m_s,
        wall_time_s: t0.elapsed().as_secs_f64(),
        moduli_method: super::result::MODULI_METHOD.to_string(),
        vtk_files: run.vtk_files,
    })
}

fn sep(world: &World, lo: usize, hi: usize, axis: usize) -> f64 {
    world.walls()[hi].point[axis] - world.walls()[lo].point[axis]
}

/// Set servo control on the listed walls.
fn servo(world: &mut World, walls: &[usize], target_pa: f64, chi: f64, vmax: f64) {
    for &w in walls {
        world.walls_mut()[w].control = WallControl::Servo {
            target_stress_pa: target_pa,
            chi,
            max_speed_m_s: vmax,
        };
    }
}

/// Cycle until every listed servo wall is within 1 % of its target (and the sample is
/// near equilibrium), checked every 50 steps. A specimen that fails under the confining
/// stresses is told apart from a servo that cannot settle: at a state beyond its strength
/// (σ1 = σ2 = 10.15 MPa over σ3 = 2.256 at L/Dmin 10, reports/true_triaxial) it flows out
/// between the σ3 walls, which retreat at their speed cap to ±0.5 m in 500,000 steps.
fn converge(world: &mut World, walls: &[(usize, f64)], max_steps: u64, what: &str) -> Result<u64> {
    let start: Vec<f64> = walls.iter().map(|&(w, _)| wall_offset(world, w)).collect();
    let size = (0..3)
        .map(|k| {
            let (lo, hi) = ball_extent(world, k);
            hi - lo
        })
        .fold(f64::INFINITY, f64::min);
    let (cracks0, bonds0) = (world.cracks().len(), world.num_bonds().max(1));
    // The wall that has travelled farthest in this stage: (distance, m; wall).
    let farthest = |world: &World| {
        walls
            .iter()
            .zip(&start)
            .map(|(&(w, _), &x0)| ((wall_offset(world, w) - x0).abs(), w))
            .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
    };
    let stresses = |world: &World| {
        walls
            .iter()
            .map(|&(w, t)| format!("wall {w}: {:.0} Pa of {:.0} Pa", world.wall_stress_pa(w), t))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let failed = |world: &World, done: u64| {
        let broke = world.cracks().len() - cracks0;
        let (far, w) = farthest(world);
        anyhow!(
            "{what}: the specimen failed under the confining stresses after {done} steps \
             ({broke} bonds broke in this stage, {:.0} % of {bonds0}; wall {w} moved {:.0} % of \
             the specimen's smallest side; {}): these stresses lie beyond its strength, so the test \
             has no axial peak (not a servo problem)",
            100.0 * broke as f64 / bonds0 as f64,
            100.0 * far / size,
            stresses(world)
        )
    };
    let mut done = 0;
    while done < max_steps {
        world.cycle(50)?;
        done += 50;
        let ok = walls
            .iter()
            .all(|&(w, t)| (world.wall_stress_pa(w) - t).abs() <= 0.01 * t.abs().max(1.0));
        if ok && world.unbalanced_force_ratio() < 2e-2 {
            return Ok(done);
        }
        // Only a specimen that flows stops early: bonds break in one that settles, too.
        if farthest(world).0 > FAILED_WALL_TRAVEL * size {
            return Err(failed(world, done));
        }
    }
    if (world.cracks().len() - cracks0) as f64 > FAILED_BOND_FRACTION * bonds0 as f64 {
        return Err(failed(world, done));
    }
    bail!("{what}: servo walls did not reach their targets in {max_steps} steps ({}); try a larger servo_chi or check the wall stiffness", stresses(world))
}

/// A confining stage has failed the specimen when a servo wall has travelled this fraction
/// of the specimen's smallest side (it flows out between the walls) ...
pub const FAILED_WALL_TRAVEL: f64 = 0.2;
/// ... or, once the stage has run out of steps, this fraction of its bonds broke in it.
pub const FAILED_BOND_FRACTION: f64 = 0.1;

/// A wall's position along its normal, m.
fn wall_offset(world: &World, w: usize) -> f64 {
    let wall = &world.walls()[w];
    wall.point.dot(&wall.normal)
}

/// Ball ids near a face (surface within one Dmin of the extent), for face-particle strain.
fn face_set(world: &World, axis: usize, high: bool, depth: f64) -> Vec<u32> {
    let (lo, hi) = ball_extent(world, axis);
    let b = world.balls();
    (0..b.len())
        .filter(|&i| {
            if high {
                b.pos[i][axis] + b.radius[i] > hi - depth
            } else {
                b.pos[i][axis] - b.radius[i] < lo + depth
            }
        })
        .map(|i| b.id[i])
        .collect()
}

/// Index of each stable id (ids are dense from 0).
fn id_index(world: &World) -> Vec<usize> {
    let b = world.balls();
    let max = b.id.iter().cloned().max().unwrap_or(0) as usize;
    let mut idx = vec![usize::MAX; max + 1];
    for (i, &id) in b.id.iter().enumerate() {
        idx[id as usize] = i;
    }
    idx
}

fn mean_coord(world: &World, idx: &[usize], set: &[u32], axis: usize) -> f64 {
    let b = world.balls();
    let (mut s, mut n) = (0.0, 0usize);
    for &id in set {
        let i = idx.get(id as usize).copied().unwrap_or(usize::MAX);
        if i != usize::MAX {
            s += b.pos[i][axis];
            n += 1;
        }
    }
    s / n.max(1) as f64
}

/// New cracks since `from`, converted.
fn take_cracks(
    world: &World,
    from: &mut usize,
    out: &mut Vec<CrackRecord>,
    counts: &mut CrackCounts,
) {
    let all = world.cracks();
    for c in &all[*from..] {
        let tensile = matches!(c.mode, crate::dem::CrackMode::Tension);
        if tensile {
            counts.tension += 1
        } else {
            counts.shear += 1
        }
        out.push(CrackRecord {
            position_m: [c.position[0], c.position[1], c.position[2]],
            normal: [c.normal[0], c.normal[1], c.normal[2]],
            tensile,
            radius_m: c.radius_m,
            strain: c.strain,
            step: c.step,
        });
    }
    *from = all.len();
}

/// The axial strain at which a test is expected to stop, for the progress bar only: bonds
/// fail near σ̄c/Ec, confinement carries the peak further. (σ̄c + 2.5·σ3)/Ec matches the
/// default UCS (Table 4 ends near 3.4e-3: 18,400 steps at L/Dmin 15, 2e-7 per step) and the
/// triaxial peaks of README's table (the strain about doubles from σ3 = 0 to 1.64 MPa).
pub fn expected_end_strain(params: &MicroParams, test: &TestSpec) -> f64 {
    let (_, s3) = test.lateral_stresses_pa();
    (params.bond_tensile_mean_pa + 2.5 * s3) / params.contact_modulus_pa
}

/// Progress of an axial stage in steps. Its length is the steps to the expected end
/// strain (the step cap would put the ETA far off), stretched when a test runs past it.
struct StrainBar {
    pb: indicatif::ProgressBar,
    rate: f64,
    cap: u64,
}

impl StrainBar {
    fn new(show: bool, expect: f64, max_strain: f64, rate: f64, name: &str) -> StrainBar {
        let cap = (max_strain / rate) as u64;
        let len = ((expect.min(max_strain) / rate) as u64).clamp(1, cap.max(1));
        let pb = if show {
            crate::progress::bar(len, name)
        } else {
            indicatif::ProgressBar::hidden()
        };
        StrainBar { pb, rate, cap }
    }
    fn set(&self, strain: f64) {
        let pos = (strain / self.rate).max(0.0) as u64;
        let len = self.pb.length().unwrap_or(1);
        if pos * 10 > len * 9 && len < self.cap {
            self.pb.set_length((pos * 5 / 4).min(self.cap));
        }
        self.pb.set_position(pos);
    }
    fn finish_and_clear(&self) {
        self.pb.finish_and_clear();
    }
}

/// UCS, triaxial and true-triaxial tests on a cube.
fn compression(
    sp: &mut Specimen,
    sample: &SampleSpec,
    test: &TestSpec,
    opts: &RunOptions,
    expect: f64,
) -> Result<Run> {
    let rate = opts.strain_per_step_for(sample);
    let record_every = opts.record_every_for(rate);
    let w = sp.walls;
    let world = &mut sp.world;
    world.prepare()?;
    let (_, s3) = test.lateral_stresses_pa();
    let steps0 = world.steps();
    let budget = opts.max_steps;
    lateral_stage(world, &w, test, opts, rate)?;

    // Axial stage references.
    world.prepare()?;
    let dt = world.dt_s();
    let h0 = sep(world, w[4], w[5], 2);
    let speed = 0.5 * rate * h0 / dt;
    let schedule = Schedule::new(opts, record_every, speed);
    let mut stage = if opts.fast_elastic_factor > 1.0 {
        Stage::Fast
    } else {
        Stage::Set
    };
    schedule.set(world, &w, stage);
    let bonds0 = world.num_bonds().max(1);
    let gauges = Gauges::new(world, &w, !matches!(test, TestSpec::Ucs), opts, h0);

    let mut rule = StopRule::new(opts.stop_fraction, opts.max_axial_strain, 1e-4);
    let mut curve = vec![];
    let mut cracks = vec![];
    let mut counts = CrackCounts::default();
    let mut seen = world.cracks().len();
    let pb = StrainBar::new(
        opts.progress,
        expect,
        opts.max_axial_strain,
        rate,
        test.name(),
    );
    let mut vtk = VtkFrames::new(opts, test);
    let mut elastic_chord = 0.0;
    let three_stage = opts.mid_rate() > 1.0;
    let stop;
    loop {
        take_cracks(world, &mut seen, &mut cracks, &mut counts);
        let p = gauges.point(world, &w, world.steps() - steps0, &counts);
        let ez = p.axial_strain;
        curve.push(p);
        pb.set(ez);
        vtk.maybe(world, ez, false)?;
        match rule.feed(ez, p.axial_stress_pa, counts.tension + counts.shear) {
            StopVerdict::PostPeakDrop => {
                stop = StopReason::PostPeakDrop;
                break;
            }
            StopVerdict::StrainLimit => {
                stop = StopReason::StrainLimit;
                break;
            }
            StopVerdict::Continue => {}
        }
        if world.steps() - steps0 >= budget {
            stop = StopReason::StepLimit;
            break;
        }
        let next = next_stage(
            stage,
            &curve,
            bonds0,
            three_stage && s3 > 0.0,
            &mut elastic_chord,
        );
        if next != stage {
            stage = next;
            schedule.set(world, &w, stage);
        }
        world.set_strain_tag(ez);
        world.cycle(schedule.run(stage).0)?;
    }
    pb.finish_and_clear();
    let last = curve.last().map_or(0.0, |p| p.axial_strain);
    vtk.maybe(world, last, true)?;
    Ok(Run {
        curve,
        cracks,
        stop,
        steps: world.steps() - steps0,
        dt_s: dt,
        platen_speed_m_s: speed,
        brazilian: false,
        vtk_files: vtk.files,
    })
}

/// The stages before the axial one: confined, hydrostatic to σ3, then σ1 = σ2 raised to σ2;
/// unconfined, the lateral faces freed and the platens seated.
fn lateral_stage(
    world: &mut World,
    w: &[usize; 6],
    test: &TestSpec,
    opts: &RunOptions,
    rate: f64,
) -> Result<()> {
    let (s2, s3) = test.lateral_stresses_pa();
    let dt = world.dt_s();
    let h_init = sep(world, w[4], w[5], 2);
    let vmax = 20.0 * rate * h_init / dt;
    let budget = opts.max_steps;
    if !matches!(test, TestSpec::Ucs) {
        servo(world, w, s3, opts.servo_chi, vmax);
        let targets: Vec<(usize, f64)> = w.iter().map(|&i| (i, s3)).collect();
        converge(world, &targets, budget / 4, "hydrostatic stage to σ3")?;
        if s2 > s3 {
            servo(world, &[w[2], w[3], w[4], w[5]], s2, opts.servo_chi, vmax);
            let mut targets: Vec<(usize, f64)> = vec![(w[0], s3), (w[1], s3)];
            targets.extend([w[2], w[3], w[4], w[5]].map(|i| (i, s2)));
            // Half the budget: with σ3 = 0 the x faces are free and a specimen near its
            // biaxial strength settles slowly (σ2 = 4.512 MPa, L/Dmin 10, seed 3: 75,650
            // steps, where a quarter of the campaign's budget, 75,000, failed it).
            converge(world, &targets, budget / 2, "raising σ1 = σ2 to σ2")?;
        }
    } else {
        for &i in &w[0..4] {
            world.disable_wall(i);
        }
        if opts.seat_stress_pa > 0.0 {
            let seat = opts.seat_stress_pa;
            servo(world, &w[4..6], seat, opts.servo_chi, vmax);
            converge(
                world,
                &[(w[4], seat), (w[5], seat)],
                budget / 4,
                "seating the platens",
            )?;
        }
    }
    Ok(())
}

/// The loading-rate schedule of the axial stage: (steps per curve point, platen speed) of
/// each stage. Curve points keep their strain spacing in every stage: a stage k times
/// faster records every record_every / k steps.
struct Schedule {
    fast: (u64, f64),
    mid: (u64, f64),
    set: (u64, f64),
}

impl Schedule {
    fn new(opts: &RunOptions, record_every: u64, speed: f64) -> Schedule {
        let stage_of = |factor: f64| {
            let every = ((record_every as f64 / factor).round() as u64).max(1);
            (every, speed * record_every as f64 / every as f64)
        };
        Schedule {
            fast: stage_of(opts.fast_elastic_factor),
            mid: stage_of(opts.mid_rate()),
            set: (record_every, speed),
        }
    }

    fn run(&self, stage: Stage) -> (u64, f64) {
        match stage {
            Stage::Fast => self.fast,
            Stage::Mid => self.mid,
            Stage::Set => self.set,
        }
    }

    /// Drive both platens at the stage's speed.
    fn set(&self, world: &mut World, w: &[usize; 6], stage: Stage) {
        for &i in &w[4..6] {
            world.walls_mut()[i].control = WallControl::Velocity {
                speed_m_s: self.run(stage).1,
            };
        }
    }
}

/// The rate stage after the curve's latest point. `bent_to_mid`: a fast stage that ends on
/// the bend goes on to the middle stage (three stages, σ3 > 0), whose reference chord it
/// sets.
fn next_stage(
    stage: Stage,
    curve: &[CurvePoint],
    bonds0: usize,
    bent_to_mid: bool,
    elastic_chord: &mut f64,
) -> Stage {
    match stage {
        Stage::Fast => match fast_end(curve, bonds0) {
            None => Stage::Fast,
            // The curve bent under σ3 > 0: damage spreads over a long hardening, and
            // the middle stage measures the chord against the fast stage's (elastic)
            // median.
            Some(FastEnd::Bent) if bent_to_mid => {
                *elastic_chord = median_chord(curve);
                Stage::Mid
            }
            // Bonds breaking while the curve is still straight mean a brittle sample near
            // its peak (at L/Dmin 9 a middle stage there ran into the peak at 4× the
            // rate and read it 12 % low), and without σ3 the curve bends only just
            // before the peak (UCS at L/Dmin 30: the middle stage ran to the peak,
            // +3.3 % against the constant rate): straight to the set rate.
            Some(_) => Stage::Set,
        },
        Stage::Mid if leave_mid(curve, *elastic_chord) => Stage::Set,
        s => s,
    }
}

/// How the axial stage reads strains and stresses: confined, from the walls; unconfined,
/// from the balls of the free lateral faces and the ball extent; the measurement sphere
/// and the core's balls in both.
struct Gauges {
    confined: bool,
    h0: f64,
    /// The four lateral face sets (x low, x high, y low, y high) of an unconfined test.
    faces: Option<[Vec<u32>; 4]>,
    wx0: f64,
    wy0: f64,
    /// Loaded area of an unconfined test, m².
    area0: f64,
    centre_xy: [f64; 2],
    sphere_r: f64,
    core: Option<CoreStrain>,
}

impl Gauges {
    fn new(world: &World, w: &[usize; 6], confined: bool, opts: &RunOptions, h0: f64) -> Gauges {
        let rmin = sp_rmin(world);
        let (faces, wx0, wy0, area0) = if confined {
            (
                None,
                sep(world, w[0], w[1], 0),
                sep(world, w[2], w[3], 1),
                0.0,
            )
        } else {
            let depth = 2.0 * rmin;
            let sets = [
                face_set(world, 0, false, depth),
                face_set(world, 0, true, depth),
                face_set(world, 1, false, depth),
                face_set(world, 1, true, depth),
            ];
            let idx = id_index(world);
            let wx0 = mean_coord(world, &idx, &sets[1], 0) - mean_coord(world, &idx, &sets[0], 0);
            let wy0 = mean_coord(world, &idx, &sets[3], 1) - mean_coord(world, &idx, &sets[2], 1);
            let (xl, xh) = ball_extent(world, 0);
            let (yl, yh) = ball_extent(world, 1);
            (Some(sets), wx0, wy0, (xh - xl) * (yh - yl))
        };
        let centre_xy = if confined {
            [
                0.5 * (world.walls()[w[0]].point[0] + world.walls()[w[1]].point[0]),
                0.5 * (world.walls()[w[2]].point[1] + world.walls()[w[3]].point[1]),
            ]
        } else {
            let (xl, xh) = ball_extent(world, 0);
            let (yl, yh) = ball_extent(world, 1);
            [0.5 * (xl + xh), 0.5 * (yl + yh)]
        };
        Gauges {
            confined,
            h0,
            faces,
            wx0,
            wy0,
            area0,
            centre_xy,
            sphere_r: opts.sphere_radius_fraction * 0.5 * h0.min(wx0).min(wy0),
            core: CoreStrain::new(world, CORE_DEPTH_DMIN * 2.0 * rmin),
        }
    }

    /// The curve point of the world as it stands, `step` steps into the test.
    fn point(&self, world: &World, w: &[usize; 6], step: u64, counts: &CrackCounts) -> CurvePoint {
        let (confined, h0, wx0, wy0) = (self.confined, self.h0, self.wx0, self.wy0);
        let h = sep(world, w[4], w[5], 2);
        let ez = (h0 - h) / h0;
        let (ex, ey) = match &self.faces {
            None => (
                (wx0 - sep(world, w[0], w[1], 0)) / wx0,
                (wy0 - sep(world, w[2], w[3], 1)) / wy0,
            ),
            Some(sets) => {
                let idx = id_index(world);
                let wx =
                    mean_coord(world, &idx, &sets[1], 0) - mean_coord(world, &idx, &sets[0], 0);
                let wy =
                    mean_coord(world, &idx, &sets[3], 1) - mean_coord(world, &idx, &sets[2], 1);
                ((wx0 - wx) / wx0, (wy0 - wy) / wy0)
            }
        };
        let (ax, ay) = if confined {
            (sep(world, w[0], w[1], 0), sep(world, w[2], w[3], 1))
        } else {
            (0.0, 0.0)
        };
        let area = if confined { ax * ay } else { self.area0 };
        let fz = 0.5 * (world.wall_force_n(w[4]) + world.wall_force_n(w[5]));
        let (sx, sy) = if confined {
            (
                0.5 * (world.wall_force_n(w[0]) + world.wall_force_n(w[1])) / (ay * h),
                0.5 * (world.wall_force_n(w[2]) + world.wall_force_n(w[3])) / (ax * h),
            )
        } else {
            (0.0, 0.0)
        };
        let zc = 0.5 * (world.walls()[w[4]].point[2] + world.walls()[w[5]].point[2]);
        let m = world.sphere_stress_pa(
            crate::dem::Vec3::new(self.centre_xy[0], self.centre_xy[1], zc),
            self.sphere_r,
        );
        CurvePoint {
            step,
            axial_strain: ez,
            strain_x: ex,
            strain_y: ey,
            lateral_strain: 0.5 * (ex + ey),
            axial_stress_pa: fz / area,
            stress_x_pa: sx,
            stress_y_pa: sy,
            sphere_axial_pa: m[(2, 2)],
            sphere_x_pa: m[(0, 0)],
            sphere_y_pa: m[(1, 1)],
            cracks_tension: counts.tension,
            cracks_shear: counts.shear,
            platen_force_n: fz,
            core_strain: self.core.as_ref().map_or([0.0; 3], |c| c.strains(world)),
        }
    }
}

/// The fast stage of the rate schedule ends when the chord modulus over the last
/// `FAST_WINDOW` curve points falls below `FAST_TANGENT_DROP` of a reference chord (the
/// curve bends: damage has begun), or when more than `FAST_CRACK_FRACTION` of the bonds
/// have broken, whichever comes first. Windows that start within the first `FAST_WINDOW`
/// points do not count: the platens start at full speed, and the inertial overshoot of
/// the first points (0.11 MPa after 50 steps where the quasi-static line has 0.07 at
/// L/Dmin 12, ×4) would end the stage before it began. The reference is the median chord
/// of the stage, not the largest: the platens' start rings for 15–26 points (one-point
/// chords with a period of about 3), the largest 5-point chord is a ringing one, and its
/// excess grows with the sample (2.611 against a settled 2.38 GPa at L/Dmin 59.3, where an
/// ordinary chord 10 % below it ended the stage at 23 % of the peak stress;
/// docs/virtual_lab.md).
pub const FAST_WINDOW: usize = 5;
pub const FAST_TANGENT_DROP: f64 = 0.9;
pub const FAST_CRACK_FRACTION: f64 = 0.02;

/// The middle stage (`RunOptions::mid_rate_factor`) follows a fast stage that ended on the
/// bend (not on broken bonds) of a test with σ3 > 0, and ends when the chord modulus falls
/// below this fraction of the fast stage's median chord (the elastic modulus): on the
/// true-triaxial test at L/Dmin 15 that is near 90 % of the peak stress.
pub const MID_TANGENT_DROP: f64 = 0.7;

/// Stages of the loading-rate schedule, in the order run (never back).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    Fast,
    Mid,
    Set,
}

/// Why the fast stage ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FastEnd {
    /// The chord fell below `FAST_TANGENT_DROP` of the reference chord.
    Bent,
    /// More than `FAST_CRACK_FRACTION` of the bonds broke first.
    Cracked,
}

fn fast_end(curve: &[CurvePoint], bonds0: usize) -> Option<FastEnd> {
    let last = curve.last()?;
    if curve.len() > 2 * FAST_WINDOW {
        let e = median_chord(curve);
        if e > 0.0 && last_chord(curve) < FAST_TANGENT_DROP * e {
            return Some(FastEnd::Bent);
        }
    }
    let cracks = (last.cracks_tension + last.cracks_shear) as f64;
    (cracks > FAST_CRACK_FRACTION * bonds0 as f64).then_some(FastEnd::Cracked)
}

#[cfg(test)]
fn leave_fast(curve: &[CurvePoint], bonds0: usize) -> bool {
    fast_end(curve, bonds0).is_some()
}

/// The middle stage ends: the last chord below `MID_TANGENT_DROP` × the fast stage's median.
fn leave_mid(curve: &[CurvePoint], elastic_chord: f64) -> bool {
    last_chord(curve) < MID_TANGENT_DROP * elastic_chord
}

/// Chord modulus (axial stress over axial strain) between two curve points, Pa.
fn chord(a: &CurvePoint, b: &CurvePoint) -> f64 {
    (b.axial_stress_pa - a.axial_stress_pa) / (b.axial_strain - a.axial_strain)
}

/// The chord modulus over the last `FAST_WINDOW` points (NaN while the curve is shorter).
fn last_chord(curve: &[CurvePoint]) -> f64 {
    match curve.len().checked_sub(FAST_WINDOW + 1) {
        Some(a) => chord(&curve[a], &curve[curve.len() - 1]),
        None => f64::NAN,
    }
}

/// The largest `FAST_WINDOW`-point chord of windows that start at or after point
/// `FAST_WINDOW` (0 when there are none): the reference that the start ringing fooled.
#[cfg(test)]
fn largest_chord(curve: &[CurvePoint]) -> f64 {
    chords(curve).fold(0.0, f64::max)
}

/// The finite `FAST_WINDOW`-point chords of windows that start at or after point
/// `FAST_WINDOW`.
fn chords(curve: &[CurvePoint]) -> impl Iterator<Item = f64> + '_ {
    curve
        .get(FAST_WINDOW..)
        .unwrap_or_default()
        .windows(FAST_WINDOW + 1)
        .map(|w| chord(&w[0], &w[FAST_WINDOW]))
        .filter(|e| e.is_finite())
}

/// Median of the `FAST_WINDOW`-point chords of windows that start at or after point
/// `FAST_WINDOW` (0 when there are none).
fn median_chord(curve: &[CurvePoint]) -> f64 {
    let mut c: Vec<f64> = chords(curve).collect();
    if c.is_empty() {
        return 0.0;
    }
    c.sort_by(f64::total_cmp);
    let m = c.len() / 2;
    if c.len() % 2 == 1 {
        c[m]
    } else {
        0.5 * (c[m - 1] + c[m])
    }
}

fn sp_rmin(world: &World) -> f64 {
    world
        .balls()
        .radius
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
}

/// Brazilian stop rule: a drop counts once the platen travel is twice the peak's
/// (local crushing under a platen drops the load briefly; the split drops it for good).
pub const BRAZILIAN_PERSISTENCE: f64 = 1.0;

/// Brazilian test: the disc (axis y) between the z platens.
fn brazilian(
    sp: &mut Specimen,
    sample: &SampleSpec,
    opts: &RunOptions,
    expect: f64,
) -> Result<Run> {
    let SampleShape::Disc {
        diameter_m,
        thickness_m,
    } = sample.shape
    else {
        bail!("the Brazilian test needs a disc sample");
    };
    let (zl, zh) = (sp.walls[4], sp.walls[5]);
    let world = &mut sp.world;
    world.prepare()?;
    let dt = world.dt_s();
    let d0 = sep(world, zl, zh, 2);
    let rate = opts.strain_per_step_for(sample);
    let record_every = opts.record_every_for(rate);
    let speed = 0.5 * rate * d0 / dt;
    for i in [zl, zh] {
        world.walls_mut()[i].control = WallControl::Velocity { speed_m_s: speed };
    }
    let (xl, xh) = ball_extent(world, 0);
    let (yl, yh) = ball_extent(world, 1);
    let centre = crate::dem::Vec3::new(0.5 * (xl + xh), 0.5 * (yl + yh), 0.0);
    let sphere_r = opts.sphere_radius_fraction * 0.5 * thickness_m;
    let steps0 = world.steps();
    let mut rule = StopRule::new(opts.stop_fraction, opts.max_axial_strain, 1e-4)
        .with_persistence(BRAZILIAN_PERSISTENCE);
    let (mut curve, mut cracks, mut counts) = (vec![], vec![], CrackCounts::default());
    let mut seen = world.cracks().len();
    let pb = StrainBar::new(
        opts.progress,
        expect,
        opts.max_axial_strain,
        rate,
        "brazilian",
    );
    let mut vtk = VtkFrames::new(opts, &TestSpec::Brazilian);
    let stop;
    loop {
        let dz = sep(world, zl, zh, 2);
        let e = (d0 - dz) / d0;
        let p_n = 0.5 * (world.wall_force_n(zl) + world.wall_force_n(zh));
        let sigma_t = 2.0 * p_n / (std::f64::consts::PI * diameter_m * thickness_m);
        let mut c = centre;
        c[2] = 0.5 * (world.walls()[zl].point[2] + world.walls()[zh].point[2]);
        let m = world.sphere_stress_pa(c, sphere_r);
        take_cracks(world, &mut seen, &mut cracks, &mut counts);
        let p = CurvePoint {
            step: world.steps() - steps0,
            axial_strain: e,
            strain_x: 0.0,
            strain_y: 0.0,
            lateral_strain: 0.0,
            axial_stress_pa: sigma_t,
            stress_x_pa: 0.0,
            stress_y_pa: 0.0,
            sphere_axial_pa: -m[(0, 0)],
            sphere_x_pa: m[(2, 2)],
            sphere_y_pa: m[(1, 1)],
            cracks_tension: counts.tension,
            cracks_shear: counts.shear,
            platen_force_n: p_n,
            core_strain: [0.0; 3],
        };
        curve.push(p);
        pb.set(e);
        vtk.maybe(world, e, false)?;
        match rule.feed(e, sigma_t, counts.tension + counts.shear) {
            StopVerdict::PostPeakDrop => {
                stop = StopReason::PostPeakDrop;
                break;
            }
            StopVerdict::StrainLimit => {
                stop = StopReason::StrainLimit;
                break;
            }
            StopVerdict::Continue => {}
        }
        if world.steps() - steps0 >= opts.max_steps {
            stop = StopReason::StepLimit;
            break;
        }
        world.set_strain_tag(e);
        world.cycle(record_every)?;
    }
    pb.finish_and_clear();
    let last = curve.last().map_or(0.0, |p| p.axial_strain);
    vtk.maybe(world, last, true)?;
    Ok(Run {
        curve,
        cracks,
        stop,
        steps: world.steps() - steps0,
        dt_s: dt,
        platen_speed_m_s: speed,
        brazilian: true,
        vtk_files: vtk.files,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(strain: f64, stress: f64, cracks: usize) -> CurvePoint {
        CurvePoint {
            step: 0,
            axial_strain: strain,
            strain_x: 0.0,
            strain_y: 0.0,
            lateral_strain: 0.0,
            axial_stress_pa: stress,
            stress_x_pa: 0.0,
            stress_y_pa: 0.0,
            sphere_axial_pa: 0.0,
            sphere_x_pa: 0.0,
            sphere_y_pa: 0.0,
            cracks_tension: cracks,
            cracks_shear: 0,
            platen_force_n: 0.0,
            core_strain: [0.0; 3],
        }
    }

    /// The fast stage lasts while the curve is straight and intact, and ends when the chord
    /// modulus falls 10 % below its largest or 2 % of the bonds have broken.
    #[test]
    fn fast_stage_ends_at_first_damage() {
        let e = 1.6e9;
        let linear: Vec<CurvePoint> = (0..30)
            .map(|k| point(1e-5 * k as f64, e * 1e-5 * k as f64, 0))
            .collect();
        assert!(!leave_fast(&linear, 1000));
        assert!(!leave_fast(&linear[..3], 1000));
        // Softening: the last 5 points at 85 % of the modulus.
        let mut soft = linear.clone();
        for _ in 0..5 {
            let p = *soft.last().unwrap();
            soft.push(point(
                p.axial_strain + 1e-5,
                p.axial_stress_pa + 0.85 * e * 1e-5,
                0,
            ));
        }
        assert_eq!(fast_end(&soft, 1000), Some(FastEnd::Bent));
        // At 95 % it stays fast.
        let mut mild = linear.clone();
        for _ in 0..5 {
            let p = *mild.last().unwrap();
            mild.push(point(
                p.axial_strain + 1e-5,
                p.axial_stress_pa + 0.95 * e * 1e-5,
                0,
            ));
        }
        assert!(!leave_fast(&mild, 1000));
        // 21 of 1000 bonds broken on a straight curve.
        let mut cracked = linear.clone();
        cracked.last_mut().unwrap().cracks_tension = 21;
        // Broken bonds on a straight curve end the stage without a middle one.
        assert_eq!(fast_end(&cracked, 1000), Some(FastEnd::Cracked));
        cracked.last_mut().unwrap().cracks_tension = 20;
        assert!(!leave_fast(&cracked, 1000));
        // An overshoot at the start (the platens' first steps) is not the modulus to fall from.
        // (The ×4 curve at L/Dmin 12: the chord from the overshoot is 88 % of the first.)
        let mut start = linear.clone();
        start[1].axial_stress_pa *= 1.6;
        for n in [7, 12, start.len()] {
            assert!(!leave_fast(&start[..n], 1000), "{n} points");
        }
    }

    /// The platens' start rings: one-point chords up to +40 / −75 % with a period of 3
    /// points, dying out over 25 points. A 5-point chord does not cancel that period: the
    /// largest is then 8 % or more above the modulus (as at L/Dmin 59.3), and an ordinary
    /// chord 7 % below the modulus must not end the stage; a 15 % drop must.
    #[test]
    fn the_start_ringing_does_not_end_the_fast_stage() {
        let e = 2.4e9;
        let h = 1e-5;
        let ring = |tail: &[f64]| {
            let mut c = vec![point(0.0, 0.0, 0)];
            for k in 1..40 + tail.len() {
                let a = if k < 25 {
                    1.5 * [0.25, 0.25, -0.5][k % 3] * (1.0 - k as f64 / 25.0)
                } else {
                    0.0
                };
                let f = tail.get(k.wrapping_sub(40)).copied().unwrap_or(1.0 + a);
                let p = *c.last().unwrap();
                c.push(point(p.axial_strain + h, p.axial_stress_pa + f * e * h, 0));
            }
            c
        };
        let c = ring(&[]);
        let largest = largest_chord(&c);
        assert!(largest > 1.08 * e, "{largest}");
        for n in 2 * FAST_WINDOW + 1..=c.len() {
            assert!(!leave_fast(&c[..n], 1000), "{n} points");
        }
        assert!(!leave_fast(&ring(&[0.93; 5]), 1000));
        assert!(leave_fast(&ring(&[0.85; 5]), 1000));
        assert!((median_chord(&c) / e - 1.0).abs() < 0.01);
        // The largest chord as the reference would end the stage there.
        let ordinary = ring(&[0.93; 5]);
        assert!(last_chord(&ordinary) < FAST_TANGENT_DROP * largest_chord(&ordinary));
    }

    /// The middle stage lasts while the chord modulus stays above MID_TANGENT_DROP (70 %)
    /// of the fast stage's: through the first softening that ends the fast stage, not to
    /// the peak.
    #[test]
    fn middle_stage_ends_near_the_peak() {
        let e = 1.6e9;
        let linear: Vec<CurvePoint> = (0..30)
            .map(|k| point(1e-5 * k as f64, e * 1e-5 * k as f64, 0))
            .collect();
        let bend = |frac: f64| {
            let mut c = linear.clone();
            for _ in 0..5 {
                let p = *c.last().unwrap();
                c.push(point(
                    p.axial_strain + 1e-5,
                    p.axial_stress_pa + frac * e * 1e-5,
                    0,
                ));
            }
            c
        };
        let elastic = median_chord(&linear);
        assert!((elastic / e - 1.0).abs() < 1e-9, "{elastic}");
        assert!(leave_fast(&bend(0.85), 1000));
        assert!(!leave_mid(&bend(0.85), elastic));
        assert!(!leave_mid(&bend(0.75), elastic));
        assert!(leave_mid(&bend(0.65), elastic));
        assert!(leave_mid(&bend(-0.1), elastic));
    }
}

//! Gapped contacts against their closed form: no force until the gap g has closed, then
//! kn·(U − g) with kn = 4·Ec·R̃, shear slip at μ·Fn; never bonded; the installed share and
//! gap sizes follow the parameters; an undamped bounce keeps its energy; a sample with
//! gapped contacts is bit-identical on 1 and 2 threads.

mod support;

use support::hold;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rockfit::dem::{LawKind, SimSettings, Vec3, WallControl, World};
use rockfit::params::MicroParams;

const R: f64 = 1.0e-3;
const DT: f64 = 1e-7;

fn gapped_pair(max_ratio: f64) -> (World, f64) {
    let mut p = MicroParams::default();
    p.local_damping = 0.0;
    p.bond_gap_ratio = 1e-9;
    let settings = SimSettings {
        fixed_dt_s: Some(DT),
        ..Default::default()
    };
    let mut w = World::new(p, settings);
    w.add_ball(Vec3::zeros(), R);
    w.add_ball(Vec3::new(2.0 * R, 0.0, 0.0), R);
    assert_eq!(w.add_gapped_contacts(9, 1.0, max_ratio), 1);
    assert_eq!(w.bond_contacts(42), 0, "a gapped pair is left unbonded");
    assert_eq!(w.num_bonds(), 0);
    let b = &w.records()[0];
    assert_eq!(b.kind, LawKind::Gapped);
    let gap = 2.0 * R - b.d0_m;
    assert!(gap > 0.0 && gap <= max_ratio * R, "gap {gap}");
    (w, gap)
}

#[test]
fn no_force_until_the_gap_closes_then_kn_times_overlap_minus_gap() {
    let (mut w, gap) = gapped_pair(0.01);
    let kn = 4.0 * w.params().contact_modulus_pa * R;
    for frac in [0.0, 0.3, 0.9, 0.999, 1.001, 1.5, 3.0] {
        let u = frac * gap;
        hold(
            &mut w,
            Vec3::new(2.0 * R - u, 0.0, 0.0),
            Vec3::zeros(),
            Vec3::zeros(),
        );
        w.step().unwrap();
        let f = w.balls().force[1].x;
        let expect = kn * (u - gap).max(0.0);
        assert!(
            (f - expect).abs() <= 1e-6 * kn * gap,
            "U = {frac}·g: force {f}, expected {expect}"
        );
        // Counted as a contact exactly while it carries force.
        assert_eq!(w.num_contacts(), usize::from(frac > 1.0), "U = {frac}·g");
    }
    // Apart: nothing, and no tension.
    hold(
        &mut w,
        Vec3::new(2.0 * R + 1e-7, 0.0, 0.0),
        Vec3::zeros(),
        Vec3::zeros(),
    );
    w.step().unwrap();
    assert_eq!(w.balls().force[1], Vec3::zeros());
}

#[test]
fn closed_gapped_contact_slips_at_mu_fn() {
    let (mut w, gap) = gapped_pair(0.01);
    let kn = 4.0 * w.params().contact_modulus_pa * R;
    let ks = kn / w.params().contact_stiffness_ratio;
    let mu = w.params().friction;
    let u = gap + 1e-7;
    let x2 = Vec3::new(2.0 * R - u, 0.0, 0.0);
    let v = 1e-2;
    let fn_ = kn * (u - gap);
    let stick = (mu * fn_ / (ks * v * DT)) as u64;
    for k in 1..=2 * stick {
        hold(&mut w, x2, Vec3::new(0.0, v, 0.0), Vec3::zeros());
        w.step().unwrap();
        let fs = -w.balls().force[1].y;
        let expect = (ks * v * DT * k as f64).min(mu * fn_);
        assert!(
            (fs - expect).abs() <= 1e-6 * mu * fn_,
            "step {k}: {fs} vs {expect}"
        );
    }
}

#[test]
fn installed_share_and_gap_sizes_follow_the_parameters() {
    let build = |fraction: f64| {
        let mut p = MicroParams::default();
        p.bond_gap_ratio = 0.1;
        let mut w = World::new(p, SimSettings::default());
        for i in 0..10 {
            for j in 0..10 {
                for k in 0..10 {
                    w.add_ball(Vec3::new(i as f64, j as f64, k as f64) * 2.0 * R, R);
                }
            }
        }
        let gapped = w.add_gapped_contacts(5, fraction, 0.02);
        let bonded = w.bond_contacts(7);
        (w, gapped, bonded)
    };
    let n = 3 * 9 * 10 * 10;
    let (_, g0, b0) = build(0.0);
    assert_eq!((g0, b0), (0, n), "off: every contact bonded");
    let f = 0.3;
    let (w, g, b) = build(f);
    assert_eq!(g + b, n, "every contact is either gapped or bonded");
    let sd = (n as f64 * f * (1.0 - f)).sqrt();
    assert!(
        (g as f64 - f * n as f64).abs() < 4.0 * sd,
        "{g} of {n} gapped"
    );
    // Gaps uniform in [0, 0.02·R̃]: mean 0.01·R̃ within 4 standard errors.
    let gaps: Vec<f64> = w
        .records()
        .iter()
        .filter(|b| b.kind == LawKind::Gapped)
        .map(|b| 2.0 * R - b.d0_m)
        .collect();
    assert!(gaps.iter().all(|&x| (0.0..=0.02 * R).contains(&x)));
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    let se = 0.02 * R / 12f64.sqrt() / (gaps.len() as f64).sqrt();
    assert!((mean - 0.01 * R).abs() < 4.0 * se, "mean gap {mean}");
    assert_eq!(w.num_bonds(), b);
}

#[test]
fn undamped_bounce_through_a_gap_keeps_its_energy() {
    let (mut w, gap) = gapped_pair(0.01);
    let mut s = w.settings().clone();
    s.fixed_dt_s = Some(1e-8);
    w.set_settings(s);
    // Ball 2 starts half a gap short of closure and approaches at v.
    let v = 0.05;
    let b = w.balls_mut();
    b.pos[1] = Vec3::new(2.0 * R - 0.5 * gap, 0.0, 0.0);
    b.vel[1] = Vec3::new(-v, 0.0, 0.0);
    let ke0 = w.kinetic_energy_j();
    let mut max_se: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        w.step().unwrap();
        let se = w.strain_energy_j();
        max_se = max_se.max(se);
        // Leapfrog velocities lag by half a step: compare within the step's work.
        worst = worst.max((w.kinetic_energy_j() + se - ke0).abs() / ke0);
        if w.balls().vel[1].x > 0.0 && w.balls().pos[1].x > 2.0 * R - 0.5 * gap {
            break;
        }
    }
    assert!(max_se > 0.5 * ke0, "the gap closed and the contact loaded");
    let ke1 = w.kinetic_energy_j();
    assert!(
        (ke1 - ke0).abs() < 1e-3 * ke0,
        "elastic bounce: KE {ke1} vs {ke0}"
    );
    assert!(worst < 0.05, "energy error during contact {worst}");
}

#[test]
fn gapped_sample_is_bit_identical_on_one_and_two_threads() {
    let mut p = MicroParams::default();
    p.bond_tensile_mean_pa = 2e5;
    p.bond_shear_mean_pa = 2e5;
    p.bond_tensile_std_pa = 5e4;
    p.bond_shear_std_pa = 5e4;
    p.bond_gap_ratio = 0.1;
    // A jittered lattice as support::dem::bonded_lattice, gapped before bonding.
    let mut w0 = World::new(p, SimSettings::default());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let m = 9;
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                let jit = Vec3::new(
                    rng.gen_range(-0.05..0.05),
                    rng.gen_range(-0.05..0.05),
                    rng.gen_range(-0.05..0.05),
                ) * R;
                let c = Vec3::new(i as f64, j as f64, k as f64) * 2.0 * R + Vec3::repeat(R) + jit;
                w0.add_ball(c, R * rng.gen_range(0.95..1.05));
            }
        }
    }
    let ids = w0.add_box_walls(Vec3::zeros(), Vec3::repeat(m as f64 * 2.0 * R));
    let gapped = w0.add_gapped_contacts(3, 0.3, 0.05);
    let bonded = w0.bond_contacts(5);
    assert!(
        gapped > 300 && bonded > 1000,
        "{gapped} gapped, {bonded} bonded"
    );
    for &k in &ids[4..] {
        w0.walls_mut()[k].control = WallControl::Velocity { speed_m_s: 0.05 };
    }
    w0.reorder_spatially();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut w = w0.clone();
        pool.install(|| w.cycle(400)).unwrap();
        w
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.balls().pos, b.balls().pos);
    assert_eq!(a.balls().angvel, b.balls().angvel);
    assert_eq!(a.records(), b.records());
    assert_eq!(a.cracks(), b.cracks());
}

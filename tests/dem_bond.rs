//! Two bonded balls against the closed forms of the parallel bond: axial k̄n·A, shear k̄s·A,
//! twist k̄s·J, bending k̄n·I; breakage exactly when the rim stress reaches the drawn strength,
//! in the right mode, with the crack logged; afterwards an ordinary frictional contact.
//! Also the contact bond: stiffness kn, tensile break at σ̄c·π·min(R)².

mod support;

use support::hold;

use std::f64::consts::PI;

use rockfit::dem::{CrackMode, SimSettings, Vec3, World};
use rockfit::params::{LawKind, MicroParams};

const R: f64 = 1.0e-3;
const DT: f64 = 1e-7;

fn bonded_pair(mut p: MicroParams) -> World {
    p.local_damping = 0.0;
    p.bond_gap_ratio = 1e-9; // touching exactly (U = 0) counts as bonded
    let settings = SimSettings {
        fixed_dt_s: Some(DT),
        ..Default::default()
    };
    let mut w = World::new(p, settings);
    w.add_ball(Vec3::zeros(), R);
    w.add_ball(Vec3::new(2.0 * R, 0.0, 0.0), R);
    assert_eq!(w.bond_contacts(42), 1);
    assert_eq!(w.num_bonds(), 1);
    w
}

struct Props {
    kn: f64,
    ks: f64,
    a: f64,
    i: f64,
    j: f64,
}

fn props(p: &MicroParams) -> Props {
    let rb = p.bond_radius_multiplier * R;
    let kn = p.bond_modulus_pa / (2.0 * R);
    Props {
        kn,
        ks: kn / p.bond_stiffness_ratio,
        a: PI * rb * rb,
        i: PI * rb.powi(4) / 4.0,
        j: PI * rb.powi(4) / 2.0,
    }
}

fn strong() -> MicroParams {
    let mut p = MicroParams::default();
    p.bond_tensile_mean_pa = 1e12;
    p.bond_shear_mean_pa = 1e12;
    p
}

#[test]
fn axial_pull_matches_kn_a() {
    let p = strong();
    let c = props(&p);
    let mut w = bonded_pair(p);
    for delta in [1e-8, 5e-8, 2e-7] {
        hold(
            &mut w,
            Vec3::new(2.0 * R + delta, 0.0, 0.0),
            Vec3::zeros(),
            Vec3::zeros(),
        );
        w.step().unwrap();
        let f = w.balls().force[1].x;
        let expect = -c.kn * c.a * delta;
        assert!(
            (f - expect).abs() < 1e-9 * expect.abs(),
            "pull {delta}: {f} vs {expect}"
        );
        assert!((w.records()[0].fn_n - expect).abs() < 1e-9 * expect.abs());
    }
}

#[test]
fn shear_twist_and_bending_match_ks_a_ks_j_kn_i() {
    let p = strong();
    let c = props(&p);
    let x2 = Vec3::new(2.0 * R, 0.0, 0.0);
    let steps = 200;
    // Shear: ball 2 slides along y at v (contact point velocity v).
    let mut w = bonded_pair(p.clone());
    let v = 1e-3;
    for _ in 0..steps {
        hold(&mut w, x2, Vec3::new(0.0, v, 0.0), Vec3::zeros());
        w.step().unwrap();
    }
    let fs = w.records()[0].fs_n.y;
    let expect = -c.ks * c.a * v * DT * steps as f64;
    assert!(
        (fs - expect).abs() < 1e-9 * expect.abs(),
        "shear {fs} vs {expect}"
    );
    // Twist: ball 2 spins about the bond axis.
    let mut w = bonded_pair(p.clone());
    let om = 1.0;
    for _ in 0..steps {
        hold(&mut w, x2, Vec3::zeros(), Vec3::new(om, 0.0, 0.0));
        w.step().unwrap();
    }
    let mt = w.records()[0].mt_nm;
    let expect = -c.ks * c.j * om * DT * steps as f64;
    assert!(
        (mt - expect).abs() < 1e-9 * expect.abs(),
        "twist {mt} vs {expect}"
    );
    // Bending: ball 2 rotates about z, translating so the contact point does not slide.
    let mut w = bonded_pair(p);
    for _ in 0..steps {
        hold(
            &mut w,
            x2,
            Vec3::new(0.0, om * R, 0.0),
            Vec3::new(0.0, 0.0, om),
        );
        w.step().unwrap();
    }
    let b = &w.records()[0];
    let expect = -c.kn * c.i * om * DT * steps as f64;
    assert!(
        (b.mb_nm.z - expect).abs() < 1e-9 * expect.abs(),
        "bend {} vs {expect}",
        b.mb_nm.z
    );
    assert!(
        b.fs_n.norm() < 1e-9 * expect.abs() / R,
        "pure bending has no shear force"
    );
}

#[test]
fn breaks_in_tension_exactly_at_strength_and_logs_crack() {
    let mut p = MicroParams::default();
    p.bond_shear_mean_pa = 1e12;
    let c = props(&p);
    let mut w = bonded_pair(p);
    let sigma_c = w.records()[0].tensile_strength_pa;
    assert!(sigma_c > 0.0);
    let ddelta = 1e-10;
    let expect_k = (sigma_c / (c.kn * ddelta)).ceil() as u64; // first step with k̄n·δ ≥ σ̄c
    w.set_strain_tag(0.125);
    let mut broke_at = None;
    for k in 1..=expect_k + 10 {
        hold(
            &mut w,
            Vec3::new(2.0 * R + ddelta * k as f64, 0.0, 0.0),
            Vec3::zeros(),
            Vec3::zeros(),
        );
        w.step().unwrap();
        if w.num_bonds() == 0 {
            broke_at = Some(k);
            break;
        }
    }
    assert_eq!(broke_at, Some(expect_k));
    assert_eq!(w.cracks().len(), 1);
    let cr = &w.cracks()[0];
    assert_eq!(cr.mode, CrackMode::Tension);
    assert_eq!(cr.strain, 0.125);
    assert_eq!(cr.balls, [0, 1]);
    assert!((cr.normal - Vec3::x()).norm() < 1e-12);
    assert!((cr.radius_m - R).abs() < 1e-15);
    let gap = ddelta * expect_k as f64;
    assert!(
        (cr.position.x - (R + 0.5 * gap)).abs() < 1e-9 * R,
        "crack at the bond centre: {:?}",
        cr.position
    );
    assert_eq!(
        w.balls().force[1],
        Vec3::zeros(),
        "a broken bond carries nothing"
    );
    // Afterwards an ordinary contact: no tension, compression kn·U.
    let kn = 4.0 * w.params().contact_modulus_pa * R;
    hold(
        &mut w,
        Vec3::new(2.0 * R - 1e-7, 0.0, 0.0),
        Vec3::zeros(),
        Vec3::zeros(),
    );
    w.step().unwrap();
    assert!((w.balls().force[1].x - kn * 1e-7).abs() < 1e-9 * kn * 1e-7);
    assert_eq!(w.cracks().len(), 1);
}

#[test]
fn breaks_in_shear_at_rim_shear_strength() {
    let mut p = MicroParams::default();
    p.bond_tensile_mean_pa = 1e12;
    p.bond_shear_mean_pa = 2e6;
    p.bond_shear_std_pa = 0.5e6;
    let c = props(&p);
    let mut w = bonded_pair(p);
    let tau_c = w.records()[0].shear_strength_pa;
    let v = 1e-3;
    let per_step = c.ks * v * DT; // rim shear stress increment = Δ|F̄s|/A
    let expect_k = (tau_c / per_step).ceil() as u64;
    let x2 = Vec3::new(2.0 * R, 0.0, 0.0);
    let mut broke_at = None;
    for k in 1..=expect_k + 10 {
        hold(&mut w, x2, Vec3::new(0.0, v, 0.0), Vec3::zeros());
        w.step().unwrap();
        if w.num_bonds() == 0 {
            broke_at = Some(k);
            break;
        }
    }
    // Float accumulation of the increments may shift the crossing by one step.
    let k = broke_at.expect("bond should break");
    assert!(
        k.abs_diff(expect_k) <= 1,
        "broke at {k}, expected {expect_k}"
    );
    assert_eq!(w.cracks()[0].mode, CrackMode::Shear);
}

#[test]
fn bending_adds_to_rim_tension() {
    // σmax = −F̄n/A + |M̄b|·R̄/I: under pure bending it breaks in tension.
    let mut p = MicroParams::default();
    p.bond_shear_mean_pa = 1e12;
    let c = props(&p);
    let mut w = bonded_pair(p);
    let sigma_c = w.records()[0].tensile_strength_pa;
    let om = 1.0;
    let per_step = c.kn * c.i * om * DT * R / c.i;
    let expect_k = (sigma_c / per_step).ceil() as u64;
    let x2 = Vec3::new(2.0 * R, 0.0, 0.0);
    let mut broke_at = None;
    for k in 1..=expect_k + 10 {
        hold(
            &mut w,
            x2,
            Vec3::new(0.0, om * R, 0.0),
            Vec3::new(0.0, 0.0, om),
        );
        w.step().unwrap();
        if w.num_bonds() == 0 {
            broke_at = Some(k);
            break;
        }
    }
    let k = broke_at.expect("bond should break");
    assert!(
        k.abs_diff(expect_k) <= 1,
        "broke at {k}, expected {expect_k}"
    );
    assert_eq!(w.cracks()[0].mode, CrackMode::Tension);
}

#[test]
fn contact_bond_pulls_with_kn_and_breaks_at_normal_strength() {
    let mut p = MicroParams::default();
    p.bond_kind = LawKind::Contact;
    p.bond_shear_mean_pa = 1e12;
    let mut w = bonded_pair(p.clone());
    let kn = 4.0 * p.contact_modulus_pa * R;
    let strength_n = w.records()[0].tensile_strength_pa * PI * R * R;
    let dd = 1e-9;
    let expect_k = (strength_n / (kn * dd)).ceil() as u64;
    let mut broke_at = None;
    for k in 1..=expect_k + 10 {
        hold(
            &mut w,
            Vec3::new(2.0 * R + dd * k as f64, 0.0, 0.0),
            Vec3::zeros(),
            Vec3::zeros(),
        );
        w.step().unwrap();
        if w.num_bonds() == 0 {
            broke_at = Some(k);
            break;
        }
        let f = w.balls().force[1].x;
        assert!(
            (f + kn * dd * k as f64).abs() < 1e-9 * kn * dd * k as f64,
            "contact-bond tension"
        );
        assert_eq!(
            w.balls().torque[1],
            Vec3::zeros(),
            "no moment in a contact bond"
        );
    }
    assert_eq!(broke_at, Some(expect_k));
    assert_eq!(w.cracks()[0].mode, CrackMode::Tension);
}

/// The initial-crack extension leaves that fraction of the genesis contacts unbonded (a
/// binomial draw: within 4 standard deviations), and 0 bonds every contact.
#[test]
fn initial_crack_fraction_leaves_that_share_of_contacts_unbonded() {
    let lattice = |fraction: f64| {
        let mut p = MicroParams::default();
        p.bond_gap_ratio = 0.1;
        p.initial_crack_fraction = fraction;
        let mut w = World::new(p, SimSettings::default());
        for i in 0..12 {
            for j in 0..12 {
                for k in 0..12 {
                    w.add_ball(Vec3::new(i as f64, j as f64, k as f64) * 2.0 * R, R);
                }
            }
        }
        w.bond_contacts(7)
    };
    let all = lattice(0.0);
    assert_eq!(
        all,
        3 * 11 * 12 * 12,
        "every face-touching pair of the lattice is bonded"
    );
    let f = 0.3;
    let kept = lattice(f) as f64;
    let n = all as f64;
    let sd = (n * f * (1.0 - f)).sqrt();
    assert!(
        (kept - n * (1.0 - f)).abs() < 4.0 * sd,
        "kept {kept} of {n} bonds with fraction {f}"
    );
    assert_eq!(lattice(1.0), 0);
}

//! Two balls joined by a flat joint against the closed forms of its element sums: axial
//! k̄n·A, shear k̄s·A, bending k̄n·ΣAᵉ(cᵉ·ŷ)², twist k̄s·ΣAᵉ|cᵉ|²; under bending the rim
//! elements break first, each when its own tensile stress reaches σ̄c; a fully broken (or
//! slit) interface is a frictional contact that still resists rotation; an undamped cluster
//! keeps its energy; 1 and 2 threads give the same bits; an interface installed across a gap
//! starts unloaded, and a slit one there carries compression only.

mod support;

use support::hold;

use std::f64::consts::PI;

use rockfit::dem::laws::flat_joint::FlatJointState;
use rockfit::dem::laws::LawState;
use rockfit::dem::{CrackMode, SimSettings, Vec3, World};
use rockfit::params::{LawKind, MicroParams};

const R: f64 = 1.0e-3;
const DT: f64 = 1e-7;

fn fj_params(nr: u32, na: u32) -> MicroParams {
    let mut p = MicroParams::default();
    p.bond_kind = LawKind::FlatJoint;
    p.fj_radial_elements = nr;
    p.fj_angular_elements = na;
    p.bond_tensile_mean_pa = 1e12;
    p.bond_shear_mean_pa = 1e12;
    p
}

fn joined_pair(mut p: MicroParams) -> World {
    p.local_damping = 0.0;
    p.bond_gap_ratio = 1e-9;
    let settings = SimSettings {
        fixed_dt_s: Some(DT),
        ..Default::default()
    };
    let mut w = World::new(p, settings);
    w.add_ball(Vec3::zeros(), R);
    w.add_ball(Vec3::new(2.0 * R, 0.0, 0.0), R);
    assert_eq!(w.bond_contacts(42), 1);
    w
}

fn fj(w: &World) -> &FlatJointState {
    match w.records()[0].state.as_deref() {
        Some(LawState::FlatJoint(s)) => s,
        other => panic!("no flat-joint state: {other:?}"),
    }
}

/// Interface stiffness per area and the element sums, from the elements' own layout.
struct Sums {
    kn: f64,
    ks: f64,
    a: f64,
    /// ΣAᵉ·(cᵉ·ŷ)² and ΣAᵉ·|cᵉ|², m⁴.
    iy: f64,
    j: f64,
}

fn sums(w: &World) -> Sums {
    let p = w.params();
    let kn = p.bond_modulus_pa / (2.0 * R);
    let a = PI * R * R;
    let st = fj(w);
    // The first in-plane axis of a joint along x is ŷ (the axis least aligned with n).
    assert!((st.t1 - Vec3::y()).norm() < 1e-12);
    let iy = st
        .elements
        .iter()
        .map(|e| e.area_fraction * a * (e.x * R).powi(2))
        .sum();
    let j = st
        .elements
        .iter()
        .map(|e| e.area_fraction * a * (e.x * e.x + e.y * e.y) * R * R)
        .sum();
    Sums {
        kn,
        ks: kn / p.bond_stiffness_ratio,
        a,
        iy,
        j,
    }
}

fn near(x: f64, expect: f64, what: &str) {
    assert!(
        (x - expect).abs() <= 1e-9 * expect.abs(),
        "{what}: {x} vs {expect}"
    );
}

#[test]
fn element_layout_sums_to_the_interface() {
    for (nr, na) in [(1, 4), (1, 8), (2, 8), (3, 6)] {
        let w = joined_pair(fj_params(nr, na));
        let st = fj(&w);
        assert_eq!(st.elements.len(), (nr * na) as usize);
        let area: f64 = st.elements.iter().map(|e| e.area_fraction).sum();
        assert!((area - 1.0).abs() < 1e-12, "areas sum to πR̄²: {area}");
        // One ring of Na sectors: centroid at (2/3)·R̄·sin(φ/2)/(φ/2), φ = 2π/Na.
        if nr == 1 {
            let h = PI / na as f64;
            let rho = 2.0 / 3.0 * h.sin() / h;
            for e in &st.elements {
                assert!(((e.x * e.x + e.y * e.y).sqrt() - rho).abs() < 1e-12);
            }
        }
        // Equally spaced sectors: bending is isotropic, ΣAᵉy² = ΣAᵉz² = ΣAᵉ|c|²/2.
        let s = sums(&w);
        near(s.iy, 0.5 * s.j, "isotropic second moment");
    }
}

#[test]
fn axial_shear_twist_and_bending_match_the_element_sums() {
    let p = fj_params(2, 8);
    let x2 = Vec3::new(2.0 * R, 0.0, 0.0);
    // Axial pull: −k̄n·A·δ (all elements bonded).
    let mut w = joined_pair(p.clone());
    let s = sums(&w);
    for delta in [1e-8, 5e-8, 2e-7] {
        hold(&mut w, x2 + Vec3::x() * delta, Vec3::zeros(), Vec3::zeros());
        w.step().unwrap();
        near(w.balls().force[1].x, -s.kn * s.a * delta, "axial force");
        near(w.records()[0].fn_n, -s.kn * s.a * delta, "axial resultant");
    }
    let steps = 200;
    let om = 1.0;
    let ks_total = |k: f64| k * DT * steps as f64;
    // Shear: ball 2 slides along y.
    let mut w = joined_pair(p.clone());
    let v = 1e-3;
    for _ in 0..steps {
        hold(&mut w, x2, Vec3::new(0.0, v, 0.0), Vec3::zeros());
        w.step().unwrap();
    }
    near(w.records()[0].fs_n.y, -s.ks * s.a * ks_total(v), "shear");
    // Twist about the joint's axis: element shear forces, k̄s·ΣAᵉ|cᵉ|².
    let mut w = joined_pair(p.clone());
    for _ in 0..steps {
        hold(&mut w, x2, Vec3::zeros(), Vec3::new(om, 0.0, 0.0));
        w.step().unwrap();
    }
    near(w.records()[0].mt_nm, -s.ks * s.j * ks_total(om), "twist");
    // Bending about z (the contact point does not slide): k̄n·ΣAᵉ(cᵉ·ŷ)².
    let mut w = joined_pair(p);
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
    near(b.mb_nm.z, -s.kn * s.iy * ks_total(om), "bending");
    assert!(b.fs_n.norm() < 1e-9 * s.kn * s.a * R * ks_total(om));
    assert!(b.fn_n.abs() < 1e-9 * s.kn * s.a * R * ks_total(om));
}

#[test]
fn bending_breaks_the_rim_elements_first_each_at_its_strength() {
    let mut p = fj_params(2, 8);
    p.bond_tensile_mean_pa = 2e6;
    p.bond_tensile_std_pa = 0.0;
    let mut w = joined_pair(p);
    let s = sums(&w);
    let sigma_c = w.records()[0].tensile_strength_pa;
    let om = 1.0;
    // Bending about z opens the elements with cᵉ·ŷ < 0 by −ω·Δt·(cᵉ·ŷ) per step; an element
    // breaks in the first step with k̄n·opening ≥ σ̄c.
    let elements = fj(&w).elements.clone();
    let expect_step = |x: f64| (sigma_c / (s.kn * om * DT * -x * R)).ceil() as u64;
    let mut order: Vec<(u64, usize)> = elements
        .iter()
        .enumerate()
        .filter(|(_, e)| e.x < 0.0)
        .map(|(k, e)| (expect_step(e.x), k))
        .collect();
    order.sort();
    let x2 = Vec3::new(2.0 * R, 0.0, 0.0);
    let last = order.last().unwrap().0;
    let mut broke_at = vec![None; elements.len()];
    for k in 1..=last + 5 {
        hold(
            &mut w,
            x2,
            Vec3::new(0.0, om * R, 0.0),
            Vec3::new(0.0, 0.0, om),
        );
        w.step().unwrap();
        for (e, b) in fj(&w).elements.iter().zip(broke_at.iter_mut()) {
            if !e.bonded && b.is_none() {
                *b = Some(k);
            }
        }
    }
    for &(expect, e) in &order {
        let k = broke_at[e].unwrap_or_else(|| panic!("element {e} should break"));
        assert!(
            k.abs_diff(expect) <= 1,
            "element {e} broke at {k}, expected {expect}"
        );
    }
    // The outer ring's most-opened pair goes first, before any inner element.
    let first = order[0].0;
    let outer = |e: usize| e >= 8;
    for (e, b) in broke_at.iter().enumerate() {
        if let Some(k) = b {
            if *k <= first + 1 {
                assert!(outer(e), "inner element {e} broke with the rim ones");
            }
        }
    }
    // Elements on the compressed side never break; each break is a tension crack.
    for (e, el) in elements.iter().enumerate() {
        if el.x > 0.0 {
            assert!(broke_at[e].is_none(), "compressed element {e} broke");
        }
    }
    assert!(!w.cracks().is_empty());
    assert!(w.cracks().iter().all(|c| c.mode == CrackMode::Tension));
    // Half the elements still bonded: the joint still counts as a bond.
    assert_eq!(w.num_bonds(), 1);
}

#[test]
fn broken_or_slit_interface_is_frictional_and_resists_rotation() {
    // A joint pulled apart until every element broke behaves as a slit one.
    let mut p = fj_params(1, 8);
    p.bond_tensile_mean_pa = 1e5;
    p.bond_tensile_std_pa = 0.0;
    let mut broken = joined_pair(p.clone());
    let x2 = Vec3::new(2.0 * R, 0.0, 0.0);
    hold(
        &mut broken,
        x2 + Vec3::x() * 1e-6,
        Vec3::zeros(),
        Vec3::zeros(),
    );
    broken.step().unwrap();
    assert_eq!(fj(&broken).bonded_elements(), 0);
    assert_eq!(broken.num_bonds(), 0);
    assert_eq!(broken.balls().force[1], Vec3::zeros());
    let mut p_slit = fj_params(1, 8);
    p_slit.fj_slit_fraction = 1.0;
    let slit = joined_pair(p_slit);
    assert_eq!(fj(&slit).bonded_elements(), 0);
    for mut w in [broken, slit] {
        let s = sums(&w);
        let mu = w.params().friction;
        // No tension.
        hold(&mut w, x2 + Vec3::x() * 1e-8, Vec3::zeros(), Vec3::zeros());
        w.step().unwrap();
        assert_eq!(w.balls().force[1], Vec3::zeros());
        // Compression k̄n·A·δ.
        let delta = 1e-7;
        let xc = x2 - Vec3::x() * delta;
        hold(&mut w, xc, Vec3::zeros(), Vec3::zeros());
        w.step().unwrap();
        let fn_ = s.kn * s.a * delta;
        near(w.balls().force[1].x, fn_, "compression");
        // Rotation resisted while every element stays closed: k̄n·ΣAᵉ(cᵉ·ŷ)² as when bonded.
        let om = 1.0;
        let steps = 50; // |θ·c| = 5e-6·0.6 R < δ: all stay closed
        for _ in 0..steps {
            hold(
                &mut w,
                xc,
                Vec3::new(0.0, om * R, 0.0),
                Vec3::new(0.0, 0.0, om),
            );
            w.step().unwrap();
        }
        near(
            w.records()[0].mb_nm.z,
            -s.kn * s.iy * om * DT * steps as f64,
            "rotational resistance",
        );
        // Sliding: shear grows at k̄s·A·v·Δt, then slips at μ·Fn.
        let v = 1e-2;
        let slip_steps = (mu * fn_ / (s.ks * s.a * v * DT)).ceil() as u64;
        let mut x = xc;
        for _ in 0..2 * slip_steps {
            hold(&mut w, x, Vec3::new(0.0, v, 0.0), Vec3::zeros());
            w.step().unwrap();
            x = xc;
        }
        let fs = w.records()[0].fs_n.norm();
        assert!(
            (fs - mu * w.records()[0].fn_n).abs() < 1e-9 * fs,
            "slips at μ·Fn: {fs} vs {}",
            mu * w.records()[0].fn_n
        );
    }
}

#[test]
fn shear_breaks_bonded_elements_at_cohesion_plus_friction() {
    // Compressed by δ, sheared: each element breaks at |Fsᵉ| = (c̄ + σᵉ·tan φ̄b)·Aᵉ.
    let mut p = fj_params(1, 4);
    p.bond_shear_mean_pa = 1e6;
    p.bond_shear_std_pa = 0.0;
    p.fj_friction_angle_deg = 30.0;
    let mut w = joined_pair(p);
    let s = sums(&w);
    let delta = 1e-8;
    let sigma = s.kn * delta;
    let tau_c = 1e6 + sigma * 30f64.to_radians().tan();
    let v = 1e-2;
    let expect = (tau_c / (s.ks * v * DT)).ceil() as u64;
    let xc = Vec3::new(2.0 * R - delta, 0.0, 0.0);
    let mut broke_at = None;
    for k in 1..=expect + 5 {
        hold(&mut w, xc, Vec3::new(0.0, v, 0.0), Vec3::zeros());
        w.step().unwrap();
        if w.num_bonds() == 0 {
            broke_at = Some(k);
            break;
        }
    }
    let k = broke_at.expect("the joint should break in shear");
    assert!(k.abs_diff(expect) <= 1, "broke at {k}, expected {expect}");
    assert_eq!(w.cracks().last().unwrap().mode, CrackMode::Shear);
}

#[test]
fn undamped_flat_joint_cluster_conserves_energy() {
    let mut p = fj_params(1, 8);
    p.local_damping = 0.0;
    p.bond_gap_ratio = 5e-3;
    let settings = SimSettings {
        dt_safety: 0.1,
        ..Default::default()
    };
    let mut w = World::new(p, settings);
    let r = 1e-3;
    let s = 2.0 * r * 1.001;
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..2 {
                let jit = 1.0 - 1e-4 * ((i * 7 + j * 3 + k) % 5) as f64;
                w.add_ball(Vec3::new(i as f64, j as f64, k as f64) * s, r * jit);
            }
        }
    }
    assert_eq!(w.bond_contacts(3), 33);
    let b = w.balls_mut();
    for k in 0..b.len() {
        let f = k as f64;
        b.vel[k] = Vec3::new((f * 1.3).sin(), (f * 2.1).cos(), (f * 0.7).sin()) * 1e-3;
        b.angvel[k] = Vec3::new((f * 0.9).cos(), (f * 1.7).sin(), (f * 2.9).cos()) * 0.5;
    }
    w.step().unwrap();
    let energy = |w: &mut World| {
        let se = w.strain_energy_j();
        let before = w.balls().clone();
        w.step().unwrap();
        let after = w.balls();
        let mut ke = 0.0;
        for k in 0..after.len() {
            let v = 0.5 * (before.vel[k] + after.vel[k]);
            let om = 0.5 * (before.angvel[k] + after.angvel[k]);
            ke +=
                0.5 * after.mass[k] * v.norm_squared() + 0.5 * after.inertia[k] * om.norm_squared();
        }
        (ke, se)
    };
    let (ke0, se0) = energy(&mut w);
    let e0 = ke0 + se0;
    let (mut lo, mut hi, mut min_ke) = (e0, e0, f64::INFINITY);
    for _ in 0..200 {
        w.cycle(50).unwrap();
        let (ke, se) = energy(&mut w);
        lo = lo.min(ke + se);
        hi = hi.max(ke + se);
        min_ke = min_ke.min(ke / e0);
    }
    assert_eq!(w.num_bonds(), 33, "nothing broke");
    assert!(min_ke < 0.8, "no exchange: min KE/E = {min_ke}");
    let spread = (hi - lo) / e0;
    assert!(spread < 1e-3, "relative energy spread {spread}");
}

#[test]
fn flat_joint_sample_is_bit_identical_on_one_and_two_threads() {
    let mut p = fj_params(1, 4);
    p.bond_tensile_mean_pa = 2e5;
    p.bond_shear_mean_pa = 2e5;
    p.bond_tensile_std_pa = 5e4;
    p.bond_shear_std_pa = 5e4;
    p.fj_gapped_fraction = 0.2;
    p.fj_slit_fraction = 0.1;
    p.fj_gap_max_ratio = 0.01;
    p.fj_friction_angle_deg = 20.0;
    let (mut w0, _) = support::dem::bonded_lattice(9, 5, p, SimSettings::default(), 0.05);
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
    assert!(!a.cracks().is_empty(), "the test should break elements");
    assert_eq!(a.balls().pos, b.balls().pos);
    assert_eq!(a.balls().angvel, b.balls().angvel);
    assert_eq!(a.records(), b.records());
    assert_eq!(a.cracks(), b.cracks());
    // And a snapshot restores the element state exactly.
    let bytes = bincode::serialize(&a).unwrap();
    let back: World = bincode::deserialize(&bytes).unwrap();
    assert_eq!(back.records(), a.records());
}

/// Potyondy (2012): a pair within the installation gap gets an interface whose notional
/// surfaces touch at the installed distance: it starts unloaded, pulls at −k̄n·A·δ while
/// bonded, and a slit interface there carries compression k̄n·A·δ only.
#[test]
fn an_interface_installed_across_a_gap_starts_unloaded_and_slits_carry_compression_only() {
    let gap = 0.2 * R;
    let at = |slit: f64| {
        let mut p = fj_params(1, 4);
        p.local_damping = 0.0;
        p.bond_gap_ratio = 0.3;
        p.fj_slit_fraction = slit;
        let settings = SimSettings {
            fixed_dt_s: Some(DT),
            ..Default::default()
        };
        let mut w = World::new(p, settings);
        w.add_ball(Vec3::zeros(), R);
        w.add_ball(Vec3::new(2.0 * R + gap, 0.0, 0.0), R);
        assert_eq!(w.bond_contacts(42), 1, "a pair {gap} m apart within 0.3 R̃");
        w
    };
    let x2 = Vec3::new(2.0 * R + gap, 0.0, 0.0);
    for (slit, pulls) in [(0.0, true), (1.0, false)] {
        let mut w = at(slit);
        let s = sums(&w);
        hold(&mut w, x2, Vec3::zeros(), Vec3::zeros());
        w.step().unwrap();
        assert_eq!(
            w.balls().force[1].norm(),
            0.0,
            "slit {slit}: loaded at install"
        );
        let delta = 5e-8;
        hold(&mut w, x2 + Vec3::x() * delta, Vec3::zeros(), Vec3::zeros());
        w.step().unwrap();
        let pull = if pulls { -s.kn * s.a * delta } else { 0.0 };
        assert!(
            (w.balls().force[1].x - pull).abs() <= 1e-9 * s.kn * s.a * delta,
            "slit {slit}: pulled {} vs {pull}",
            w.balls().force[1].x
        );
        hold(&mut w, x2 - Vec3::x() * delta, Vec3::zeros(), Vec3::zeros());
        w.step().unwrap();
        near(w.balls().force[1].x, s.kn * s.a * delta, "pushed");
    }
}

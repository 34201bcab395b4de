//! Two balls pressed together: Fn = kn·U with kn = 4·Ec·R̃; tangential loading grows the
//! shear force by ks·Vs·Δt per step until it reaches μ·Fn and stays there.

mod support;

use support::hold;

use rockfit::dem::{SimSettings, Vec3, World};
use rockfit::params::MicroParams;

fn pair_world(params: MicroParams, r1: f64, r2: f64, overlap: f64) -> World {
    let settings = SimSettings {
        fixed_dt_s: Some(1e-7),
        ..Default::default()
    };
    let mut w = World::new(params, settings);
    w.add_ball(Vec3::zeros(), r1);
    w.add_ball(Vec3::new(r1 + r2 - overlap, 0.0, 0.0), r2);
    w
}

#[test]
fn normal_force_is_kn_times_overlap() {
    let p = MicroParams::default();
    let (r1, r2) = (1.0e-3, 1.5e-3);
    for overlap in [1e-7, 4e-7, 2e-6] {
        let mut w = pair_world(p.clone(), r1, r2, overlap);
        w.step().unwrap();
        let kn = 4.0 * p.contact_modulus_pa * 0.5 * (r1 + r2);
        let f2 = w.balls().force[1];
        let rel = (f2.x - kn * overlap).abs() / (kn * overlap);
        assert!(
            rel < 1e-9,
            "overlap {overlap}: Fn {} vs kn·U {}",
            f2.x,
            kn * overlap
        );
        assert!(f2.y.abs() < 1e-12 && f2.z.abs() < 1e-12);
        assert_eq!(w.balls().force[0], -f2, "action = reaction");
        assert_eq!(w.num_contacts(), 1);
    }
    // Apart: no force.
    let mut w = pair_world(p, r1, r2, -1e-6);
    w.step().unwrap();
    assert_eq!(w.balls().force[1], Vec3::zeros());
}

#[test]
fn shear_grows_incrementally_then_slips_at_mu_fn() {
    let mut p = MicroParams::default();
    p.local_damping = 0.0;
    let (r1, r2, overlap) = (1.0e-3, 1.0e-3, 1e-6);
    let mut w = pair_world(p.clone(), r1, r2, overlap);
    let x2 = Vec3::new(r1 + r2 - overlap, 0.0, 0.0);
    let dt = 1e-7;
    let v = 1e-3; // ball 2 slides along +y relative to ball 1
    let kn = 4.0 * p.contact_modulus_pa * 0.5 * (r1 + r2);
    let ks = kn / p.contact_stiffness_ratio;
    let fn_ = kn * overlap;
    let limit = p.friction * fn_;
    let slip_step = (limit / (ks * v * dt)).ceil() as usize;
    for k in 1..=slip_step + 50 {
        hold(&mut w, x2, Vec3::new(0.0, v, 0.0), Vec3::zeros());
        w.step().unwrap();
        let f = w.balls().force[1];
        let expect = (ks * v * dt * k as f64).min(limit);
        assert!(
            (-f.y - expect).abs() <= 1e-9 * limit,
            "step {k}: shear {} expected {expect}",
            -f.y
        );
        assert!((f.x - fn_).abs() < 1e-9 * fn_);
    }
    // Reverse the sliding: the force unloads elastically from +limit.
    hold(&mut w, x2, Vec3::new(0.0, -v, 0.0), Vec3::zeros());
    w.step().unwrap();
    let f = w.balls().force[1];
    assert!((-f.y - (limit - ks * v * dt)).abs() < 1e-9 * limit);
}

#[test]
fn rolling_resistance_caps_moment_at_mu_r_r_fn() {
    let mut p = MicroParams::default();
    p.rolling_resistance = 0.1;
    let (r, overlap) = (1.0e-3, 1e-6);
    let mut w = pair_world(p.clone(), r, r, overlap);
    let x2 = Vec3::new(2.0 * r - overlap, 0.0, 0.0);
    let kn = 4.0 * p.contact_modulus_pa * r;
    let limit = p.rolling_resistance * r * kn * overlap;
    let mut last = 0.0;
    for _ in 0..4000 {
        // Ball 2 rolls about z: contact-point velocity cancelled by translating ball 2.
        let om = 10.0;
        let arm = r - 0.5 * overlap;
        hold(
            &mut w,
            x2,
            Vec3::new(0.0, om * arm, 0.0),
            Vec3::new(0.0, 0.0, om),
        );
        w.step().unwrap();
        last = w.balls().torque[1].z;
    }
    assert!(
        (last.abs() - limit).abs() < 1e-6 * limit,
        "rolling moment {last} vs limit {limit}"
    );
}

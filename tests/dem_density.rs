//! Density scaling: masses and inertias grow by the factor s, the automatic time step by √s,
//! and dynamics slow down by √s: two pressed balls released from rest separate after a
//! quarter period (π/2)·√(m_eff/kn), with and without scaling.

use rockfit::dem::{SimSettings, Vec3, World};
use rockfit::params::MicroParams;

const R1: f64 = 1.0e-3;
const R2: f64 = 1.4e-3;

fn released_pair(scale: f64) -> World {
    let mut p = MicroParams::default();
    p.local_damping = 0.0;
    let settings = SimSettings {
        density_scale: scale,
        dt_safety: 0.02,
        ..Default::default()
    };
    let mut w = World::new(p, settings);
    w.add_ball(Vec3::zeros(), R1);
    w.add_ball(Vec3::new(R1 + R2 - 1e-6, 0.0, 0.0), R2);
    w.prepare().unwrap();
    w
}

/// Time until the balls stop touching.
fn separation_time(w: &mut World) -> f64 {
    for _ in 0..100_000 {
        w.step().unwrap();
        let b = w.balls();
        if (b.pos[1] - b.pos[0]).norm() >= R1 + R2 {
            return w.time_s();
        }
    }
    panic!("the balls never separated");
}

#[test]
fn density_scaling_scales_mass_time_step_and_period() {
    let s = 100.0;
    let mut a = released_pair(1.0);
    let mut b = released_pair(s);
    let p = a.params().clone();
    for (k, r) in [R1, R2].into_iter().enumerate() {
        let m = p.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        assert!((a.balls().mass[k] - m).abs() < 1e-12 * m);
        assert!((b.balls().mass[k] - s * m).abs() < 1e-12 * s * m);
        assert!((b.balls().inertia[k] - s * 0.4 * m * r * r).abs() < 1e-12 * s * m * r * r);
    }
    let ratio = b.dt_s() / a.dt_s();
    assert!(
        (ratio - s.sqrt()).abs() < 1e-9 * s.sqrt(),
        "dt ratio {ratio}, expected √{s}"
    );
    let kn = 4.0 * p.contact_modulus_pa * 0.5 * (R1 + R2);
    for (w, scale) in [(&mut a, 1.0), (&mut b, s)] {
        let (m1, m2) = (w.balls().mass[0], w.balls().mass[1]);
        let m_eff = m1 * m2 / (m1 + m2);
        let expect = 0.5 * std::f64::consts::PI * (m_eff / kn).sqrt();
        let dt = w.dt_s();
        let t = separation_time(w);
        assert!(
            (t - expect).abs() <= 2.0 * dt,
            "scale {scale}: separated after {t:.4e} s, quarter period {expect:.4e} s (dt {dt:.2e})"
        );
    }
}

//! The automatic time step against its closed form, with and without `shear_free_dt`: for
//! one frictionless pair the shear springs carry no force, so leaving them out lengthens the
//! step by √(1 + 3.5/kr) (shear springs act on 1/m + R²/I = 3.5/m per ball), and that step
//! still gives the pair's exact quarter period; with friction the setting changes nothing.

use rockfit::dem::{SimSettings, Vec3, World};
use rockfit::params::MicroParams;

const R: f64 = 1.0e-3;

fn pressed_pair(friction: f64, shear_free_dt: bool) -> World {
    let p = MicroParams {
        local_damping: 0.0,
        friction,
        rolling_resistance: 0.0,
        ..Default::default()
    };
    let settings = SimSettings {
        dt_safety: 1.0,
        shear_free_dt,
        ..Default::default()
    };
    let mut w = World::new(p, settings);
    w.add_ball(Vec3::zeros(), R);
    w.add_ball(Vec3::new(2.0 * R - 1e-7, 0.0, 0.0), R);
    w.prepare().unwrap();
    w
}

#[test]
fn frictionless_pairs_leave_their_shear_springs_out_of_the_time_step() {
    let kr = MicroParams::default().contact_stiffness_ratio;
    let ratio = pressed_pair(0.0, true).dt_s() / pressed_pair(0.0, false).dt_s();
    let expect = (1.0 + 3.5 / kr).sqrt();
    assert!(
        (ratio - expect).abs() < 1e-12 * expect,
        "dt ratio {ratio}, closed form {expect} (kr {kr})"
    );
    // With friction the shear springs act: the setting must not touch the step.
    assert_eq!(
        pressed_pair(0.5, true).dt_s(),
        pressed_pair(0.5, false).dt_s()
    );
}

#[test]
fn the_longer_step_keeps_the_pair_exact() {
    // Equal balls: m_eff = m/2; released from rest they part after (π/2)·√(m_eff/kn).
    let mut w = pressed_pair(0.0, true);
    let p = w.params().clone();
    let m = w.balls().mass[0];
    let kn = 4.0 * p.contact_modulus_pa * R;
    let expect = 0.5 * std::f64::consts::PI * (0.5 * m / kn).sqrt();
    let dt = w.dt_s();
    let mut t = None;
    for _ in 0..10_000 {
        w.step().unwrap();
        let b = w.balls();
        if (b.pos[1] - b.pos[0]).norm() >= 2.0 * R {
            t = Some(w.time_s());
            break;
        }
    }
    let t = t.expect("the balls never separated");
    assert!(
        (t - expect).abs() <= 2.0 * dt,
        "separated after {t:.4e} s, quarter period {expect:.4e} s (dt {dt:.2e})"
    );
}

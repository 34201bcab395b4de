//! A bonded cluster set vibrating without damping keeps kinetic + strain energy constant to
//! a tight tolerance over many periods; with α = 0.7 it comes to rest.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rockfit::dem::{SimSettings, Vec3, World};
use rockfit::params::MicroParams;

fn vibrating_cluster(alpha: f64, dt_safety: f64) -> World {
    let mut p = MicroParams::default();
    p.local_damping = alpha;
    p.bond_tensile_mean_pa = 1e12;
    p.bond_shear_mean_pa = 1e12;
    p.bond_gap_ratio = 5e-3; // balls sit 0.1–0.2 % apart: the bonds carry everything
    let settings = SimSettings {
        dt_safety,
        check_every: 1000,
        ..Default::default()
    };
    let mut w = World::new(p, settings);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let r = 1e-3;
    let s = 2.0 * r * 1.001;
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                let rr = r * rng.gen_range(0.999..1.0);
                w.add_ball(Vec3::new(i as f64 * s, j as f64 * s, k as f64 * s), rr);
            }
        }
    }
    let nb = w.bond_contacts(3);
    assert_eq!(nb, 54, "lattice neighbours bonded");
    let b = w.balls_mut();
    for k in 0..b.len() {
        b.vel[k] = Vec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        ) * 1e-3;
        b.angvel[k] = Vec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        ) * 0.5;
    }
    w
}

/// Energy at a whole step n: strain energy at x(n) plus kinetic energy of the leapfrog
/// velocity at n, the mean of v(n − ½) and v(n + ½) (the half-step velocities alone are off
/// by O(ω·Δt)).
fn energy_at_step(w: &mut World) -> (f64, f64) {
    let strain = w.strain_energy_j();
    let before = w.balls().clone();
    w.step().unwrap();
    let after = w.balls();
    let mut ke = 0.0;
    for k in 0..after.len() {
        let v = 0.5 * (before.vel[k] + after.vel[k]);
        let om = 0.5 * (before.angvel[k] + after.angvel[k]);
        ke += 0.5 * after.mass[k] * v.norm_squared() + 0.5 * after.inertia[k] * om.norm_squared();
    }
    (ke, strain)
}

#[test]
fn undamped_cluster_conserves_energy() {
    let mut w = vibrating_cluster(0.0, 0.1);
    w.step().unwrap();
    let (ke0, se0) = energy_at_step(&mut w);
    let e0 = ke0 + se0;
    let (mut lo, mut hi) = (e0, e0);
    let mut min_ke = f64::INFINITY;
    for _ in 0..400 {
        w.cycle(50).unwrap();
        let (ke, se) = energy_at_step(&mut w);
        let e = ke + se;
        lo = lo.min(e);
        hi = hi.max(e);
        min_ke = min_ke.min(ke / e0);
        if std::env::var("EDEBUG").is_ok() {
            println!("{} {:.6e} {:.4}", w.steps(), (e - e0) / e0, ke / e0);
        }
    }
    // The energy really moves between kinetic and strain (it vibrates) ...
    assert!(min_ke < 0.8, "no exchange: min KE/E = {min_ke}");
    // ... and the total is kept: spread over ~20,000 steps (hundreds of periods).
    let spread = (hi - lo) / e0;
    assert!(spread < 3e-4, "relative energy spread {spread}");
    println!(
        "steps {} dt {:e} relative energy spread {spread:e}",
        w.steps(),
        w.dt_s()
    );
}

#[test]
fn damped_cluster_comes_to_rest() {
    let mut w = vibrating_cluster(0.7, 0.8);
    w.step().unwrap();
    let ke0 = w.kinetic_energy_j();
    w.cycle(3000).unwrap();
    let ke = w.kinetic_energy_j();
    assert!(ke < 1e-8 * ke0, "KE {ke} of {ke0}");
    assert!(w.unbalanced_force_ratio() < 1e-3);
}

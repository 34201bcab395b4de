//! Test support: a small dense random packing in a box (radius expansion then an isotropic
//! servo squeeze), built only from the public `World` API.

#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rockfit::dem::{SimSettings, Vec3, WallControl, World};
use rockfit::params::MicroParams;

/// A packed (unbonded) sample of about `n` balls in a cube with edge `edge_m`, held by six
/// servo walls at `stress_pa`. Returns the world and the box wall ids.
pub fn packed_cube(
    n: usize,
    edge_m: f64,
    stress_pa: f64,
    seed: u64,
    params: MicroParams,
) -> (World, [usize; 6]) {
    // Frictionless genesis packs denser and settles faster; friction is restored at the end.
    let mut genesis = params.clone();
    genesis.friction = 0.0;
    let mut world = World::new(genesis, SimSettings::default());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Final radii ~ porosity 0.38 of the box; start at half size, grow.
    let ratio = 1.66f64;
    let mean_r3 = (1.0 + ratio) * (1.0 + ratio * ratio) / 4.0; // E[r³]/rmin³ for uniform r
    let rmin =
        (0.64 * edge_m.powi(3) / (n as f64 * 4.0 / 3.0 * std::f64::consts::PI * mean_r3)).cbrt();
    let start = 0.5;
    for _ in 0..n {
        let r = rmin * rng.gen_range(1.0..ratio);
        let p = Vec3::new(
            rng.gen_range(r..edge_m - r),
            rng.gen_range(r..edge_m - r),
            rng.gen_range(r..edge_m - r),
        );
        world.add_ball(p, r * start);
    }
    let ids = world.add_box_walls(Vec3::zeros(), Vec3::repeat(edge_m));
    let steps_per_stage = 150;
    let stages = 12;
    let f = (1.0 / start as f64).powf(1.0 / stages as f64);
    for _ in 0..stages {
        world.scale_radii(f);
        world.cycle(steps_per_stage).expect("genesis growth");
    }
    let vmax = 1e-3 * rmin / world.dt_s();
    for &w in &ids {
        world.walls_mut()[w].control = WallControl::Servo {
            target_stress_pa: stress_pa,
            chi: 0.5,
            max_speed_m_s: vmax,
        };
    }
    for _ in 0..200 {
        world.cycle(100).expect("genesis servo");
        let ok = ids
            .iter()
            .all(|&w| (world.wall_stress_pa(w) - stress_pa).abs() < 0.02 * stress_pa);
        if ok && world.unbalanced_force_ratio() < 0.01 {
            break;
        }
    }
    world.set_params(params);
    (world, ids)
}

/// A jittered cubic lattice of `m`³ overlapping balls (fast to build, loaded at once),
/// bonded across gaps up to 10 % of R̃, inside a box whose z walls close at `platen_m_s`.
pub fn bonded_lattice(
    m: usize,
    seed: u64,
    params: MicroParams,
    settings: SimSettings,
    platen_m_s: f64,
) -> (World, [usize; 6]) {
    let mut p = params;
    p.bond_gap_ratio = 0.1;
    let mut world = World::new(p, settings);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let r = 1e-3;
    let s = 2.0 * r;
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                let jit = Vec3::new(
                    rng.gen_range(-0.05..0.05),
                    rng.gen_range(-0.05..0.05),
                    rng.gen_range(-0.05..0.05),
                ) * r;
                let c = Vec3::new(i as f64, j as f64, k as f64) * s + Vec3::repeat(r) + jit;
                world.add_ball(c, r * rng.gen_range(0.95..1.05));
            }
        }
    }
    let edge = m as f64 * s;
    let ids = world.add_box_walls(Vec3::zeros(), Vec3::repeat(edge));
    world.bond_contacts(seed);
    for &w in &ids[4..] {
        world.walls_mut()[w].control = WallControl::Velocity {
            speed_m_s: platen_m_s,
        };
    }
    (world, ids)
}

//! Test support: a small dense random packing in a box (radius expansion then an isotropic
//! servo squeeze), built only from the public `World` API.

#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rockfit::dem::{SimSettings, Vec3, Wall, WallControl, World};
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
    let mut world = World::new(params, SimSettings::default());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Final radii ~ porosity 0.38 of the box; start at half size, grow.
    let ratio = 1.66f64;
    let mean_r3 = (1.0 + ratio) * (1.0 + ratio * ratio) / 4.0; // E[r³]/rmin³ for uniform r
    let rmin =
        (0.62 * edge_m.powi(3) / (n as f64 * 4.0 / 3.0 * std::f64::consts::PI * mean_r3)).cbrt();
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
    let vmax = 0.02 * rmin / world.dt_s().max(1e-12) * 0.05;
    for &w in &ids {
        world.walls_mut()[w].control = WallControl::Servo {
            target_stress_pa: stress_pa,
            chi: 0.5,
            max_speed_m_s: vmax,
        };
    }
    world.cycle(1500).expect("genesis servo");
    let _ = Wall::new(Vec3::zeros(), Vec3::x());
    (world, ids)
}

//! Grains of bonded balls (model extension, off by default): the sample is cut into grains,
//! the Voronoi cells of random seed points, and a bond between two balls of one grain is
//! `grain_strength_factor` times stronger than the bonds between grains (`World::bond_contacts`).
//! Owns only the assignment of balls to grains; the bonds and their laws are unchanged.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::Vec3;

/// The grain of every ball: seeds drawn uniformly in the box of the ball centres (one per
/// `balls_per_grain` balls, at least one), each ball in the cell of its nearest seed (ties to
/// the lower seed). ChaCha8 seeded by `seed`; the same on any thread count.
pub fn grain_ids(pos: &[Vec3], balls_per_grain: f64, seed: u64) -> Vec<u32> {
    if pos.is_empty() {
        return Vec::new();
    }
    let (mut lo, mut hi) = (pos[0], pos[0]);
    for p in pos {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let count = ((pos.len() as f64 / balls_per_grain).round() as usize).max(1);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let seeds: Vec<Vec3> = (0..count)
        .map(|_| {
            Vec3::new(
                lo[0] + rng.gen::<f64>() * (hi[0] - lo[0]),
                lo[1] + rng.gen::<f64>() * (hi[1] - lo[1]),
                lo[2] + rng.gen::<f64>() * (hi[2] - lo[2]),
            )
        })
        .collect();
    // Brute force, O(balls × grains): bonding runs once per specimen.
    pos.par_iter()
        .map(|p| {
            let mut best = (f64::INFINITY, 0u32);
            for (g, s) in seeds.iter().enumerate() {
                let d2 = (p - s).norm_squared();
                if d2 < best.0 {
                    best = (d2, g as u32);
                }
            }
            best.1
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grains_are_deterministic_and_hold_the_asked_number_of_balls() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let pos: Vec<Vec3> = (0..3000)
            .map(|_| Vec3::new(rng.gen(), rng.gen(), rng.gen()))
            .collect();
        let ids = grain_ids(&pos, 6.0, 11);
        assert_eq!(ids, grain_ids(&pos, 6.0, 11), "deterministic");
        let grains = *ids.iter().max().unwrap() as usize + 1;
        assert!(grains <= 500);
        let mut size = vec![0usize; grains];
        for &g in &ids {
            size[g as usize] += 1;
        }
        let used = size.iter().filter(|&&n| n > 0).count();
        // Poisson–Voronoi cells are all non-empty but for the box's edge effects.
        assert!(used > 450, "{used} of 500 grains hold a ball");
        let mean = 3000.0 / used as f64;
        assert!((mean - 6.0).abs() < 0.7, "mean grain {mean} balls");
        // Fewer balls than one grain asks for: a single grain.
        assert_eq!(grain_ids(&pos, 1e9, 3), vec![0; 3000], "one grain");
    }
}

//! The cell-grid Verlet search finds exactly the pairs a brute-force search finds, and a
//! running world always holds every touching pair in its interaction lists.

mod support;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rockfit::dem::neighbour::{brute_force_pairs, candidate_pairs};
use rockfit::dem::Vec3;
use rockfit::params::MicroParams;

fn cloud(n: usize, seed: u64, spread: f64) -> (Vec<Vec3>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pos = (0..n)
        .map(|_| {
            Vec3::new(
                rng.gen_range(0.0..spread),
                rng.gen_range(0.0..spread),
                rng.gen_range(0.0..0.5 * spread),
            )
        })
        .collect();
    let radius = (0..n).map(|_| rng.gen_range(1e-3..1.66e-3)).collect();
    (pos, radius)
}

#[test]
fn grid_equals_brute_force() {
    for (seed, n, spread) in [
        (1, 500, 0.03),
        (2, 1200, 0.05),
        (3, 50, 0.01),
        (4, 300, 0.2),
    ] {
        let (pos, radius) = cloud(n, seed, spread);
        for margin in [0.0, 2e-4, 1e-3] {
            let a = candidate_pairs(&pos, &radius, margin);
            let b = brute_force_pairs(&pos, &radius, margin);
            assert_eq!(a, b, "seed {seed} margin {margin}");
            if seed == 1 {
                assert!(b.len() > 100, "the dense cloud has pairs");
            }
        }
    }
}

#[test]
fn grid_survives_an_outlier_far_away() {
    let (mut pos, mut radius) = cloud(400, 9, 0.03);
    pos.push(Vec3::new(1e3, -2e3, 5e2)); // would make a huge grid
    radius.push(1e-3);
    assert_eq!(
        candidate_pairs(&pos, &radius, 1e-4),
        brute_force_pairs(&pos, &radius, 1e-4)
    );
}

#[test]
fn world_lists_hold_every_touching_pair() {
    let (mut w, _) = support::dem::packed_cube(300, 0.02, 1e5, 5, MicroParams::default());
    w.bond_contacts(1);
    for _ in 0..5 {
        w.cycle(200).unwrap();
        let b = w.balls();
        let touching = brute_force_pairs(&b.pos, &b.radius, 0.0);
        let mut held: Vec<(u32, u32)> = w
            .records()
            .iter()
            .map(|x| (x.i, x.j))
            .chain(w.pairs().iter().map(|p| (p.i, p.j)))
            .collect();
        held.sort_unstable();
        for t in &touching {
            assert!(held.binary_search(t).is_ok(), "touching pair {t:?} missing");
        }
    }
}

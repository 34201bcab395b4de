//! Same seed → bit-identical state after N steps on 1 and 2 threads, including bond breakage
//! and the crack log; a world restored from a snapshot continues bit-identically.

mod support;

use rockfit::dem::{SimSettings, World};
use rockfit::params::MicroParams;

fn run(world: &World, threads: usize, steps: u64) -> World {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut w = world.clone();
    pool.install(|| w.cycle(steps)).unwrap();
    w
}

fn assert_same(a: &World, b: &World) {
    let (x, y) = (a.balls(), b.balls());
    for k in 0..x.len() {
        for c in 0..3 {
            assert_eq!(
                x.pos[k][c].to_bits(),
                y.pos[k][c].to_bits(),
                "pos of ball {k}"
            );
            assert_eq!(
                x.vel[k][c].to_bits(),
                y.vel[k][c].to_bits(),
                "vel of ball {k}"
            );
            assert_eq!(
                x.angvel[k][c].to_bits(),
                y.angvel[k][c].to_bits(),
                "angvel of ball {k}"
            );
        }
    }
    assert_eq!(a.cracks(), b.cracks());
    assert_eq!(a.records(), b.records());
    for w in 0..a.walls().len() {
        assert_eq!(a.wall_force_n(w).to_bits(), b.wall_force_n(w).to_bits());
    }
    assert_eq!(
        a.kinetic_energy_j().to_bits(),
        b.kinetic_energy_j().to_bits()
    );
    assert_eq!(a.strain_energy_j().to_bits(), b.strain_energy_j().to_bits());
}

fn sample() -> World {
    let mut p = MicroParams::default();
    p.bond_tensile_mean_pa = 2e5;
    p.bond_shear_mean_pa = 2e5;
    p.bond_tensile_std_pa = 5e4;
    p.bond_shear_std_pa = 5e4;
    let (mut w, _) = support::dem::bonded_lattice(12, 7, p, SimSettings::default(), 0.05);
    w.reorder_spatially();
    w
}

/// Index in `before`'s bond list of each crack's pair.
fn crack_bond_indices(before: &World, after: &World) -> Vec<usize> {
    let (ids, bonds) = (&before.balls().id, before.records());
    after
        .cracks()
        .iter()
        .map(|c| {
            bonds
                .iter()
                .position(|b| {
                    let pair = [ids[b.i as usize], ids[b.j as usize]];
                    pair == c.balls || pair == [c.balls[1], c.balls[0]]
                })
                .expect("a crack names a bonded pair")
        })
        .collect()
}

#[test]
fn one_and_two_threads_are_bit_identical() {
    let w0 = sample();
    assert!(w0.num_bonds() > 3000);
    let a = run(&w0, 1, 400);
    let b = run(&w0, 2, 400);
    assert!(!a.cracks().is_empty(), "the test should exercise breakage");
    // Every bond that broke is logged once, with breaks in more than one of the bond pass's
    // chunks (1,024 bonds each, world.rs `BOND_CHUNK`; > 3 chunks here).
    assert_eq!(a.cracks().len(), w0.num_bonds() - a.num_bonds());
    let chunks: std::collections::BTreeSet<usize> = crack_bond_indices(&w0, &a)
        .iter()
        .map(|k| k / 1024)
        .collect();
    assert!(chunks.len() > 1, "breaks in one chunk only: {chunks:?}");
    assert_same(&a, &b);
    let c = run(&w0, 3, 400);
    assert_same(&a, &c);
}

#[test]
fn snapshot_round_trip_continues_bit_identically() {
    let w0 = run(&sample(), 2, 150);
    let bytes = bincode::serialize(&w0).unwrap();
    let restored: World = bincode::deserialize(&bytes).unwrap();
    let a = run(&w0, 1, 200);
    let b = run(&restored, 2, 200);
    assert_same(&a, &b);
}

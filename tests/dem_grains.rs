//! Grains of bonded balls (`grain_ball_count`, `grain_strength_factor`, dem/grains.rs): the
//! bonds inside a grain carry the factor times the strengths drawn for them, the bonds between
//! grains exactly the strengths of the same sample without grains.

use rockfit::dem::grains::grain_ids;
use rockfit::dem::{SimSettings, Vec3, World};
use rockfit::params::MicroParams;

/// A 6 × 6 × 6 simple-cubic block of touching 1 mm balls.
fn block(p: &MicroParams) -> World {
    let mut w = World::new(p.clone(), SimSettings::default());
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..6 {
                w.add_ball(Vec3::new(i as f64, j as f64, k as f64) * 2e-3, 1e-3);
            }
        }
    }
    w
}

#[test]
fn intra_grain_bonds_are_the_factor_stronger_and_the_others_unchanged() {
    let base = MicroParams::paper_table4();
    let mut plain = block(&base);
    let n = plain.bond_contacts(9);
    assert_eq!(n, 3 * 6 * 6 * 5, "every face-to-face neighbour bonded");

    let mut p = base.clone();
    p.grain_ball_count = 8.0;
    p.grain_strength_factor = 50.0;
    p.validate().unwrap();
    let mut grained = block(&p);
    assert_eq!(grained.bond_contacts(9), n);

    let ids = grain_ids(&grained.balls().pos, 8.0, 9 ^ 0x6EA1_5EED);
    let index: std::collections::HashMap<u32, usize> = grained
        .balls()
        .id
        .iter()
        .enumerate()
        .map(|(k, &id)| (id, k))
        .collect();
    let (mut inside, mut between) = (0, 0);
    for (a, b) in plain.records().iter().zip(grained.records()) {
        assert_eq!((a.i, a.j), (b.i, b.j));
        let same = ids[index[&b.i]] == ids[index[&b.j]];
        let f = if same { 50.0 } else { 1.0 };
        assert_eq!(b.tensile_strength_pa, f * a.tensile_strength_pa);
        assert_eq!(b.shear_strength_pa, f * a.shear_strength_pa);
        if same {
            inside += 1
        } else {
            between += 1
        }
    }
    // 216 balls in 27 grains: most bonds lie between grains, a good share inside.
    assert!(
        inside > 100 && between > 100,
        "{inside} inside, {between} between"
    );
}

#[test]
fn grain_fields_are_checked() {
    let mut p = MicroParams::paper_table4();
    p.grain_ball_count = 1.0;
    p.grain_strength_factor = 10.0;
    assert!(p.validate().unwrap_err().contains("grain_ball_count ≥ 2"));
    p.grain_ball_count = 0.0;
    assert!(p
        .validate()
        .unwrap_err()
        .contains("needs grain_ball_count > 0"));
    p.grain_strength_factor = 0.0;
    p.validate().unwrap();
}

//! A world where nothing can turn a ball (no bonds, frictionless contacts without rolling
//! resistance) steps spin-free: normal forces alone, on a compact view of its pairs. Its
//! balls must move exactly as they do through the general kernels, which a vanishing
//! rolling resistance selects: the same bits at every check, through growth and rebuilds.

mod support;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rockfit::dem::Vec3;
use rockfit::params::MicroParams;

#[test]
fn spin_free_steps_move_balls_as_the_general_path() {
    let mut p = MicroParams::default();
    p.friction = 0.0;
    let (mut free, _) = support::dem::packed_cube(400, 0.02, 1e5, 3, p.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut spinning = free.clone();
    let mut q = p.clone();
    q.rolling_resistance = 1e-9;
    // Both rebuild afresh (set_params), so both take the same time step.
    free.set_params(p);
    spinning.set_params(q);
    let kick: Vec<Vec3> = (0..free.balls().len())
        .map(|_| Vec3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), 0.0) * 1e-2)
        .collect();
    for w in [&mut free, &mut spinning] {
        for (v, k) in w.balls_mut().vel.iter_mut().zip(&kick) {
            *v += k;
        }
    }
    let builds0 = free.neighbour_builds();
    for round in 0..6 {
        if round == 3 {
            free.scale_radii(1.01);
            spinning.scale_radii(1.01);
        }
        free.cycle(300).unwrap();
        spinning.cycle(300).unwrap();
        let bits = |w: &rockfit::dem::World| -> Vec<u64> {
            let b = w.balls();
            b.pos
                .iter()
                .chain(&b.vel)
                .chain(&b.force)
                .flatten()
                .map(|x| x.to_bits())
                .collect()
        };
        assert!(
            bits(&free) == bits(&spinning),
            "round {round}: the balls differ"
        );
        assert_eq!(
            free.unbalanced_force_ratio().to_bits(),
            spinning.unbalanced_force_ratio().to_bits()
        );
    }
    assert!(
        free.neighbour_builds() > builds0 + 1,
        "the run rebuilt its lists"
    );
    let turned = |w: &rockfit::dem::World| w.balls().angvel.iter().any(|a| a.norm() > 0.0);
    assert!(
        turned(&spinning),
        "the general path ran (its balls turn by rounding)"
    );
    // The last forces as read back (the spin-free view against the general slots).
    let forces = |w: &rockfit::dem::World| -> Vec<u64> {
        w.contacts()
            .iter()
            .flat_map(|c| c.force_n.map(f64::to_bits).data.0[0])
            .collect()
    };
    assert!(
        free.contacts()
            .iter()
            .filter(|c| c.force_n.norm() > 0.0)
            .count()
            > 100
    );
    assert!(forces(&free) == forces(&spinning));
}

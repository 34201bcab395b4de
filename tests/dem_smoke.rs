mod dem_support;
use rockfit::params::MicroParams;

#[test]
fn smoke_pack_bond_run() {
    let t = std::time::Instant::now();
    let (mut w, ids) = dem_support::packed_cube(800, 0.03, 1e5, 1, MicroParams::default());
    println!(
        "genesis {:?} dt {:e} contacts {} builds {}",
        t.elapsed(),
        w.dt_s(),
        w.num_contacts(),
        w.neighbour_builds()
    );
    for &i in &ids {
        println!(
            "wall {i} stress {:.4e} contacts {}",
            w.wall_stress_pa(i),
            w.wall_contacts(i)
        );
    }
    let nb = w.bond_contacts(7);
    println!(
        "bonds {nb} ke {:e} se {:e} ubf {:e}",
        w.kinetic_energy_j(),
        w.strain_energy_j(),
        w.unbalanced_force_ratio()
    );
    let t = std::time::Instant::now();
    w.cycle(1000).unwrap();
    println!(
        "1000 steps {:?} -> {:.3e} particle-steps/s",
        t.elapsed(),
        1000.0 * w.balls().len() as f64 / t.elapsed().as_secs_f64()
    );
    println!(
        "sphere {:?}",
        w.sphere_stress_pa(rockfit::dem::Vec3::repeat(0.015), 0.01)
    );
}

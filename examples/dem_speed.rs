//! Development speed check of the DEM engine (the official one is `rockfit bench`): a bonded
//! random dense pack of about N balls loaded by z platens; prints particle-steps/s on 1 and
//! 2 threads. The packed sample is cached under target/ between runs.
//!
//!     cargo run --release --example dem_speed -- [balls=7000] [steps=2000] [gap_ratio=0.3]

#[path = "../tests/support/dem.rs"]
mod dem_support;

use std::time::Instant;

use rockfit::dem::{WallControl, World};
use rockfit::params::MicroParams;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(7000);
    let steps: u64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(2000);
    let gap: f64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(0.3);
    let cache = format!("{}/target/dem_speed_{n}.bin", env!("CARGO_MANIFEST_DIR"));
    let mut world: World = match std::fs::read(&cache) {
        Ok(bytes) => bincode::deserialize(&bytes).unwrap(),
        Err(_) => {
            let t = Instant::now();
            let (w, _) = dem_support::packed_cube(n, 0.16, 1e5, 1, MicroParams::default());
            eprintln!(
                "genesis {:.1} s, {} steps",
                t.elapsed().as_secs_f64(),
                w.steps()
            );
            std::fs::write(&cache, bincode::serialize(&w).unwrap()).unwrap();
            w
        }
    };
    let mut p = world.params().clone();
    p.bond_gap_ratio = gap;
    world.set_params(p);
    world.bond_contacts(5);
    world.reorder_spatially();
    let ids = world.box_walls().unwrap();
    for &w in &ids[4..] {
        world.walls_mut()[w].control = WallControl::Velocity { speed_m_s: 0.01 };
    }
    world.cycle(10).unwrap();
    let balls = world.balls().len();
    println!(
        "balls={balls} bonds={} contacts={} candidate_pairs={} memory={:.1} MB ({:.0} B/ball)",
        world.num_bonds(),
        world.num_contacts(),
        world.pairs().len(),
        world.memory_bytes() as f64 / 1e6,
        world.memory_bytes() as f64 / balls as f64
    );
    let counts: Vec<usize> = match std::env::var("DEM_THREADS") {
        Ok(t) => t.split(',').map(|x| x.parse().unwrap()).collect(),
        Err(_) => vec![1, 2],
    };
    for threads in counts {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut w = world.clone();
        let builds0 = w.neighbour_builds();
        let t = Instant::now();
        pool.install(|| w.cycle(steps)).unwrap();
        let s = t.elapsed().as_secs_f64();
        println!(
            "threads={threads} balls={balls} bonds={} particle-steps/s={:.3e} contact-steps/s={:.3e} rebuilds={} cracks={}",
            w.num_bonds(),
            balls as f64 * steps as f64 / s,
            w.num_contacts() as f64 * steps as f64 / s,
            w.neighbour_builds() - builds0,
            w.cracks().len()
        );
    }
}

//! Issue 15, goal 3: the Fast genesis schedule against the Standard one on the same specs —
//! genesis time and steps, porosity, coordination, floaters, and the Table-4 UCS, E, ν, toe
//! ratio and platen seating at a resolution over seeds (prints a table; nothing to assert).
//! The UCS tests seat their platens at the default stress unless told (0 = unseated).
//!
//!     cargo run --release --example genesis_schedule_ucs -- [L/Dmin, default 15] [seeds, default 3] [standard|fast|both, default both] [seat MPa]

use rockfit::params::MicroParams;
use rockfit::virtual_lab::cache::store;
use rockfit::virtual_lab::genesis::{pack_with, GenesisOptions, GenesisSchedule};
use rockfit::virtual_lab::specimen::prepare;
use rockfit::virtual_lab::{run_test, RunOptions, SampleSpec, TestSpec};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let res: f64 = args.first().map_or(Ok(15.0), |a| a.parse())?;
    let seeds: u64 = args.get(1).map_or(Ok(3), |a| a.parse())?;
    let only = args
        .get(2)
        .map(|a| a.to_lowercase())
        .filter(|a| a != "both");
    let seat_pa = match args.get(3) {
        Some(a) => a.parse::<f64>()? * 1e6,
        None => RunOptions::default().seat_stress_pa,
    };
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/genesis_schedule");
    println!(
        "{:>9} {:>4} {:>6} {:>7} {:>7} {:>8} {:>7} {:>6} {:>6} {:>6} {:>8} {:>7} {:>6} {:>5} {:>5}",
        "schedule",
        "seed",
        "balls",
        "gen s",
        "steps",
        "por box",
        "por core",
        "Z core",
        "grown",
        "remov",
        "UCS MPa",
        "E GPa",
        "nu",
        "toe",
        "seat"
    );
    for seed in 1..=seeds {
        for schedule in [GenesisSchedule::Standard, GenesisSchedule::Fast] {
            if only
                .as_ref()
                .is_some_and(|o| *o != format!("{schedule:?}").to_lowercase())
            {
                continue;
            }
            let spec = SampleSpec::cube(0.16, res, seed);
            let t = std::time::Instant::now();
            let (s, _) = pack_with(&spec, &GenesisOptions { schedule })?;
            let gen_s = t.elapsed().as_secs_f64();
            let dir = root.join(format!("{schedule:?}").to_lowercase());
            store(&dir, &s)?;
            let opts = RunOptions {
                cache_dir: Some(dir),
                seat_stress_pa: seat_pa,
                ..RunOptions::default()
            };
            // The process cache is keyed by spec, not schedule: read the file just stored.
            rockfit::virtual_lab::cache::clear_memory_cache();
            let r = run_test(&MicroParams::paper_table4(), &spec, &TestSpec::Ucs, &opts)?;
            // Initial tangent (0–10 % of the peak) over E50: 1 for a curve straight from the
            // start, below it where the platens seat on a loose face.
            let toe = rockfit::measured::curve::toe_ratio(&r.measured_curve()).unwrap_or(f64::NAN);
            // Seating: the fewer balls within 0.1 % of Rmin of the two z platens once the
            // specimen is prepared (a face with relief meets its platen at a few balls).
            let sp = prepare(&MicroParams::paper_table4(), &s, &opts)?;
            let seat = [4, 5]
                .map(|k| {
                    let w = &sp.world.walls()[sp.walls[k]];
                    let b = sp.world.balls();
                    b.pos
                        .iter()
                        .zip(&b.radius)
                        .filter(|(p, r)| w.distance(p) - **r < 1e-3 * spec.rmin_m())
                        .count()
                })
                .into_iter()
                .min()
                .unwrap_or(0);
            println!(
                "{:>9} {:>4} {:>6} {:>7.1} {:>7} {:>8.4} {:>7.4} {:>6.3} {:>6} {:>6} {:>8.2} {:>7.2} {:>6.3} {:>5.2} {:>5}",
                format!("{schedule:?}"),
                seed,
                s.pos.len(),
                gen_s,
                s.genesis_steps,
                s.porosity(),
                s.core.porosity,
                s.core.coordination,
                s.floaters_grown,
                s.floaters_removed,
                r.peak_stress_pa * 1e-6,
                r.young_modulus_pa * 1e-9,
                r.poisson_ratio,
                toe,
                seat
            );
        }
    }
    Ok(())
}

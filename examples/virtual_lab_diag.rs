//! Diagnostic scripts of the virtual lab (they print, nothing to assert): stress relaxation
//! at fixed platens (separates a loading-rate effect from step-count drift), packing and
//! disc statistics, and the Brazilian platen contact. Samples are cached under target/.
//!
//!     cargo run --release --example virtual_lab_diag -- relaxation|packing|disc|brazilian
//!     (relaxation reads RF_RES, default 10, and RF_HOLD_MPA, default 2)

use rockfit::dem::WallControl;
use rockfit::params::MicroParams;
use rockfit::virtual_lab::cache::packed_sample;
use rockfit::virtual_lab::specimen::prepare;
use rockfit::virtual_lab::{RunOptions, SampleSpec};

fn relaxation_at_fixed_platens() {
    let res: f64 = std::env::var("RF_RES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10.0);
    let target: f64 = std::env::var("RF_HOLD_MPA")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2.0)
        * 1e6;
    let spec = SampleSpec::cube(0.16, res, 1);
    let opts = RunOptions {
        cache_dir: Some(concat!(env!("CARGO_MANIFEST_DIR"), "/target/virtual_lab_diag").into()),
        ..RunOptions::default()
    };
    let (packed, _) = packed_sample(&spec, opts.cache_dir.as_deref()).unwrap();
    let mut sp = prepare(&MicroParams::paper_table4(), &packed, &opts).unwrap();
    let w = sp.walls;
    let world = &mut sp.world;
    for &i in &w[0..4] {
        world.disable_wall(i);
    }
    world.prepare().unwrap();
    let dt = world.dt_s();
    let h0 = world.walls()[w[5]].point[2] - world.walls()[w[4]].point[2];
    let (xl, xh) = rockfit::virtual_lab::specimen::ball_extent(world, 0);
    let (yl, yh) = rockfit::virtual_lab::specimen::ball_extent(world, 1);
    let area = (xh - xl) * (yh - yl);
    let speed = 0.5 * 1e-6 * h0 / dt;
    for &i in &w[4..6] {
        world.walls_mut()[i].control = WallControl::Velocity { speed_m_s: speed };
    }
    let stress = |world: &rockfit::dem::World| {
        0.5 * (world.wall_force_n(w[4]) + world.wall_force_n(w[5])) / area
    };
    while stress(world) < target {
        world.cycle(20).unwrap();
    }
    for &i in &w[4..6] {
        world.walls_mut()[i].control = WallControl::Fixed;
    }
    let e = (h0 - (world.walls()[w[5]].point[2] - world.walls()[w[4]].point[2])) / h0;
    eprintln!(
        "held at strain {e:.5}, stress {:.4} MPa, cracks {}",
        stress(world) * 1e-6,
        world.cracks().len()
    );
    for k in 0..20 {
        world.cycle(1000).unwrap();
        eprintln!(
            "{:>6} steps held: stress {:.4} MPa, cracks {}, bonds {}, KE {:.3e} J, unbalanced {:.3e}",
            (k + 1) * 1000,
            stress(world) * 1e-6,
            world.cracks().len(),
            world.num_bonds(),
            world.kinetic_energy_j(),
            world.unbalanced_force_ratio()
        );
    }
}

fn packing_statistics() {
    for res in [8.0, 10.0, 15.0] {
        let spec = SampleSpec::cube(0.16, res, 1);
        let p = rockfit::virtual_lab::genesis::pack(&spec).unwrap();
        let side: Vec<f64> = (0..3).map(|k| p.box_hi[k] - p.box_lo[k]).collect();
        // Porosity of the inner core (one Rmax away from the walls) excludes the wall layer.
        let rmax = 1.66 * spec.rmin_m();
        let inner: Vec<f64> = (0..3).map(|k| side[k] - 4.0 * rmax).collect();
        let mut vs = 0.0;
        for (q, r) in p.pos.iter().zip(&p.radius) {
            if (0..3).all(|k| q[k] > p.box_lo[k] + 2.0 * rmax && q[k] < p.box_hi[k] - 2.0 * rmax) {
                vs += 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            }
        }
        eprintln!(
            "res {res}: {} balls, floaters {}, box {:?}, porosity {:.3}, core porosity (approx) {:.3}, genesis steps {}",
            p.pos.len(),
            p.floaters_removed,
            side,
            p.porosity(),
            1.0 - vs / inner.iter().product::<f64>(),
            p.genesis_steps
        );
    }
}

fn disc_statistics() {
    let spec = SampleSpec::disc(0.05, 10.0, 3);
    let d = rockfit::virtual_lab::genesis::pack(&spec).unwrap();
    let vs: f64 = d
        .radius
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    eprintln!(
        "disc: {} balls, floaters {}, centre {:?}, lo {:?} hi {:?}, solid {vs:.3e}",
        d.pos.len(),
        d.floaters_removed,
        d.centre,
        d.box_lo,
        d.box_hi
    );
    let ys: Vec<f64> = d.pos.iter().map(|p| p[1]).collect();
    eprintln!(
        "y range {:?}",
        (
            ys.iter().cloned().fold(f64::INFINITY, f64::min),
            ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        )
    );
}

fn brazilian_platen_contact() {
    use rockfit::virtual_lab::specimen::ball_extent;
    let spec = SampleSpec::disc(0.16, 14.4, 1);
    let opts = RunOptions {
        cache_dir: None,
        ..RunOptions::default()
    };
    let (packed, _) = packed_sample(&spec, None).unwrap();
    let mut sp = prepare(&MicroParams::paper_table4(), &packed, &opts).unwrap();
    let (zl, zh) = (sp.walls[4], sp.walls[5]);
    let world = &mut sp.world;
    world.prepare().unwrap();
    let show = |world: &rockfit::dem::World, tag: &str| {
        let (lo, hi) = ball_extent(world, 2);
        let (xl, xh) = ball_extent(world, 0);
        eprintln!(
            "{tag}: step {} walls z {:.6} {:.6}, balls z {:.6} {:.6} x {:.6} {:.6}, forces {:.3e} {:.3e} contacts {} {} bonds {} cracks {}",
            world.steps(), world.walls()[zl].point[2], world.walls()[zh].point[2], lo, hi, xl, xh,
            world.wall_force_n(zl), world.wall_force_n(zh), world.wall_contacts(zl), world.wall_contacts(zh),
            world.num_bonds(), world.cracks().len()
        );
    };
    show(world, "start");
    let dt = world.dt_s();
    let speed = 0.5 * 2e-7 * 0.16 / dt;
    for i in [zl, zh] {
        world.walls_mut()[i].control = WallControl::Velocity { speed_m_s: speed };
    }
    for k in 0..30 {
        world.cycle(1000).unwrap();
        show(world, &format!("{k}"));
    }
}

fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("relaxation") => relaxation_at_fixed_platens(),
        Some("packing") => packing_statistics(),
        Some("disc") => disc_statistics(),
        Some("brazilian") => brazilian_platen_contact(),
        _ => {
            eprintln!("usage: virtual_lab_diag relaxation|packing|disc|brazilian");
            std::process::exit(2);
        }
    }
}

//! Helpers shared by the integration tests: a test file includes them with `mod support;`.
//! Scratch folders, the CI rule for missing data or environment, two-ball set-ups, and
//! small DEM samples built from the public `World` API (`dem`), the local Slurm (`slurm`).

#![allow(dead_code)]

pub mod dem;
pub mod slurm;

use std::path::PathBuf;

use rockfit::calibrate::{Outcome, VirtualTest};
use rockfit::dem::{Vec3, World};
use rockfit::measured::Curve;
use rockfit::virtual_lab::TestSpec;

/// An empty scratch folder for this test process: `<temp>/rockfit-<pid>-<name>`, removed
/// first if an earlier run left it.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rockfit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Whether this is a CI run (`CI=true`, set by `.ci/run`).
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// A test that cannot check what it is for here, because `why` (data or environment)
/// is missing. Under CI=true that is a failure, so a CI pass never means "checked nothing";
/// elsewhere the test says loudly that it skipped, and its caller returns.
pub fn skip(test: &str, why: &str) {
    if in_ci() {
        panic!("CI=true and {test} cannot run: {why}");
    }
    eprintln!("\n*** SKIPPED {test}: {why} (it fails instead under CI=true) ***\n");
}

/// The published reference data (`../shared/data/<sub>` beside the repository), or `None`
/// after [`skip`] when it is missing.
pub fn shared_data(test: &str, sub: &str) -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(sub);
    if d.is_dir() {
        Some(d)
    } else {
        skip(test, &format!("{} not found", d.display()));
        None
    }
}

/// Two-ball tests: ball 0 held at the origin at rest, ball 1 at `x2` with velocity `v2`
/// and spin `w2`, set before each step.
pub fn hold(w: &mut World, x2: Vec3, v2: Vec3, w2: Vec3) {
    let b = w.balls_mut();
    b.pos[0] = Vec3::zeros();
    b.pos[1] = x2;
    b.vel[0] = Vec3::zeros();
    b.vel[1] = v2;
    b.angvel[0] = Vec3::zeros();
    b.angvel[1] = w2;
}

/// A closed-form lab's reading of `test` on sample `seed` (the closed-form labs of the
/// calibration and posterior recovery tests): the elastic probe does not break, a Brazilian
/// disc fails at `tensile_mpa`, a compression test at `ucs + q σ3`; the peak, E and ν each
/// carry `noise` of their own seed; no cracks, a stub curve.
pub fn closed_form_reading(
    test: &VirtualTest,
    seed: u64,
    noise: fn(u64) -> f64,
    (e_gpa, nu, ucs_mpa, q): (f64, f64, f64, f64),
    tensile_mpa: f64,
) -> Outcome {
    let peak_mpa = match test {
        VirtualTest::Elastic => 1e9,
        VirtualTest::Test(TestSpec::Brazilian) => tensile_mpa,
        VirtualTest::Test(t) => ucs_mpa + q * t.sigma3_mpa(),
    } * (1.0 + noise(seed));
    Outcome {
        peak_mpa,
        youngs_modulus_gpa: Some(e_gpa * (1.0 + noise(seed + 1))),
        poisson_ratio: Some(nu * (1.0 + noise(seed + 2))),
        cracks_tension: 0,
        cracks_shear: 0,
        steps: 0,
        wall_s: 0.0,
        stop: "strain_limit".into(),
        curve: Curve {
            axial_strain: vec![0.0, 0.001],
            axial_stress_mpa: vec![0.0, 1.0],
            lateral_strain: None,
        },
    }
}

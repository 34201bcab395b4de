//! Platen seating (`RunOptions::seat_stress_pa`): a UCS specimen whose loaded face meets
//! its platen at a few balls reads a toe (initial tangent over 0–10 % of the peak well
//! below E50) that no bond or crack explains; seating the platens under a small stress
//! first removes it and leaves the peak and E where they were.

use rockfit::measured::curve::toe_ratio;
use rockfit::params::MicroParams;
use rockfit::virtual_lab::{run_test, RunOptions, SampleSpec, TestSpec};

#[test]
fn seating_the_platens_removes_the_seating_toe() {
    // Default (Fast) genesis, L/Dmin 10, seed 1: one z platen touches 1 of its ≈ 50 face
    // balls within 0.1 % of Rmin (examples/genesis_schedule_ucs.rs, "seat" column).
    let spec = SampleSpec::cube(0.16, 10.0, 1);
    let params = MicroParams::paper_table4();
    let seated = RunOptions {
        cache_dir: None,
        ..RunOptions::default()
    };
    let base = RunOptions {
        seat_stress_pa: 0.0,
        ..seated.clone()
    };
    let seat_pa = seated.seat_stress_pa;
    assert!(seat_pa > 0.0, "UCS tests seat their platens by default");
    let r0 = run_test(&params, &spec, &TestSpec::Ucs, &base).unwrap();
    let r1 = run_test(&params, &spec, &TestSpec::Ucs, &seated).unwrap();
    let toe = |r: &rockfit::virtual_lab::TestResult| {
        toe_ratio(&r.measured_curve()).expect("a curve long enough to measure")
    };
    let (t0, t1) = (toe(&r0), toe(&r1));
    eprintln!(
        "toe ratio {t0:.3} → {t1:.3}; peak {:.4} → {:.4} MPa; E {:.4} → {:.4} GPa",
        r0.peak_stress_pa * 1e-6,
        r1.peak_stress_pa * 1e-6,
        r0.young_modulus_pa * 1e-9,
        r1.young_modulus_pa * 1e-9
    );
    assert!(
        t0 < 0.85,
        "this specimen should seat on a few balls (toe ratio {t0:.3})"
    );
    // Measured 0.693 → 0.975; over seeds 1–10 of both schedules seated ratios lie in
    // 0.95–1.03 (docs/virtual_lab.md).
    assert!(
        t1 > 0.92,
        "seated, the curve should be straight from the start ({t1:.3})"
    );
    assert!((r1.peak_stress_pa / r0.peak_stress_pa - 1.0).abs() < 0.02);
    assert!((r1.young_modulus_pa / r0.young_modulus_pa - 1.0).abs() < 0.02);
    // The test starts from the seating stress, not from zero.
    let first = r1.curve.first().unwrap().axial_stress_pa;
    assert!(
        (first / seat_pa - 1.0).abs() < 0.1,
        "first point at {first} Pa"
    );
}

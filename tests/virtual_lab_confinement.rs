//! The confining stages of a true-triaxial test: a specimen that cannot hold σ1 = σ2 over σ3
//! fails with a message that says so (it flows out between the σ3 walls), stopped early, not
//! after the stage's whole step budget as a servo that "did not reach its targets".

use rockfit::params::MicroParams;
use rockfit::virtual_lab::{run_test, RunOptions, SampleSpec, TestSpec};

/// Table 4 at L/Dmin 6, seed 1, packed afresh (no disk cache).
fn specimen() -> (SampleSpec, MicroParams, RunOptions) {
    let opts = RunOptions {
        cache_dir: None,
        ..RunOptions::default()
    };
    (
        SampleSpec::cube(0.16, 6.0, 1),
        MicroParams::paper_table4(),
        opts,
    )
}

/// (σ3, σ2) in MPa, in the order the assertions read them.
fn true_triaxial(sigma3_mpa: f64, sigma2_mpa: f64) -> TestSpec {
    TestSpec::true_triaxial_mpa(sigma2_mpa, sigma3_mpa)
}

#[test]
fn a_specimen_beyond_its_strength_under_confinement_is_reported_as_failed() {
    // Table 4 at L/Dmin 6 has a UCS near 4 MPa (reports/studies/resolution): σ1 = σ2 = 20 MPa
    // over σ3 = 0.5 MPa is far beyond its strength on the σ1 = σ2 path.
    let (spec, params, opts) = specimen();
    let opts = RunOptions {
        max_steps: 400_000,
        ..opts
    };
    let err = run_test(&params, &spec, &true_triaxial(0.5, 20.0), &opts)
        .expect_err("σ1 = σ2 = 20 MPa over σ3 = 0.5 MPa must fail the specimen");
    let text = format!("{err:#}");
    eprintln!("{text}");
    assert!(
        text.contains("raising σ1 = σ2 to σ2")
            && text.contains("the specimen failed under the confining stresses"),
        "{text}"
    );
    assert!(!text.contains("try a larger servo_chi"), "{text}");
    // Stopped once a σ3 wall had moved 20 % of the side, well inside the stage's budget.
    let steps: u64 = text
        .split("after ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("the message gives the steps");
    assert!(steps < opts.max_steps / 2, "{steps} steps");
}

#[test]
fn a_state_within_its_strength_still_reaches_its_axial_peak() {
    // The same specimen at σ1 = σ2 = 2 MPa over σ3 = 0.5 MPa: a peak above σ2.
    let (spec, params, opts) = specimen();
    let r = run_test(&params, &spec, &true_triaxial(0.5, 2.0), &opts).unwrap();
    assert!(r.peak_stress_pa > 2.0e6, "peak {} Pa", r.peak_stress_pa);
}

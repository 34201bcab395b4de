//! The virtual laboratory across the range of real rocks: Ec from 0.1 to 100 GPa and bond
//! strengths from 0.5 to 500 MPa, at the modulus ratios rocks have (E/UCS about 100–1,000,
//! Deere & Miller). Every test runs and reads a post-peak drop, and the model scales as
//! it should: stresses ∝ Ec at a fixed σ̄c/Ec (time ∝ 1/√Ec, the servo gains ∝ 1/k), so a
//! weak and a hard rock with the same ratio break at the same σ/σ̄c (the packing's prestress,
//! capped at the genesis 50 kPa, is a fraction of a per cent of these strengths). Bonds too
//! weak for the prestress fail before any test with a message naming them.

use rockfit::params::MicroParams;
use rockfit::virtual_lab::{run_test, RunOptions, SampleSpec, StopReason, TestResult, TestSpec};

/// Table 4 at contact and bond modulus `ec_pa` and both bond strengths `strength_pa`
/// (scatter 25 % as in the paper).
fn rock(ec_pa: f64, strength_pa: f64) -> MicroParams {
    let mut p = MicroParams::paper_table4();
    p.contact_modulus_pa = ec_pa;
    p.bond_modulus_pa = ec_pa;
    p.bond_tensile_mean_pa = strength_pa;
    p.bond_shear_mean_pa = strength_pa;
    p.bond_tensile_std_pa = 0.25 * strength_pa;
    p.bond_shear_std_pa = 0.25 * strength_pa;
    p
}

fn opts() -> RunOptions {
    RunOptions {
        cache_dir: None,
        ..RunOptions::default()
    }
}

/// (Ec, σ̄c) pairs, Pa: the range's two ends and its middle at Ec/σ̄c = 200 and 1,000.
const GRID: [(f64, f64); 6] = [
    (0.1e9, 0.5e6),
    (0.5e9, 0.5e6),
    (3e9, 15e6),
    (3e9, 3e6),
    (100e9, 500e6),
    (100e9, 100e6),
];

/// The four tests, confinements as fractions of σ̄c (σ3 = 5 %, σ2 = 20 %).
fn tests(strength_pa: f64) -> [(TestSpec, SampleSpec); 4] {
    let cube = SampleSpec::cube(0.05, 6.0, 1);
    [
        (TestSpec::Ucs, cube.clone()),
        (
            TestSpec::Triaxial {
                confining_pa: 0.05 * strength_pa,
            },
            cube.clone(),
        ),
        (
            TestSpec::TrueTriaxial {
                sigma2_pa: 0.2 * strength_pa,
                sigma3_pa: 0.05 * strength_pa,
            },
            cube,
        ),
        (TestSpec::Brazilian, SampleSpec::disc(0.05, 10.0, 1)),
    ]
}

fn strength_pa(r: &TestResult) -> f64 {
    r.tensile_strength_pa.unwrap_or(r.peak_stress_pa)
}

#[test]
#[ignore = "slow: four tests on each of six rocks (18 s in release); .ci/run's release pass runs it"]
fn every_test_runs_and_peaks_from_weak_to_hard_rock() {
    // Strength / σ̄c of each test at each grid point.
    let mut rows: Vec<(f64, f64, Vec<f64>)> = Vec::new();
    let mut e_over_ec = Vec::new();
    for &(ec, sc) in &GRID {
        let p = rock(ec, sc);
        let mut reads = Vec::new();
        for (test, sample) in tests(sc) {
            let r = run_test(&p, &sample, &test, &opts()).unwrap_or_else(|e| {
                panic!(
                    "{test:?} at Ec {:.1} GPa, σ̄c {:.1} MPa: {e:#}",
                    ec * 1e-9,
                    sc * 1e-6
                )
            });
            // A read peak: the curve falls well below it afterwards. (A Brazilian disc at
            // Ec/σ̄c = 200 peaks at 2 % platen travel and falls to 3 % of its peak by the
            // 3 % strain limit, before its stop rule's twice-the-peak travel.)
            let peak = r.peak_stress_pa;
            let last = r.curve.last().expect("a curve").axial_stress_pa;
            assert!(
                r.stop_reason == StopReason::PostPeakDrop
                    || (r.stop_reason == StopReason::StrainLimit && last < 0.8 * peak),
                "{test:?} at Ec {:.1} GPa, σ̄c {:.1} MPa should pass its peak ({:?}, last \
                 {last:.3e} Pa of a {peak:.3e} Pa peak)",
                ec * 1e-9,
                sc * 1e-6,
                r.stop_reason
            );
            let s = strength_pa(&r);
            assert!(s.is_finite() && s > 0.0);
            reads.push(s / sc);
            if matches!(test, TestSpec::Ucs) {
                e_over_ec.push(r.young_modulus_pa / ec);
            }
        }
        eprintln!(
            "Ec {:6.1} GPa σ̄c {:6.1} MPa: E/Ec {:.3}; UCS, triaxial, true-triaxial, Brazilian / σ̄c = {:.3} {:.3} {:.3} {:.3}",
            ec * 1e-9,
            sc * 1e-6,
            e_over_ec.last().unwrap(),
            reads[0],
            reads[1],
            reads[2],
            reads[3]
        );
        rows.push((ec, sc, reads));
    }
    // Scaling: at the same σ̄c/Ec every strength over σ̄c agrees from 0.5 to 500 MPa. Below
    // the genesis modulus (1.25 GPa) the model is exactly self-similar (prestress ∝ Ec; the
    // 50 kPa seating stress moves the weak end's UCS by 0.2 %); above it the packing is
    // expanded to the genesis prestress before bonding, which opens its least loaded
    // contacts by up to 4e-5 of their length: measured within 3.2 % (UCS at Ec/σ̄c 1,000).
    for ratio in [200.0, 1000.0] {
        let same: Vec<&(f64, f64, Vec<f64>)> = rows
            .iter()
            .filter(|(ec, sc, _)| ((ec / sc) / ratio - 1.0).abs() < 1e-9)
            .collect();
        assert!(same.len() >= 2);
        for k in 0..4 {
            let v: Vec<f64> = same.iter().map(|r| r.2[k]).collect();
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, 0.0f64), |a, &x| (a.0.min(x), a.1.max(x)));
            let tol = 0.05;
            assert!(
                hi / lo - 1.0 < tol,
                "test {k} at Ec/σ̄c = {ratio}: strength/σ̄c {v:?} should not depend on Ec"
            );
        }
    }
}

#[test]
fn bonds_too_weak_for_the_prestress_are_named_before_the_test() {
    // Table 4's stiffness with 0.05 MPa bonds: the packing's 50 kPa prestress breaks them on
    // release (7 of 1,367 kept at L/Dmin 10, seed 2; L/Dmin 6 here, quick in debug). Without
    // this check a sample like it once failed in the seating servo after 500,000 steps with
    // "try a larger servo_chi".
    let p = rock(1.25e9, 0.05e6);
    let e = run_test(
        &p,
        &SampleSpec::cube(0.061, 6.0, 2),
        &TestSpec::Ucs,
        &opts(),
    )
    .expect_err("no sample to test");
    let msg = format!("{e:#}");
    assert!(msg.contains("fell apart on release"), "{msg}");
    assert!(
        msg.contains("0.050 MPa prestress"),
        "names the prestress: {msg}"
    );
    assert!(msg.contains("σ̄c 0.050 MPa"), "names the strength: {msg}");
}

#[test]
fn a_stiff_rock_carries_the_genesis_prestress_not_47_times_it() {
    // A granite's Ec with the paper's 4.25 MPa bonds: with the packing's overlaps made at
    // 1.25 GPa its contacts would lock in 2.4 MPa and break 1,306 of 1,367 bonds on release.
    // Expanded to the genesis stress first, the sample keeps its bonds and its test runs
    // (UCS 3.37 MPa at L/Dmin 10; L/Dmin 6 here, quick in debug).
    let p = rock(59.4e9, 4.25e6);
    let r = run_test(
        &p,
        &SampleSpec::cube(0.061, 6.0, 2),
        &TestSpec::Ucs,
        &opts(),
    )
    .unwrap();
    assert!(
        r.peak_stress_pa > 0.5 * 4.25e6,
        "peak {} Pa",
        r.peak_stress_pa
    );
    assert!(rockfit::virtual_lab::specimen::prestress_pa(&p) == 4e-5 * 1.25e9);
}

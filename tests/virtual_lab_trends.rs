//! The physics trends the paper reports, on very coarse samples: peak rises with σ3
//! (triaxial) and with σ2 at fixed σ3 (true triaxial); the Brazilian strength is well
//! below the UCS with mostly tensile cracks; shear cracks gain on tensile ones as
//! confinement rises; a UCS curve has a peak, a post-peak drop and sensible E and ν.

use rayon::prelude::*;
use rockfit::params::MicroParams;
use rockfit::virtual_lab::{run_test, RunOptions, SampleSpec, StopReason, TestResult, TestSpec};

const RES: f64 = 9.0;

fn opts() -> RunOptions {
    RunOptions {
        cache_dir: None,
        ..RunOptions::default()
    }
}

fn run_all(specs: &[(SampleSpec, TestSpec)]) -> Vec<TestResult> {
    let p = MicroParams::paper_table4();
    specs
        .par_iter()
        .map(|(s, t)| run_test(&p, s, t, &opts()).unwrap())
        .collect()
}

fn mpa(v: f64) -> f64 {
    v * 1e-6
}

#[test]
#[ignore = "slow: a UCS and three triaxial tests × 2 seeds at L/Dmin 9; .ci/run's release pass runs it"]
fn confinement_raises_strength_and_shear_cracking() {
    let seeds = [1u64, 2];
    let sigma3 = [0.0, 0.53e6, 1.11e6, 1.64e6];
    let mut specs = vec![];
    for &seed in &seeds {
        for &s3 in &sigma3 {
            let t = if s3 == 0.0 {
                TestSpec::Ucs
            } else {
                TestSpec::Triaxial { confining_pa: s3 }
            };
            specs.push((SampleSpec::cube(0.16, RES, seed), t));
        }
    }
    let r = run_all(&specs);
    let mean = |k: usize| {
        (0..seeds.len())
            .map(|s| r[s * sigma3.len() + k].peak_stress_pa)
            .sum::<f64>()
            / seeds.len() as f64
    };
    let peaks: Vec<f64> = (0..sigma3.len()).map(mean).collect();
    eprintln!(
        "triaxial peaks (MPa): {:?}",
        peaks.iter().map(|p| mpa(*p)).collect::<Vec<_>>()
    );
    for k in 1..peaks.len() {
        assert!(peaks[k] > peaks[k - 1], "peak must rise with σ3: {peaks:?}");
    }
    // Every test saw its peak and stopped after it.
    for t in &r {
        assert_eq!(
            t.stop_reason,
            StopReason::PostPeakDrop,
            "{:?} {:?}",
            t.test,
            t.stop_reason
        );
    }
    // Shear relative to tensile cracks grows from UCS to the highest σ3.
    let ratio = |k: usize| {
        let (s, t) = (0..seeds.len()).fold((0, 0), |(s, t), i| {
            let c = r[i * sigma3.len() + k].cracks_total;
            (s + c.shear, t + c.tension)
        });
        s as f64 / t.max(1) as f64
    };
    eprintln!(
        "shear/tension ratio: UCS {:.3}, σ3 = 1.64 MPa {:.3}",
        ratio(0),
        ratio(3)
    );
    assert!(ratio(3) > ratio(0));

    let ucs = &r[0];
    assert!(
        ucs.young_modulus_pa > 0.2e9 && ucs.young_modulus_pa < 5e9,
        "E {}",
        ucs.young_modulus_pa
    );
    assert!(
        ucs.poisson_ratio > 0.0 && ucs.poisson_ratio < 0.5,
        "ν {}",
        ucs.poisson_ratio
    );
    assert!(
        ucs.sphere_peak_stress_pa > 0.5 * ucs.peak_stress_pa
            && ucs.sphere_peak_stress_pa < 2.0 * ucs.peak_stress_pa
    );
    assert!(
        ucs.cracks
            .iter()
            .all(|c| c.strain >= 0.0 && c.strain <= 0.03),
        "cracks carry the axial strain"
    );
}

#[test]
#[ignore = "slow: three true-triaxial tests × 2 seeds at L/Dmin 9; .ci/run's release pass runs it"]
fn sigma2_raises_true_triaxial_strength_at_fixed_sigma3() {
    let s3 = 0.53e6;
    let sigma2 = [0.53e6, 1.6e6, 2.7e6];
    let mut specs = vec![];
    for &seed in &[1u64, 2] {
        for &s2 in &sigma2 {
            specs.push((
                SampleSpec::cube(0.16, RES, seed),
                TestSpec::TrueTriaxial {
                    sigma2_pa: s2,
                    sigma3_pa: s3,
                },
            ));
        }
    }
    let r = run_all(&specs);
    let peaks: Vec<f64> = (0..sigma2.len())
        .map(|k| 0.5 * (r[k].peak_stress_pa + r[sigma2.len() + k].peak_stress_pa))
        .collect();
    eprintln!(
        "true-triaxial peaks at σ3 = 0.53 MPa (MPa): {:?}",
        peaks.iter().map(|p| mpa(*p)).collect::<Vec<_>>()
    );
    for k in 1..peaks.len() {
        assert!(
            peaks[k] > peaks[k - 1],
            "peak must rise with σ2 over the first steps: {peaks:?}"
        );
    }
    // The servo walls held σ2 and σ3 during axial loading.
    let t = &r[2];
    let last = t.curve[t.curve.len() / 2];
    assert!(
        (last.stress_x_pa / s3 - 1.0).abs() < 0.1,
        "σ3 held: {}",
        last.stress_x_pa
    );
    assert!(
        (last.stress_y_pa / 2.7e6 - 1.0).abs() < 0.1,
        "σ2 held: {}",
        last.stress_y_pa
    );
}

#[test]
#[ignore = "slow: a Brazilian test at D/Dmin 14.4 and a UCS test at L/Dmin 9; .ci/run's release pass runs it"]
fn brazilian_strength_is_well_below_ucs_with_tensile_cracks() {
    let specs = [
        (SampleSpec::disc(0.16, RES * 1.6, 1), TestSpec::Brazilian),
        (SampleSpec::cube(0.16, RES, 1), TestSpec::Ucs),
    ];
    let r = run_all(&specs);
    let (bz, ucs) = (&r[0], &r[1]);
    let st = bz.tensile_strength_pa.unwrap();
    eprintln!(
        "Brazilian σt {:.3} MPa (sphere {:.3}), UCS {:.3} MPa, cracks {:?}",
        mpa(st),
        mpa(bz.sphere_peak_stress_pa),
        mpa(ucs.peak_stress_pa),
        bz.cracks_at_peak
    );
    assert!(st > 0.0 && st < 0.5 * ucs.peak_stress_pa);
    assert_eq!(st, bz.peak_stress_pa);
    // σt = 2P/(πDt) with the peak platen force P, the disc's D and t.
    let (d, t) = match bz.sample.shape {
        rockfit::virtual_lab::SampleShape::Disc {
            diameter_m,
            thickness_m,
        } => (diameter_m, thickness_m),
        _ => unreachable!(),
    };
    let p = bz.peak_platen_force_n;
    assert!((st / (2.0 * p / (std::f64::consts::PI * d * t)) - 1.0).abs() < 1e-12);
    // The disc fails at its centre in tension: the sphere there reads σxx of the same order.
    assert!(bz.sphere_peak_stress_pa > 0.3 * st && bz.sphere_peak_stress_pa < 3.0 * st);
    let c = bz.cracks_total;
    assert!(c.tension > c.shear, "mostly tensile: {c:?}");
}

/// A sample with 60 % of its contacts gapped carries almost nothing until the gaps close;
/// the platens' start-up ringing made a 0.03–0.04 MPa "peak" there, and the stop rule ended
/// the test at it, with no bond broken (reports/extensions, seeds 2 and 3 at L/Dmin 10,
/// 126 steps under the loading-rate schedule). A drop counts only after damage now: the
/// test reaches the sample's real peak, with cracks.
#[test]
fn a_mostly_gapped_sample_is_not_stopped_by_start_up_ringing() {
    let p = MicroParams {
        gapped_contact_fraction: 0.6,
        gapped_contact_max_ratio: 0.002,
        ..MicroParams::paper_table4()
    };
    let r = run_test(
        &p,
        &SampleSpec::cube(0.16, 10.0, 2),
        &TestSpec::Ucs,
        &opts(),
    )
    .unwrap();
    let cracks = r.cracks_total.tension + r.cracks_total.shear;
    assert!(
        cracks > 0,
        "stopped with no bond broken: {:?}",
        r.stop_reason
    );
    assert!(
        r.peak_stress_pa > 0.3e6,
        "peak {:.3} MPa: the start-up ringing, not the sample",
        mpa(r.peak_stress_pa)
    );
}

/// The schedule's middle stage (`mid_rate_factor`, ×4 by default) saves steps between the
/// end of the fast stage and the approach to the peak, and keeps the curve points at the
/// strain spacing of the set rate (the readings of E, ν and the peak see the same grid).
#[test]
#[ignore = "slow: a true-triaxial test at L/Dmin 12 with and without the middle stage; .ci/run's release pass runs it"]
fn the_middle_stage_saves_steps_and_keeps_the_strain_grid() {
    let p = MicroParams::paper_table4();
    // At L/Dmin 9 the curve bends too soon for the stage to matter (2 % fewer steps).
    let sample = SampleSpec::cube(0.16, 12.0, 1);
    let test = TestSpec::true_triaxial_mpa(5.64, 2.256);
    let runs: Vec<TestResult> = [1.0, 4.0]
        .par_iter()
        .map(|&mid| {
            let o = RunOptions {
                mid_rate_factor: mid,
                ..opts()
            };
            run_test(&p, &sample, &test, &o).unwrap()
        })
        .collect();
    let (two, three) = (&runs[0], &runs[1]);
    // Steps to the peak: after it the stop depends on the failure path (at this coarse
    // resolution a different path can add more post-peak steps than the stage saved).
    let to_peak = |r: &TestResult| {
        r.curve
            .iter()
            .max_by(|a, b| a.axial_stress_pa.total_cmp(&b.axial_stress_pa))
            .unwrap()
            .step
    };
    eprintln!(
        "steps to the peak {} -> {}, in all {} -> {}, peak {:.3} -> {:.3} MPa",
        to_peak(two),
        to_peak(three),
        two.steps,
        three.steps,
        mpa(two.peak_stress_pa),
        mpa(three.peak_stress_pa)
    );
    assert!(
        (to_peak(three) as f64) < 0.9 * to_peak(two) as f64,
        "{} steps to the peak with the middle stage, {} without",
        to_peak(three),
        to_peak(two)
    );
    let spacing = |r: &TestResult| {
        let c = &r.curve;
        let n = c.len().min(40);
        (c[n - 1].axial_strain - c[1].axial_strain) / (n - 2) as f64
    };
    let (a, b) = (spacing(two), spacing(three));
    assert!((a - b).abs() < 0.02 * a, "strain per point {a:e} vs {b:e}");
}

/// Closing bonds (issue 38): the same sample with every bond's compression opened by a
/// closure gap starts soft — initial tangent well below E50, where the parallel bond's is
/// about E50 — and keeps most of its strength, since every bond is still there.
#[test]
#[ignore = "slow: UCS tests with and without closing bonds at L/Dmin 10; .ci/run's release pass runs it"]
fn closing_bonds_give_a_toe_and_keep_the_strength() {
    let base = MicroParams::paper_table4();
    let closing = MicroParams {
        closure_gap_ratio: 0.008,
        ..base.clone()
    };
    // L/Dmin 10: at 8 the parallel bond's own toe read 0.34 on seed 1 (reports/extensions:
    // 0.99 ± 0.02 at 10, closing bonds at this gap 0.29 ± 0.01)..
    let sample = SampleSpec::cube(0.16, 10.0, 1);
    let runs: Vec<TestResult> = [&base, &closing]
        .par_iter()
        .map(|p| run_test(p, &sample, &TestSpec::Ucs, &opts()).unwrap())
        .collect();
    let toe = |r: &TestResult| {
        rockfit::measured::curve::toe_ratio(&r.measured_curve()).expect("a curve to its peak")
    };
    let (b, c) = (&runs[0], &runs[1]);
    eprintln!(
        "toe {:.2} -> {:.2}, UCS {:.2} -> {:.2} MPa, bonds {} -> {}",
        toe(b),
        toe(c),
        mpa(b.peak_stress_pa),
        mpa(c.peak_stress_pa),
        b.sample_info.bonds,
        c.sample_info.bonds
    );
    assert!(toe(b) > 0.8, "the parallel bond's own toe {:.2}", toe(b));
    assert!(toe(c) < 0.5, "closing bonds' toe {:.2}", toe(c));
    assert!(
        c.peak_stress_pa > 0.75 * b.peak_stress_pa,
        "UCS {:.2} of the base's {:.2} MPa",
        mpa(c.peak_stress_pa),
        mpa(b.peak_stress_pa)
    );
    assert_eq!(
        c.sample_info.bonds, b.sample_info.bonds,
        "the bonded network stays whole"
    );
}

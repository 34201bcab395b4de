//! Calibration recovers known micro-parameters: "lab" targets are produced by
//! the DEM virtual lab itself from chosen parameters, and the Yang sequence,
//! started from the paper's Table 4, must find them again. The targets come from
//! the same sample seeds the calibration uses, so the sample-to-sample scatter of
//! these tiny samples (≈ 100 balls) does not blur what is tested: the sequence.

use rockfit::calibrate::dem_lab::DemLab;
use rockfit::calibrate::problems::{set_strengths, Knob};
use rockfit::calibrate::{
    calibrate, DriverConfig, Evaluator, Store, Targets, VirtualLab, VirtualTest,
};
use rockfit::params::MicroParams;

const RESOLUTION: f64 = 6.0;

#[test]
fn recovers_known_micro_parameters() {
    let lab = DemLab::new(0.16, 0.05, RESOLUTION, Some("cache/samples".into()));
    let mut truth = MicroParams::paper_table4();
    Knob::Modulus.apply(&mut truth, 2.0);
    Knob::StiffnessRatio.apply(&mut truth, 1.8);
    set_strengths(&mut truth, 6.0, 6.0);
    truth.friction = 0.35;

    // the "lab": E and ν from unbreakable-bond runs (what stages 1–2 match), UCS from ordinary runs
    let lab_seeds = [1u64, 2];
    let mut strong = truth.clone();
    set_strengths(&mut strong, 1e6, 1e6);
    let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
    let el: Vec<_> = lab_seeds
        .iter()
        .map(|&s| lab.run(&strong, &VirtualTest::Elastic, s).unwrap())
        .collect();
    let ucs: Vec<_> = lab_seeds
        .iter()
        .map(|&s| lab.run(&truth, &VirtualTest::Ucs, s).unwrap())
        .collect();
    let confinements = vec![0.5, 1.0, 1.5];
    let mut pts: Vec<(f64, f64)> = ucs.iter().map(|o| (0.0, o.peak_mpa)).collect();
    for &s3 in &confinements {
        for &s in &lab_seeds {
            pts.push((
                s3,
                lab.run(&truth, &VirtualTest::Triaxial { sigma3_mpa: s3 }, s)
                    .unwrap()
                    .peak_mpa,
            ));
        }
    }
    let phi = rockfit::lab::fit_mohr_coulomb(&pts)
        .unwrap()
        .friction_angle_deg;
    let targets = Targets {
        youngs_modulus_gpa: mean(el.iter().map(|o| o.youngs_modulus_gpa.unwrap()).collect()),
        poisson_ratio: mean(el.iter().map(|o| o.poisson_ratio.unwrap()).collect()),
        ucs_mpa: mean(ucs.iter().map(|o| o.peak_mpa).collect()),
        friction_angle_deg: Some(phi),
        tensile_mpa: None,
        confinements_mpa: confinements,
    };
    eprintln!("targets from the engine: {targets:?}");

    let store = Store::open(None).unwrap();
    let eval = Evaluator::new(&lab, &store, vec![1, 2]);
    let cfg = DriverConfig {
        rel_tol: 0.01,
        within_noise: false,
        polish_iters: 0,
        ..DriverConfig::default()
    };
    let cal = calibrate(&eval, &targets, &cfg).unwrap();
    let p = &cal.params;
    for s in &cal.stages {
        eprintln!(
            "{}: {} = {:.4} → {:.4} (target {:.4}) {}",
            s.stage,
            s.knob.label(),
            s.value,
            s.achieved.value,
            s.target,
            s.note
        );
    }
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(
        rel(p.contact_modulus_pa, truth.contact_modulus_pa) < 0.10,
        "Ec {} vs {}",
        p.contact_modulus_pa,
        truth.contact_modulus_pa
    );
    assert!(
        rel(p.contact_stiffness_ratio, truth.contact_stiffness_ratio) < 0.15,
        "kr {} vs {}",
        p.contact_stiffness_ratio,
        truth.contact_stiffness_ratio
    );
    assert!(
        rel(p.bond_tensile_mean_pa, truth.bond_tensile_mean_pa) < 0.12,
        "σ̄c {} vs {}",
        p.bond_tensile_mean_pa,
        truth.bond_tensile_mean_pa
    );
    assert!(
        rel(p.friction, truth.friction) < 0.3,
        "μ {} vs {}",
        p.friction,
        truth.friction
    );
    assert_eq!(p.bond_tensile_mean_pa, p.bond_shear_mean_pa);
    assert_eq!(p.bond_tensile_std_pa, 0.25 * p.bond_tensile_mean_pa);
}

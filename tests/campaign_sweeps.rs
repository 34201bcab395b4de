//! Parameter-study specs: every committed spec parses; bad specs are rejected; `bond_cov`
//! and micro-parameter values land in the parameters; a tiny study's Mohr–Coulomb envelope
//! is the closed form of its two conventional tests.

use rockfit::campaign::runner::RunnerOptions;
use rockfit::campaign::sweeps::{run_and_report, StudySpec};
use rockfit::params::{LawKind, MicroParams};
use rockfit::virtual_lab::RunOptions;

#[test]
fn committed_specs_parse_and_apply() {
    let base = MicroParams::paper_table4();
    for f in [
        "study_resolution",
        "study_bond_cov",
        "study_friction",
        "study_bond_model",
    ] {
        let s = StudySpec::read(format!("experiments/{f}.json").as_ref()).unwrap();
        assert!(!s.values.is_empty(), "{f}");
    }
    let s = StudySpec::read("experiments/study_bond_cov.json".as_ref()).unwrap();
    let (p, _) = s.apply(&base, &serde_json::json!(0.4), 12.0).unwrap();
    assert!((p.bond_tensile_std_pa - 0.4 * p.bond_tensile_mean_pa).abs() < 1e-6);
    assert!((p.bond_shear_std_pa - 0.4 * p.bond_shear_mean_pa).abs() < 1e-6);
    let s = StudySpec::read("experiments/study_bond_model.json".as_ref()).unwrap();
    let (p, _) = s.apply(&base, &serde_json::json!("contact"), 12.0).unwrap();
    assert_eq!(p.bond_kind, LawKind::Contact);
    let s = StudySpec::read("experiments/study_resolution.json".as_ref()).unwrap();
    let (_, r) = s.apply(&base, &serde_json::json!(18), 12.0).unwrap();
    assert_eq!(r, 18.0);
}

#[test]
fn bad_specs_are_rejected() {
    let bad = |t: &str| format!("{:#}", StudySpec::parse("s.json", t).unwrap_err());
    let e = bad(r#"{"name":"x","vary":"fricton","values":[0.5],"tests":[{"kind":"ucs"}]}"#);
    assert!(e.contains("fricton") && e.contains("neither"), "{e}");
    let e = bad(r#"{"name":"x","vary":"friction","values":[-0.5],"tests":[{"kind":"ucs"}]}"#);
    assert!(e.contains("friction must be a non-negative"), "{e}");
    let e = bad(
        r#"{"name":"x","vary":"friction","values":[0.5],"tests":[{"kind":"ucs","confining_mpa":1}]}"#,
    );
    assert!(e.contains("unknown field `confining_mpa`"), "{e}");
    let e = bad(
        r#"{"name":"x","vary":"friction","values":[0.5],"tests":[{"kind":"true_triaxial","sigma3_mpa":2,"sigma2_mpa":1}]}"#,
    );
    assert!(e.contains("σ2 ≥ σ3"), "{e}");
    let e = bad(r#"{"name":"x","vary":"bond_kind","values":["glue"],"tests":[{"kind":"ucs"}]}"#);
    assert!(e.contains("glue"), "{e}");
    let e =
        bad(r#"{"name":"x","vary":"friction","values":[0.5],"tests":[{"kind":"ucs"}],"seed":3}"#);
    assert!(e.contains("unknown field `seed`"), "{e}");
}

#[test]
fn tiny_friction_study_envelope_is_the_two_point_closed_form() {
    let dir = std::env::temp_dir().join(format!("rockfit-campaign-study-{}", std::process::id()));
    let spec = StudySpec::parse(
        "tiny",
        r#"{"name":"tiny_friction","vary":"friction","values":[0.3,0.9],
            "tests":[{"kind":"ucs"},{"kind":"triaxial","sigma3_mpa":1.128}],"seeds":1,"resolution":8}"#,
    )
    .unwrap();
    let runner = RunnerOptions {
        checkpoint_dir: Some(dir.join("runs")),
        run: RunOptions {
            cache_dir: None,
            ..Default::default()
        },
        ..Default::default()
    };
    let r = run_and_report(
        &spec,
        &MicroParams::paper_table4(),
        "Table 4",
        None,
        &runner,
        &dir,
        "test",
    )
    .unwrap();
    assert_eq!(r.rows.len(), 4);
    assert_eq!(r.counts.computed, 4);
    assert_eq!(r.envelopes.len(), 2);
    for (i, e) in r.envelopes.iter().enumerate() {
        let ucs = r.rows[2 * i].peak_mpa.mean;
        let tri = r.rows[2 * i + 1].peak_mpa.mean;
        // Two points: q = tan²(45° + φ/2) = Δσ1/Δσ3, C0 = σ1(σ3 = 0) = 2c·tan(45° + φ/2).
        let q = (tri - ucs) / 1.128;
        let phi = (2.0 * q.sqrt().atan() - std::f64::consts::FRAC_PI_2).to_degrees();
        assert!((e.phi_deg - phi).abs() < 1e-6, "{} vs {phi}", e.phi_deg);
        assert!((e.c0_mpa - ucs).abs() < 1e-6);
        assert!((e.c_mpa - ucs / (2.0 * q.sqrt())).abs() < 1e-6);
    }
    for f in [
        "README.md",
        "results.csv",
        "study.json",
        "ucs_peak.svg",
        "ucs_modulus.svg",
        "ucs_curves.svg",
        "friction_angle.svg",
        "cohesion.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // A rerun is served from the checkpoint.
    let r2 = run_and_report(
        &spec,
        &MicroParams::paper_table4(),
        "Table 4",
        None,
        &runner,
        &dir,
        "test",
    )
    .unwrap();
    assert_eq!((r2.counts.computed, r2.counts.reused), (0, 4));
    assert_eq!(r2.rows[1].peak_mpa, r.rows[1].peak_mpa);
    std::fs::remove_dir_all(dir).ok();
}

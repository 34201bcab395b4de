//! The posterior recovers known micro-parameters: the recovery study (`rockfit posterior
//! --recovery`) makes lab files at knobs drawn from the prior, on other seeds with the real
//! file's rows and scatter, and the 90 % intervals of every knob the data identify must hold
//! the truth in at least 8 of 10 cases. On a closed-form stand-in for the DEM (seconds), and
//! on the DEM at L/Dmin 6 (ignored: slow); the committed GAA study is checked as it stands.

mod support;

use std::path::Path;

use rockfit::calibrate::{Outcome, Store, VirtualLab, VirtualTest};
use rockfit::measured::read_lab_file;
use rockfit::params::MicroParams;
use rockfit::posterior::command::{dem_lab_for, stage_knobs};
use rockfit::posterior::design::prior_box;
use rockfit::posterior::recovery::{recover, Study};
use rockfit::posterior::Settings;

/// Smooth laws of the five knobs with a little seed noise.
struct ClosedForm;

fn noise(seed: u64) -> f64 {
    [0.004, -0.003, 0.002, -0.004, 0.001][(seed % 5) as usize]
}

impl VirtualLab for ClosedForm {
    fn run(&self, p: &MicroParams, test: &VirtualTest, seed: u64) -> anyhow::Result<Outcome> {
        let ec = p.contact_modulus_pa / 1e9;
        let kr = p.contact_stiffness_ratio;
        let s = p.bond_tensile_mean_pa / 1e6;
        let t = p.bond_shear_mean_pa / 1e6;
        let mu = p.friction;
        let e = 0.9 * ec / (0.8 + 0.1 * kr);
        let nu = 0.3 * (kr - 0.5) / (kr + 1.5);
        let ucs = 0.5 * s + 0.6 * t * mu.sqrt();
        let q = 1.5 + 1.2 * mu;
        Ok(support::closed_form_reading(
            test,
            seed,
            noise,
            (e, nu, ucs, q),
            0.3 * s,
        ))
    }
    fn fingerprint(&self) -> String {
        "closed-form posterior".into()
    }
    fn resolution(&self) -> f64 {
        1.0
    }
}

/// (Ec GPa, kr, σ̄c MPa, τ̄c MPa, μ) → micro-parameters.
fn params(x: [f64; 5]) -> MicroParams {
    let mut p = MicroParams::paper_table4();
    for ((k, _), v) in stage_knobs().iter().zip(x) {
        k.apply(&mut p, v);
    }
    p
}

fn repo(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The study on `lab` around `base` (prior ×/÷ 2), GAA's rows and scatter.
fn study(
    lab: &dyn VirtualLab,
    base: &MicroParams,
    n: usize,
    seeds: Vec<u64>,
    s: &Settings,
) -> Study {
    let real = read_lab_file(&repo("lab_data/gaa.csv")).unwrap();
    let axes = prior_box(base, &stage_knobs(), 2.0).unwrap();
    let store = Store::open(None).unwrap();
    let (st, tests) = recover(lab, &store, seeds, &real, base, &axes, n, s).unwrap();
    assert!(tests.computed > 0);
    for (c, k) in st
        .cases
        .iter()
        .flat_map(|c| c.marginals.iter().map(move |m| (c, m)))
    {
        eprintln!(
            "case {}: {} truth {:.4} 90 % [{:.4}, {:.4}] width {:.2}",
            c.case,
            k.label,
            c.truth[st.knobs.iter().position(|x| x.label == k.label).unwrap()],
            k.q05,
            k.q95,
            k.width_ratio
        );
    }
    for c in &st.cases {
        assert!(
            c.acceptance > 0.1,
            "case {}: acceptance {}",
            c.case,
            c.acceptance
        );
    }
    st
}

fn assert_identified(st: &Study, pinned: &[usize]) {
    for &k in pinned {
        let r = &st.knobs[k];
        assert!(r.identified_by_data, "{} not identified: {r:?}", r.label);
    }
    for k in &st.knobs {
        if !k.identified_by_data {
            // reported as such: wide, not a false precision
            assert!(k.median_width_ratio >= 0.5, "{k:?}");
        }
    }
}

#[test]
fn the_posterior_holds_the_truth_of_ten_closed_form_labs() {
    let s = Settings {
        design: 30,
        refine: 6,
        verify: 2,
        steps: 1200,
        burn: 400,
        ..Settings::default()
    };
    let st = study(
        &ClosedForm,
        &params([3.0, 2.0, 6.0, 7.0, 0.6]),
        10,
        vec![1, 2, 3],
        &s,
    );
    // E pins Ec and T pins σ̄c (T = 0.3 σ̄c)
    assert_identified(&st, &[0, 2]);
    assert!(st.accepted(), "{:#?}", st.knobs);
}

/// The same on the DEM: two lab files the engine made at L/Dmin 6 on other seeds, two seeds
/// per evaluation, a 14-point design.
#[test]
#[ignore = "slow: about 25 DEM evaluations at L/Dmin 6"]
fn the_posterior_holds_the_truth_of_dem_made_labs() {
    let real = read_lab_file(&repo("lab_data/gaa.csv")).unwrap();
    let lab = dem_lab_for(&real, 6.0, None);
    let s = Settings {
        design: 14,
        refine: 2,
        verify: 1,
        steps: 1500,
        burn: 500,
        ..Settings::default()
    };
    let st = study(&lab, &params([0.8, 1.5, 5.0, 5.0, 0.3]), 2, vec![1, 2], &s);
    // E pins Ec in every case
    assert_eq!(st.knobs[0].identified_in, 2, "{:?}", st.knobs[0]);
    assert_eq!(st.knobs[0].covered_in, 2, "{:?}", st.knobs[0]);
}

/// The committed study (reports/posterior/gaa_recovery) holds the bar as written.
#[test]
fn the_committed_gaa_recovery_meets_its_bar() {
    let path = repo("reports/posterior/gaa_recovery/recovery.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let st: Study = serde_json::from_value(v["study"].clone()).unwrap();
    assert_eq!(st.cases.len(), 10);
    for c in &st.cases {
        for ((m, t), ok) in c.marginals.iter().zip(&c.truth).zip(&c.covered) {
            assert_eq!(
                *ok,
                (m.q05..=m.q95).contains(t),
                "case {}: {}",
                c.case,
                m.label
            );
        }
    }
    assert!(st.knobs.iter().any(|k| k.identified_by_data));
    assert!(st.accepted(), "{:#?}", st.knobs);
    let readme = std::fs::read_to_string(path.with_file_name("README.md")).unwrap();
    assert!(readme.contains("**Recovered.**"), "the README's verdict");
}

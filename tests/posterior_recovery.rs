//! The posterior recovers known micro-parameters. A lab file is made from known knobs (its
//! specimens scattered symmetrically about the model's values, so the truth is where the
//! likelihood peaks); the posterior, started from a calibrated point off the truth, must hold
//! the truth inside the 90 % interval of every knob it reports as identified, identify at
//! least the ones the data pin, and its emulator must pass its own leave-one-out check.
//! On a closed-form stand-in for the DEM (seconds), and on the DEM at L/Dmin 6 (ignored: slow).

use std::path::Path;

use rockfit::calibrate::config::{full_tests, Targets};
use rockfit::calibrate::{Evaluator, Outcome, Store, VirtualLab, VirtualTest};
use rockfit::diagnose::compare::LabView;
use rockfit::measured::{parse_lab, Curve, MacroProps};
use rockfit::params::MicroParams;
use rockfit::posterior::command::{dem_lab_for, stage_knobs};
use rockfit::posterior::design::prior_box;
use rockfit::posterior::{run, summarize, Settings};
use rockfit::virtual_lab::TestSpec;

const CONFINEMENTS_MPA: [f64; 2] = [0.5, 1.5];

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
        let peak = match test {
            VirtualTest::Elastic => 1e9,
            VirtualTest::Test(TestSpec::Brazilian) => 0.3 * s,
            VirtualTest::Test(x) => ucs + q * x.sigma3_mpa(),
        } * (1.0 + noise(seed));
        Ok(Outcome {
            peak_mpa: peak,
            youngs_modulus_gpa: Some(e * (1.0 + noise(seed + 1))),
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
        })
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

/// A lab file from the model's seed means at `truth` (seeds `seeds`): three UCS specimens
/// and five discs at ±5 % around them, one triaxial per confinement, E and ν as properties.
fn lab_text(lab: &dyn VirtualLab, truth: &MicroParams, seeds: &[u64]) -> String {
    let mean = |t: VirtualTest, f: fn(&Outcome) -> f64| {
        seeds
            .iter()
            .map(|&s| f(&lab.run(truth, &t, s).unwrap()))
            .sum::<f64>()
            / seeds.len() as f64
    };
    let ucs = mean(VirtualTest::ucs(), |o| o.peak_mpa);
    let e = mean(VirtualTest::ucs(), |o| o.youngs_modulus_gpa.unwrap());
    let nu = mean(VirtualTest::ucs(), |o| o.poisson_ratio.unwrap());
    let t = mean(VirtualTest::brazilian(), |o| o.peak_mpa);
    let mut s = String::from(
        "test_type,id,sigma3_mpa,sigma2_mpa,sigma1_mpa,diameter_mm,thickness_mm,load_kn,tensile_mpa,value,curve_file,note\n\
         property,name,,,,,,,,synthetic,,\nproperty,sample_size_mm,,,,,,,,50,,\n",
    );
    s += &format!(
        "property,youngs_modulus_gpa,,,,,,,,{e},,\nproperty,poisson_ratio,,,,,,,,{nu},,\n"
    );
    for (i, f) in [0.95, 1.0, 1.05].iter().enumerate() {
        s += &format!("ucs,U{i},0,,{},,,,,,,\n", ucs * f);
    }
    for (i, &c) in CONFINEMENTS_MPA.iter().enumerate() {
        let p = mean(VirtualTest::triaxial_mpa(c), |o| o.peak_mpa);
        s += &format!("triaxial,X{i},{c},,{p},,,,,,,\n");
    }
    for (i, f) in [0.9, 0.95, 1.0, 1.05, 1.1].iter().enumerate() {
        let tv = t * f;
        let load_kn = tv * std::f64::consts::PI * 50.0 * 25.0 / 2.0 / 1000.0;
        s += &format!("brazilian,B{i},,,,50,25,{load_kn},{tv},,,\n");
    }
    s
}

struct Case {
    truth: [f64; 5],
    /// The "calibrated" start: the truth moved by these factors.
    off: [f64; 5],
}

/// `pinned`: the knobs (by index) the data must identify.
fn recover(
    lab: &dyn VirtualLab,
    c: &Case,
    seeds: Vec<u64>,
    lab_seeds: &[u64],
    s: &Settings,
    pinned: &[usize],
) {
    let truth = params(c.truth);
    let text = lab_text(lab, &truth, lab_seeds);
    let data = parse_lab(Path::new("synthetic.csv"), &text).unwrap();
    let targets = Targets::from_macro(&MacroProps::from_lab(&data)).unwrap();
    let view = LabView::new(&data);
    let start: Vec<f64> = c.truth.iter().zip(c.off).map(|(t, f)| t * f).collect();
    let base = params(start.try_into().unwrap());
    let axes = prior_box(&base, &stage_knobs(), 2.0).unwrap();
    let store = Store::open(None).unwrap();
    let eval = Evaluator::new(lab, &store, seeds);
    let post = run(&eval, &view, &base, axes, &full_tests(&targets), s).unwrap();
    let sum = summarize(&post);
    for (b, l) in sum.bands.iter().zip(&post.loo) {
        eprintln!(
            "{}: lab {:.4} band [{:.4}, {:.4}] loo {l:?}",
            b.label, b.lab, b.q05, b.q95
        );
    }
    let mut identified = 0;
    for (m, &t) in sum.marginals.iter().zip(&c.truth) {
        eprintln!(
            "{}: truth {t} calibrated {:.4} median {:.4} 90 % [{:.4}, {:.4}] width ratio {:.2}",
            m.label, m.point, m.median, m.q05, m.q95, m.width_ratio
        );
        if m.identified {
            identified += 1;
            assert!(
                (m.q05..=m.q95).contains(&t),
                "{}: truth {t} outside the 90 % interval [{}, {}]",
                m.label,
                m.q05,
                m.q95
            );
        }
    }
    for &k in pinned {
        let m = &sum.marginals[k];
        assert!(
            m.identified,
            "{} not identified ({identified} were)",
            m.label
        );
    }
    assert!(sum.acceptance > 0.1, "acceptance {}", sum.acceptance);
    for b in &sum.bands {
        assert!(rockfit::posterior::summary::lab_in_band(b), "{b:?}");
    }
}

#[test]
fn the_posterior_holds_the_truth_of_a_closed_form_lab() {
    let lab = ClosedForm;
    let s = Settings {
        design: 30,
        refine: 8,
        verify: 4,
        steps: 1500,
        burn: 500,
        ..Settings::default()
    };
    for c in [
        Case {
            truth: [2.0, 2.5, 4.0, 6.0, 0.5],
            off: [1.1, 0.9, 1.15, 0.9, 1.2],
        },
        Case {
            truth: [5.0, 1.8, 10.0, 8.0, 0.9],
            off: [0.85, 1.2, 0.9, 1.1, 0.8],
        },
    ] {
        // E pins Ec and T pins σ̄c (T = 0.3 σ̄c)
        recover(&lab, &c, vec![1, 2, 3], &[6, 7, 8], &s, &[0, 2]);
    }
}

/// The same on the DEM: a lab file the engine made at L/Dmin 6 from known knobs on other
/// seeds, two seeds per evaluation, a 14-point design (measured: 542 s on 2 busy cores).
#[test]
#[ignore = "slow: 21 DEM evaluations at L/Dmin 6 (measured 7–9 min in release on 2 cores shared by four agents)"]
fn the_posterior_holds_the_truth_of_a_dem_made_lab() {
    let data0 = parse_lab(
        Path::new("probe.csv"),
        "test_type,id,sigma3_mpa,sigma2_mpa,sigma1_mpa,diameter_mm,thickness_mm,load_kn,tensile_mpa,value,curve_file,note\nproperty,sample_size_mm,,,,,,,,50,,\nbrazilian,B,,,,50,25,1,1,,,\n",
    )
    .unwrap();
    let lab = dem_lab_for(&data0, 6.0, None);
    let s = Settings {
        design: 14,
        refine: 4,
        verify: 2,
        steps: 1500,
        burn: 500,
        ..Settings::default()
    };
    let case = Case {
        truth: [1.5, 1.5, 5.0, 5.0, 0.5],
        off: [1.1, 0.9, 1.1, 0.9, 1.15],
    };
    // E pins Ec; on 2 seeds at L/Dmin 6 the Brazilian disc's T moves with σ̄c and τ̄c both
    // and scatters by ~9 % (measured: σ̄c's interval 0.74 of the prior's), so only Ec must be
    recover(&lab, &case, vec![1, 2], &[11, 12], &s, &[0]);
}

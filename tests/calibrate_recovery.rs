//! Calibration recovers known micro-parameters, and says which it cannot pin.
//! On a closed-form lab with seed noise, over several truths (one where φ is flat
//! in μ), every parameter lies within the interval the calibration reports, and μ on
//! the plateau is flagged as not identified. On the DEM lab, "lab" targets are produced
//! by the DEM virtual lab itself from chosen parameters, and the Yang sequence,
//! started from the paper's Table 4, must find them again. The targets come from
//! the same sample seeds and resolution the calibration uses, so seed scatter
//! does not blur what is tested (the sequence); each parameter's tolerance is the
//! driver's match band carried through the model's sensitivities, measured here.

mod support;

use nalgebra::{Matrix4, Vector4};
use rockfit::calibrate::dem_backend::DemLab;
use rockfit::calibrate::identify::{identify_all, Identification};
use rockfit::calibrate::problems::{set_strengths, Knob};
use rockfit::calibrate::{
    calibrate, Calibration, DriverConfig, Evaluator, Outcome, Store, Targets, VirtualLab,
    VirtualTest,
};
use rockfit::params::MicroParams;

/// ≈ 240 balls. On ≈ 100 (L/Dmin 6, 2 seeds) the elastic test's ν barely moved with kr once
/// it ran to its strain limit (kr ±59 %); its earlier pass stood on seed 1's elastic test
/// stopping at the platens' start-up ringing (E 0.14 GPa after 300 steps).
const RESOLUTION: f64 = 8.0;
const SEEDS: [u64; 3] = [1, 2, 3];
const CONFINEMENTS_MPA: [f64; 3] = [0.5, 1.0, 1.5];
/// Relative match band of every stage (the driver's `rel_tol`).
const REL_TOL: f64 = 0.01;

/// (Ec GPa, kr, σ̄c = τ̄c MPa, μ) → micro-parameters.
fn params(x: &Vector4<f64>) -> MicroParams {
    let mut p = MicroParams::paper_table4();
    Knob::modulus().apply(&mut p, x[0]);
    Knob::stiffness_ratio().apply(&mut p, x[1]);
    set_strengths(&mut p, x[2], x[2]);
    p.friction = x[3];
    p
}

/// (E GPa, ν, UCS MPa, φ °) as the driver measures them: E and ν with unbreakable
/// bonds, UCS and φ from ordinary UCS + triaxial tests, means over SEEDS.
fn macro_props(eval: &Evaluator, x: &Vector4<f64>) -> Vector4<f64> {
    let p = params(x);
    let mut strong = p.clone();
    set_strengths(&mut strong, 1e6, 1e6);
    let el = eval.evaluate(&strong, &[VirtualTest::Elastic]).unwrap();
    let mut tests = vec![VirtualTest::ucs()];
    tests.extend(
        CONFINEMENTS_MPA
            .iter()
            .map(|&s| VirtualTest::triaxial_mpa(s)),
    );
    let comp = eval.evaluate(&p, &tests).unwrap();
    let pts: Vec<(f64, f64)> = comp
        .iter()
        .map(|t| (t.test.sigma3_mpa(), t.peak_mpa.mean))
        .collect();
    Vector4::new(
        el[0].youngs_modulus_gpa.as_ref().unwrap().mean,
        el[0].poisson_ratio.as_ref().unwrap().mean,
        comp[0].peak_mpa.mean,
        rockfit::measured::fit_mohr_coulomb(&pts)
            .unwrap()
            .friction_angle_deg,
    )
}

fn knobs() -> [Knob; 4] {
    [
        Knob::modulus(),
        Knob::stiffness_ratio(),
        Knob::bond_strength(),
        Knob::friction(),
    ]
}

fn identification(cal: &Calibration, knob: &Knob) -> Identification {
    identify_all(&cal.stages)
        .iter()
        .find(|i| i.knob == *knob)
        .cloned()
        .unwrap_or_else(|| panic!("no identification reported for {}", knob.label()))
}

/// Smooth monotone laws with ±1 % seed noise; above μ = 0.5 φ no longer depends on μ.
struct ClosedForm;

const PLATEAU_MU: f64 = 0.5;

/// (E GPa, ν, UCS MPa, Mohr–Coulomb slope q) of the closed-form lab, noise-free.
fn closed_form(x: &Vector4<f64>) -> (f64, f64, f64, f64) {
    let (ec, kr, s, mu) = (x[0], x[1], x[2], x[3]);
    (
        0.9 * ec / (0.8 + 0.1 * kr),
        0.3 * (kr - 1.0) / (kr + 1.5),
        1.1 * s,
        1.5 + 1.2 * mu.min(PLATEAU_MU),
    )
}

fn noise(seed: u64) -> f64 {
    [0.01, -0.008, 0.004, -0.006][(seed % 4) as usize]
}

impl VirtualLab for ClosedForm {
    fn run(&self, p: &MicroParams, test: &VirtualTest, seed: u64) -> anyhow::Result<Outcome> {
        let x = Vector4::new(
            p.contact_modulus_pa / 1e9,
            p.contact_stiffness_ratio,
            p.bond_tensile_mean_pa / 1e6,
            p.friction,
        );
        let (e, nu, ucs, q) = closed_form(&x);
        Ok(support::closed_form_reading(
            test,
            seed,
            noise,
            (e, nu, ucs, q),
            0.3 * x[2],
        ))
    }
    fn fingerprint(&self) -> String {
        "closed-form".into()
    }
    fn resolution(&self) -> f64 {
        1.0
    }
}

#[test]
fn reported_intervals_hold_the_truth_and_flag_mu_where_phi_is_flat() {
    // (Ec GPa, kr, σ̄c = τ̄c MPa, μ): two truths where φ moves with μ, one on the plateau
    let truths = [
        Vector4::new(2.0, 3.0, 4.0, 0.3),
        Vector4::new(1.0, 2.0, 8.0, 0.15),
        Vector4::new(2.0, 3.0, 4.0, 1.2),
    ];
    for truth in truths {
        let (e, nu, ucs, q) = closed_form(&truth);
        let targets = Targets {
            youngs_modulus_gpa: e,
            poisson_ratio: nu,
            ucs_mpa: ucs,
            friction_angle_deg: Some((2.0 * q.sqrt().atan()).to_degrees() - 90.0),
            tensile_mpa: None,
            confinements_mpa: CONFINEMENTS_MPA.to_vec(),
            toe_ratio: None,
        };
        let store = Store::open(None).unwrap();
        let eval = Evaluator::new(&ClosedForm, &store, vec![1, 2, 3]);
        let cfg = DriverConfig {
            rel_tol: 0.005,
            polish_iters: 0,
            ..DriverConfig::default()
        };
        let cal = calibrate(&eval, &targets, &cfg).unwrap();
        for (j, knob) in knobs().into_iter().enumerate() {
            let id = identification(&cal, &knob);
            eprintln!("truth {:.3}: {id:?}", truth[j]);
            assert_eq!(id.value, knob.get(&cal.params), "{}", knob.label());
            let on_plateau = knob == Knob::friction() && truth[3] > PLATEAU_MU;
            if on_plateau {
                assert!(
                    !id.identified,
                    "μ = {} is on the φ plateau, yet reported identified: {id:?}",
                    truth[3]
                );
                continue;
            }
            assert!(id.identified, "{}: {id:?}", knob.label());
            // a ±1 standard-error interval, doubled for the match band the driver accepts
            assert!(
                (id.value - truth[j]).abs() <= 2.0 * id.half_width,
                "{}: found {:.4}, truth {:.4}, reported ±{:.4}",
                knob.label(),
                id.value,
                truth[j],
                id.half_width
            );
        }
    }
}

#[test]
#[ignore = "slow: a full DEM calibration, 3 seeds at L/Dmin 8 (63 s in release); .ci/run's release pass runs it"]
fn recovers_known_micro_parameters() {
    let mut lab = DemLab::new(0.16, 0.05, RESOLUTION, Some("cache/samples".into()));
    // At the constant rate: the sensitivities below are forward differences of 3-seed
    // means on ≈ 240 balls, and the default schedule's peak shifts (≤ 2 %, within the
    // seed scatter; reports/performance) are of their size (measured with it: σ̄c found
    // 5.86 MPa against 6.0, outside the calibration's reported ±0.07).
    lab.options.fast_elastic_factor = 1.0;
    // The truth sits where the lab data identify it. On ≈ 100-ball samples φ
    // rises steeply with μ below μ ≈ 0.3 and is nearly flat above (measured, L/Dmin 6,
    // seeds 1–2: μ 0.10 → 14.3°, 0.20 → 16.8°, 0.25 → 19.4°, 0.35 → 21.3°, 0.70 → 23.0°,
    // 1.2 → 26.3°). On the plateau φ cannot fix μ, and because contact slip makes ν
    // depend on μ (∂ν/∂μ ≈ −0.15), a μ miss turns into a kr miss: at μ = 0.35 the
    // sequence wandered between μ = 0.25 and 0.50 and kr between 1.57 and 2.15. ν also
    // flattens in kr above ≈ 2 (measured at L/Dmin 8, seeds 1–3, Ec 2 GPa, σ̄c 6 MPa, on
    // genesis v4: kr 1.5 and 1.8 recovered, kr ±5–6 %; kr 2.2 and 2.5 not identified,
    // ±24 % and ±19 %). On genesis v5's packings with seated platens kr 1.8 is not
    // identified (±11.6 %) and kr 1.3 is (below).
    let truth = Vector4::new(2.0, 1.3, 6.0, 0.22);
    let store = Store::open(None).unwrap();
    let eval = Evaluator::new(&lab, &store, SEEDS.to_vec());
    let q0 = macro_props(&eval, &truth);
    let targets = Targets {
        youngs_modulus_gpa: q0[0],
        poisson_ratio: q0[1],
        ucs_mpa: q0[2],
        friction_angle_deg: Some(q0[3]),
        tensile_mpa: None,
        confinements_mpa: CONFINEMENTS_MPA.to_vec(),
        toe_ratio: None,
    };
    eprintln!("targets from the engine: {targets:?}");

    // sensitivities ∂(E, ν, UCS, φ)/∂(Ec, kr, σ̄c, μ) at the truth (forward differences)
    let steps = Vector4::new(0.1 * truth[0], 0.1 * truth[1], 0.1 * truth[2], 0.03);
    let mut jac = Matrix4::zeros();
    for j in 0..4 {
        let mut x = truth;
        x[j] += steps[j];
        jac.set_column(j, &((macro_props(&eval, &x) - q0) / steps[j]));
    }
    eprintln!("sensitivities (rows E, ν, UCS, φ; columns Ec, kr, σ̄c, μ): {jac:.4}");
    let inv = jac
        .try_inverse()
        .expect("the four lab properties do not determine the four parameters here");
    // a parameter error the bands allow: |δx_j| ≤ Σ_i |J⁻¹_ji|·band_i; doubled for the
    // curvature of the response and the roughness of fixed-seed DEM runs
    let band = q0.map(|v| REL_TOL * v.abs());
    let tol = 2.0 * inv.abs() * band;
    let names = ["Ec (GPa)", "kr", "σ̄c (MPa)", "μ"];
    // identifiability: the tolerances carried from 1 % bands must be meaningful,
    // or the test would pass whatever the driver returned
    // (measured at L/Dmin 8, seeds 1–3, genesis v5: Ec ±3.1 %, kr ±5.2 %, σ̄c ±4.9 %,
    // μ ±15.5 %)
    let caps = [0.06, 0.10, 0.06, 0.20];
    for j in 0..4 {
        eprintln!(
            "{}: tolerance ±{:.4} ({:.1} %)",
            names[j],
            tol[j],
            100.0 * tol[j] / truth[j]
        );
        assert!(
            tol[j] < caps[j] * truth[j],
            "{} is not identified by the lab properties at this sample size: ±{:.1} %",
            names[j],
            100.0 * tol[j] / truth[j]
        );
    }

    let cfg = DriverConfig {
        rel_tol: REL_TOL,
        within_noise: false,
        polish_iters: 0,
        // the targets' φ is fitted over every confinement (macro_props): measure it so
        friction_all_confinements: true,
        ..DriverConfig::default()
    };
    let cal = calibrate(&eval, &targets, &cfg).unwrap();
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
    eprintln!("{}", cal.sequence_note);
    let p = &cal.params;
    let found = Vector4::new(
        p.contact_modulus_pa / 1e9,
        p.contact_stiffness_ratio,
        p.bond_tensile_mean_pa / 1e6,
        p.friction,
    );
    for j in 0..4 {
        assert!(
            (found[j] - truth[j]).abs() <= tol[j],
            "{}: found {:.4}, truth {:.4}, tolerance ±{:.4}",
            names[j],
            found[j],
            truth[j],
            tol[j]
        );
    }
    // the calibration's own interval (seed scatter / measured sensitivity) holds the truth:
    // a ±1 standard-error interval, doubled for the match band the driver accepts, as in the
    // sweep above (at Ec 2 GPa, above the genesis modulus, the prestress relief moved σ̄c
    // from inside ±1 s.e. to 5.942 against 6.0 at ±0.046: 1.26 s.e.)
    for (j, knob) in knobs().into_iter().enumerate() {
        let id = identification(&cal, &knob);
        eprintln!("{}: reported {id:?}", names[j]);
        assert!(
            (found[j] - truth[j]).abs() <= 2.0 * id.half_width,
            "{}: found {:.4}, truth {:.4}, reported ±{:.4}",
            names[j],
            found[j],
            truth[j],
            id.half_width
        );
    }
    assert_eq!(p.bond_tensile_mean_pa, p.bond_shear_mean_pa);
    assert_eq!(p.bond_tensile_std_pa, 0.25 * p.bond_tensile_mean_pa);
    assert_eq!(p.contact_modulus_pa, p.bond_modulus_pa);
    assert_eq!(p.contact_stiffness_ratio, p.bond_stiffness_ratio);
}

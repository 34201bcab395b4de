//! Hidden-effect tests of `rockfit diagnose` (issues 11 and 38): "measured" lab files made
//! in a temp folder from the DEM engine with an extension switched on at values the
//! diagnosis is not told (or an analytic toe curve / σ2 gain laid on engine data), plus
//! lab-like noise. The repair cases start from a base the diagnosis calibrates itself (the
//! parallel-bond family bent to fit, as a user's calibration is) and must end with the
//! hidden extension, or a candidate at least as good on the lab rows, accepted beyond two
//! standard errors; the clean controls try every applicable candidate and must accept none.
//! The naming-only cases (an analytic toe, σ2) are told their base and must name the cause;
//! the engine-made toe is told its base and must be repaired. Prints the
//! hit and false-alarm rates. CI-sized: L/Dmin 6–10, 2–3 diagnosis seeds.

mod support;

use support::tmp;

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use rockfit::calibrate::dem_backend::DemLab;
use rockfit::calibrate::{Outcome, VirtualLab, VirtualTest};
use rockfit::diagnose::command::{run_diagnosis, DiagnoseOptions};
use rockfit::diagnose::select::Select;
use rockfit::params::{LawKind, MicroParams};
use rockfit::virtual_lab::spec::TestSpec;

const RES: f64 = 6.0;
/// Seeds of the "lab specimens": other than the diagnosis's (101, 102).
const LAB_SEEDS: [u64; 3] = [201, 202, 203];

fn cache() -> PathBuf {
    let d = std::env::temp_dir().join(format!("rockfit_diag_{}_cache", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn lab(res: f64) -> DemLab {
    DemLab::new(0.16, 0.05, res, Some(cache()))
}

fn run_all(p: &MicroParams, jobs: &[(VirtualTest, u64)], res: f64) -> Vec<Outcome> {
    let l = lab(res);
    jobs.par_iter()
        .map(|(t, s)| l.run(p, t, *s).unwrap())
        .collect()
}

/// Lab-like multiplicative noise, deterministic per (case, row).
fn noisy(v: f64, cov: f64, k: u64) -> f64 {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(k);
    let z: f64 = StandardNormal.sample(&mut r);
    v * (1.0 + cov * z.clamp(-2.0, 2.0))
}

#[derive(Default)]
struct Spec {
    curves: bool,
    /// Replace the measured UCS curves by an analytic toe curve.
    toe: bool,
    brazilian: usize,
    /// Lab triaxial specimens per confinement beyond the two of every case (`lab_seed`).
    extra_triaxial: usize,
    /// True-triaxial rows (σ2, σ3) and the extra σ2 gain laid on the engine's peaks.
    true_triaxial: Vec<(f64, f64)>,
    sigma2_extra: f64,
}

/// σ = E ε²/(2 ε_t) up to ε_t (the toe closes at 50 % of the peak), then E (ε − ε_t/2) up to
/// the peak, then a linear softening to 70 % of it.
fn toe_curve(e_gpa: f64, peak_mpa: f64) -> Vec<(f64, f64)> {
    let e = e_gpa * 1e3; // MPa
    let et = peak_mpa / e; // closes at 50 % of the peak
    let eps_pk = peak_mpa / e + et / 2.0;
    let mut v = Vec::new();
    for i in 0..=120 {
        let x = eps_pk * 1.3 * i as f64 / 120.0;
        let s = if x < et {
            e * x * x / (2.0 * et)
        } else if x <= eps_pk {
            e * (x - et / 2.0)
        } else {
            peak_mpa - (x - eps_pk) / (0.3 * eps_pk) * 0.3 * peak_mpa
        };
        v.push((x, s));
    }
    v
}

/// The i-th lab specimen of a kind: LAB_SEEDS, then LAB_SEEDS + 10, …
fn lab_seed(i: usize) -> u64 {
    LAB_SEEDS[i % LAB_SEEDS.len()] + 10 * (i / LAB_SEEDS.len()) as u64
}

/// Write a lab file of `truth` (the engine at LAB_SEEDS) into `dir`; returns its path.
fn make_lab(dir: &Path, name: &str, truth: &MicroParams, spec: &Spec, res: f64) -> PathBuf {
    let confinements = [1.0, 2.0];
    let mut jobs: Vec<(VirtualTest, u64)> =
        LAB_SEEDS.iter().map(|&s| (VirtualTest::ucs(), s)).collect();
    for &s3 in &confinements {
        for i in 0..2 + spec.extra_triaxial {
            jobs.push((VirtualTest::triaxial_mpa(s3), lab_seed(i)));
        }
    }
    // Each row its own specimen, as in a lab: on one seed every row shares that packing's
    // strength, and the σ2 gain carried its error whole.
    for (k, &(s2, s3)) in spec.true_triaxial.iter().enumerate() {
        jobs.push((
            VirtualTest::true_triaxial_mpa(s2, s3),
            LAB_SEEDS[k % LAB_SEEDS.len()],
        ));
    }
    for i in 0..spec.brazilian {
        jobs.push((VirtualTest::brazilian(), lab_seed(i)));
    }
    let out = run_all(truth, &jobs, res);
    let mut csv = String::from(
        "test_type,id,sigma3_mpa,sigma2_mpa,sigma1_mpa,diameter_mm,thickness_mm,load_kn,value,curve_file\n",
    );
    csv += &format!("property,name,,,,,,,{name},\nproperty,sample_size_mm,,,,,,,160,\n");
    let mut k = 0u64;
    let mut next = || {
        k += 1;
        k + 1000 * name.len() as u64
    };
    for ((t, _), o) in jobs.iter().zip(&out) {
        let kk = next();
        match t {
            t if t.is_compression() => {
                let s3 = t.sigma3_mpa();
                let id = format!("C{kk}");
                let peak = noisy(o.peak_mpa, 0.03, kk);
                let mut cf = String::new();
                if spec.curves && *t == VirtualTest::ucs() {
                    let pts: Vec<(f64, f64, f64)> = if spec.toe {
                        toe_curve(o.youngs_modulus_gpa.unwrap(), peak)
                            .into_iter()
                            .map(|(a, b)| (a, b, 0.0))
                            .collect()
                    } else {
                        let c = &o.curve;
                        (0..c.len())
                            .map(|i| {
                                (
                                    c.axial_strain[i],
                                    c.axial_stress_mpa[i] * peak / o.peak_mpa,
                                    c.lateral_strain.as_ref().unwrap()[i],
                                )
                            })
                            .collect()
                    };
                    let mut s = String::from("axial_strain,axial_stress_mpa,lateral_strain\n");
                    for p in pts {
                        s += &format!("{},{},{}\n", p.0, p.1, p.2);
                    }
                    cf = format!("{id}.csv");
                    std::fs::write(dir.join(&cf), s).unwrap();
                }
                if *t == VirtualTest::ucs() {
                    csv += &format!("ucs,{id},0,,{peak},,,,,{cf}\n");
                    csv += &format!(
                        "property,youngs_modulus_gpa,,,,,,,{},\n",
                        noisy(o.youngs_modulus_gpa.unwrap(), 0.03, kk + 7)
                    );
                    // A lab discards a ν outside the elastic range: on ≈ 100 balls a
                    // specimen cracking before half its peak reads one (0.77 on seed 201
                    // of the fast schedule with a settled isotropic stress).
                    let nu = o.poisson_ratio.unwrap() + 0.01 * (noisy(1.0, 1.0, kk + 9) - 1.0);
                    if (0.0..0.5).contains(&nu) {
                        csv += &format!("property,poisson_ratio,,,,,,,{nu},\n");
                    }
                } else {
                    csv += &format!("triaxial,{id},{s3},,{peak},,,,,\n");
                }
            }
            VirtualTest::Test(TestSpec::TrueTriaxial { .. }) => {
                let (sigma2_mpa, sigma3_mpa) = (t.sigma2_mpa(), t.sigma3_mpa());
                let peak = noisy(o.peak_mpa * (1.0 + spec.sigma2_extra), 0.03, kk);
                csv += &format!("true_triaxial,TT{kk},{sigma3_mpa},{sigma2_mpa},{peak},,,,,\n");
            }
            VirtualTest::Test(TestSpec::Brazilian) => {
                let t = noisy(o.peak_mpa, 0.05, kk);
                let load_kn = t * std::f64::consts::PI * 50.0 * 25.0 / 2.0 / 1000.0;
                csv += &format!("brazilian,B{kk},,,,50,25,{load_kn},,\n");
            }
            _ => unreachable!(),
        }
    }
    let path = dir.join(format!("{name}.csv"));
    std::fs::write(&path, csv).unwrap();
    path
}

struct Case {
    name: &'static str,
    /// The data's hidden truth.
    truth: MicroParams,
    /// The base the diagnosis is told; None: it calibrates one itself (OUT/base).
    base: Option<MicroParams>,
    spec: Spec,
    /// The cause it must name; None: a clean control (must name `none` and accept nothing).
    expect: Option<&'static str>,
    /// The candidate(s) the hidden effect is (empty: naming only). The repair holds when one
    /// of them was tried and a candidate at least as good on the lab rows was accepted.
    repair: &'static [&'static str],
    select: Select,
    /// `--candidates`: the FJ polish on Brazilian discs (D/Dmin 15, ≈ 15 s a test beside
    /// other work) would take most of the test's time, so cases with discs leave it out.
    candidates: Option<&'static [&'static str]>,
    /// Diagnosis seeds scoring the comparison and the candidates (4 for the repairs: on 2, a
    /// steep envelope's rolling resistance gained 14.4 ± 9.2, the model means' own scatter).
    seeds: usize,
    /// Sample resolution L/Dmin of the lab data and the diagnosis.
    res: f64,
    /// A hidden parameter the accepted model must recover: (field, value, relative error).
    recover: Option<(&'static str, f64, f64)>,
}

fn diagnose(c: &Case) -> (Vec<String>, rockfit::diagnose::report::Diagnosis) {
    let dir = tmp(c.name);
    let labf = make_lab(&dir, c.name, &c.truth, &c.spec, c.res);
    let calibration = c.base.as_ref().map(|b| {
        let cal = dir.join("base");
        std::fs::create_dir_all(&cal).unwrap();
        std::fs::write(cal.join("params.json"), serde_json::to_string(b).unwrap()).unwrap();
        cal
    });
    let args = DiagnoseOptions {
        lab: labf,
        calibration,
        resolution: Some(c.res),
        seeds: Some(c.seeds),
        // the base's and the candidates' calibrations on 2 seeds; the scoring on `seeds`
        calibration_seeds: Some(2),
        seed: 101,
        out: Some(dir.join("out")),
        select: c.select,
        candidates: c
            .candidates
            .map(|v| v.iter().map(|s| s.to_string()).collect()),
        max_iters: 10,
        polish_iters: 2,
        threads: None,
        sample_cache: cache(),
        max_runs: None,
        // CI-sized runs; the run-size cap is tested in bad_inputs_diagnose, not here
        yes: true,
        ..Default::default()
    };
    let d = run_diagnosis(&args).unwrap();
    for f in [
        "diagnosis.json",
        "README.md",
        "residuals.svg",
        "envelope.svg",
    ] {
        assert!(dir.join("out").join(f).exists(), "{}: {f} missing", c.name);
    }
    let ids = d.cause_ids();
    (ids, d)
}

fn table4_kr(kr: f64) -> MicroParams {
    let mut p = MicroParams::paper_table4();
    p.contact_stiffness_ratio = kr;
    p.bond_stiffness_ratio = kr;
    p
}

#[test]
#[ignore = "slow: nine DEM diagnoses and their calibrations (1,492 s in release); .ci/run's release pass runs it"]
fn hidden_effects_are_repaired_and_clean_controls_accept_nothing() {
    let t4 = MicroParams::paper_table4();
    let mut other = t4.clone();
    other.contact_modulus_pa = 2.0e9;
    other.bond_modulus_pa = 2.0e9;
    other.friction = 0.45;
    rockfit::calibrate::problems::set_strengths(&mut other, 6.0, 6.0);
    let mut strong_t = t4.clone();
    rockfit::calibrate::problems::set_strengths(&mut strong_t, 4.25 * 3.0, 4.25);
    let mut fj = t4.clone();
    fj.bond_kind = LawKind::FlatJoint;
    fj.fj_slit_fraction = 0.2;
    fj.fj_friction_angle_deg = 30.0;
    // the steep envelope of reports/extensions (φ ≈ 51° at L/Dmin 10)
    let mut steep = t4.clone();
    steep.rolling_resistance = 0.5;
    steep.friction = 1.0;
    rockfit::calibrate::problems::set_strengths(&mut steep, 2.5, 7.5);
    // a toe from closing bonds (toe ratio 0.29 against the base's 0.99 at L/Dmin 10, UCS
    // 92 % of the base's: reports/extensions)
    let mut closing = t4.clone();
    closing.closure_gap_ratio = 0.008;
    let cases = vec![
        Case {
            name: "control_base",
            truth: t4.clone(),
            base: None,
            spec: Spec {
                curves: true,
                ..Default::default()
            },
            expect: None,
            repair: &[],
            select: Select::All,
            candidates: None,
            seeds: 4,
            res: RES,
            recover: None,
        },
        Case {
            name: "control_other",
            truth: other.clone(),
            base: None,
            spec: Spec {
                brazilian: 3,
                true_triaxial: vec![(4.0, 1.0)],
                ..Default::default()
            },
            expect: None,
            repair: &[],
            select: Select::All,
            candidates: Some(&["strength_ratio", "rolling_resistance"]),
            seeds: 4,
            res: RES,
            recover: None,
        },
        Case {
            name: "toe_analytic",
            truth: t4.clone(),
            base: Some(t4.clone()),
            spec: Spec {
                curves: true,
                toe: true,
                ..Default::default()
            },
            expect: Some("crack_closure"),
            // naming only: the toe curve is no model's (the engine-made toe below is repaired)
            repair: &[],
            select: Select::None,
            candidates: None,
            seeds: 3,
            // At L/Dmin 6 (≈ 100 balls) the model's own toe is 0.48 ± 0.24 over seeds
            // 101–103, so the lab's 0.22 is within noise (z +1.1). At 10 the base toe is
            // 0.99 ± 0.02 (reports/extensions).
            res: 10.0,
            recover: None,
        },
        Case {
            name: "toe",
            truth: closing,
            base: Some(t4.clone()),
            spec: Spec {
                curves: true,
                ..Default::default()
            },
            expect: Some("crack_closure"),
            repair: &["crack_closure"],
            select: Select::Auto,
            candidates: Some(&["crack_closure"]),
            seeds: 3,
            res: 10.0,
            // recovered 0.0081 (2026-12-24), 0.0077 after the prestress relief
            recover: Some(("closure_gap_ratio", 0.008, 0.25)),
        },
        Case {
            name: "tensile",
            truth: strong_t,
            base: None,
            spec: Spec {
                brazilian: 5,
                ..Default::default()
            },
            expect: Some("strength_ratio"),
            repair: &["strength_ratio", "flat_joint"],
            select: Select::Auto,
            candidates: Some(&["strength_ratio"]),
            seeds: 4,
            res: RES,
            recover: None,
        },
        Case {
            name: "steep",
            truth: steep,
            base: None,
            spec: Spec {
                extra_triaxial: 2,
                ..Default::default()
            },
            expect: Some("interlocking"),
            repair: &["rolling_resistance", "flat_joint"],
            select: Select::Auto,
            candidates: None,
            seeds: 4,
            res: 10.0,
            recover: None,
        },
        Case {
            name: "flatjoint",
            truth: fj,
            base: None,
            spec: Spec {
                // Four lab specimens per confinement, at L/Dmin 10: with two at L/Dmin 8 the
                // lab φ carried a bootstrap noise of 5.7° (z −1.9), with four 5.2° (z −2.6).
                extra_triaxial: 2,
                ..Default::default()
            },
            expect: Some("interlocking"),
            repair: &["flat_joint"],
            select: Select::Auto,
            candidates: None,
            seeds: 4,
            res: 10.0,
            recover: None,
        },
        Case {
            name: "sigma2",
            truth: t4.clone(),
            base: Some(t4.clone()),
            spec: Spec {
                // Two specimens per state, σ2 at most 4 MPa above σ3 (one per state: lab
                // scatter ≈ 25 % at ≈ 100 balls put the +100 % gain at z −2.7).
                true_triaxial: [(3.0, 1.0), (5.0, 1.0), (4.0, 2.0), (6.0, 2.0)].repeat(2),
                sigma2_extra: 1.0,
                ..Default::default()
            },
            expect: Some("intermediate_stress"),
            // naming only: the gain laid on the data is no model's
            repair: &[],
            select: Select::None,
            candidates: None,
            seeds: 2,
            res: RES,
            recover: None,
        },
        Case {
            name: "kr",
            truth: table4_kr(0.4),
            base: None,
            spec: Spec::default(),
            expect: Some("elastic_ratio"),
            repair: &["flat_joint"],
            select: Select::Auto,
            candidates: None,
            seeds: 4,
            res: RES,
            recover: None,
        },
    ];
    // ROCKFIT_HIDDEN_CASES=toe,kr runs those cases alone (a developer's check; CI runs all)
    let cases: Vec<Case> = match std::env::var("ROCKFIT_HIDDEN_CASES") {
        Ok(only) => {
            let only: Vec<&str> = only.split(',').map(str::trim).collect();
            cases
                .into_iter()
                .filter(|c| only.contains(&c.name))
                .collect()
        }
        Err(_) => cases,
    };
    let results: Vec<(Vec<String>, rockfit::diagnose::report::Diagnosis)> =
        cases.par_iter().map(diagnose).collect();
    let (mut named, mut to_name, mut repaired, mut to_repair, mut alarms, mut controls) =
        (0, 0, 0, 0, 0, 0);
    let mut failures = Vec::new();
    for (c, (ids, d)) in cases.iter().zip(&results) {
        let flagged: Vec<String> = d
            .observations
            .iter()
            .filter(|o| o.flagged)
            .map(|o| format!("{} z={:+.1}", o.id, o.score))
            .collect();
        eprintln!("{}: causes {:?}; flagged {:?}", c.name, ids, flagged);
        for r in &d.candidates {
            eprintln!(
                "{}:   #{} {} ({}): Σz² {:.1} → {:.1}, net {:+.1} ± {:.1}{}",
                c.name,
                r.rank,
                r.candidate.id,
                r.reasons.join("; "),
                r.score.base_sum,
                r.score.candidate_sum,
                r.score.net,
                r.score.uncertainty,
                if r.accepted { ", accepted" } else { "" }
            );
        }
        let accepted = d.accepted().map(|r| r.candidate.id.as_str());
        match c.expect {
            Some(id) => {
                to_name += 1;
                if ids.iter().any(|x| x == id) {
                    named += 1;
                } else {
                    failures.push(format!("{}: expected cause {id}, got {ids:?}", c.name));
                }
                if !c.repair.is_empty() {
                    // the hidden extension, or one at least as good on the lab rows: the
                    // accepted model ranks first, so the hidden one must have been tried
                    to_repair += 1;
                    let tried = d
                        .candidates
                        .iter()
                        .any(|r| c.repair.contains(&r.candidate.id.as_str()));
                    match accepted {
                        Some(_) if tried => repaired += 1,
                        other => failures.push(format!(
                            "{}: expected {:?} (or one at least as good) accepted, got {other:?} (tried: {tried})",
                            c.name, c.repair
                        )),
                    }
                }
            }
            None => {
                controls += 1;
                if *ids != ["none"] || accepted.is_some() {
                    alarms += 1;
                    failures.push(format!(
                        "{}: clean control gave causes {ids:?}, accepted {accepted:?}",
                        c.name
                    ));
                }
                if d.candidates.is_empty() {
                    failures.push(format!("{}: --select all tried no candidate", c.name));
                }
            }
        }
        // an accepted model is beyond noise and its observations were re-simulated
        if let Some(r) = d.accepted() {
            assert!(r.score.beyond_noise(), "{}: {:?}", c.name, r.score);
            assert_eq!(r.observations.len(), d.observations.len(), "{}", c.name);
        }
        if let Some((field, want, rel)) = c.recover {
            let got = d.accepted().and_then(|r| {
                serde_json::to_value(&r.refit.params)
                    .ok()?
                    .get(field)?
                    .as_f64()
            });
            eprintln!("{}: {field} recovered {got:?} (hidden {want})", c.name);
            match got {
                Some(v) if (v / want - 1.0).abs() <= rel => {}
                other => failures.push(format!(
                    "{}: {field} {other:?}, hidden {want} (± {:.0} %)",
                    c.name,
                    100.0 * rel
                )),
            }
        }
    }
    let line = format!(
        "diagnose hidden-effect tests: causes named {named}/{to_name}, repairs accepted {repaired}/{to_repair}, false-alarm rate {alarms}/{controls}"
    );
    println!("{line}");
    eprintln!("{line}");
    assert!(failures.is_empty(), "{failures:#?}");
}

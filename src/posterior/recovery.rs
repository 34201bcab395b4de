//! The recovery study (`rockfit posterior --recovery N`): N synthetic lab files made by the
//! engine at known knobs drawn from the prior (other seeds, the real lab file's rows and
//! scatter), the posterior run on each around one calibrated point (the design is shared
//! through the checkpoint), and per knob whether its 90 % interval holds the truth.

use std::path::Path;
use std::sync::atomic::Ordering;

use anyhow::{anyhow, Context, Result};
use serde::{Deserialize, Serialize};

use super::design::{latin_hypercube, params_at, Axis};
use super::pipeline::{run, Settings};
use super::summary::{lab_in_band, summarize, Marginal};
use crate::calibrate::config::{full_tests, Targets};
use crate::calibrate::{Evaluator, Store, VirtualLab, VirtualTest};
use crate::diagnose::compare::LabView;
use crate::diagnose::noise;
use crate::measured::read::LAB_COLUMNS;
use crate::measured::{parse_lab, CompressionKind, LabData, MacroProps};
use crate::params::MicroParams;

/// Truths are drawn on [m, 1 − m] of each knob's unit prior axis, so that an interval has
/// room on both sides of the truth and the box's edges do not decide the coverage.
pub const TRUTH_MARGIN: f64 = 0.15;
/// The bar: a knob the data identify must have its truth inside the 90 % interval
/// in at least this share of the cases.
pub const REQUIRED_COVERAGE: f64 = 0.8;
/// First sample seed of the synthetic labs (case i uses LAB_SEED + 100 i onwards, a seed
/// per specimen), far from the evaluation seeds: a case's lab file is other specimens than
/// the model's.
pub const LAB_SEED: u64 = 1001;

/// The scatter a synthetic file's rows get, taken from the real file where it has a
/// scatter (≥ 2 values) and the diagnosis's assumed one otherwise: COVs of compression
/// peaks, Brazilian T and E, and ν's absolute s.d.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LabScatter {
    pub strength_cov: f64,
    pub tensile_cov: f64,
    pub youngs_modulus_cov: f64,
    pub poisson_sd: f64,
}

fn cov(v: &[f64]) -> Option<f64> {
    let (m, s) = crate::stats::mean_std(v)?;
    Some(s? / m)
}

impl LabScatter {
    pub fn of(lab: &LabData) -> LabScatter {
        let ucs: Vec<f64> = lab.ucs_tests().map(|t| t.sigma1_peak_mpa).collect();
        let t: Vec<f64> = lab.brazilian.iter().map(|b| b.tensile_mpa()).collect();
        LabScatter {
            strength_cov: cov(&ucs).unwrap_or(noise::ASSUMED_COV_STRENGTH),
            tensile_cov: cov(&t).unwrap_or(noise::ASSUMED_COV_TENSILE),
            youngs_modulus_cov: cov(&lab.youngs_modulus_gpa).unwrap_or(noise::ASSUMED_COV_E),
            poisson_sd: crate::stats::mean_std(&lab.poisson_ratio)
                .and_then(|m| m.1)
                .unwrap_or(noise::ASSUMED_SD_NU),
        }
    }
}

/// The truth's specimens, one sample seed each: a lab's specimens are distinct pieces of
/// rock, so a file's scatter holds the model's seed scatter as a real file holds the rock's.
#[derive(Clone, Debug, PartialEq)]
pub struct Specimens {
    /// (peak MPa, E GPa, ν) of each UCS specimen.
    pub ucs: Vec<(f64, Option<f64>, Option<f64>)>,
    /// The peak of each triaxial row of the real file, in its order.
    pub triaxial_mpa: Vec<f64>,
    /// T of each disc.
    pub tensile_mpa: Vec<f64>,
    /// Every seed used, in that order.
    pub seeds: Vec<u64>,
}

/// Seed offsets of a case's specimens (from LAB_SEED + 100 i): UCS, triaxial rows, discs.
const UCS_SEEDS: u64 = 0;
const TRIAXIAL_SEEDS: u64 = 30;
const DISC_SEEDS: u64 = 60;

/// Run the truth's specimens for the real file's rows, case `i` (0-based), each test on
/// its own seeds through the store.
pub fn specimens(
    lab: &dyn VirtualLab,
    store: &Store,
    real: &LabData,
    truth: &MicroParams,
    i: usize,
    tests: &mut TestsRun,
) -> Result<Specimens> {
    let first = LAB_SEED + 100 * i as u64;
    let mut seeds = Vec::new();
    let mut run = |test: VirtualTest, these: Vec<u64>| -> Result<Vec<crate::calibrate::Outcome>> {
        if these.is_empty() {
            return Ok(Vec::new());
        }
        seeds.extend(&these);
        let e = Evaluator::new(lab, store, these);
        e.set_stage(&format!("recovery case {}: the truth's specimens", i + 1));
        let st = e.evaluate(truth, &[test])?;
        tests.computed += e.computed.load(Ordering::SeqCst);
        tests.reused += e.reused.load(Ordering::SeqCst);
        Ok(st
            .into_iter()
            .next()
            .map(|s| s.outcomes)
            .unwrap_or_default())
    };
    let n_ucs = real.ucs_tests().count() as u64;
    let ucs = run(
        VirtualTest::ucs(),
        (0..n_ucs).map(|j| first + UCS_SEEDS + j).collect(),
    )?
    .into_iter()
    .map(|o| (o.peak_mpa, o.youngs_modulus_gpa, o.poisson_ratio))
    .collect();
    let mut triaxial_mpa = Vec::new();
    for (j, t) in real.triaxial_tests().enumerate() {
        let o = run(
            VirtualTest::triaxial_mpa(t.sigma3_mpa),
            vec![first + TRIAXIAL_SEEDS + j as u64],
        )?;
        triaxial_mpa.push(o[0].peak_mpa);
    }
    let n_discs = real.brazilian.len() as u64;
    let tensile_mpa = run(
        VirtualTest::brazilian(),
        (0..n_discs).map(|j| first + DISC_SEEDS + j).collect(),
    )?
    .into_iter()
    .map(|o| o.peak_mpa)
    .collect();
    Ok(Specimens {
        ucs,
        triaxial_mpa,
        tensile_mpa,
        seeds,
    })
}

fn mean_of(v: impl Iterator<Item = Option<f64>>, what: &str) -> Result<f64> {
    let v: Option<Vec<f64>> = v.collect();
    let v = v
        .filter(|v| !v.is_empty())
        .ok_or_else(|| anyhow!("the truth's UCS specimens gave no {what}"))?;
    Ok(v.iter().sum::<f64>() / v.len() as f64)
}

/// A lab file with the real file's rows (UCS specimens, triaxial rows at their σ3,
/// Brazilian discs of their size; E and ν one value each, the UCS specimens' mean), each
/// value its specimen's times (1 + COV·z) (ν: + s.d.·z), z standard normal from `seed`.
pub fn synthetic_lab(
    real: &LabData,
    name: &str,
    sp: &Specimens,
    scatter: &LabScatter,
    seed: u64,
) -> Result<String> {
    let mut z = noise::normals(seed);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(LAB_COLUMNS)?;
    // a record over the reader's columns, the named ones filled
    let mut row = |fields: &[(&str, String)]| {
        w.write_record(LAB_COLUMNS.iter().map(|c| {
            fields
                .iter()
                .find(|f| f.0 == *c)
                .map_or("", |f| f.1.as_str())
        }))
    };
    let property = |key: &str, v: f64| {
        [
            ("test_type", "property".to_string()),
            ("id", key.to_string()),
            ("value", v.to_string()),
        ]
    };
    row(&[
        ("test_type", "property".into()),
        ("id", "name".into()),
        ("value", name.into()),
        ("note", "synthetic: rockfit posterior --recovery".into()),
    ])?;
    if let Some(s) = real.sample_size_mm {
        row(&property("sample_size_mm", s))?;
    }
    if !real.youngs_modulus_gpa.is_empty() {
        let e = mean_of(sp.ucs.iter().map(|u| u.1), "E")?;
        row(&property(
            "youngs_modulus_gpa",
            e * (1.0 + scatter.youngs_modulus_cov * z()),
        ))?;
    }
    if !real.poisson_ratio.is_empty() {
        let nu = mean_of(sp.ucs.iter().map(|u| u.2), "ν")?;
        row(&property("poisson_ratio", nu + scatter.poisson_sd * z()))?;
    }
    let mut ucs = sp.ucs.iter();
    let mut tri = sp.triaxial_mpa.iter();
    for t in &real.compression {
        let (kind, s3, peak) = match t.kind {
            CompressionKind::Ucs => ("ucs", 0.0, ucs.next().map(|u| u.0)),
            CompressionKind::Triaxial => ("triaxial", t.sigma3_mpa, tri.next().copied()),
            // the posterior conditions on UCS, T, c, φ, E and ν only
            _ => continue,
        };
        let peak = peak.ok_or_else(|| anyhow!("no specimen for row {}", t.id))?;
        row(&[
            ("test_type", kind.into()),
            ("id", t.id.clone()),
            ("sigma3_mpa", s3.to_string()),
            (
                "sigma1_mpa",
                (peak * (1.0 + scatter.strength_cov * z())).to_string(),
            ),
        ])?;
    }
    for (b, t_mpa) in real.brazilian.iter().zip(&sp.tensile_mpa) {
        let tv = t_mpa * (1.0 + scatter.tensile_cov * z());
        // σt = 2P/(πDt): 1 kN/mm² = 1000 MPa
        let load_kn = tv * std::f64::consts::PI * b.diameter_mm * b.thickness_mm / 2.0 / 1000.0;
        row(&[
            ("test_type", "brazilian".into()),
            ("id", b.id.clone()),
            ("diameter_mm", b.diameter_mm.to_string()),
            ("thickness_mm", b.thickness_mm.to_string()),
            ("load_kn", load_kn.to_string()),
            ("tensile_mpa", tv.to_string()),
        ])?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// One synthetic lab file and what its posterior said of each knob.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// 1-based.
    pub case: usize,
    pub lab_seeds: Vec<u64>,
    /// The knobs the file was made at, in the knobs' units.
    pub truth: Vec<f64>,
    pub marginals: Vec<Marginal>,
    /// Whether each knob's 90 % interval holds its truth.
    pub covered: Vec<bool>,
    /// Lab observations inside their posterior-predictive band (widened by the lab scatter).
    pub bands_holding_lab: usize,
    pub bands: usize,
    pub acceptance: f64,
    /// The synthetic lab file itself.
    pub lab_csv: String,
}

/// Per knob over the cases.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KnobRecovery {
    pub label: String,
    pub identified_in: usize,
    pub covered_in: usize,
    /// Of the cases that identified the knob, how many cover its truth.
    pub covered_when_identified: usize,
    /// Cases that identified the knob and missed its truth: false precision.
    #[serde(default)]
    pub false_precision_in: usize,
    /// Median over the cases of the 90 % interval's width over the prior's (log space).
    pub median_width_ratio: f64,
    /// Identified in at least half the cases: the data identify it.
    pub identified_by_data: bool,
    /// A knob the data identify: its truth inside the interval in ≥ REQUIRED_COVERAGE of
    /// the cases; one they do not: a narrow interval that misses the truth (false
    /// precision) in at most the other (1 − REQUIRED_COVERAGE) of them.
    pub passes: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Study {
    pub axes: Vec<Axis>,
    pub scatter: LabScatter,
    pub cases: Vec<Case>,
    pub knobs: Vec<KnobRecovery>,
}

impl Study {
    /// Every knob passes its bar.
    pub fn accepted(&self) -> bool {
        self.knobs.iter().all(|k| k.passes)
    }
}

fn knob_recovery(axes: &[Axis], cases: &[Case]) -> Vec<KnobRecovery> {
    let n = cases.len();
    axes.iter()
        .enumerate()
        .map(|(j, a)| {
            let identified_in = cases.iter().filter(|c| c.marginals[j].identified).count();
            let covered_in = cases.iter().filter(|c| c.covered[j]).count();
            let covered_when_identified = cases
                .iter()
                .filter(|c| c.marginals[j].identified && c.covered[j])
                .count();
            let mut w: Vec<f64> = cases.iter().map(|c| c.marginals[j].width_ratio).collect();
            w.sort_by(|a, b| a.total_cmp(b));
            let identified_by_data = 2 * identified_in >= n && n > 0;
            let false_precision_in = identified_in - covered_when_identified;
            KnobRecovery {
                label: a.knob.label().to_string(),
                identified_in,
                covered_in,
                covered_when_identified,
                false_precision_in,
                median_width_ratio: super::summary::quantile(&w, 0.5),
                identified_by_data,
                passes: if identified_by_data {
                    covered_in as f64 >= REQUIRED_COVERAGE * n as f64
                } else {
                    false_precision_in as f64 <= (1.0 - REQUIRED_COVERAGE) * n as f64 + 1e-9
                },
            }
        })
        .collect()
}

/// The truths of `n` cases: a Latin hypercube on the middle of the prior box (unit space).
pub fn truths(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
    latin_hypercube(n, d, seed ^ 0x7e57)
        .into_iter()
        .map(|u| {
            u.into_iter()
                .map(|x| TRUTH_MARGIN + (1.0 - 2.0 * TRUTH_MARGIN) * x)
                .collect()
        })
        .collect()
}

/// DEM tests a study computed and took from the store.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TestsRun {
    pub computed: usize,
    pub reused: usize,
}

/// Run the study on `seeds` (the model's) through one store: the design points are the
/// same for every case, so they are computed once; each case's lab file is made on its
/// own seeds.
#[allow(clippy::too_many_arguments)]
pub fn recover(
    lab: &dyn VirtualLab,
    store: &Store,
    seeds: Vec<u64>,
    real: &LabData,
    base: &MicroParams,
    axes: &[Axis],
    n: usize,
    s: &Settings,
) -> Result<(Study, TestsRun)> {
    let targets = Targets::from_macro(&MacroProps::from_lab(real))
        .with_context(|| real.source_file.display().to_string())?;
    let tests = full_tests(&targets);
    let scatter = LabScatter::of(real);
    let eval = Evaluator::new(lab, store, seeds);
    let mut lab_tests = TestsRun::default();
    let mut cases = Vec::new();
    for (i, u) in truths(n, axes.len(), s.seed).into_iter().enumerate() {
        let case = i + 1;
        let label = format!("recovery case {case}/{n}");
        if crate::progress::enabled() {
            eprintln!("posterior: {label}");
        }
        let truth_p = params_at(base, axes, &u);
        let sp = specimens(lab, store, real, &truth_p, i, &mut lab_tests).context(label.clone())?;
        let name = format!("{}_recovery_{case:02}", real.name);
        let text = synthetic_lab(real, &name, &sp, &scatter, s.seed ^ (case as u64 * 7919))?;
        let data = parse_lab(Path::new(&format!("{name}.csv")), &text)
            .map_err(|e| anyhow!("{label}: the synthetic lab file does not read back: {e}"))?;
        let view = LabView::new(&data);
        eval.set_stage(&format!("{label}: posterior"));
        let post = run(&eval, &view, base, axes.to_vec(), &tests, s).context(label.clone())?;
        let sum = summarize(&post);
        let truth: Vec<f64> = axes.iter().zip(&u).map(|(a, &x)| a.value(x)).collect();
        let covered = sum
            .marginals
            .iter()
            .zip(&truth)
            .map(|(m, t)| (m.q05..=m.q95).contains(t))
            .collect();
        cases.push(Case {
            case,
            lab_seeds: sp.seeds,
            truth,
            covered,
            bands_holding_lab: sum.bands.iter().filter(|b| lab_in_band(b)).count(),
            bands: sum.bands.len(),
            acceptance: sum.acceptance,
            marginals: sum.marginals,
            lab_csv: text,
        });
    }
    let knobs = knob_recovery(axes, &cases);
    let tests_run = TestsRun {
        computed: lab_tests.computed + eval.computed.load(Ordering::SeqCst),
        reused: lab_tests.reused + eval.reused.load(Ordering::SeqCst),
    };
    Ok((
        Study {
            axes: axes.to_vec(),
            scatter,
            cases,
            knobs,
        },
        tests_run,
    ))
}

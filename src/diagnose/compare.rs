//! The comparison: which virtual tests re-create the lab file (every UCS, triaxial and
//! true-triaxial row at its own stresses, the Brazilian discs), and the observations read
//! off both sides — per row, per curve, and derived (UCS/T, c, φ, toe, σ2 gain) — each with
//! its noise and z-score; plus the checks the lab file cannot support, and why.

use serde::{Deserialize, Serialize};

use super::noise::{self, Scatter};
use crate::calibrate::{TestStats, VirtualTest};
use crate::measured::curve::toe_ratio;
use crate::measured::{fit_mohr_coulomb, CompressionKind, Curve, LabData, MacroProps};

/// One measured quantity against the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    pub id: String,
    /// ucs, triaxial, true_triaxial, brazilian, youngs_modulus, poisson_ratio, ucs_mean,
    /// tensile_mean, ucs_over_t, cohesion, friction_angle, toe_ratio, peak_strain,
    /// curve_modulus, sigma2_gain.
    pub kind: String,
    /// What it is, in words.
    pub label: String,
    pub unit: String,
    pub measured: f64,
    /// Standard deviation of `measured` as an estimate (one specimen: its scatter).
    pub lab_sd: f64,
    pub lab_source: String,
    /// Mean over seeds (derived measures: from the seed means).
    pub simulated: f64,
    pub per_seed: Vec<f64>,
    /// Seed-to-seed standard deviation of the model's value.
    pub model_sd: f64,
    /// sqrt(lab_sd² + model_sd²/n_seeds).
    pub noise: f64,
    /// (simulated − measured) / noise.
    pub score: f64,
    pub flagged: bool,
    /// Lab rows it depends on ("curve:<id>" for a curve's shape, "E", "nu" for properties):
    /// the extension step holds out the observations that share no row with its fit.
    pub rows: Vec<String>,
    pub sigma3_mpa: Option<f64>,
}

/// A measured curve and the virtual test that re-creates it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LabCurve {
    pub row: String,
    pub test: VirtualTest,
    pub curve: Curve,
}

/// What the lab file offers the comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LabView {
    pub lab: LabData,
    pub macros: MacroProps,
    /// The virtual tests that re-create every observation.
    pub tests: Vec<VirtualTest>,
    /// Specimen scatter of compression peaks as a coefficient of variation.
    pub strength_cov: f64,
    pub strength_cov_source: String,
    pub curves: Vec<LabCurve>,
    /// What cannot be checked, and why (shown on stderr and in the report).
    pub unchecked: Vec<String>,
    /// Scatter assumptions in force (one specimen per test etc.).
    pub assumptions: Vec<String>,
}

fn test_of(kind: CompressionKind, s3: f64, s2: f64) -> VirtualTest {
    match kind {
        CompressionKind::Ucs => VirtualTest::ucs(),
        CompressionKind::Triaxial => VirtualTest::triaxial_mpa(s3),
        CompressionKind::TrueTriaxial => VirtualTest::true_triaxial_mpa(s2, s3),
    }
}

/// The virtual tests that re-create a lab file: UCS (always: E, ν and the rescaling read it),
/// one triaxial per distinct σ3, one true-triaxial per distinct (σ2, σ3), the Brazilian disc.
pub fn tests_for(lab: &LabData) -> Vec<VirtualTest> {
    let mut v = vec![VirtualTest::ucs()];
    for t in &lab.compression {
        let vt = test_of(t.kind, t.sigma3_mpa, t.sigma2_mpa);
        if !v.contains(&vt) {
            v.push(vt);
        }
    }
    if !lab.brazilian.is_empty() {
        v.push(VirtualTest::brazilian());
    }
    v
}

impl LabView {
    pub fn new(lab: &LabData) -> LabView {
        let macros = MacroProps::from_lab(lab);
        let mut unchecked = Vec::new();
        let mut assumptions = Vec::new();
        let ucs: Vec<f64> = lab.ucs_tests().map(|t| t.sigma1_peak_mpa).collect();
        let sc = Scatter::of(&ucs, Some(noise::ASSUMED_COV_STRENGTH), None);
        let (strength_cov, strength_cov_source) = if ucs.len() >= 2 && sc.sd > 0.0 {
            (
                sc.sd / mean(&ucs), // Scatter::of keeps it ≥ half the assumed COV
                format!("from {} repeated UCS specimens", ucs.len()),
            )
        } else {
            assumptions.push(format!(
                "compression peaks: fewer than two UCS specimens, so no measured scatter; assumed COV {:.0} % per specimen",
                noise::ASSUMED_COV_STRENGTH * 100.0
            ));
            (
                noise::ASSUMED_COV_STRENGTH,
                format!(
                    "assumed COV {:.0} % (fewer than two UCS specimens)",
                    noise::ASSUMED_COV_STRENGTH * 100.0
                ),
            )
        };
        let mut per_s3 = std::collections::BTreeMap::<String, usize>::new();
        for t in lab
            .compression
            .iter()
            .filter(|t| t.kind != CompressionKind::Ucs)
        {
            *per_s3
                .entry(format!("{} {}", t.sigma3_mpa, t.sigma2_mpa))
                .or_default() += 1;
        }
        if !per_s3.is_empty() && per_s3.values().all(|&n| n == 1) {
            assumptions.push(format!(
                "confined tests: one specimen per confinement; their scatter is taken as the UCS coefficient of variation ({strength_cov_source})"
            ));
        }
        let curves: Vec<LabCurve> = lab
            .compression
            .iter()
            .filter_map(|t| {
                t.curve.as_ref().map(|c| LabCurve {
                    row: t.id.clone(),
                    test: test_of(t.kind, t.sigma3_mpa, t.sigma2_mpa),
                    curve: c.clone(),
                })
            })
            .collect();
        if curves.is_empty() {
            unchecked.push(
                "crack-closure toe and strain at peak: cannot be checked: the lab file has no stress–strain curves (no curve_point rows or curve_file); the crack_closure cause cannot be tested".into(),
            );
        }
        if !lab
            .compression
            .iter()
            .any(|t| t.kind == CompressionKind::TrueTriaxial)
        {
            unchecked.push(
                "σ2 effect: cannot be checked: the lab file has no true-triaxial rows; the intermediate_stress cause cannot be tested".into(),
            );
        }
        if lab.brazilian.is_empty() {
            unchecked.push(
                "tensile strength T and UCS/T: cannot be checked: the lab file has no Brazilian rows; the strength_ratio cause cannot be tested".into(),
            );
        } else if lab.brazilian.len() == 1 {
            assumptions.push(format!(
                "Brazilian T: one disc, no measured scatter; assumed COV {:.0} %",
                noise::ASSUMED_COV_TENSILE * 100.0
            ));
        }
        if macros.mohr_coulomb.is_none() {
            unchecked.push(
                "c and φ (the envelope): cannot be checked: needs UCS or triaxial tests at two or more confinements".into(),
            );
        }
        if lab.ucs_tests().next().is_none() {
            unchecked.push("UCS: cannot be checked: the lab file has no UCS rows".into());
        }
        if macros.youngs_modulus_gpa.is_none() {
            unchecked.push(
                "E: cannot be checked: no youngs_modulus_gpa property and no UCS curves".into(),
            );
        } else if macros.youngs_modulus_gpa.as_ref().unwrap().n < 2 {
            assumptions.push(format!(
                "E: one value, no measured scatter; assumed COV {:.0} %",
                noise::ASSUMED_COV_E * 100.0
            ));
        }
        if macros.poisson_ratio.is_none() {
            unchecked.push("ν: cannot be checked: no poisson_ratio property and no UCS curves with lateral strain; the elastic_ratio cause cannot be tested".into());
        } else if macros.poisson_ratio.as_ref().unwrap().n < 2 {
            assumptions.push(format!(
                "ν: one value, no measured scatter; assumed ± {} absolute",
                noise::ASSUMED_SD_NU
            ));
        }
        LabView {
            lab: lab.clone(),
            macros,
            tests: tests_for(lab),
            strength_cov,
            strength_cov_source,
            curves,
            unchecked,
            assumptions,
        }
    }
}

/// Axial strain at peak and tangent E at 50 % (GPa) of a curve, by the one curve reader.
pub fn peak_strain_and_modulus(c: &Curve) -> Option<(f64, f64)> {
    let pa: Vec<f64> = c.axial_stress_mpa.iter().map(|s| s * 1e6).collect();
    let zeros = vec![0.0; c.len()];
    let r = crate::measured::curve::analyse(&c.axial_strain, &pa, &zeros)?;
    Some((r.peak_strain, r.e_tangent_pa / 1e9))
}

fn find<'a>(stats: &'a [TestStats], t: &VirtualTest) -> Option<&'a TestStats> {
    stats.iter().find(|s| &s.test == t)
}

/// Builder of observations: measured side fixed, the model side per seed.
struct Acc<'a> {
    out: Vec<Observation>,
    n_seeds: usize,
    _v: std::marker::PhantomData<&'a ()>,
}

impl Acc<'_> {
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        id: String,
        kind: &str,
        label: String,
        unit: &str,
        measured: f64,
        lab_sd: f64,
        lab_source: String,
        simulated: f64,
        per_seed: Vec<f64>,
        rows: Vec<String>,
        sigma3_mpa: Option<f64>,
        model_floor: f64,
    ) {
        let fin: Vec<f64> = per_seed.iter().cloned().filter(|v| v.is_finite()).collect();
        let model_sd = crate::stats::mean_std(&fin)
            .and_then(|m| m.1)
            .unwrap_or(0.0)
            .max(model_floor);
        let noise = noise::combined(lab_sd * lab_sd, model_sd, self.n_seeds);
        let score = noise::z_score(simulated, measured, noise);
        self.out.push(Observation {
            id,
            kind: kind.into(),
            label,
            unit: unit.into(),
            measured,
            lab_sd,
            lab_source,
            simulated,
            per_seed,
            model_sd,
            noise,
            score,
            flagged: score.abs() > noise::Z_THRESHOLD,
            rows,
            sigma3_mpa,
        });
    }
}

/// The crate's one mean (stats::mean_std); NaN for an empty list.
fn mean(v: &[f64]) -> f64 {
    crate::stats::mean_std(v).map_or(f64::NAN, |m| m.0)
}

/// Per-seed Mohr–Coulomb (C0, q) of the model's UCS + triaxial peaks, then of the seed means.
fn model_lines(stats: &[TestStats], n: usize) -> (Vec<Option<(f64, f64)>>, Option<(f64, f64)>) {
    let comp: Vec<&TestStats> = stats.iter().filter(|s| s.test.is_compression()).collect();
    let per = (0..n)
        .map(|i| {
            let pts: Vec<(f64, f64)> = comp
                .iter()
                .map(|s| (s.test.sigma3_mpa(), s.peak_mpa.values[i]))
                .collect();
            fit_mohr_coulomb(&pts).map(|f| (f.c0_mpa, f.q))
        })
        .collect();
    let pts: Vec<(f64, f64)> = comp
        .iter()
        .map(|s| (s.test.sigma3_mpa(), s.peak_mpa.mean))
        .collect();
    (per, fit_mohr_coulomb(&pts).map(|f| (f.c0_mpa, f.q)))
}

/// (cohesion, φ) of a line σ1 = C0 + q σ3.
fn c_phi(c0: f64, q: f64) -> (f64, f64) {
    (
        c0 / (2.0 * q.sqrt()),
        (2.0 * q.sqrt().atan()).to_degrees() - 90.0,
    )
}

/// Mean relative σ2 gain of true-triaxial points over a conventional line: σ1 / (C0 + q σ3) − 1.
fn sigma2_gain(pts: &[(f64, f64)], line: (f64, f64)) -> f64 {
    mean(
        &pts.iter()
            .map(|&(s3, s1)| s1 / (line.0 + line.1 * s3) - 1.0)
            .collect::<Vec<_>>(),
    )
}

/// Seed scatter pooled over the tests of one evaluation: a floor under each test's own seed
/// std, which from 2–3 seeds can come out near zero by chance (seen: E 1.023 and 1.021 GPa
/// on two seeds, while the specimens scatter by 5 %).
struct Pooled {
    peak_cov: f64,
    e_cov: f64,
    nu_sd: f64,
    toe_sd: f64,
}

fn pooled(stats: &[TestStats]) -> Pooled {
    let rms = |v: Vec<f64>| -> f64 {
        let v: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            0.0
        } else {
            (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
        }
    };
    let comp: Vec<&TestStats> = stats
        .iter()
        .filter(|s| s.test != VirtualTest::brazilian() && s.peak_mpa.values.len() >= 2)
        .collect();
    let toe_sd = rms(comp
        .iter()
        .map(|s| {
            let t: Vec<f64> = s
                .outcomes
                .iter()
                .filter_map(|o| toe_ratio(&o.curve))
                .collect();
            crate::stats::mean_std(&t)
                .and_then(|m| m.1)
                .unwrap_or(f64::NAN)
        })
        .collect());
    Pooled {
        peak_cov: rms(comp
            .iter()
            .map(|s| s.peak_mpa.std / s.peak_mpa.mean)
            .collect()),
        e_cov: rms(comp
            .iter()
            .filter_map(|s| s.youngs_modulus_gpa.as_ref().map(|e| e.std / e.mean))
            .collect()),
        nu_sd: rms(comp
            .iter()
            .filter_map(|s| s.poisson_ratio.as_ref().map(|e| e.std))
            .collect()),
        toe_sd,
    }
}

/// Every observation of `view` against one evaluation (`stats` over `view.tests`).
pub fn observe(view: &LabView, stats: &[TestStats]) -> Vec<Observation> {
    let lab = &view.lab;
    let n = stats.first().map_or(0, |s| s.peak_mpa.values.len());
    let pooled = pooled(stats);
    let mut acc = Acc {
        out: Vec::new(),
        n_seeds: n,
        _v: std::marker::PhantomData,
    };
    let cov = view.strength_cov;
    // --- per row: every compression test at its own stresses
    for t in &lab.compression {
        let vt = test_of(t.kind, t.sigma3_mpa, t.sigma2_mpa);
        let Some(s) = find(stats, &vt) else { continue };
        let (kind, label) = match t.kind {
            CompressionKind::Ucs => ("ucs", format!("UCS of {}", t.id)),
            CompressionKind::Triaxial => (
                "triaxial",
                format!("peak σ1 of {} (σ3 = {} MPa)", t.id, t.sigma3_mpa),
            ),
            CompressionKind::TrueTriaxial => (
                "true_triaxial",
                format!(
                    "peak σ1 of {} (σ2 = {}, σ3 = {} MPa)",
                    t.id, t.sigma2_mpa, t.sigma3_mpa
                ),
            ),
        };
        acc.push(
            t.id.clone(),
            kind,
            label,
            "MPa",
            t.sigma1_peak_mpa,
            cov * t.sigma1_peak_mpa,
            view.strength_cov_source.clone(),
            s.peak_mpa.mean,
            s.peak_mpa.values.clone(),
            vec![t.id.clone()],
            Some(t.sigma3_mpa),
            pooled.peak_cov * s.peak_mpa.mean,
        );
    }
    // --- Brazilian discs
    let braz = find(stats, &VirtualTest::brazilian());
    let t_vals: Vec<f64> = lab.brazilian.iter().map(|b| b.tensile_mpa()).collect();
    let t_sc = Scatter::of(&t_vals, Some(noise::ASSUMED_COV_TENSILE), None);
    if let Some(s) = braz {
        for (b, &tv) in lab.brazilian.iter().zip(&t_vals) {
            acc.push(
                b.id.clone(),
                "brazilian",
                format!("Brazilian σt of {}", b.id),
                "MPa",
                tv,
                t_sc.sd,
                t_sc.source.clone(),
                s.peak_mpa.mean,
                s.peak_mpa.values.clone(),
                vec![b.id.clone()],
                None,
                0.0,
            );
        }
    }
    let ucs_rows: Vec<String> = lab.ucs_tests().map(|t| t.id.clone()).collect();
    let ucs_vals: Vec<f64> = lab.ucs_tests().map(|t| t.sigma1_peak_mpa).collect();
    let ucs_test = find(stats, &VirtualTest::ucs());
    // --- means and their ratio
    if let (Some(s), false) = (ucs_test, ucs_vals.is_empty()) {
        let m = mean(&ucs_vals);
        let sd = cov * m / (ucs_vals.len() as f64).sqrt();
        acc.push(
            "ucs_mean".into(),
            "ucs_mean",
            format!("mean UCS ({} specimens)", ucs_vals.len()),
            "MPa",
            m,
            sd,
            view.strength_cov_source.clone(),
            s.peak_mpa.mean,
            s.peak_mpa.values.clone(),
            ucs_rows.clone(),
            Some(0.0),
            pooled.peak_cov * s.peak_mpa.mean,
        );
    }
    let braz_rows: Vec<String> = lab.brazilian.iter().map(|b| b.id.clone()).collect();
    if let Some(s) = braz {
        let m = mean(&t_vals);
        let se = t_sc.sd / (t_vals.len() as f64).sqrt();
        acc.push(
            "tensile_mean".into(),
            "tensile_mean",
            format!("mean Brazilian T ({} discs)", t_vals.len()),
            "MPa",
            m,
            se,
            t_sc.source.clone(),
            s.peak_mpa.mean,
            s.peak_mpa.values.clone(),
            braz_rows.clone(),
            None,
            0.0,
        );
        if let (Some(u), false) = (ucs_test, ucs_vals.is_empty()) {
            let (mu, mt) = (mean(&ucs_vals), m);
            let rel = ((cov / (ucs_vals.len() as f64).sqrt()).powi(2) + (se / mt).powi(2)).sqrt();
            let per: Vec<f64> = u
                .peak_mpa
                .values
                .iter()
                .zip(&s.peak_mpa.values)
                .map(|(a, b)| a / b)
                .collect();
            acc.push(
                "ucs_over_t".into(),
                "ucs_over_t",
                "UCS / T".into(),
                "–",
                mu / mt,
                rel * mu / mt,
                "delta method on the two means".into(),
                u.peak_mpa.mean / s.peak_mpa.mean,
                per,
                ucs_rows.iter().chain(&braz_rows).cloned().collect(),
                None,
                0.0,
            );
        }
    }
    // --- the envelope: c and φ, lab side bootstrapped from the per-row scatter
    let conv: Vec<&crate::measured::CompressionTest> = lab
        .compression
        .iter()
        .filter(|t| t.kind != CompressionKind::TrueTriaxial)
        .collect();
    let lab_line = view.macros.mohr_coulomb.as_ref().map(|f| (f.c0_mpa, f.q));
    let (seed_lines, mean_line) = model_lines(stats, n);
    if let (Some(ll), Some(ml)) = (lab_line, mean_line) {
        let mut draw = noise::normals(17);
        let (mut cs, mut phis) = (Vec::new(), Vec::new());
        for _ in 0..noise::BOOTSTRAP_DRAWS {
            let pts: Vec<(f64, f64)> = conv
                .iter()
                .map(|t| (t.sigma3_mpa, t.sigma1_peak_mpa * (1.0 + cov * draw())))
                .collect();
            if let Some(f) = fit_mohr_coulomb(&pts) {
                cs.push(f.cohesion_mpa);
                phis.push(f.friction_angle_deg);
            }
        }
        let sd = |v: &[f64]| {
            crate::stats::mean_std(v)
                .and_then(|m| m.1)
                .unwrap_or(f64::NAN)
        };
        let rows: Vec<String> = conv.iter().map(|t| t.id.clone()).collect();
        let (lc, lp) = c_phi(ll.0, ll.1);
        let (mc, mp) = c_phi(ml.0, ml.1);
        let per_c: Vec<f64> = seed_lines
            .iter()
            .map(|l| l.map_or(f64::NAN, |l| c_phi(l.0, l.1).0))
            .collect();
        let per_p: Vec<f64> = seed_lines
            .iter()
            .map(|l| l.map_or(f64::NAN, |l| c_phi(l.0, l.1).1))
            .collect();
        let src = format!(
            "bootstrap of the {} peaks ({})",
            conv.len(),
            view.strength_cov_source
        );
        acc.push(
            "cohesion".into(),
            "cohesion",
            "Mohr–Coulomb cohesion c".into(),
            "MPa",
            lc,
            sd(&cs),
            src.clone(),
            mc,
            per_c,
            rows.clone(),
            None,
            0.0,
        );
        acc.push(
            "friction_angle".into(),
            "friction_angle",
            "Mohr–Coulomb friction angle φ".into(),
            "°",
            lp,
            sd(&phis),
            src,
            mp,
            per_p,
            rows,
            None,
            0.0,
        );
    }
    // --- σ2 gain of the true-triaxial rows over each side's conventional line
    let tt: Vec<&crate::measured::CompressionTest> = lab
        .compression
        .iter()
        .filter(|t| t.kind == CompressionKind::TrueTriaxial)
        .collect();
    if let (false, Some(ll), Some(ml)) = (tt.is_empty(), lab_line, mean_line) {
        let lab_pts: Vec<(f64, f64)> = tt
            .iter()
            .map(|t| (t.sigma3_mpa, t.sigma1_peak_mpa))
            .collect();
        let mut draw = noise::normals(29);
        let mut draws = Vec::new();
        for _ in 0..noise::BOOTSTRAP_DRAWS {
            let c: Vec<(f64, f64)> = conv
                .iter()
                .map(|t| (t.sigma3_mpa, t.sigma1_peak_mpa * (1.0 + cov * draw())))
                .collect();
            let p: Vec<(f64, f64)> = lab_pts
                .iter()
                .map(|&(a, b)| (a, b * (1.0 + cov * draw())))
                .collect();
            if let Some(f) = fit_mohr_coulomb(&c) {
                draws.push(sigma2_gain(&p, (f.c0_mpa, f.q)));
            }
        }
        let tt_stats: Vec<&TestStats> = tt
            .iter()
            .filter_map(|t| find(stats, &test_of(t.kind, t.sigma3_mpa, t.sigma2_mpa)))
            .collect();
        if tt_stats.len() == tt.len() {
            let per: Vec<f64> = (0..n)
                .map(|i| match seed_lines[i] {
                    Some(l) => sigma2_gain(
                        &tt_stats
                            .iter()
                            .map(|s| (s.test.sigma3_mpa(), s.peak_mpa.values[i]))
                            .collect::<Vec<_>>(),
                        l,
                    ),
                    None => f64::NAN,
                })
                .collect();
            let sim = sigma2_gain(
                &tt_stats
                    .iter()
                    .map(|s| (s.test.sigma3_mpa(), s.peak_mpa.mean))
                    .collect::<Vec<_>>(),
                ml,
            );
            acc.push(
                "sigma2_gain".into(),
                "sigma2_gain",
                format!(
                    "σ2 effect: mean σ1 of the {} true-triaxial rows over the conventional envelope at their σ3, − 1",
                    tt.len()
                ),
                "–",
                sigma2_gain(&lab_pts, ll),
                crate::stats::mean_std(&draws).and_then(|m| m.1).unwrap_or(f64::NAN),
                format!("bootstrap of every peak ({})", view.strength_cov_source),
                sim,
                per,
                lab.compression.iter().map(|t| t.id.clone()).collect(),
                None,
                0.0,
            );
        }
    }
    // --- elastic constants
    if let (Some(s), Some(e)) = (ucs_test, &view.macros.youngs_modulus_gpa) {
        if let Some(me) = &s.youngs_modulus_gpa {
            let sc = Scatter::of(&lab.youngs_modulus_gpa, Some(noise::ASSUMED_COV_E), None);
            let sd = if e.n >= 2 {
                e.std_or_zero().max(0.5 * noise::ASSUMED_COV_E * e.mean)
            } else {
                noise::ASSUMED_COV_E * e.mean
            };
            acc.push(
                "youngs_modulus".into(),
                "youngs_modulus",
                format!(
                    "Young's modulus E at 50 % of peak ({})",
                    view.macros.elastic_source
                ),
                "GPa",
                e.mean,
                sd / (e.n as f64).sqrt(),
                if e.n >= 2 {
                    format!("{} values", e.n)
                } else {
                    sc.source
                },
                me.mean,
                me.values.clone(),
                vec!["E".into()],
                None,
                pooled.e_cov * me.mean,
            );
        }
    }
    if let (Some(s), Some(nu)) = (ucs_test, &view.macros.poisson_ratio) {
        if let Some(mn) = &s.poisson_ratio {
            let sd = if nu.n >= 2 {
                nu.std_or_zero().max(0.5 * noise::ASSUMED_SD_NU)
            } else {
                noise::ASSUMED_SD_NU
            };
            acc.push(
                "poisson_ratio".into(),
                "poisson_ratio",
                format!(
                    "Poisson's ratio ν at 50 % of peak ({})",
                    view.macros.elastic_source
                ),
                "–",
                nu.mean,
                sd / (nu.n as f64).sqrt(),
                if nu.n >= 2 {
                    format!("{} values", nu.n)
                } else {
                    format!("assumed ± {} (one value)", noise::ASSUMED_SD_NU)
                },
                mn.mean,
                mn.values.clone(),
                vec!["nu".into()],
                None,
                pooled.nu_sd,
            );
        }
    }
    // --- curve shapes: toe, strain at peak, E50 of every measured curve
    let toes: Vec<f64> = view
        .curves
        .iter()
        .filter_map(|c| toe_ratio(&c.curve))
        .collect();
    let toe_sc = Scatter::of(&toes, None, Some(noise::ASSUMED_SD_TOE));
    let strains: Vec<f64> = view
        .curves
        .iter()
        .filter(|c| c.test == VirtualTest::ucs())
        .filter_map(|c| peak_strain_and_modulus(&c.curve).map(|r| r.0))
        .collect();
    let strain_cov = match Scatter::of(&strains, Some(noise::ASSUMED_COV_PEAK_STRAIN), None) {
        s if strains.len() >= 2 => (s.sd / mean(&strains), s.source),
        s => (noise::ASSUMED_COV_PEAK_STRAIN, s.source),
    };
    for c in &view.curves {
        let Some(s) = find(stats, &c.test) else {
            continue;
        };
        let rows = vec![format!("curve:{}", c.row)];
        let sims = |f: &dyn Fn(&Curve) -> Option<f64>| -> (f64, Vec<f64>) {
            let per: Vec<f64> = s
                .outcomes
                .iter()
                .map(|o| f(&o.curve).unwrap_or(f64::NAN))
                .collect();
            let fin: Vec<f64> = per.iter().cloned().filter(|v| v.is_finite()).collect();
            (if fin.is_empty() { f64::NAN } else { mean(&fin) }, per)
        };
        if let Some(lt) = toe_ratio(&c.curve) {
            let (m, per) = sims(&toe_ratio);
            let sd = if toes.len() >= 2 {
                toe_sc.sd
            } else {
                noise::ASSUMED_SD_TOE
            };
            acc.push(
                format!("toe:{}", c.row),
                "toe_ratio",
                format!("toe of {}: initial tangent (0–10 % of peak) / E50", c.row),
                "–",
                lt,
                sd,
                toe_sc.source.clone(),
                m,
                per,
                rows.clone(),
                Some(c.test.sigma3_mpa()),
                pooled.toe_sd,
            );
        }
        if let Some((eps, e50)) = peak_strain_and_modulus(&c.curve) {
            let (m, per) = sims(&|c: &Curve| peak_strain_and_modulus(c).map(|r| r.0));
            acc.push(
                format!("peak_strain:{}", c.row),
                "peak_strain",
                format!("axial strain at peak of {}", c.row),
                "–",
                eps,
                strain_cov.0 * eps,
                strain_cov.1.clone(),
                m,
                per,
                rows.clone(),
                Some(c.test.sigma3_mpa()),
                0.0,
            );
            let (m, per) = sims(&|c: &Curve| peak_strain_and_modulus(c).map(|r| r.1));
            acc.push(
                format!("curve_modulus:{}", c.row),
                "curve_modulus",
                format!("tangent E at 50 % of peak of the {} curve", c.row),
                "GPa",
                e50,
                noise::ASSUMED_COV_E * e50,
                format!("assumed COV {:.0} %", noise::ASSUMED_COV_E * 100.0),
                m,
                per,
                rows,
                Some(c.test.sigma3_mpa()),
                pooled.e_cov * m,
            );
        }
    }
    acc.out
}

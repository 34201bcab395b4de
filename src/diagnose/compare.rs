//! The comparison: which virtual tests re-create the lab file (every UCS, triaxial and
//! true-triaxial row at its own stresses, the Brazilian discs), and the observations read
//! off both sides — per row, per curve, and derived (UCS/T, c, φ, toe, σ2 gain) — each with
//! its noise and z-score; plus the checks the lab file cannot support, and why.

use serde::{Deserialize, Serialize};

use super::noise::{self, Scatter};
use crate::calibrate::{TestStats, VirtualTest};
use crate::measured::curve::toe_ratio;
use crate::measured::{
    fit_mohr_coulomb, CompressionKind, CompressionTest, Curve, LabData, MacroProps,
};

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

/// One observation before its noise and score: the measured side and the model's seeds.
struct Reading {
    id: String,
    kind: &'static str,
    label: String,
    unit: &'static str,
    measured: f64,
    lab_sd: f64,
    lab_source: String,
    simulated: f64,
    per_seed: Vec<f64>,
    rows: Vec<String>,
    sigma3_mpa: Option<f64>,
    /// Floor under the model's seed std (`Pooled`).
    model_floor: f64,
}

/// Builder of observations: measured side fixed, the model side per seed.
struct Acc {
    out: Vec<Observation>,
    n_seeds: usize,
}

impl Acc {
    fn push(&mut self, r: Reading) {
        let fin: Vec<f64> = r
            .per_seed
            .iter()
            .cloned()
            .filter(|v| v.is_finite())
            .collect();
        let model_sd = crate::stats::mean_std(&fin)
            .and_then(|m| m.1)
            .unwrap_or(0.0)
            .max(r.model_floor);
        let noise = noise::combined(r.lab_sd * r.lab_sd, model_sd, self.n_seeds);
        let score = noise::z_score(r.simulated, r.measured, noise);
        self.out.push(Observation {
            id: r.id,
            kind: r.kind.into(),
            label: r.label,
            unit: r.unit.into(),
            measured: r.measured,
            lab_sd: r.lab_sd,
            lab_source: r.lab_source,
            simulated: r.simulated,
            per_seed: r.per_seed,
            model_sd,
            noise,
            score,
            flagged: score.abs() > noise::Z_THRESHOLD,
            rows: r.rows,
            sigma3_mpa: r.sigma3_mpa,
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

/// What the steps of `observe` share: both sides, and what more than one step reads.
struct Sides<'a> {
    view: &'a LabView,
    stats: &'a [TestStats],
    /// Seeds per test.
    n: usize,
    /// Specimen COV of compression peaks (`LabView::strength_cov`).
    cov: f64,
    pooled: Pooled,
    braz: Option<&'a TestStats>,
    /// Brazilian T of each disc, MPa, and their scatter.
    t_vals: Vec<f64>,
    t_sc: Scatter,
    ucs_test: Option<&'a TestStats>,
    ucs_rows: Vec<String>,
    ucs_vals: Vec<f64>,
    /// The conventional (UCS and triaxial) rows, which the envelope is fitted to.
    conv: Vec<&'a CompressionTest>,
    /// Mohr–Coulomb (C0, q): the lab's, the model's per seed and of its seed means.
    lab_line: Option<(f64, f64)>,
    seed_lines: Vec<Option<(f64, f64)>>,
    mean_line: Option<(f64, f64)>,
}

/// Every observation of `view` against one evaluation (`stats` over `view.tests`).
pub fn observe(view: &LabView, stats: &[TestStats]) -> Vec<Observation> {
    let sides = Sides::new(view, stats);
    let mut acc = Acc {
        out: Vec::new(),
        n_seeds: sides.n,
    };
    sides.rows(&mut acc);
    sides.discs(&mut acc);
    sides.means(&mut acc);
    sides.envelope(&mut acc);
    sides.sigma2_effect(&mut acc);
    sides.elastic(&mut acc);
    sides.curve_shapes(&mut acc);
    acc.out
}

impl<'a> Sides<'a> {
    fn new(view: &'a LabView, stats: &'a [TestStats]) -> Sides<'a> {
        let lab = &view.lab;
        let n = stats.first().map_or(0, |s| s.peak_mpa.values.len());
        let t_vals: Vec<f64> = lab.brazilian.iter().map(|b| b.tensile_mpa()).collect();
        let t_sc = Scatter::of(&t_vals, Some(noise::ASSUMED_COV_TENSILE), None);
        let (seed_lines, mean_line) = model_lines(stats, n);
        Sides {
            view,
            stats,
            n,
            cov: view.strength_cov,
            pooled: pooled(stats),
            braz: find(stats, &VirtualTest::brazilian()),
            t_vals,
            t_sc,
            ucs_test: find(stats, &VirtualTest::ucs()),
            ucs_rows: lab.ucs_tests().map(|t| t.id.clone()).collect(),
            ucs_vals: lab.ucs_tests().map(|t| t.sigma1_peak_mpa).collect(),
            conv: lab
                .compression
                .iter()
                .filter(|t| t.kind != CompressionKind::TrueTriaxial)
                .collect(),
            lab_line: view.macros.mohr_coulomb.as_ref().map(|f| (f.c0_mpa, f.q)),
            seed_lines,
            mean_line,
        }
    }

    /// Per row: every compression test at its own stresses.
    fn rows(&self, acc: &mut Acc) {
        for t in &self.view.lab.compression {
            let vt = test_of(t.kind, t.sigma3_mpa, t.sigma2_mpa);
            let Some(s) = find(self.stats, &vt) else {
                continue;
            };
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
            acc.push(Reading {
                id: t.id.clone(),
                kind,
                label,
                unit: "MPa",
                measured: t.sigma1_peak_mpa,
                lab_sd: self.cov * t.sigma1_peak_mpa,
                lab_source: self.view.strength_cov_source.clone(),
                simulated: s.peak_mpa.mean,
                per_seed: s.peak_mpa.values.clone(),
                rows: vec![t.id.clone()],
                sigma3_mpa: Some(t.sigma3_mpa),
                model_floor: self.pooled.peak_cov * s.peak_mpa.mean,
            });
        }
    }

    /// The Brazilian discs, one by one.
    fn discs(&self, acc: &mut Acc) {
        let Some(s) = self.braz else { return };
        for (b, &tv) in self.view.lab.brazilian.iter().zip(&self.t_vals) {
            acc.push(Reading {
                id: b.id.clone(),
                kind: "brazilian",
                label: format!("Brazilian σt of {}", b.id),
                unit: "MPa",
                measured: tv,
                lab_sd: self.t_sc.sd,
                lab_source: self.t_sc.source.clone(),
                simulated: s.peak_mpa.mean,
                per_seed: s.peak_mpa.values.clone(),
                rows: vec![b.id.clone()],
                sigma3_mpa: None,
                model_floor: 0.0,
            });
        }
    }

    /// The mean UCS, the mean Brazilian T, and their ratio.
    fn means(&self, acc: &mut Acc) {
        let ucs_vals = &self.ucs_vals;
        if let (Some(s), false) = (self.ucs_test, ucs_vals.is_empty()) {
            let m = mean(ucs_vals);
            let sd = self.cov * m / (ucs_vals.len() as f64).sqrt();
            acc.push(Reading {
                id: "ucs_mean".into(),
                kind: "ucs_mean",
                label: format!("mean UCS ({} specimens)", ucs_vals.len()),
                unit: "MPa",
                measured: m,
                lab_sd: sd,
                lab_source: self.view.strength_cov_source.clone(),
                simulated: s.peak_mpa.mean,
                per_seed: s.peak_mpa.values.clone(),
                rows: self.ucs_rows.clone(),
                sigma3_mpa: Some(0.0),
                model_floor: self.pooled.peak_cov * s.peak_mpa.mean,
            });
        }
        let braz_rows: Vec<String> = self
            .view
            .lab
            .brazilian
            .iter()
            .map(|b| b.id.clone())
            .collect();
        let Some(s) = self.braz else { return };
        let t_vals = &self.t_vals;
        let m = mean(t_vals);
        let se = self.t_sc.sd / (t_vals.len() as f64).sqrt();
        acc.push(Reading {
            id: "tensile_mean".into(),
            kind: "tensile_mean",
            label: format!("mean Brazilian T ({} discs)", t_vals.len()),
            unit: "MPa",
            measured: m,
            lab_sd: se,
            lab_source: self.t_sc.source.clone(),
            simulated: s.peak_mpa.mean,
            per_seed: s.peak_mpa.values.clone(),
            rows: braz_rows.clone(),
            sigma3_mpa: None,
            model_floor: 0.0,
        });
        let (Some(u), false) = (self.ucs_test, ucs_vals.is_empty()) else {
            return;
        };
        let (mu, mt) = (mean(ucs_vals), m);
        let rel = ((self.cov / (ucs_vals.len() as f64).sqrt()).powi(2) + (se / mt).powi(2)).sqrt();
        let per: Vec<f64> = u
            .peak_mpa
            .values
            .iter()
            .zip(&s.peak_mpa.values)
            .map(|(a, b)| a / b)
            .collect();
        acc.push(Reading {
            id: "ucs_over_t".into(),
            kind: "ucs_over_t",
            label: "UCS / T".into(),
            unit: "–",
            measured: mu / mt,
            lab_sd: rel * mu / mt,
            lab_source: "delta method on the two means".into(),
            simulated: u.peak_mpa.mean / s.peak_mpa.mean,
            per_seed: per,
            rows: self.ucs_rows.iter().chain(&braz_rows).cloned().collect(),
            sigma3_mpa: None,
            model_floor: 0.0,
        });
    }

    /// The envelope: c and φ, the lab side bootstrapped from the per-row scatter.
    fn envelope(&self, acc: &mut Acc) {
        let (Some(ll), Some(ml)) = (self.lab_line, self.mean_line) else {
            return;
        };
        let conv = &self.conv;
        let mut draw = noise::normals(17);
        let (mut cs, mut phis) = (Vec::new(), Vec::new());
        for _ in 0..noise::BOOTSTRAP_DRAWS {
            let pts: Vec<(f64, f64)> = conv
                .iter()
                .map(|t| (t.sigma3_mpa, t.sigma1_peak_mpa * (1.0 + self.cov * draw())))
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
        let per_c: Vec<f64> = self
            .seed_lines
            .iter()
            .map(|l| l.map_or(f64::NAN, |l| c_phi(l.0, l.1).0))
            .collect();
        let per_p: Vec<f64> = self
            .seed_lines
            .iter()
            .map(|l| l.map_or(f64::NAN, |l| c_phi(l.0, l.1).1))
            .collect();
        let src = format!(
            "bootstrap of the {} peaks ({})",
            conv.len(),
            self.view.strength_cov_source
        );
        acc.push(Reading {
            id: "cohesion".into(),
            kind: "cohesion",
            label: "Mohr–Coulomb cohesion c".into(),
            unit: "MPa",
            measured: lc,
            lab_sd: sd(&cs),
            lab_source: src.clone(),
            simulated: mc,
            per_seed: per_c,
            rows: rows.clone(),
            sigma3_mpa: None,
            model_floor: 0.0,
        });
        acc.push(Reading {
            id: "friction_angle".into(),
            kind: "friction_angle",
            label: "Mohr–Coulomb friction angle φ".into(),
            unit: "°",
            measured: lp,
            lab_sd: sd(&phis),
            lab_source: src,
            simulated: mp,
            per_seed: per_p,
            rows,
            sigma3_mpa: None,
            model_floor: 0.0,
        });
    }

    /// The σ2 gain of the true-triaxial rows over each side's conventional line.
    fn sigma2_effect(&self, acc: &mut Acc) {
        let lab = &self.view.lab;
        let tt: Vec<&CompressionTest> = lab
            .compression
            .iter()
            .filter(|t| t.kind == CompressionKind::TrueTriaxial)
            .collect();
        let (false, Some(ll), Some(ml)) = (tt.is_empty(), self.lab_line, self.mean_line) else {
            return;
        };
        let cov = self.cov;
        let lab_pts: Vec<(f64, f64)> = tt
            .iter()
            .map(|t| (t.sigma3_mpa, t.sigma1_peak_mpa))
            .collect();
        let mut draw = noise::normals(29);
        let mut draws = Vec::new();
        for _ in 0..noise::BOOTSTRAP_DRAWS {
            let c: Vec<(f64, f64)> = self
                .conv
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
            .filter_map(|t| find(self.stats, &test_of(t.kind, t.sigma3_mpa, t.sigma2_mpa)))
            .collect();
        if tt_stats.len() != tt.len() {
            return;
        }
        let per: Vec<f64> = (0..self.n)
            .map(|i| match self.seed_lines[i] {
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
        acc.push(Reading {
            id: "sigma2_gain".into(),
            kind: "sigma2_gain",
            label: format!(
                "σ2 effect: mean σ1 of the {} true-triaxial rows over the conventional envelope at their σ3, − 1",
                tt.len()
            ),
            unit: "–",
            measured: sigma2_gain(&lab_pts, ll),
            lab_sd: crate::stats::mean_std(&draws).and_then(|m| m.1).unwrap_or(f64::NAN),
            lab_source: format!("bootstrap of every peak ({})", self.view.strength_cov_source),
            simulated: sim,
            per_seed: per,
            rows: lab.compression.iter().map(|t| t.id.clone()).collect(),
            sigma3_mpa: None,
            model_floor: 0.0,
        });
    }

    /// The elastic constants E and ν.
    fn elastic(&self, acc: &mut Acc) {
        let view = self.view;
        if let (Some(s), Some(e)) = (self.ucs_test, &view.macros.youngs_modulus_gpa) {
            if let Some(me) = &s.youngs_modulus_gpa {
                let sc = Scatter::of(
                    &view.lab.youngs_modulus_gpa,
                    Some(noise::ASSUMED_COV_E),
                    None,
                );
                let sd = if e.n >= 2 {
                    e.std_or_zero().max(0.5 * noise::ASSUMED_COV_E * e.mean)
                } else {
                    noise::ASSUMED_COV_E * e.mean
                };
                acc.push(Reading {
                    id: "youngs_modulus".into(),
                    kind: "youngs_modulus",
                    label: format!(
                        "Young's modulus E at 50 % of peak ({})",
                        view.macros.elastic_source
                    ),
                    unit: "GPa",
                    measured: e.mean,
                    lab_sd: sd / (e.n as f64).sqrt(),
                    lab_source: if e.n >= 2 {
                        format!("{} values", e.n)
                    } else {
                        sc.source
                    },
                    simulated: me.mean,
                    per_seed: me.values.clone(),
                    rows: vec!["E".into()],
                    sigma3_mpa: None,
                    model_floor: self.pooled.e_cov * me.mean,
                });
            }
        }
        if let (Some(s), Some(nu)) = (self.ucs_test, &view.macros.poisson_ratio) {
            if let Some(mn) = &s.poisson_ratio {
                let sd = if nu.n >= 2 {
                    nu.std_or_zero().max(0.5 * noise::ASSUMED_SD_NU)
                } else {
                    noise::ASSUMED_SD_NU
                };
                acc.push(Reading {
                    id: "poisson_ratio".into(),
                    kind: "poisson_ratio",
                    label: format!(
                        "Poisson's ratio ν at 50 % of peak ({})",
                        view.macros.elastic_source
                    ),
                    unit: "–",
                    measured: nu.mean,
                    lab_sd: sd / (nu.n as f64).sqrt(),
                    lab_source: if nu.n >= 2 {
                        format!("{} values", nu.n)
                    } else {
                        format!("assumed ± {} (one value)", noise::ASSUMED_SD_NU)
                    },
                    simulated: mn.mean,
                    per_seed: mn.values.clone(),
                    rows: vec!["nu".into()],
                    sigma3_mpa: None,
                    model_floor: self.pooled.nu_sd,
                });
            }
        }
    }

    /// Curve shapes: the toe, the strain at peak and E50 of every measured curve.
    fn curve_shapes(&self, acc: &mut Acc) {
        let view = self.view;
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
            let Some(s) = find(self.stats, &c.test) else {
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
                acc.push(Reading {
                    id: format!("toe:{}", c.row),
                    kind: "toe_ratio",
                    label: format!("toe of {}: initial tangent (0–10 % of peak) / E50", c.row),
                    unit: "–",
                    measured: lt,
                    lab_sd: sd,
                    lab_source: toe_sc.source.clone(),
                    simulated: m,
                    per_seed: per,
                    rows: rows.clone(),
                    sigma3_mpa: Some(c.test.sigma3_mpa()),
                    model_floor: self.pooled.toe_sd,
                });
            }
            if let Some((eps, e50)) = peak_strain_and_modulus(&c.curve) {
                let (m, per) = sims(&|c: &Curve| peak_strain_and_modulus(c).map(|r| r.0));
                acc.push(Reading {
                    id: format!("peak_strain:{}", c.row),
                    kind: "peak_strain",
                    label: format!("axial strain at peak of {}", c.row),
                    unit: "–",
                    measured: eps,
                    lab_sd: strain_cov.0 * eps,
                    lab_source: strain_cov.1.clone(),
                    simulated: m,
                    per_seed: per,
                    rows: rows.clone(),
                    sigma3_mpa: Some(c.test.sigma3_mpa()),
                    model_floor: 0.0,
                });
                let (m, per) = sims(&|c: &Curve| peak_strain_and_modulus(c).map(|r| r.1));
                acc.push(Reading {
                    id: format!("curve_modulus:{}", c.row),
                    kind: "curve_modulus",
                    label: format!("tangent E at 50 % of peak of the {} curve", c.row),
                    unit: "GPa",
                    measured: e50,
                    lab_sd: noise::ASSUMED_COV_E * e50,
                    lab_source: format!("assumed COV {:.0} %", noise::ASSUMED_COV_E * 100.0),
                    simulated: m,
                    per_seed: per,
                    rows,
                    sigma3_mpa: Some(c.test.sigma3_mpa()),
                    model_floor: self.pooled.e_cov * m,
                });
            }
        }
    }
}

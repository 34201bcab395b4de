//! The measured reach of the model extensions (issue 10): for each named setting (micro-
//! parameters set on top of the base), resolution and seed, a UCS, a Brazilian and triaxial
//! tests give UCS/T, the Mohr–Coulomb c and φ, E, ν and the crack-closure toe of the UCS
//! curve; written as README.md with the table, two SVG plots and prose from the numbers.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::plot::{chart_svg, Series};
use super::runner::{run_jobs_soft, Job, RunCounts, RunnerOptions, Stats, TestRecord};
use crate::criteria::{fit_all, CriterionKind, FitMode, FitOptions, StressTable};
use crate::io::{write_atomic, write_json};
use crate::measured::curve::toe_measure;
use crate::params::MicroParams;
use crate::virtual_lab::cost::{TestKind, Tests};
use crate::virtual_lab::{SampleSpec, TestSpec};

/// One setting of an extension.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReachSetting {
    /// Row label, e.g. `gapped 30 %`.
    pub name: String,
    /// The extension it shows (`base` for the model without extensions).
    pub extension: String,
    /// MicroParams fields set on top of the base parameters.
    #[serde(default)]
    pub params: serde_json::Map<String, Value>,
    /// Resolutions of this setting when not all of the spec's (a slow law at fewer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolutions: Option<Vec<f64>>,
}

/// A reach spec file (experiments/reach_*.json).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReachSpec {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub settings: Vec<ReachSetting>,
    /// L/Dmin of the samples.
    pub resolutions: Vec<f64>,
    pub seeds: u64,
    #[serde(default = "one")]
    pub seed_base: u64,
    /// Confining stresses of the triaxial tests, MPa (with the UCS: the envelope).
    pub confining_mpa: Vec<f64>,
    #[serde(default = "side")]
    pub side_mm: f64,
    #[serde(default = "disc")]
    pub disc_mm: f64,
}

/// The low-confinement window of φ, as a fraction of the UCS.
pub const LOW_CONFINEMENT_FRACTION: f64 = 0.04;

fn nan() -> f64 {
    f64::NAN
}

fn one() -> u64 {
    1
}
fn side() -> f64 {
    160.0
}
fn disc() -> f64 {
    50.0
}

impl ReachSpec {
    pub fn read(path: &Path) -> Result<ReachSpec> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading reach spec {}", path.display()))?;
        let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
        let s: ReachSpec = serde_json::from_str(&text)
            .with_context(|| format!("reach spec {}: invalid", path.display()))?;
        s.validate(&MicroParams::paper_table4())
            .map_err(|e| anyhow!("reach spec {}: {e}", path.display()))?;
        Ok(s)
    }

    pub fn validate(&self, base: &MicroParams) -> Result<(), String> {
        if self.settings.is_empty() || self.resolutions.is_empty() || self.seeds == 0 {
            return Err("needs at least one setting, one resolution and one seed".into());
        }
        if self.seed_base.checked_add(self.seeds).is_none() {
            return Err(format!(
                "fields `seed_base` {} + `seeds` {} overflow (the seeds would wrap to 0)",
                self.seed_base, self.seeds
            ));
        }
        if self.confining_mpa.len() < 2 || self.confining_mpa.iter().any(|&c| !(c > 0.0)) {
            return Err("`confining_mpa` needs at least two positive stresses".into());
        }
        let names: Vec<&String> = self.settings.iter().map(|s| &s.name).collect();
        crate::io::check_distinct("`settings` names", &names, |n| n.to_string())?;
        crate::io::check_distinct("`confining_mpa`", &self.confining_mpa, f64::to_string)?;
        crate::io::check_distinct("`resolutions`", &self.resolutions, f64::to_string)?;
        for s in &self.settings {
            let what = format!("setting {:?}: `resolutions`", s.name);
            crate::io::check_distinct(&what, s.resolutions(self), f64::to_string)?;
        }
        for s in &self.settings {
            let p = s.apply(base).map_err(|e| format!("{e:#}"))?;
            p.validate()
                .and_then(|_| crate::params::laws::validate(&p))
                .map_err(|e| format!("setting {:?}: {e}", s.name))?;
        }
        for &r in self.settings.iter().flat_map(|s| s.resolutions(self)) {
            SampleSpec::cube(self.side_mm * 1e-3, r, 1).validate()?;
        }
        if self.settings.iter().any(|s| s.resolutions(self).is_empty()) {
            return Err("a setting's `resolutions` is empty".into());
        }
        Ok(())
    }
}

impl ReachSetting {
    /// The L/Dmin this setting runs at: its own list, else the spec's.
    pub fn resolutions<'a>(&'a self, spec: &'a ReachSpec) -> &'a [f64] {
        self.resolutions.as_deref().unwrap_or(&spec.resolutions)
    }

    pub fn apply(&self, base: &MicroParams) -> Result<MicroParams> {
        let mut obj = serde_json::to_value(base)?;
        let map = obj.as_object_mut().expect("params are an object");
        for (k, v) in &self.params {
            if !map.contains_key(k) {
                bail!("setting {:?}: `{k}` is not a micro-parameter", self.name);
            }
            map.insert(k.clone(), v.clone());
        }
        serde_json::from_value(obj).with_context(|| format!("setting {:?}", self.name))
    }
}

/// One (setting, resolution) over its seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReachRow {
    pub setting: String,
    pub extension: String,
    pub resolution: f64,
    pub balls: f64,
    pub ucs_mpa: Stats,
    pub tensile_mpa: Stats,
    pub ucs_over_t: f64,
    pub c_mpa: f64,
    pub phi_deg: f64,
    /// Hoek–Brown m_i through the same peaks (σci fitted with it).
    #[serde(default = "nan")]
    pub hoek_brown_mi: f64,
    /// φ through the UCS and the peaks at σ3 ≤ LOW_CONFINEMENT_FRACTION · UCS (NaN with
    /// fewer than two such confinements).
    #[serde(default = "nan")]
    pub phi_low_deg: f64,
    pub young_modulus_gpa: Stats,
    pub poisson_ratio: Stats,
    pub toe_ratio: Stats,
    pub closure_mpa: Stats,
    /// Tensile and shear bond breaks up to the UCS peak.
    pub ucs_cracks_tension: Stats,
    pub ucs_cracks_shear: Stats,
    /// Mean bond tensile strength σ̄c of the setting, MPa (UCS and T in units of it).
    pub bond_tensile_mpa: f64,
    /// First seed's UCS curve (axial strain, σ1 MPa).
    pub ucs_curve: Vec<[f64; 2]>,
}

/// Everything the report is made of.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReachResult {
    pub spec: ReachSpec,
    pub params_source: String,
    pub rows: Vec<ReachRow>,
    pub counts: RunCounts,
    /// Tests that failed (label: message); left out of the statistics.
    pub failed: Vec<String>,
    pub wall_time_s: f64,
    pub load_start: String,
    pub load_end: String,
    pub command: String,
}

/// The named parameters of `kind` fitted through (σ3, σ1) peaks by the criteria engine's
/// paper fit (NaN where the fit fails).
fn fitted(label: &str, pts: &[(f64, f64)], kind: CriterionKind, names: &[&str]) -> Vec<f64> {
    let triples: Vec<(f64, f64, f64)> = pts.iter().map(|&(s3, s1)| (s3, s3, s1)).collect();
    let table = StressTable::from_triples(label, &triples);
    let fits = fit_all(
        &table,
        &FitOptions {
            kinds: vec![kind],
            keep_maps: false,
            ..Default::default()
        },
    );
    let f = fits.get(kind, FitMode::Paper);
    names
        .iter()
        .map(|name| {
            f.and_then(|f| f.params.iter().find(|p| p.name == *name))
                .map_or(f64::NAN, |p| p.value)
        })
        .collect()
}

/// The tests of every (setting, resolution): UCS, Brazilian, then each confinement.
fn reach_tests(spec: &ReachSpec) -> Vec<TestSpec> {
    let mut tests = vec![TestSpec::Ucs, TestSpec::Brazilian];
    tests.extend(
        spec.confining_mpa
            .iter()
            .map(|&c| TestSpec::triaxial_mpa(c)),
    );
    tests
}

/// The tests `run_reach` runs on `base`, per setting, resolution and kind, for the run-size
/// cap: counted, not built, so a spec of a billion seeds is priced, not allocated.
pub fn reach_test_groups(spec: &ReachSpec, base: &MicroParams) -> Result<Vec<Tests>> {
    let tests = reach_tests(spec);
    let mut groups = Vec::new();
    for s in &spec.settings {
        let p = s.apply(base)?;
        for &res in s.resolutions(spec) {
            for t in &tests {
                let kind = TestKind::of(t);
                let res = if t.needs_disc() {
                    res.max(crate::virtual_lab::spec::MIN_DISC_RESOLUTION)
                } else {
                    res
                };
                groups.push(Tests::new(spec.seeds, kind, res, &p));
            }
        }
    }
    Ok(groups)
}

/// The jobs of a reach spec (setting by setting, resolution, test, seed) and each
/// setting's mean bond tensile strength σ̄c, MPa.
fn reach_jobs(spec: &ReachSpec, base: &MicroParams) -> Result<(Vec<Job>, Vec<f64>)> {
    spec.validate(base)
        .map_err(|e| anyhow!("reach {}: {e}", spec.name))?;
    let seeds: Vec<u64> = (0..spec.seeds).map(|k| spec.seed_base + k).collect();
    let tests = reach_tests(spec);
    let mut jobs = Vec::new();
    let mut sigma_c_mpa = Vec::new();
    for (is, s) in spec.settings.iter().enumerate() {
        let p = s.apply(base)?;
        sigma_c_mpa.push(p.bond_tensile_mean_pa * 1e-6);
        for &res in s.resolutions(spec) {
            for t in &tests {
                for &seed in &seeds {
                    let sample = if t.needs_disc() {
                        // Discs no coarser than the calibration's (finer cubes keep their own).
                        SampleSpec::disc(
                            spec.disc_mm * 1e-3,
                            res.max(crate::virtual_lab::spec::MIN_DISC_RESOLUTION),
                            seed,
                        )
                    } else {
                        SampleSpec::cube(spec.side_mm * 1e-3, res, seed)
                    };
                    jobs.push(Job {
                        label: format!("s{is}_res{res}_{}_seed{seed}", t.label()),
                        params: p.clone(),
                        sample,
                        test: *t,
                        keep_cracks: false,
                        keep_curve: matches!(t, TestSpec::Ucs),
                    });
                }
            }
        }
    }
    Ok((jobs, sigma_c_mpa))
}

/// Run every setting × resolution × test × seed through the checkpointed runner.
pub fn run_reach(
    spec: &ReachSpec,
    base: &MicroParams,
    runner: &RunnerOptions,
) -> Result<(Vec<ReachRow>, RunCounts, Vec<String>)> {
    let (jobs, sigma_c_mpa) = reach_jobs(spec, base)?;
    let nt = reach_tests(spec).len();
    let ns = spec.seeds as usize;
    // A test that fails (e.g. a disc whose genesis servo does not settle) is reported and
    // left out of its row's statistics; the others still count.
    let (results, counts) = run_jobs_soft(&jobs, runner)?;
    let mut failed = Vec::new();
    let recs: Vec<Option<TestRecord>> = results
        .into_iter()
        .zip(&jobs)
        .map(|(r, j)| match r {
            Ok(rec) => Some(rec),
            Err(e) => {
                failed.push(format!("{}: {e}", j.label));
                None
            }
        })
        .collect();
    let mut rows = Vec::new();
    let mut k = 0;
    for (is, s) in spec.settings.iter().enumerate() {
        for &res in s.resolutions(spec) {
            let block = &recs[k..k + nt * ns];
            k += nt * ns;
            let of = |it: usize| -> Vec<&TestRecord> {
                block[it * ns..(it + 1) * ns].iter().flatten().collect()
            };
            let st = |rs: Vec<&TestRecord>, f: fn(&TestRecord) -> f64| {
                Stats::of(&rs.into_iter().map(f).collect::<Vec<_>>())
            };
            let ucs = st(of(0), |r| r.peak_mpa);
            let t = st(of(1), |r| r.tensile_strength_mpa.unwrap_or(f64::NAN));
            let mut env = vec![(0.0, ucs.mean)];
            for (ic, &c) in spec.confining_mpa.iter().enumerate() {
                env.push((c, st(of(2 + ic), |r| r.peak_mpa).mean));
            }
            let mc = fitted(&s.name, &env, CriterionKind::MohrCoulomb, &["c", "phi"]);
            let hb = fitted(&s.name, &env, CriterionKind::HoekBrown, &["mi"]);
            // the issue's window: confinements of 1–4 % of the UCS, where a granite is steepest
            let low: Vec<(f64, f64)> = env
                .iter()
                .copied()
                .filter(|&(c, _)| c <= LOW_CONFINEMENT_FRACTION * ucs.mean)
                .collect();
            let phi_low_deg = if low.len() >= 3 {
                fitted(&s.name, &low, CriterionKind::MohrCoulomb, &["phi"])[0]
            } else {
                f64::NAN
            };
            let toes: Vec<(f64, f64)> =
                of(0).iter().filter_map(|r| toe_measure(&r.curve)).collect();
            rows.push(ReachRow {
                setting: s.name.clone(),
                extension: s.extension.clone(),
                resolution: res,
                balls: st(of(0), |r| r.balls as f64).mean,
                ucs_over_t: ucs.mean / t.mean,
                ucs_mpa: ucs,
                tensile_mpa: t,
                c_mpa: mc[0],
                phi_deg: mc[1],
                hoek_brown_mi: hb[0],
                phi_low_deg,
                young_modulus_gpa: st(of(0), |r| r.young_modulus_gpa),
                poisson_ratio: st(of(0), |r| r.poisson_ratio),
                toe_ratio: Stats::of(&toes.iter().map(|x| x.0).collect::<Vec<_>>()),
                closure_mpa: Stats::of(&toes.iter().map(|x| x.1).collect::<Vec<_>>()),
                ucs_cracks_tension: st(of(0), |r| r.cracks_at_peak.tension as f64),
                ucs_cracks_shear: st(of(0), |r| r.cracks_at_peak.shear as f64),
                bond_tensile_mpa: sigma_c_mpa[is],
                ucs_curve: of(0).first().map(|r| r.curve.clone()).unwrap_or_default(),
            });
        }
    }
    Ok((rows, counts, failed))
}

fn pm(s: &Stats, digits: usize) -> String {
    if !s.mean.is_finite() {
        return "–".into();
    }
    if s.n > 1 && s.std.is_finite() {
        format!("{:.*} ± {:.*}", digits, s.mean, digits, s.std)
    } else {
        format!("{:.*}", digits, s.mean)
    }
}

/// Goal lines of the issue, worded from the rows.
fn findings(rows: &[ReachRow]) -> Vec<String> {
    let mut out = Vec::new();
    let name = |r: &ReachRow| format!("{} (L/Dmin {})", r.setting, r.resolution);
    let lowest = rows
        .iter()
        .filter(|r| r.toe_ratio.mean.is_finite())
        .min_by(|a, b| a.toe_ratio.mean.total_cmp(&b.toe_ratio.mean));
    let base_at = |res: f64| {
        rows.iter()
            .find(|b| b.extension == "base" && b.resolution == res)
    };
    // A toe bought by unbonding contacts costs strength: say how much, against the base.
    let priced = |r: &ReachRow| match base_at(r.resolution) {
        Some(b) if b.ucs_mpa.mean > 0.0 => format!(
            "{} (toe {:.2}, UCS {:.0} % of the base's)",
            name(r),
            r.toe_ratio.mean,
            100.0 * r.ucs_mpa.mean / b.ucs_mpa.mean
        ),
        _ => name(r),
    };
    let toe_ok: Vec<String> = rows
        .iter()
        .filter(|r| r.toe_ratio.mean <= 0.5)
        .map(priced)
        .collect();
    out.push(match (toe_ok.is_empty(), lowest) {
        (false, _) => format!("Toe ratio ≤ 0.5 reached by: {}.", toe_ok.join(", ")),
        (true, Some(r)) => format!(
            "Toe ratio ≤ 0.5 not reached; lowest {:.2} by {}.",
            r.toe_ratio.mean,
            name(r)
        ),
        (true, None) => "No toe ratio could be measured.".into(),
    });
    // issue 38: a toe that keeps the strength
    let kept: Vec<String> = rows
        .iter()
        .filter(|r| {
            r.toe_ratio.mean <= 0.5
                && base_at(r.resolution).map_or(false, |b| r.ucs_mpa.mean >= 0.7 * b.ucs_mpa.mean)
        })
        .map(priced)
        .collect();
    out.push(if kept.is_empty() {
        "No setting gives a toe ratio ≤ 0.5 with at least 70 % of the base's UCS.".into()
    } else {
        format!(
            "Toe ratio ≤ 0.5 with at least 70 % of the base's UCS: {}.",
            kept.join(", ")
        )
    });
    let both: Vec<String> = rows
        .iter()
        .filter(|r| r.ucs_over_t >= 15.0 && r.phi_deg >= 45.0)
        .map(|r| {
            format!(
                "{} (UCS/T {:.1}, φ {:.1}°, {:.1}° through σ3 ≤ {:.0} % of the UCS, Hoek–Brown m_i {:.1})",
                name(r),
                r.ucs_over_t,
                r.phi_deg,
                r.phi_low_deg,
                100.0 * LOW_CONFINEMENT_FRACTION,
                r.hoek_brown_mi
            )
        })
        .collect();
    let best_ratio = rows
        .iter()
        .filter(|r| r.ucs_over_t.is_finite())
        .max_by(|a, b| a.ucs_over_t.total_cmp(&b.ucs_over_t));
    let best_phi = rows
        .iter()
        .filter(|r| r.phi_deg.is_finite())
        .max_by(|a, b| a.phi_deg.total_cmp(&b.phi_deg));
    out.push(if both.is_empty() {
        format!(
            "UCS/T ≥ 15 with φ ≥ 45° not reached; highest UCS/T {}, highest φ {}.",
            best_ratio.map_or("–".into(), |r| format!(
                "{:.1} by {}",
                r.ucs_over_t,
                name(r)
            )),
            best_phi.map_or("–".into(), |r| format!(
                "{:.1}° by {}",
                r.phi_deg,
                name(r)
            ))
        )
    } else {
        format!("UCS/T ≥ 15 with φ ≥ 45° reached by: {}.", both.join(", "))
    });
    let phi_ok: Vec<String> = rows
        .iter()
        .filter(|r| r.phi_deg >= 45.0)
        .map(|r| {
            format!(
                "{} (φ {:.1}°, UCS/T {:.1})",
                name(r),
                r.phi_deg,
                r.ucs_over_t
            )
        })
        .collect();
    if !phi_ok.is_empty() {
        out.push(format!("φ ≥ 45° reached by: {}.", phi_ok.join(", ")));
    }
    out.extend(with_resolution(rows));
    if rows.iter().all(|r| !(r.ucs_over_t >= 15.0)) {
        out.extend(why_ucs_over_t(rows));
    }
    let base: Vec<&ReachRow> = rows.iter().filter(|r| r.extension == "base").collect();
    if !base.is_empty() {
        let range = |f: fn(&ReachRow) -> f64| {
            let v: Vec<f64> = base
                .iter()
                .map(|r| f(r))
                .filter(|x| x.is_finite())
                .collect();
            let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            format!("{lo:.2}–{hi:.2}")
        };
        out.push(format!(
            "Base model: UCS/T {}, φ {}°, toe ratio {}.",
            range(|r| r.ucs_over_t),
            range(|r| r.phi_deg),
            range(|r| r.toe_ratio.mean)
        ));
    }
    out
}

/// How UCS, T, UCS/T and φ move with the resolution, for every setting measured at more
/// than one.
fn with_resolution(rows: &[ReachRow]) -> Vec<String> {
    let mut names: Vec<&str> = Vec::new();
    for r in rows {
        if !names.contains(&r.setting.as_str()) {
            names.push(&r.setting);
        }
    }
    names
        .into_iter()
        .filter_map(|n| {
            let mine: Vec<&ReachRow> = rows.iter().filter(|r| r.setting == n).collect();
            (mine.len() > 1).then(|| {
                let at = |f: &dyn Fn(&ReachRow) -> String| {
                    mine.iter()
                        .map(|r| format!("{} ({})", f(r), r.resolution))
                        .collect::<Vec<_>>()
                        .join(" → ")
                };
                format!(
                    "With resolution (L/Dmin in brackets), {n}: UCS/T {}; UCS {} MPa; T {} MPa; φ {}°.",
                    at(&|r| format!("{:.1}", r.ucs_over_t)),
                    at(&|r| format!("{:.2}", r.ucs_mpa.mean)),
                    at(&|r| format!("{:.3}", r.tensile_mpa.mean)),
                    at(&|r| format!("{:.1}", r.phi_deg)),
                )
            })
        })
        .collect()
}

/// Why UCS/T stays where it is, from the crack modes at the UCS peak and the strengths in
/// units of each setting's σ̄c. None when no row has both UCS and T.
fn why_ucs_over_t(rows: &[ReachRow]) -> Option<String> {
    let ok: Vec<&ReachRow> = rows
        .iter()
        .filter(|r| r.ucs_over_t.is_finite() && r.bond_tensile_mpa > 0.0)
        .collect();
    if ok.is_empty() {
        return None;
    }
    let span = |v: Vec<f64>| {
        let s = Stats::of(&v);
        (s.min, s.max)
    };
    let tensile: Vec<&&ReachRow> = ok
        .iter()
        .filter(|r| r.ucs_cracks_tension.mean >= r.ucs_cracks_shear.mean)
        .collect();
    let (t_lo, t_hi) = span(
        tensile
            .iter()
            .map(|r| r.ucs_cracks_tension.mean / r.ucs_cracks_shear.mean.max(1.0))
            .collect(),
    );
    let (u_lo, u_hi) = span(
        ok.iter()
            .map(|r| r.ucs_mpa.mean / r.bond_tensile_mpa)
            .collect(),
    );
    let (b_lo, b_hi) = span(
        ok.iter()
            .map(|r| r.tensile_mpa.mean / r.bond_tensile_mpa)
            .collect(),
    );
    let (q_lo, q_hi) = span(ok.iter().map(|r| r.ucs_over_t).collect());
    let mut line = format!(
        "Why UCS/T stays at {q_lo:.1}–{q_hi:.1}: at the UCS peak {} of {} rows break at least as many bonds in tension as in shear",
        tensile.len(),
        ok.len()
    );
    if !tensile.is_empty() {
        let _ = write!(line, " ({t_lo:.1}–{t_hi:.1} tensile per shear break)");
    }
    let _ = write!(
        line,
        ", so the UCS, like the Brazilian T, is a failure of bonds in tension: in units of each setting's mean σ̄c the UCS is {u_lo:.2}–{u_hi:.2} σ̄c and T {b_lo:.3}–{b_hi:.3} σ̄c."
    );
    if let (Some(b), Some(top)) = (
        ok.iter().find(|r| r.extension == "base"),
        ok.iter()
            .max_by(|a, b| a.ucs_over_t.total_cmp(&b.ucs_over_t)),
    ) {
        let _ = write!(
            line,
            " The most any setting raises UCS/T over the base's {:.1} is {:.2}× ({}, L/Dmin {})",
            b.ucs_over_t,
            top.ucs_over_t / b.ucs_over_t,
            top.setting,
            top.resolution
        );
        if top.ucs_cracks_tension.mean >= top.ucs_cracks_shear.mean {
            let _ = write!(
                line,
                ", and its UCS is a tensile failure too ({:.0} tensile, {:.0} shear breaks at the peak)",
                top.ucs_cracks_tension.mean, top.ucs_cracks_shear.mean
            );
        }
        line.push_str(". Rigid clumps of overlapping spheres (Cho, Martin & Sego 2007, in two dimensions) are the route not built here.");
    }
    Some(line)
}

/// Write reach.json, the two plots and README.md into `dir`.
pub fn write_reach_report(dir: &Path, r: &ReachResult) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_json(&dir.join("reach.json"), r)?;
    // UCS/T against φ, one series per extension.
    let mut exts: Vec<&str> = r.rows.iter().map(|x| x.extension.as_str()).collect();
    exts.dedup();
    let map: Vec<Series> = exts
        .iter()
        .map(|e| Series {
            label: e.to_string(),
            points: r
                .rows
                .iter()
                .filter(|x| x.extension == *e && x.phi_deg.is_finite())
                .map(|x| (x.phi_deg, x.ucs_over_t, 0.0))
                .collect(),
            line: false,
            light: false,
        })
        .collect();
    write_atomic(
        &dir.join("ucs_t_vs_phi.svg"),
        chart_svg("UCS/T against φ", "φ (°)", "UCS/T", &map, None)?.as_bytes(),
    )?;
    // One UCS curve without and one with the most pronounced toe.
    let base = r.rows.iter().find(|x| x.extension == "base");
    let toe = r
        .rows
        .iter()
        .filter(|x| x.toe_ratio.mean.is_finite())
        .min_by(|a, b| a.toe_ratio.mean.total_cmp(&b.toe_ratio.mean));
    let curves: Vec<Series> = [base, toe]
        .into_iter()
        .flatten()
        .map(|x| Series {
            label: format!("{} (toe ratio {:.2})", x.setting, x.toe_ratio.mean),
            points: x
                .ucs_curve
                .iter()
                .map(|p| (p[0] * 100.0, p[1], 0.0))
                .collect(),
            line: true,
            light: false,
        })
        .collect();
    write_atomic(
        &dir.join("ucs_toe.svg"),
        chart_svg("UCS curves", "axial strain (%)", "σ1 (MPa)", &curves, None)?.as_bytes(),
    )?;
    let mut s = String::new();
    s.push_str(&crate::io::report_header(&r.command, r.wall_time_s));
    let _ = writeln!(s, "# Reach of the model extensions\n");
    let _ = writeln!(
        s,
        "Measured: {:.0} s ({} tests computed, {} from the checkpoint); load average {} at the start, {} at the end (shared 2-core machine).\n",
        r.wall_time_s, r.counts.computed, r.counts.reused, r.load_start, r.load_end
    );
    if !r.spec.description.is_empty() {
        let _ = writeln!(s, "{}\n", r.spec.description);
    }
    let _ = writeln!(
        s,
        "Base micro-parameters: {}. Tests per setting and resolution: UCS, Brazilian (T; disc D/Dmin = max(L/Dmin, 15), as the calibration's), triaxial at {} MPa; {} seed(s) each (mean ± std). c and φ: Mohr–Coulomb, and m_i: Hoek–Brown (σci fitted with it), through the UCS and triaxial peaks. Toe ratio: initial tangent modulus over 0–10 % of the UCS peak / E50 (tangent over 40–60 %); closure stress: where the tangent over a 10 %-of-peak window first reaches 0.9·E50.\n",
        r.params_source,
        r.spec.confining_mpa.iter().map(|c| format!("{c}")).collect::<Vec<_>>().join(", "),
        r.spec.seeds
    );
    let _ = writeln!(s, "| setting | extension | L/Dmin | balls | UCS (MPa) | T (MPa) | UCS/T | c (MPa) | φ (°) | HB m_i | E (GPa) | ν | toe ratio | closure (MPa) | cracks t/s at UCS peak |");
    let _ = writeln!(
        s,
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for x in &r.rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.0} | {} | {} | {:.1} | {:.2} | {:.1} | {:.1} | {} | {} | {} | {} | {:.0}/{:.0} |",
            x.setting,
            x.extension,
            x.resolution,
            x.balls,
            pm(&x.ucs_mpa, 2),
            pm(&x.tensile_mpa, 3),
            x.ucs_over_t,
            x.c_mpa,
            x.phi_deg,
            x.hoek_brown_mi,
            pm(&x.young_modulus_gpa, 3),
            pm(&x.poisson_ratio, 3),
            pm(&x.toe_ratio, 2),
            pm(&x.closure_mpa, 2),
            x.ucs_cracks_tension.mean,
            x.ucs_cracks_shear.mean
        );
    }
    if !r.failed.is_empty() {
        let _ = writeln!(
            s,
            "\n{} test(s) failed and are left out of their rows:\n",
            r.failed.len()
        );
        for f in &r.failed {
            let _ = writeln!(s, "- {f}");
        }
    }
    let _ = writeln!(s, "\n## What the numbers say\n");
    for f in findings(&r.rows) {
        let _ = writeln!(s, "- {f}");
    }
    let _ = writeln!(
        s,
        "\nPlots: [UCS/T against φ](ucs_t_vs_phi.svg), [UCS curves with and without the toe](ucs_toe.svg). Settings: see `reach.json` (`spec`)."
    );
    write_atomic(&dir.join("README.md"), s.as_bytes())?;
    Ok(())
}

/// What a reach.json says of the run that wrote it, when that run computed tests.
struct PreviousRun {
    rows: usize,
    counts: RunCounts,
    wall_time_s: f64,
    load_start: String,
    load_end: String,
}

fn previous_run(out: &Path) -> Option<PreviousRun> {
    let v: Value = crate::io::read_json(&out.join("reach.json")).ok()?;
    fn field<T: serde::de::DeserializeOwned>(v: &Value, k: &str) -> Option<T> {
        serde_json::from_value(v.get(k)?.clone()).ok()
    }
    let p = PreviousRun {
        rows: v.get("rows")?.as_array()?.len(),
        counts: field(&v, "counts")?,
        wall_time_s: field(&v, "wall_time_s")?,
        load_start: field(&v, "load_start")?,
        load_end: field(&v, "load_end")?,
    };
    (p.counts.computed > 0).then_some(p)
}

/// Run the reach study and write its report.
pub fn run_and_report(
    spec: &ReachSpec,
    base: &MicroParams,
    params_source: &str,
    runner: &RunnerOptions,
    out: &Path,
    command: &str,
) -> Result<ReachResult> {
    let load_start = super::load_average();
    let t0 = Instant::now();
    let (rows, counts, failed) = run_reach(spec, base, runner)?;
    let r = ReachResult {
        spec: spec.clone(),
        params_source: params_source.to_string(),
        rows,
        counts,
        failed,
        wall_time_s: t0.elapsed().as_secs_f64(),
        load_start,
        load_end: super::load_average(),
        command: command.to_string(),
    };
    // A rerun that computed nothing reports the run that computed the tests (its time,
    // counts and loads), as a campaign does: the checkpoint is not committed, so a clean
    // clone's regeneration takes that run's time, not this one's. The caller still gets
    // this run's counts. Read field by field: a row's NaN (φ through too few low
    // confinements) is written as null, which a whole ReachResult would not parse back.
    let kept = (r.counts.computed == 0)
        .then(|| previous_run(out))
        .flatten()
        .filter(|p| p.rows == r.rows.len());
    match kept {
        Some(p) => {
            eprintln!(
                "every test came from the checkpoint: the report keeps the timing of the run that computed them ({:.0} s); this run took {:.1} s",
                p.wall_time_s, r.wall_time_s
            );
            let reported = ReachResult {
                wall_time_s: p.wall_time_s,
                counts: p.counts,
                load_start: p.load_start,
                load_end: p.load_end,
                ..r.clone()
            };
            write_reach_report(out, &reported)?;
        }
        None => write_reach_report(out, &r)?,
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_rejects_unknown_fields_and_bad_settings() {
        let good = r#"{"name":"x","settings":[{"name":"base","extension":"base"}],"resolutions":[6],"seeds":1,"confining_mpa":[1,2]}"#;
        let s: ReachSpec = serde_json::from_str(good).unwrap();
        assert!(s.validate(&MicroParams::paper_table4()).is_ok());
        let bad = good.replace(
            r#""extension":"base""#,
            r#""extension":"base","params":{"fricton":0.1}"#,
        );
        let s: ReachSpec = serde_json::from_str(&bad).unwrap();
        assert!(s
            .validate(&MicroParams::paper_table4())
            .unwrap_err()
            .contains("fricton"));
        let bad = good.replace(r#""confining_mpa":[1,2]"#, r#""confining_mpa":[1]"#);
        let s: ReachSpec = serde_json::from_str(&bad).unwrap();
        assert!(s.validate(&MicroParams::paper_table4()).is_err());
        // A setting's own resolutions replace the spec's; an empty list is refused.
        let own = good.replace(
            r#""extension":"base""#,
            r#""extension":"base","resolutions":[8]"#,
        );
        let s: ReachSpec = serde_json::from_str(&own).unwrap();
        assert_eq!(s.settings[0].resolutions(&s), &[8.0]);
        let s: ReachSpec = serde_json::from_str(good).unwrap();
        assert_eq!(s.settings[0].resolutions(&s), &[6.0]);
        let empty = good.replace(
            r#""extension":"base""#,
            r#""extension":"base","resolutions":[]"#,
        );
        let s: ReachSpec = serde_json::from_str(&empty).unwrap();
        assert!(s.validate(&MicroParams::paper_table4()).is_err());
    }

    fn row(ext: &str, ucs: f64, t: f64, phi: f64, toe: f64, cracks: (f64, f64)) -> ReachRow {
        let one = |v: f64| Stats::of(&[v]);
        ReachRow {
            setting: format!("{ext} setting"),
            extension: ext.into(),
            resolution: 10.0,
            balls: 480.0,
            ucs_mpa: one(ucs),
            tensile_mpa: one(t),
            ucs_over_t: ucs / t,
            c_mpa: 1.0,
            phi_deg: phi,
            hoek_brown_mi: f64::NAN,
            phi_low_deg: f64::NAN,
            young_modulus_gpa: one(1.0),
            poisson_ratio: one(0.3),
            toe_ratio: one(toe),
            closure_mpa: one(0.1),
            ucs_cracks_tension: one(cracks.0),
            ucs_cracks_shear: one(cracks.1),
            bond_tensile_mpa: 4.0,
            ucs_curve: vec![],
        }
    }

    /// A reach.json whose rows hold a NaN (written as null) still gives back the timing of
    /// the run that wrote it, so a rerun from the checkpoint keeps it.
    #[test]
    fn previous_run_reads_a_report_with_nan_fields() {
        let dir = std::env::temp_dir().join(format!("rockfit_reach_prev_{}", std::process::id()));
        let spec: ReachSpec = serde_json::from_str(
            r#"{"name":"x","settings":[{"name":"base","extension":"base"}],"resolutions":[6],"seeds":1,"confining_mpa":[1]}"#,
        )
        .unwrap();
        let r = ReachResult {
            spec,
            params_source: "Table 4".into(),
            rows: vec![row("base", 5.0, 0.8, 30.0, 0.9, (1.0, 1.0))],
            counts: RunCounts {
                computed: 5,
                reused: 0,
            },
            failed: vec![],
            wall_time_s: 123.0,
            load_start: "1".into(),
            load_end: "2".into(),
            command: "c".into(),
        };
        assert!(r.rows[0].phi_low_deg.is_nan());
        write_reach_report(&dir, &r).unwrap();
        let p = previous_run(&dir).expect("the report's timing");
        assert_eq!((p.rows, p.counts.computed, p.wall_time_s), (1, 5, 123.0));
        assert_eq!((p.load_start.as_str(), p.load_end.as_str()), ("1", "2"));
        std::fs::remove_dir_all(dir).ok();
    }

    /// The findings are worded from the rows: the toe's price against the base, the φ goal
    /// on its own, and the crack-mode reason only while no row reaches UCS/T 15.
    #[test]
    fn findings_price_the_toe_and_explain_a_low_ucs_over_t() {
        let rows = vec![
            row("base", 5.0, 0.8, 23.0, 0.9, (100.0, 25.0)),
            row("gapped contacts", 2.0, 0.4, 24.0, 0.4, (60.0, 20.0)),
            row("rolling_resistance", 4.0, 0.8, 50.0, 0.95, (40.0, 50.0)),
        ];
        let f = findings(&rows).join("\n");
        assert!(f.contains("UCS 40 % of the base's"), "{f}");
        assert!(
            f.contains("φ ≥ 45° reached by: rolling_resistance setting"),
            "{f}"
        );
        assert!(f.contains("2 of 3 rows"), "{f}");
        assert!(f.contains("(3.0–4.0 tensile per shear break)"), "{f}");
        assert!(f.contains("the UCS is 0.50–1.25 σ̄c"), "{f}");
        assert!(f.contains("over the base's 6.2 is 1.00× (base"), "{f}");
        let mut high = rows.clone();
        high.push(row("flat joint", 15.0, 0.9, 50.0, 1.0, (10.0, 90.0)));
        let f = findings(&high).join("\n");
        assert!(!f.contains("Why UCS/T stays"), "{f}");
        assert!(
            f.contains("UCS/T ≥ 15 with φ ≥ 45° reached by: flat joint setting"),
            "{f}"
        );
        assert!(
            !f.contains("With resolution"),
            "one resolution per setting: {f}"
        );
        // A setting at two resolutions gets its trend, coarse first.
        let mut fine = row("flat joint", 18.0, 0.8, 55.0, 1.0, (10.0, 90.0));
        fine.resolution = 20.0;
        high.push(fine);
        let f = findings(&high).join("\n");
        assert!(
            f.contains(
                "flat joint setting: UCS/T 16.7 (10) → 22.5 (20); UCS 15.00 (10) → 18.00 (20) MPa"
            ),
            "{f}"
        );
    }
}

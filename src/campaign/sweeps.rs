//! The paper's parameter studies (its sections 4–6) as JSON experiment specs: one quantity
//! varied (resolution L/Dmin, cov of bond strength, a micro-parameter such as μ, the bond
//! model PBM/CBM), a few lab tests per value on several seeds, written as results.csv,
//! derived Mohr–Coulomb c and φ, SVG plots and a README worded from the numbers.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::plot::{chart_svg, Series};
use super::runner::{run_jobs, Job, RunCounts, RunnerOptions, Stats, TestRecord};
use crate::criteria::{fit_all, CriterionKind, FitMode, FitOptions, StressTable};
use crate::io::{write_atomic, write_json};
use crate::params::MicroParams;
use crate::virtual_lab::cost::{TestKind, Tests};
use crate::virtual_lab::{SampleSpec, TestSpec, DEFAULT_RESOLUTION};

/// A study spec file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Which of the paper's figures this reproduces.
    #[serde(default)]
    pub figures: String,
    /// `resolution`, `bond_cov` (std/mean of both bond strengths) or a MicroParams field.
    pub vary: String,
    pub values: Vec<Value>,
    /// The tests, in their MPa form (`{"kind": "triaxial", "sigma3_mpa": 1.128}`).
    #[serde(with = "crate::virtual_lab::spec::mpa::vec")]
    pub tests: Vec<TestSpec>,
    #[serde(default = "two")]
    pub seeds: u64,
    #[serde(default = "one")]
    pub seed_base: u64,
    /// Resolution for studies that do not vary it (None: the virtual_lab default, 15).
    #[serde(default)]
    pub resolution: Option<f64>,
    #[serde(default = "side")]
    pub side_mm: f64,
    #[serde(default = "disc")]
    pub disc_mm: f64,
    /// MicroParams fields set on top of the base parameters for every value.
    #[serde(default)]
    pub params: Option<serde_json::Map<String, Value>>,
}

fn two() -> u64 {
    2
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

fn value_label(v: &Value) -> String {
    match v {
        Value::Number(n) => n.to_string(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl StudySpec {
    pub fn read(path: &Path) -> Result<StudySpec> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading study spec {}", path.display()))?;
        Self::parse(&path.display().to_string(), &text)
    }

    pub fn parse(file: &str, text: &str) -> Result<StudySpec> {
        // a UTF-8 byte-order mark (Windows editors) is no JSON value
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let s: StudySpec =
            serde_json::from_str(text).with_context(|| format!("study spec {file}: invalid"))?;
        s.validate(&MicroParams::paper_table4())
            .map_err(|e| anyhow!("study spec {file}: {e}"))?;
        Ok(s)
    }

    /// Check the spec: every value must give valid parameters / samples.
    pub fn validate(&self, base: &MicroParams) -> Result<(), String> {
        if self.values.is_empty() {
            return Err("field `values` is empty".into());
        }
        crate::io::check_distinct("field `values`", &self.values, value_label)?;
        if self.tests.is_empty() {
            return Err("field `tests` is empty".into());
        }
        if self.seeds == 0 {
            return Err("field `seeds` must be at least 1".into());
        }
        if self.seed_base.checked_add(self.seeds).is_none() {
            return Err(format!(
                "fields `seed_base` {} + `seeds` {} overflow (the seeds would wrap to 0)",
                self.seed_base, self.seeds
            ));
        }
        for t in &self.tests {
            t.check_stresses()?;
        }
        for v in &self.values {
            let (p, res) = self
                .apply(base, v, self.resolution.unwrap_or(DEFAULT_RESOLUTION))
                .map_err(|e| format!("{e:#}"))?;
            p.validate()
                .and_then(|_| crate::params::bounds::check(&p))
                .map_err(|e| format!("value {}: {e}", value_label(v)))?;
            SampleSpec::cube(self.side_mm * 1e-3, res, 1)
                .validate()
                .map_err(|e| format!("value {}: {e}", value_label(v)))?;
        }
        Ok(())
    }

    /// The parameters and resolution for one value of the varied quantity.
    pub fn apply(
        &self,
        base: &MicroParams,
        v: &Value,
        resolution: f64,
    ) -> Result<(MicroParams, f64)> {
        let mut obj = serde_json::to_value(base)?;
        let map = obj.as_object_mut().expect("params are an object");
        if let Some(extra) = &self.params {
            for (k, x) in extra {
                map.insert(k.clone(), x.clone());
            }
        }
        let mut res = resolution;
        match self.vary.as_str() {
            "resolution" => {
                res = v
                    .as_f64()
                    .ok_or_else(|| anyhow!("`resolution` values must be numbers, got {v}"))?;
            }
            "bond_cov" => {
                let c = v
                    .as_f64()
                    .ok_or_else(|| anyhow!("`bond_cov` values must be numbers, got {v}"))?;
                if !(0.0..=2.0).contains(&c) {
                    bail!("bond_cov must be in [0, 2], got {c}");
                }
                for (m, sd) in [
                    ("bond_tensile_mean_pa", "bond_tensile_std_pa"),
                    ("bond_shear_mean_pa", "bond_shear_std_pa"),
                ] {
                    let mean = map[m].as_f64().unwrap_or(0.0);
                    map.insert(sd.into(), Value::from(c * mean));
                }
            }
            field => {
                if !map.contains_key(field) {
                    bail!(
                        "`vary` = `{field}` is neither `resolution`, `bond_cov` nor a micro-parameter (known: {})",
                        map.keys().cloned().collect::<Vec<_>>().join(", ")
                    );
                }
                map.insert(field.into(), v.clone());
            }
        }
        let p: MicroParams = serde_json::from_value(obj)
            .with_context(|| format!("value {} of `{}`", value_label(v), self.vary))?;
        Ok((p, res))
    }

    fn numeric(&self) -> bool {
        self.values.iter().all(|v| v.is_number())
    }
}

/// One (value, test) over its seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StudyRow {
    pub value: String,
    pub x: f64,
    pub test: String,
    pub resolution: f64,
    pub balls: f64,
    pub peak_mpa: Stats,
    pub sphere_peak_mpa: Stats,
    pub young_modulus_gpa: Stats,
    pub sphere_young_modulus_gpa: Stats,
    pub poisson_ratio: Stats,
    pub poisson_ratio_secant: Stats,
    pub poisson_ratio_core: Stats,
    /// Bonds per core ball (2 Dmin in), the bonding gap included.
    pub core_bonds_per_ball: Stats,
    pub cracks_tension_at_peak: Stats,
    pub cracks_shear_at_peak: Stats,
    /// First seed's curve (axial strain, σ1 MPa).
    pub curve: Vec<[f64; 2]>,
}

/// Mohr–Coulomb envelope of one value from its conventional tests.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Envelope {
    pub value: String,
    pub x: f64,
    pub c_mpa: f64,
    pub phi_deg: f64,
    pub c0_mpa: f64,
    pub rmse_mpa: f64,
}

/// The result of a study.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StudyResult {
    pub spec: StudySpec,
    pub params_source: String,
    pub rows: Vec<StudyRow>,
    pub envelopes: Vec<Envelope>,
    pub counts: RunCounts,
    pub wall_time_s: f64,
    pub load_start: String,
    pub load_end: String,
    pub command: String,
}

/// The tests of a study (value by value, test by test, seed by seed: the order of the cluster
/// task list), with (value index, test, resolution) per group of seeds.
#[allow(clippy::type_complexity)]
pub(crate) fn study_jobs(
    spec: &StudySpec,
    base: &MicroParams,
    resolution: Option<f64>,
) -> Result<(Vec<Job>, Vec<(usize, TestSpec, f64)>)> {
    spec.validate(base)
        .map_err(|e| anyhow!("study {}: {e}", spec.name))?;
    let res0 = resolution.or(spec.resolution).unwrap_or(DEFAULT_RESOLUTION);
    let seeds: Vec<u64> = (0..spec.seeds).map(|k| spec.seed_base + k).collect();
    let mut jobs = Vec::new();
    let mut meta = Vec::new();
    for (iv, v) in spec.values.iter().enumerate() {
        let (p, res) = spec.apply(base, v, res0)?;
        for t in &spec.tests {
            for &s in &seeds {
                let sample = if t.needs_disc() {
                    SampleSpec::disc(spec.disc_mm * 1e-3, res, s)
                } else {
                    SampleSpec::cube(spec.side_mm * 1e-3, res, s)
                };
                jobs.push(Job {
                    label: format!(
                        "{}_{}_{}_seed{s}",
                        spec.vary,
                        value_label(v).replace(['/', ' '], "_"),
                        t.label()
                    ),
                    params: p.clone(),
                    sample,
                    test: *t,
                    keep_cracks: false,
                    keep_curve: s == seeds[0],
                });
            }
            meta.push((iv, *t, res));
        }
    }
    Ok((jobs, meta))
}

/// The tests `study_jobs` makes, per value and test (a disc at the value's resolution too),
/// for the run-size cap:
/// counted, not built, so a spec of a billion seeds is priced, not allocated.
pub(crate) fn study_test_groups(
    spec: &StudySpec,
    base: &MicroParams,
    resolution: Option<f64>,
) -> Result<Vec<Tests>> {
    let res0 = resolution.or(spec.resolution).unwrap_or(DEFAULT_RESOLUTION);
    let mut groups = Vec::new();
    for v in &spec.values {
        let (p, res) = spec.apply(base, v, res0)?;
        for t in &spec.tests {
            groups.push(Tests::new(spec.seeds, TestKind::of(t), res, &p));
        }
    }
    Ok(groups)
}

/// Run a study: every value × test × seed through the checkpointed runner.
pub fn run_study(
    spec: &StudySpec,
    base: &MicroParams,
    resolution: Option<f64>,
    runner: &RunnerOptions,
) -> Result<(Vec<StudyRow>, Vec<Envelope>, RunCounts)> {
    let (jobs, meta) = study_jobs(spec, base, resolution)?;
    let (recs, counts) = run_jobs(&jobs, runner)?;
    let n = spec.seeds as usize;
    let numeric = spec.numeric();
    let mut rows = Vec::new();
    for (k, &(iv, t, res)) in meta.iter().enumerate() {
        let rs: &[TestRecord] = &recs[k * n..(k + 1) * n];
        let st = |f: fn(&TestRecord) -> f64| Stats::of(&rs.iter().map(f).collect::<Vec<_>>());
        let v = &spec.values[iv];
        rows.push(StudyRow {
            value: value_label(v),
            x: if numeric {
                v.as_f64().unwrap()
            } else {
                iv as f64
            },
            test: t.label(),
            resolution: res,
            balls: st(|r| r.balls as f64).mean,
            peak_mpa: st(|r| r.tensile_strength_mpa.unwrap_or(r.peak_mpa)),
            sphere_peak_mpa: st(|r| r.sphere_peak_mpa),
            young_modulus_gpa: st(|r| r.young_modulus_gpa),
            sphere_young_modulus_gpa: st(|r| r.sphere_young_modulus_gpa),
            poisson_ratio: st(|r| r.poisson_ratio),
            poisson_ratio_secant: st(|r| r.poisson_ratio_secant),
            poisson_ratio_core: st(|r| r.poisson_ratio_core),
            core_bonds_per_ball: st(|r| r.core_bonds_per_ball),
            cracks_tension_at_peak: st(|r| r.cracks_at_peak.tension as f64),
            cracks_shear_at_peak: st(|r| r.cracks_at_peak.shear as f64),
            curve: rs[0].curve.clone(),
        });
    }
    // Mohr–Coulomb (c, φ) per value from the conventional tests, by the criteria engine.
    let mut envelopes = Vec::new();
    let conv: Vec<(usize, f64)> = spec
        .tests
        .iter()
        .enumerate()
        .filter_map(|(i, t)| t.conventional_sigma3_mpa().map(|s| (i, s)))
        .collect();
    if conv.len() >= 2 {
        for (iv, v) in spec.values.iter().enumerate() {
            let triples: Vec<(f64, f64, f64)> = conv
                .iter()
                .map(|&(it, s3)| {
                    let r = &rows[iv * spec.tests.len() + it];
                    (s3, s3, r.peak_mpa.mean)
                })
                .collect();
            let table =
                StressTable::from_triples(&format!("{} = {}", spec.vary, value_label(v)), &triples);
            let fits = fit_all(
                &table,
                &FitOptions {
                    kinds: vec![CriterionKind::MohrCoulomb],
                    keep_maps: false,
                    ..Default::default()
                },
            );
            if let Some(f) = fits.get(CriterionKind::MohrCoulomb, FitMode::Paper) {
                let q = |name: &str| {
                    f.params
                        .iter()
                        .find(|p| p.name == name)
                        .map_or(f64::NAN, |p| p.value)
                };
                envelopes.push(Envelope {
                    value: value_label(v),
                    x: if numeric {
                        v.as_f64().unwrap()
                    } else {
                        iv as f64
                    },
                    c_mpa: q("c"),
                    phi_deg: q("phi"),
                    c0_mpa: q("C0"),
                    rmse_mpa: f.rmse_mpa,
                });
            }
        }
    }
    Ok((rows, envelopes, counts))
}

/// `v` to `digits` decimals, or a dash where it could not be measured.
fn fixed(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "–".into()
    }
}

fn f3(v: f64) -> String {
    fixed(v, 3)
}

fn results_csv(rows: &[StudyRow], vary: &str) -> String {
    let mut s = format!("{vary},test,resolution,balls,n_seeds,peak_mpa,peak_std_mpa,sphere_peak_mpa,sphere_peak_std_mpa,young_modulus_gpa,young_modulus_std_gpa,sphere_young_modulus_gpa,sphere_young_modulus_std_gpa,poisson_ratio,cracks_tension_at_peak,cracks_shear_at_peak,poisson_ratio_secant,poisson_ratio_core,core_bonds_per_ball\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{:.0},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.1},{:.1},{:.4},{:.4},{:.3}",
            r.value,
            r.test,
            r.resolution,
            r.balls,
            r.peak_mpa.n,
            r.peak_mpa.mean,
            r.peak_mpa.std,
            r.sphere_peak_mpa.mean,
            r.sphere_peak_mpa.std,
            r.young_modulus_gpa.mean,
            r.young_modulus_gpa.std,
            r.sphere_young_modulus_gpa.mean,
            r.sphere_young_modulus_gpa.std,
            r.poisson_ratio.mean,
            r.cracks_tension_at_peak.mean,
            r.cracks_shear_at_peak.mean,
            r.poisson_ratio_secant.mean,
            r.poisson_ratio_core.mean,
            r.core_bonds_per_ball.mean
        );
    }
    s
}

/// Write results.csv, envelopes.csv, study.json, the plots and README.md.
pub fn write_study_report(dir: &Path, r: &StudyResult) -> Result<()> {
    let spec = &r.spec;
    write_atomic(
        &dir.join("results.csv"),
        results_csv(&r.rows, &spec.vary).as_bytes(),
    )?;
    write_json(&dir.join("study.json"), r)?;
    let numeric = spec.numeric();
    let ticks: Vec<String> = spec.values.iter().map(value_label).collect();
    let ticks_opt = (!numeric).then_some(ticks.as_slice());
    let xl = spec.vary.as_str();
    let mut plots: Vec<(String, String)> = Vec::new();
    for t in &spec.tests {
        let tl = t.label();
        let rows: Vec<&StudyRow> = r.rows.iter().filter(|x| x.test == tl).collect();
        let ser = |name: &str, f: &dyn Fn(&StudyRow) -> &Stats, light: bool| Series {
            label: name.to_string(),
            points: rows.iter().map(|x| (x.x, f(x).mean, f(x).std)).collect(),
            line: true,
            light,
        };
        let brazil = t.needs_disc();
        let peak_name = if brazil {
            "tensile strength"
        } else {
            "peak σ1"
        };
        let mut peak = vec![ser(
            &format!("{peak_name}, wall method"),
            &|x| &x.peak_mpa,
            false,
        )];
        if !brazil {
            peak.push(ser(
                "peak σ1, measurement sphere",
                &|x| &x.sphere_peak_mpa,
                false,
            ));
        }
        let f = format!("{tl}_peak.svg");
        write_atomic(
            &dir.join(&f),
            chart_svg(
                &format!("{}: {tl} {peak_name} against {xl}", spec.name),
                xl,
                "MPa",
                &peak,
                ticks_opt,
            )?
            .as_bytes(),
        )?;
        plots.push((format!("{tl}: {peak_name} (wall and sphere)"), f));
        if !brazil {
            let e = vec![
                ser("E, wall method", &|x| &x.young_modulus_gpa, false),
                ser(
                    "E, measurement sphere",
                    &|x| &x.sphere_young_modulus_gpa,
                    false,
                ),
            ];
            let f = format!("{tl}_modulus.svg");
            write_atomic(
                &dir.join(&f),
                chart_svg(
                    &format!("{}: {tl} Young's modulus against {xl}", spec.name),
                    xl,
                    "E (GPa)",
                    &e,
                    ticks_opt,
                )?
                .as_bytes(),
            )?;
            plots.push((format!("{tl}: Young's modulus (wall and sphere)"), f));
        }
        let c = vec![
            ser(
                "tensile cracks at peak",
                &|x| &x.cracks_tension_at_peak,
                false,
            ),
            ser("shear cracks at peak", &|x| &x.cracks_shear_at_peak, false),
        ];
        let f = format!("{tl}_cracks.svg");
        write_atomic(
            &dir.join(&f),
            chart_svg(
                &format!("{}: {tl} cracks at peak against {xl}", spec.name),
                xl,
                "cracks",
                &c,
                ticks_opt,
            )?
            .as_bytes(),
        )?;
        plots.push((format!("{tl}: cracks at peak by mode"), f));
        let curves: Vec<Series> = rows
            .iter()
            .map(|x| Series {
                label: format!("{xl} = {}", x.value),
                points: x.curve.iter().map(|p| (p[0] * 100.0, p[1], 0.0)).collect(),
                line: true,
                light: false,
            })
            .collect();
        let f = format!("{tl}_curves.svg");
        write_atomic(
            &dir.join(&f),
            chart_svg(
                &format!("{}: {tl} stress–strain (first seed)", spec.name),
                "axial strain (%)",
                "axial stress (MPa)",
                &curves,
                None,
            )?
            .as_bytes(),
        )?;
        plots.push((format!("{tl}: stress–strain curves"), f));
    }
    if !r.envelopes.is_empty() {
        let one = |name: &str, f: fn(&Envelope) -> f64| Series {
            label: name.to_string(),
            points: r.envelopes.iter().map(|e| (e.x, f(e), 0.0)).collect(),
            line: true,
            light: false,
        };
        let f = "friction_angle.svg".to_string();
        write_atomic(
            &dir.join(&f),
            chart_svg(
                &format!("{}: Mohr–Coulomb friction angle against {xl}", spec.name),
                xl,
                "φ (°)",
                &[one("φ", |e| e.phi_deg)],
                ticks_opt,
            )?
            .as_bytes(),
        )?;
        plots.push(("Mohr–Coulomb friction angle φ".into(), f));
        let f = "cohesion.svg".to_string();
        write_atomic(
            &dir.join(&f),
            chart_svg(
                &format!("{}: Mohr–Coulomb cohesion against {xl}", spec.name),
                xl,
                "c (MPa)",
                &[one("c", |e| e.c_mpa)],
                ticks_opt,
            )?
            .as_bytes(),
        )?;
        plots.push(("Mohr–Coulomb cohesion c".into(), f));
    }
    let md = [
        crate::io::report_header(&r.command, r.wall_time_s),
        intro_md(spec, r, &ticks),
        results_md(spec, r),
        envelope_md(spec, r),
        numbers_md(spec, r),
        plots_md(spec, &plots),
    ]
    .concat();
    write_atomic(&dir.join("README.md"), md.as_bytes())
}

/// Title, what was varied and how, what the run took.
fn intro_md(spec: &StudySpec, r: &StudyResult, ticks: &[String]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Parameter study: {}\n", spec.name);
    if !spec.description.is_empty() {
        let _ = writeln!(s, "{}\n", spec.description);
    }
    if !spec.figures.is_empty() {
        let _ = writeln!(s, "Reproduces, in kind: {}.\n", spec.figures);
    }
    let _ = writeln!(
        s,
        "Varied: `{}` over {}; tests: {}; {} seeds each; base micro-parameters: {}.\n",
        spec.vary,
        ticks.join(", "),
        spec.tests
            .iter()
            .map(|t| t.label())
            .collect::<Vec<_>>()
            .join(", "),
        spec.seeds,
        r.params_source
    );
    let _ = writeln!(
        s,
        "Measured: {:.0} s ({} tests computed, {} from the checkpoint); load average {} at the start, {} at the end (shared 2-core machine).\n",
        r.wall_time_s, r.counts.computed, r.counts.reused, r.load_start, r.load_end
    );
    s
}

/// Every value and test: strengths, moduli, cracks (mean ± std over seeds).
fn results_md(spec: &StudySpec, r: &StudyResult) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Results (mean ± std over seeds)\n");
    let _ = writeln!(s, "| {} | test | L/Dmin | balls | peak, wall (MPa) | peak, sphere (MPa) | sphere/wall | E wall (GPa) | E sphere (GPa) | ν | ν secant | ν core | core bonds/ball | cracks t/s at peak |", spec.vary);
    let _ = writeln!(
        s,
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for x in &r.rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.0} | {} ± {} | {} ± {} | {} | {} ± {} | {} ± {} | {} | {} | {} | {} | {:.0}/{:.0} |",
            x.value, x.test, x.resolution, x.balls,
            f3(x.peak_mpa.mean), f3(x.peak_mpa.std),
            f3(x.sphere_peak_mpa.mean), f3(x.sphere_peak_mpa.std),
            f3(x.sphere_peak_mpa.mean / x.peak_mpa.mean),
            f3(x.young_modulus_gpa.mean), f3(x.young_modulus_gpa.std),
            f3(x.sphere_young_modulus_gpa.mean), f3(x.sphere_young_modulus_gpa.std),
            f3(x.poisson_ratio.mean),
            f3(x.poisson_ratio_secant.mean),
            f3(x.poisson_ratio_core.mean),
            fixed(x.core_bonds_per_ball.mean, 2),
            x.cracks_tension_at_peak.mean, x.cracks_shear_at_peak.mean
        );
    }
    s
}

/// The Mohr–Coulomb envelope at each value.
fn envelope_md(spec: &StudySpec, r: &StudyResult) -> String {
    let mut s = String::new();
    if !r.envelopes.is_empty() {
        let _ = writeln!(s, "\n## Mohr–Coulomb envelope per value (paper-mode regression on the conventional tests)\n");
        let _ = writeln!(
            s,
            "| {} | c (MPa) | φ (°) | C0 (MPa) | RMSE (MPa) |\n|---|---:|---:|---:|---:|",
            spec.vary
        );
        for e in &r.envelopes {
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {} | {} |",
                e.value,
                f3(e.c_mpa),
                e.phi_deg,
                f3(e.c0_mpa),
                f3(e.rmse_mpa)
            );
        }
    }
    // Trends, worded from the numbers.
    s
}

/// What the numbers say: the change from the first to the last value against its noise.
fn numbers_md(spec: &StudySpec, r: &StudyResult) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "\n## What the numbers say\n");
    for t in &spec.tests {
        let tl = t.label();
        let rows: Vec<&StudyRow> = r.rows.iter().filter(|x| x.test == tl).collect();
        if rows.len() < 2 {
            continue;
        }
        let (a, b) = (rows[0], rows[rows.len() - 1]);
        let change = |f: fn(&StudyRow) -> f64| 100.0 * (f(b) / f(a) - 1.0);
        let noise = (a.peak_mpa.sem().powi(2) + b.peak_mpa.sem().powi(2)).sqrt();
        let dpk = b.peak_mpa.mean - a.peak_mpa.mean;
        let _ = writeln!(
            s,
            "- {tl}: from {} = {} to {}, the wall peak changes by {:+.1} % ({}), E by {:+.1} %, tensile cracks at peak by {:+.1} %.",
            spec.vary, a.value, b.value,
            change(|x| x.peak_mpa.mean),
            if dpk.abs() > 2.0 * noise { "beyond twice the standard error" } else { "within twice the standard error" },
            change(|x| x.young_modulus_gpa.mean),
            change(|x| x.cracks_tension_at_peak.mean),
        );
        if !t.needs_disc() {
            let diffs: Vec<String> = rows
                .iter()
                .map(|x| {
                    format!(
                        "{} {:+.1} %",
                        x.value,
                        100.0 * (x.sphere_peak_mpa.mean / x.peak_mpa.mean - 1.0)
                    )
                })
                .collect();
            let agree = rows
                .iter()
                .find(|x| (x.sphere_peak_mpa.mean / x.peak_mpa.mean - 1.0).abs() < 0.05)
                .map_or("at none of the values".to_string(), |x| {
                    format!("first at {} = {}", spec.vary, x.value)
                });
            let _ = writeln!(
                s,
                "  Sphere against wall peak: {}; they agree within 5 % {agree} (the paper: agreement from L/Dmin ≈ 60–80).",
                diffs.join(", ")
            );
        }
    }
    if spec.vary == "resolution" {
        s.push_str(&extrapolation_md(spec, r));
    }
    if r.envelopes.len() >= 2 {
        let (a, b) = (&r.envelopes[0], &r.envelopes[r.envelopes.len() - 1]);
        let _ = writeln!(
            s,
            "- Envelope: from {} = {} to {}, φ goes from {:.1}° to {:.1}° and c from {:.3} to {:.3} MPa.",
            spec.vary, a.value, b.value, a.phi_deg, b.phi_deg, a.c_mpa, b.c_mpa
        );
    }
    s
}

/// Links to the plots.
/// The smallest L/Dmin a resolution extrapolation uses: below it a cube holds a few hundred
/// balls and its strength and stiffness are dominated by the walls and the seed.
const MIN_FIT_RESOLUTION: f64 = 10.0;

/// X(L) = X∞ + a/L fitted by least squares over a resolution study's values (L = L/Dmin),
/// returned as (X∞, X at L, RMS residual).
fn inverse_fit(l: &[f64], y: &[f64], at: f64) -> Option<(f64, f64, f64)> {
    let inv: Vec<f64> = l.iter().map(|v| 1.0 / v).collect();
    let (x_inf, a) = crate::stats::line(&inv, y)?;
    let rms = (inv
        .iter()
        .zip(y)
        .map(|(u, v)| (x_inf + a * u - v).powi(2))
        .sum::<f64>()
        / y.len() as f64)
        .sqrt();
    Some((x_inf, x_inf + a / at, rms))
}

/// A resolution study's extrapolation to the paper's L/Dmin, per compression test, with
/// the paper's PFC3D values beside it when the base is Table 4 unchanged.
fn extrapolation_md(spec: &StudySpec, r: &StudyResult) -> String {
    use crate::paper::{
        MODEL_E_GPA as PAPER_MODEL_E_GPA, MODEL_POISSON as PAPER_MODEL_POISSON,
        MODEL_UCS_MPA as PAPER_MODEL_UCS_MPA,
    };
    use crate::virtual_lab::spec::PAPER_RESOLUTION;
    let mut s = String::new();
    for t in spec.tests.iter().filter(|t| !t.needs_disc()) {
        let tl = t.label();
        let rows: Vec<&StudyRow> = r
            .rows
            .iter()
            .filter(|x| x.test == tl && x.resolution >= MIN_FIT_RESOLUTION)
            .collect();
        if rows.len() < 3 {
            continue;
        }
        let l: Vec<f64> = rows.iter().map(|x| x.resolution).collect();
        let fit = |f: fn(&StudyRow) -> f64| {
            let (l, y): (Vec<f64>, Vec<f64>) = l
                .iter()
                .zip(&rows)
                .map(|(&l, x)| (l, f(x)))
                .filter(|(_, y)| y.is_finite())
                .unzip();
            if l.len() < 3 {
                return None;
            }
            inverse_fit(&l, &y, PAPER_RESOLUTION)
        };
        let paper = matches!(t, TestSpec::Ucs)
            && r.params_source.contains("Table 4")
            && spec.params.is_none();
        let part = |name: &str, unit: &str, f: fn(&StudyRow) -> f64, paper_v: f64, d: usize| {
            fit(f).map_or(format!("{name}: –"), |(inf, at, rms)| {
                format!(
                    "{name} {at:.d$}{unit} (X∞ {inf:.d$}, RMS residual {rms:.d$}{})",
                    if paper {
                        format!("; the paper's PFC3D {paper_v}{unit}")
                    } else {
                        String::new()
                    }
                )
            })
        };
        let _ = writeln!(
            s,
            "- {tl}, extrapolated to the paper's L/Dmin {PAPER_RESOLUTION:.1} by a least-squares fit X(L) = X∞ + a/L over L/Dmin {}: {}; {}; {}; {}.",
            l.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "),
            part("wall peak", " MPa", |x| x.peak_mpa.mean, PAPER_MODEL_UCS_MPA, 2),
            part("E", " GPa", |x| x.young_modulus_gpa.mean, PAPER_MODEL_E_GPA, 2),
            part("tangent ν", "", |x| x.poisson_ratio.mean, PAPER_MODEL_POISSON, 3),
            part("secant ν", "", |x| x.poisson_ratio_secant.mean, PAPER_MODEL_POISSON, 3),
        );
    }
    s
}

fn plots_md(spec: &StudySpec, plots: &[(String, String)]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "\n## Plots\n");
    for (t, f) in plots {
        let _ = writeln!(s, "- [{t}]({f})");
    }
    if let Some((_, f)) = plots.first() {
        let _ = writeln!(s, "\n![{}]({f})", spec.name);
    }
    s
}

/// Run a study and write its report; `command` is recorded in the README.
pub fn run_and_report(
    spec: &StudySpec,
    base: &MicroParams,
    params_source: &str,
    resolution: Option<f64>,
    runner: &RunnerOptions,
    out: &Path,
    command: &str,
) -> Result<StudyResult> {
    let load_start = super::load_average();
    let t0 = Instant::now();
    let (rows, envelopes, counts) = run_study(spec, base, resolution, runner)?;
    let r = StudyResult {
        spec: spec.clone(),
        params_source: params_source.to_string(),
        rows,
        envelopes,
        counts,
        wall_time_s: t0.elapsed().as_secs_f64(),
        load_start,
        load_end: super::load_average(),
        command: command.to_string(),
    };
    write_study_report(out, &r)?;
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::runner::job_key;
    use crate::virtual_lab::RunOptions;

    /// A study file as written before the tests were one `TestSpec` (the `StudyTest` form:
    /// `confining_mpa`; true triaxial σ3 before σ2).
    const OLD: &str = r#"{
  "name": "old", "vary": "friction", "values": [0.2, 1.0],
  "tests": [ { "kind": "ucs" }, { "kind": "triaxial", "confining_mpa": 1.128 },
             { "kind": "true_triaxial", "sigma3_mpa": 1.128, "sigma2_mpa": 2.256 },
             { "kind": "brazilian" } ],
  "seeds": 2, "resolution": 8
}"#;

    #[test]
    fn a_study_file_in_the_old_form_loads_identically() {
        let spec = StudySpec::parse("old.json", OLD).unwrap();
        // what StudyTest::spec() made of it: MPa × 1e6, bit for bit
        assert_eq!(
            spec.tests,
            [
                TestSpec::Ucs,
                TestSpec::Triaxial {
                    confining_pa: 1.128 * 1e6
                },
                TestSpec::TrueTriaxial {
                    sigma2_pa: 2.256 * 1e6,
                    sigma3_pa: 1.128 * 1e6
                },
                TestSpec::Brazilian,
            ]
        );
        let (jobs, meta) = study_jobs(&spec, &MicroParams::paper_table4(), None).unwrap();
        assert_eq!(jobs.len(), 2 * 4 * 2);
        assert_eq!(meta.len(), 2 * 4);
        // record names and keys as before, so the committed runs/ records are reused
        let labels: Vec<&str> = jobs[..8].iter().map(|j| j.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "friction_0.2_ucs_seed1",
                "friction_0.2_ucs_seed2",
                "friction_0.2_triaxial_1.128_seed1",
                "friction_0.2_triaxial_1.128_seed2",
                "friction_0.2_true_triaxial_1.128_2.256_seed1",
                "friction_0.2_true_triaxial_1.128_2.256_seed2",
                "friction_0.2_brazilian_seed1",
                "friction_0.2_brazilian_seed2",
            ]
        );
        let key = job_key(&jobs[2], &RunOptions::default());
        assert!(
            key.contains(r#"{"kind":"triaxial","confining_pa":1128000.0}"#),
            "{key}"
        );
        let key = job_key(&jobs[4], &RunOptions::default());
        assert!(
            key.contains(r#"{"kind":"true_triaxial","sigma2_pa":2256000.0,"sigma3_pa":1128000.0}"#),
            "{key}"
        );
        // The loading-rate schedule is part of the key: constant-rate records never stand
        // in for the default schedule's, and key_diff names it.
        let constant = RunOptions {
            fast_elastic_factor: 1.0,
            ..RunOptions::default()
        };
        let constant_key = job_key(&jobs[4], &constant);
        assert_ne!(constant_key, key);
        assert_eq!(
            crate::campaign::runner::key_diff(&key, &constant_key),
            vec!["run options.fast_elastic_factor: 4.0 → 1.0".to_string()]
        );
        assert!(matches!(
            jobs[6].sample.shape,
            crate::virtual_lab::SampleShape::Disc { .. }
        ));
        // saved in the one MPa form, which loads to the same tests
        let saved = serde_json::to_string(&spec).unwrap();
        assert!(
            saved.contains(r#"{"kind":"triaxial","sigma3_mpa":1.128}"#),
            "{saved}"
        );
        assert_eq!(StudySpec::parse("saved", &saved).unwrap().tests, spec.tests);
        // a stray field on a test is refused with the file and line
        let bad = OLD.replace(
            r#""confining_mpa": 1.128"#,
            r#""confining_mpa": 1.128, "sigma": 1"#,
        );
        let e = format!("{:#}", StudySpec::parse("old.json", &bad).unwrap_err());
        assert!(
            e.contains("old.json") && e.contains("unknown field `sigma`") && e.contains("line 3"),
            "{e}"
        );
    }

    /// The extrapolation recovers X∞ and a from data made with them, and reads X at the
    /// paper's resolution off the fitted curve.
    #[test]
    fn inverse_fit_recovers_a_known_resolution_law() {
        let l = [10.0, 15.0, 20.0, 30.0, 40.0];
        let y: Vec<f64> = l.iter().map(|v| 7.5 - 25.0 / v).collect();
        let (inf, at, rms) = inverse_fit(&l, &y, 59.3).unwrap();
        assert!((inf - 7.5).abs() < 1e-9 && rms < 1e-9, "{inf} {rms}");
        assert!((at - (7.5 - 25.0 / 59.3)).abs() < 1e-9);
        assert!(inverse_fit(&l[..1], &y[..1], 59.3).is_none());
    }
}

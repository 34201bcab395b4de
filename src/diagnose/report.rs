//! The diagnosis report: diagnosis.json in the schema, details.json with everything
//! behind it, README.md in a rock engineer's words (what is wrong, why, what fixed it, how
//! much, what is still wrong) and the SVG plots (curves, envelopes, residuals).

use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use super::causes::{unexplained, NamedCause, CATALOGUE};
use super::compare::{LabView, Observation};
use super::extend::ExtensionResult;
use super::noise::Z_THRESHOLD;
use crate::calibrate::{TestStats, VirtualTest};
use crate::campaign::plot::{chart_svg, Series};
use crate::measured::CompressionKind;
use crate::params::MicroParams;

/// Where and how the diagnosis ran.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    pub command: String,
    pub lab_file: String,
    pub base_params_file: String,
    pub resolution: f64,
    pub disc_resolution: f64,
    pub seeds: Vec<u64>,
    pub extend_iters: u64,
    pub tests_computed: usize,
    pub tests_reused: usize,
    pub wall_time_s: f64,
    /// (phase, wall seconds): what dominates the time.
    pub phases: Vec<(String, f64)>,
    pub threads: usize,
}

/// Everything one diagnosis found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Diagnosis {
    pub rock: String,
    pub base_params: MicroParams,
    pub observations: Vec<Observation>,
    pub causes: Vec<NamedCause>,
    pub extensions: Vec<ExtensionResult>,
    pub unchecked: Vec<String>,
    pub assumptions: Vec<String>,
    pub verdict: String,
    /// The base model's statistics (curves inside), for the plots.
    pub base_stats: Vec<TestStats>,
}

impl Diagnosis {
    /// The cause ids named (["none"] when nothing is beyond noise).
    pub fn cause_ids(&self) -> Vec<String> {
        if self.causes.is_empty() {
            vec!["none".into()]
        } else {
            self.causes.iter().map(|c| c.id.clone()).collect()
        }
    }
}

/// The one-line verdict.
pub fn verdict(obs: &[Observation], causes: &[NamedCause], ext: &[ExtensionResult]) -> String {
    let nf = obs.iter().filter(|o| o.flagged).count();
    if causes.is_empty() {
        return if nf == 0 {
            format!(
                "none: all {} observations are within noise (|z| ≤ {Z_THRESHOLD})",
                obs.len()
            )
        } else {
            format!("none of the catalogued causes; {nf} observation(s) beyond noise without a catalogued signature")
        };
    }
    let parts: Vec<String> = causes
        .iter()
        .map(|c| {
            let e = ext.iter().find(|e| e.extension.cause == c.id);
            match e {
                Some(e) if e.accepted => {
                    format!("{} (fixed by {}: accepted)", c.id, e.extension.name)
                }
                Some(e) => format!("{} ({} tried, rejected)", c.id, e.extension.name),
                None => format!("{} (extension not run)", c.id),
            }
        })
        .collect();
    format!(
        "{nf} of {} observations beyond noise; causes: {}",
        obs.len(),
        parts.join("; ")
    )
}

/// diagnosis.json, exactly the schema.
pub fn schema_json(d: &Diagnosis) -> Value {
    let obs: Vec<Value> = d
        .observations
        .iter()
        .map(|o| {
            json!({"id": o.id, "kind": o.kind, "measured": o.measured, "simulated": o.simulated,
                   "noise": o.noise, "score": o.score, "flagged": o.flagged})
        })
        .collect();
    let causes: Vec<Value> = if d.causes.is_empty() {
        vec![
            json!({"id": "none", "evidence": [], "extension": null, "gain": null, "accepted": false}),
        ]
    } else {
        d.causes
            .iter()
            .map(|c| {
                let e = d.extensions.iter().find(|e| e.extension.cause == c.id);
                json!({
                    "id": c.id,
                    "evidence": c.evidence,
                    "extension": e.map(|e| json!({"params": e.params})),
                    "gain": e.and_then(|e| e.gain.as_ref()).map(|g| json!({
                        "metric": g.metric, "before": g.before, "after": g.after,
                        "uncertainty": g.uncertainty, "held_out": g.held_out})),
                    "accepted": e.map_or(false, |e| e.accepted),
                })
            })
            .collect()
    };
    json!({
        "rock": d.rock,
        "base_params": d.base_params,
        "observations": obs,
        "causes": causes,
        "verdict": d.verdict,
    })
}

fn f(v: f64) -> String {
    if !v.is_finite() {
        "—".into()
    } else if v.abs() >= 100.0 {
        format!("{v:.1}")
    } else if v.abs() >= 1.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.4}")
    }
}

fn curve_pts(c: &crate::measured::Curve) -> Vec<(f64, f64, f64)> {
    c.axial_strain
        .iter()
        .zip(&c.axial_stress_mpa)
        .map(|(e, s)| (e * 100.0, *s, 0.0))
        .collect()
}

fn find<'a>(s: &'a [TestStats], t: &VirtualTest) -> Option<&'a TestStats> {
    s.iter().find(|x| &x.test == t)
}

/// The extension whose model the plots show: the first accepted, else the first tried.
fn shown(d: &Diagnosis) -> Option<&ExtensionResult> {
    d.extensions
        .iter()
        .find(|e| e.accepted)
        .or(d.extensions.first())
}

fn write_plots(
    dir: &Path,
    view: &LabView,
    d: &Diagnosis,
    ext_stats: Option<&[TestStats]>,
) -> Result<Vec<String>> {
    let mut files = Vec::new();
    let ext_name = shown(d).map(|e| e.extension.name.clone());
    // curves
    let mut series = Vec::new();
    for c in view.curves.iter().take(3) {
        series.push(Series {
            label: format!("{} measured", c.row),
            points: curve_pts(&c.curve),
            line: true,
            light: false,
        });
        if let Some(s) = find(&d.base_stats, &c.test) {
            series.push(Series {
                label: format!("{} base model", c.row),
                points: curve_pts(&s.outcomes[0].curve),
                line: true,
                light: true,
            });
        }
        if let (Some(es), Some(n)) = (ext_stats, &ext_name) {
            if let Some(s) = find(es, &c.test) {
                series.push(Series {
                    label: format!("{} with {n}", c.row),
                    points: curve_pts(&s.outcomes[0].curve),
                    line: true,
                    light: false,
                });
            }
        }
    }
    let title = if view.curves.is_empty() {
        // no measured curve: the model's UCS curves, so the reader still sees its shape
        if let Some(s) = find(&d.base_stats, &VirtualTest::ucs()) {
            series.push(Series {
                label: "UCS, base model".into(),
                points: curve_pts(&s.outcomes[0].curve),
                line: true,
                light: false,
            });
        }
        if let (Some(es), Some(n)) = (ext_stats, &ext_name) {
            if let Some(s) = find(es, &VirtualTest::ucs()) {
                series.push(Series {
                    label: format!("UCS with {n}"),
                    points: curve_pts(&s.outcomes[0].curve),
                    line: true,
                    light: false,
                });
            }
        }
        format!(
            "{}: model UCS curves (the lab file has no measured curves)",
            d.rock
        )
    } else {
        format!("{}: measured vs model stress–strain curves", d.rock)
    };
    if !series.is_empty() {
        let svg = chart_svg(
            &title,
            "axial strain (%)",
            "axial stress (MPa)",
            &series,
            None,
        )?;
        crate::io::write_atomic(&dir.join("curves.svg"), svg.as_bytes())?;
        files.push("curves.svg".into());
    }
    // envelopes
    let lab_pts: Vec<(f64, f64, f64)> = view
        .lab
        .compression
        .iter()
        .filter(|t| t.kind != CompressionKind::TrueTriaxial)
        .map(|t| (t.sigma3_mpa, t.sigma1_peak_mpa, 0.0))
        .collect();
    let model = |s: &[TestStats]| -> Vec<(f64, f64, f64)> {
        let mut v: Vec<(f64, f64, f64)> = s
            .iter()
            .filter(|t| t.test.is_compression())
            .map(|t| (t.test.sigma3_mpa(), t.peak_mpa.mean, t.peak_mpa.std))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    let mut env = vec![
        Series {
            label: "lab (UCS, triaxial)".into(),
            points: lab_pts,
            line: false,
            light: false,
        },
        Series {
            label: "base model (mean ± seed std)".into(),
            points: model(&d.base_stats),
            line: true,
            light: false,
        },
    ];
    if let (Some(es), Some(n)) = (ext_stats, &ext_name) {
        env.push(Series {
            label: format!("with {n}"),
            points: model(es),
            line: true,
            light: false,
        });
    }
    let tt: Vec<(f64, f64, f64)> = view
        .lab
        .compression
        .iter()
        .filter(|t| t.kind == CompressionKind::TrueTriaxial)
        .map(|t| (t.sigma3_mpa, t.sigma1_peak_mpa, 0.0))
        .collect();
    if !tt.is_empty() {
        env.push(Series {
            label: "lab true-triaxial (σ2 > σ3)".into(),
            points: tt,
            line: false,
            light: false,
        });
    }
    let svg = chart_svg(
        &format!("{}: peak σ1 against σ3", d.rock),
        "σ3 (MPa)",
        "σ1 at peak (MPa)",
        &env,
        None,
    )?;
    crate::io::write_atomic(&dir.join("envelope.svg"), svg.as_bytes())?;
    files.push("envelope.svg".into());
    // residuals
    let ticks: Vec<String> = d.observations.iter().map(|o| o.id.clone()).collect();
    let zs = |obs: &[Observation]| -> Vec<(f64, f64, f64)> {
        d.observations
            .iter()
            .enumerate()
            .filter_map(|(i, b)| {
                obs.iter()
                    .find(|o| o.id == b.id)
                    .filter(|o| o.score.is_finite())
                    .map(|o| (i as f64, o.score.clamp(-20.0, 20.0), 0.0))
            })
            .collect()
    };
    let n = d.observations.len().max(1) as f64 - 1.0;
    let mut res = vec![Series {
        label: "base model z".into(),
        points: zs(&d.observations),
        line: false,
        light: false,
    }];
    if let Some(e) = shown(d) {
        res.push(Series {
            label: format!("z with {}", e.extension.name),
            points: zs(&e.observations),
            line: false,
            light: false,
        });
    }
    for s in [Z_THRESHOLD, -Z_THRESHOLD] {
        res.push(Series {
            label: format!("z = {s:+}"),
            points: vec![(0.0, s, 0.0), (n, s, 0.0)],
            line: true,
            light: true,
        });
    }
    let svg = chart_svg(
        &format!(
            "{}: z = (model − lab) / noise per observation (clipped at ±20)",
            d.rock
        ),
        "observation",
        "z",
        &res,
        Some(&ticks),
    )?;
    crate::io::write_atomic(&dir.join("residuals.svg"), svg.as_bytes())?;
    files.push("residuals.svg".into());
    Ok(files)
}

/// README.md in words.
pub fn readme(view: &LabView, d: &Diagnosis, run: &RunInfo, plots: &[String]) -> String {
    let mut s = crate::io::report_header(&run.command, run.wall_time_s);
    s += &format!(
        "# Diagnosis of {}: what the calibrated model gets wrong\n\n",
        d.rock
    );
    s += &format!("**Verdict:** {}.\n\n", d.verdict);
    s += &format!(
        "Lab file `{}`; base model `{}` (Ec = {:.3} GPa, kr = {:.3}, σ̄c = {:.3} MPa, τ̄c = {:.3} MPa, μ = {:.3}); every observation re-simulated at its own stresses at L/Dmin {} (discs D/Dmin {}) on {} seeds ({}).\n\n",
        run.lab_file,
        run.base_params_file,
        d.base_params.contact_modulus_pa / 1e9,
        d.base_params.contact_stiffness_ratio,
        d.base_params.bond_tensile_mean_pa / 1e6,
        d.base_params.bond_shear_mean_pa / 1e6,
        d.base_params.friction,
        run.resolution,
        run.disc_resolution,
        run.seeds.len(),
        run.seeds.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", ")
    );
    s += "## What cannot be checked\n\n";
    if d.unchecked.is_empty() {
        s += "Every check of the catalogue has the data it needs.\n\n";
    } else {
        for u in &d.unchecked {
            s += &format!("- {u}\n");
        }
        s += "\n";
    }
    s += &format!(
        "## Noise\n\nA discrepancy counts only beyond noise: z = (model − lab) / sqrt(s_lab² + s_model²/n_seeds), flagged when |z| > {Z_THRESHOLD}. s_lab is the scatter of the measured value as an estimate (one specimen: the specimen scatter; a mean: scatter/√n), from repeated specimens where the file has them; s_model the seed-to-seed scatter of the model. Derived measures (c, φ, σ2 effect) carry a bootstrap of the peaks on the lab side and per-seed fits on the model side (docs/diagnose.md).\n\n"
    );
    for a in &d.assumptions {
        s += &format!("- {a}\n");
    }
    if !d.assumptions.is_empty() {
        s += "\n";
    }
    s += "## Observations\n\n| observation | what | lab | model | noise | z | beyond noise |\n|---|---|---:|---:|---:|---:|:---:|\n";
    for o in &d.observations {
        s += &format!(
            "| `{}` | {} ({}; lab scatter: {}) | {} | {} | {} | {:+.2} | {} |\n",
            o.id,
            o.label,
            o.unit,
            o.lab_source,
            f(o.measured),
            f(o.simulated),
            f(o.noise),
            o.score,
            if o.flagged { "**yes**" } else { "no" }
        );
    }
    s += "\n## Causes\n\n";
    if d.causes.is_empty() {
        s += "None of the catalogued causes shows: `none`.\n\n";
    }
    for c in &d.causes {
        let cat = CATALOGUE.iter().find(|k| k.id == c.id);
        s += &format!("### `{}`\n\n{}.\n\n", c.id, c.why);
        if let Some(k) = cat {
            s += &format!(
                "Signature: {}. Extension: {}.\n\n",
                k.signature, k.extension
            );
        }
        s += &format!(
            "Evidence: {}.\n\n",
            c.evidence
                .iter()
                .map(|e| format!("`{e}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        match d.extensions.iter().find(|e| e.extension.cause == c.id) {
            None => s += "The extension was not run (`--extend-iters 0`).\n\n",
            Some(e) => {
                s += &format!(
                    "**{}** switched on, {} refitted to {:.4} ({} probes; E and UCS kept by rescaling Ec and the bond strengths). Split: {}. The fit set (Σz² {:.1} → {:.1}) is scored apart from the held-out set, so an extra parameter earns its place only by what it predicts.\n\n",
                    e.extension.name, e.extension.knob, e.knob_value, e.probes.len(), e.split, e.fit_before, e.fit_after
                );
                if let Some(g) = &e.gain {
                    s += &format!(
                        "| held-out measure | base | extended | gain | ± (seeds) |\n|---|---:|---:|---:|---:|\n| {} ({} observations) | {:.2} | {:.2} | {:.2} | {:.2} |\n\n",
                        g.metric, g.held_out.len(), g.before, g.after, g.before - g.after, g.uncertainty
                    );
                }
                s += &format!(
                    "**{}** — {}.\n\n",
                    if e.accepted { "Accepted" } else { "Rejected" },
                    e.note
                );
            }
        }
    }
    s += "## What is still wrong\n\n";
    let un = unexplained(&d.observations, &d.causes);
    if un.is_empty() {
        s += "No flagged observation is left without a catalogued cause.\n";
    } else {
        s += "Beyond noise but without a catalogued signature (the calibration itself, or an effect not in the catalogue):\n\n";
        for o in un {
            s += &format!(
                "- `{}` {}: lab {} vs model {} (z = {:+.1})\n",
                o.id,
                o.label,
                f(o.measured),
                f(o.simulated),
                o.score
            );
        }
    }
    for e in d.extensions.iter().filter(|e| e.accepted) {
        let left: Vec<&Observation> = e.observations.iter().filter(|o| o.flagged).collect();
        s += &format!(
            "\nWith {} on, {} observation(s) remain beyond noise{}\n",
            e.extension.name,
            left.len(),
            if left.is_empty() {
                ".".to_string()
            } else {
                format!(
                    ": {}.",
                    left.iter()
                        .map(|o| format!("`{}`", o.id))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        );
    }
    s += "\n## Plots\n\n";
    for p in plots {
        s += &format!("- [{p}]({p})\n");
    }
    s += &format!(
        "\n## Run\n\n{} virtual tests computed, {} taken from the checkpoint; {} thread(s). Time by phase: {}.\n",
        run.tests_computed,
        run.tests_reused,
        run.threads,
        run.phases.iter().map(|(p, t)| format!("{p} {}", crate::io::duration_text(*t))).collect::<Vec<_>>().join(", ")
    );
    let _ = view;
    s
}

/// Write diagnosis.json, details.json, README.md and the plots into `dir`.
pub fn write_all(
    dir: &Path,
    view: &LabView,
    d: &Diagnosis,
    run: &RunInfo,
    ext_stats: Option<&[TestStats]>,
) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    let plots = write_plots(dir, view, d, ext_stats)?;
    crate::io::write_json(&dir.join("diagnosis.json"), &schema_json(d))?;
    crate::io::write_json(
        &dir.join("details.json"),
        &json!({"diagnosis": d, "run": run}),
    )?;
    crate::io::write_atomic(
        &dir.join("README.md"),
        readme(view, d, run, &plots).as_bytes(),
    )?;
    Ok(())
}

//! The diagnosis report: diagnosis.json in the schema, details.json with everything
//! behind it, README.md in a rock engineer's words (what is wrong, why, what fixed it, how
//! much, what is still wrong) and the SVG plots (curves, envelopes, residuals).

use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use super::causes::{unexplained, NamedCause, CATALOGUE};
use super::compare::{LabView, Observation};
use super::noise::Z_THRESHOLD;
use super::select::{CandidateResult, ACCEPT_STANDARD_ERRORS};
use crate::calibrate::Limit;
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
    pub select: super::select::Select,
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
    /// Where the base calibration ran into its family's limits (evidence for candidates).
    pub base_limits: Vec<Limit>,
    /// Every candidate tried, ranked (best first).
    pub candidates: Vec<CandidateResult>,
    /// Candidates nominated but not tried, and why.
    pub not_tried: Vec<String>,
    pub unchecked: Vec<String>,
    pub assumptions: Vec<String>,
    pub verdict: String,
    /// The base model's statistics (curves inside), for the plots.
    pub base_stats: Vec<TestStats>,
}

impl Diagnosis {
    /// The accepted candidate, if any.
    pub fn accepted(&self) -> Option<&CandidateResult> {
        self.candidates.iter().find(|c| c.accepted)
    }
    /// The best candidate answering cause `id`.
    pub fn best_for(&self, id: &str) -> Option<&CandidateResult> {
        self.candidates
            .iter()
            .find(|c| c.candidate.answers.iter().any(|a| a == id))
    }
    /// The cause ids named (["none"] when nothing is beyond noise).
    pub fn cause_ids(&self) -> Vec<String> {
        if self.causes.is_empty() {
            vec!["none".into()]
        } else {
            self.causes.iter().map(|c| c.id.clone()).collect()
        }
    }
}

/// The one-line verdict: what is wrong, what repaired it, what is left.
pub fn verdict(obs: &[Observation], causes: &[NamedCause], cands: &[CandidateResult]) -> String {
    let nf = obs.iter().filter(|o| o.flagged).count();
    let named = if causes.is_empty() {
        if nf == 0 {
            format!(
                "none: all {} observations are within noise (|z| ≤ {Z_THRESHOLD})",
                obs.len()
            )
        } else {
            format!("none of the catalogued causes; {nf} observation(s) beyond noise without a catalogued signature")
        }
    } else {
        format!(
            "{nf} of {} observations beyond noise; causes: {}",
            obs.len(),
            causes
                .iter()
                .map(|c| c.id.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let repair = match cands.iter().find(|c| c.accepted) {
        Some(c) => {
            let left = c.observations.iter().filter(|o| o.flagged).count();
            format!(
                "; accepted {} (Σz² over the lab rows {:.1} → {:.1}, penalised gain {:.1} ± {:.1}); with it {left} of {} beyond noise",
                c.candidate.name,
                c.score.base_sum,
                c.score.candidate_sum,
                c.score.net,
                c.score.uncertainty,
                c.observations.len()
            )
        }
        None if cands.is_empty() => String::new(),
        None => format!(
            "; no candidate accepted ({} tried; best {}: penalised gain {:.1} ± {:.1})",
            cands.len(),
            cands[0].candidate.name,
            cands[0].score.net,
            cands[0].score.uncertainty
        ),
    };
    named + &repair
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
    let obs_json = |v: &[Observation]| -> Vec<Value> {
        v.iter()
            .map(|o| {
                json!({"id": o.id, "kind": o.kind, "measured": o.measured, "simulated": o.simulated,
                       "noise": o.noise, "score": o.score, "flagged": o.flagged})
            })
            .collect()
    };
    let gain = |c: &CandidateResult| {
        json!({"metric": c.score.metric, "before": c.score.base_sum, "after": c.score.candidate_sum,
               "gain": c.score.gain, "penalty": c.score.penalty, "net": c.score.net,
               "uncertainty": c.score.uncertainty, "lower_bound": c.score.lower_bound,
               "held_out": c.score.rows})
    };
    let causes: Vec<Value> = if d.causes.is_empty() {
        vec![
            json!({"id": "none", "evidence": [], "extension": null, "gain": null, "accepted": false}),
        ]
    } else {
        d.causes
            .iter()
            .map(|c| {
                let e = d.best_for(&c.id);
                json!({
                    "id": c.id,
                    "evidence": c.evidence,
                    "extension": e.map(|e| json!({"name": e.candidate.name, "params": e.refit.params})),
                    "gain": e.map(gain),
                    "accepted": e.map_or(false, |e| e.accepted),
                })
            })
            .collect()
    };
    let candidates: Vec<Value> = d
        .candidates
        .iter()
        .map(|c| {
            json!({"id": c.candidate.id, "name": c.candidate.name, "model": c.candidate.model,
                   "polished": c.refit.used_polished, "reasons": c.reasons, "rank": c.rank,
                   "gain": gain(c), "accepted": c.accepted,
                   "calibration": c.refit.folder, "wall_time_s": c.refit.wall_time_s})
        })
        .collect();
    let acc = d.accepted();
    json!({
        "rock": d.rock,
        "base_params": d.base_params,
        "observations": obs,
        "causes": causes,
        "verdict": d.verdict,
        "accepted_model": acc.map(|c| json!({"id": c.candidate.id, "name": c.candidate.name, "params": c.refit.params})),
        "observations_after": acc.map(|c| obs_json(&c.observations)),
        "candidates": candidates,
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

/// The candidate the plots show: the accepted one, else the best ranked.
fn shown(d: &Diagnosis) -> Option<&CandidateResult> {
    d.accepted().or(d.candidates.first())
}

fn write_plots(
    dir: &Path,
    view: &LabView,
    d: &Diagnosis,
    ext_stats: Option<&[TestStats]>,
) -> Result<Vec<String>> {
    let mut files = Vec::new();
    let ext_name = shown(d).map(|e| e.candidate.name.clone());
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
            label: format!("z with {}", e.candidate.name),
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

/// The model selection: the candidates ranked with their gains, the accepted model's
/// parameters and every observation before and after.
fn repair_md(d: &Diagnosis) -> String {
    let mut s = String::from("## Repair: model selection\n\n");
    if d.candidates.is_empty() && d.not_tried.is_empty() {
        s += "No candidate was nominated (nothing flagged and no limit of the base calibration), or selection was switched off (`--select none`).\n\n";
        return s;
    }
    s += &format!(
        "Each candidate is calibrated in full by `rockfit calibrate`'s own stages (the Yang sequence with the candidate's family and knobs, then the polish; its report in its folder), re-simulated on the diagnosis's seeds, and scored on every lab row: gain = Σz² of the base − Σz² of the candidate (z with the noise both share), less {} per fitted parameter beyond the base's (AIC). Accepted: the best candidate when its penalised gain stays positive at {ACCEPT_STANDARD_ERRORS} standard errors (its one-sided 2.3 % quantile over {} draws of both models' means within their seed error, rows of one virtual test drawn together). Means, UCS/T, c, φ and the σ2 effect are read from these rows and are not summed again.\n\n",
        super::select::AIC_PENALTY_PER_PARAMETER,
        super::select::SCORE_DRAWS
    );
    if !d.candidates.is_empty() {
        s += "| rank | candidate | why tried | result used | Σz² base → candidate (rows) | gain | penalty | net ± s.d. | lower bound | verdict | calibration | time |\n|---:|---|---|---|---|---:|---:|---:|---:|---|---|---:|\n";
        for c in &d.candidates {
            s += &format!(
                "| {} | {} | {} | {} | {:.1} → {:.1} ({}) | {:.1} | {:.1} | {:.1} ± {:.1} | {:.1} | {} | `{}` | {} |\n",
                c.rank,
                c.candidate.name,
                c.reasons.join("; "),
                if c.refit.used_polished { "polished (σ̄c ≠ τ̄c)" } else { "paper-style" },
                c.score.base_sum,
                c.score.candidate_sum,
                c.score.rows.len(),
                c.score.gain,
                c.score.penalty,
                c.score.net,
                c.score.uncertainty,
                c.score.lower_bound,
                if c.accepted {
                    "**accepted**"
                } else if c.score.beyond_noise() {
                    "beyond noise, not the best"
                } else {
                    "not beyond noise"
                },
                c.refit.folder,
                if c.refit.wall_time_s > 0.0 {
                    crate::io::duration_text(c.refit.wall_time_s)
                } else {
                    "the base's polish".to_string()
                }
            );
        }
        s += "\n";
    }
    for n in &d.not_tried {
        s += &format!("- {n}\n");
    }
    if !d.not_tried.is_empty() {
        s += "\n";
    }
    for c in &d.candidates {
        for l in &c.refit.limits {
            s += &format!(
                "- {}: {} = {:.4}, {} ({:.4}). {}.\n",
                c.candidate.name, l.label, l.value, l.kind, l.bound, l.meaning
            );
        }
        for m in &c.refit.missed {
            s += &format!("- {}: {m}\n", c.candidate.name);
        }
    }
    let Some(c) = d.accepted().or(d.candidates.first()) else {
        return s;
    };
    let p = &c.refit.params;
    s += &format!(
        "\n### {}: {}\n\nEc = {:.3} GPa, kr = {:.3}, σ̄c = {:.3} MPa, τ̄c = {:.3} MPa, μ = {:.3}{}{} (`{}`).\n\n",
        if c.accepted { "Accepted model" } else { "Best candidate (not accepted)" },
        c.candidate.name,
        p.contact_modulus_pa / 1e9,
        p.contact_stiffness_ratio,
        p.bond_tensile_mean_pa / 1e6,
        p.bond_shear_mean_pa / 1e6,
        p.friction,
        if p.rolling_resistance > 0.0 { format!(", μr = {:.3}", p.rolling_resistance) } else { String::new() },
        match p.bond_kind {
            crate::params::LawKind::FlatJoint => ", flat joints",
            _ => "",
        },
        c.refit.folder
    );
    s += "| observation | lab | base model | z | candidate | z | beyond noise after |\n|---|---:|---:|---:|---:|---:|:---:|\n";
    for b in &d.observations {
        if let Some(a) = c.observations.iter().find(|o| o.id == b.id) {
            s += &format!(
                "| `{}` | {} | {} | {:+.2} | {} | {:+.2} | {} |\n",
                b.id,
                f(b.measured),
                f(b.simulated),
                b.score,
                f(a.simulated),
                a.score,
                if a.flagged { "**yes**" } else { "no" }
            );
        }
    }
    s + "\n"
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
    s += &crate::calibrate::report::overridden_md(&view.lab);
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
                "Signature: {}. Answered by: {}.\n\n",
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
    }
    if !d.base_limits.is_empty() {
        s += "### Limits of the base calibration\n\n";
        for l in &d.base_limits {
            s += &format!(
                "- {} = {:.4}: {} ({:.4}). {}.\n",
                l.label, l.value, l.kind, l.bound, l.meaning
            );
        }
        s += "\n";
    }
    s += &repair_md(d);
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
    if let Some(c) = d.accepted() {
        let left: Vec<&Observation> = c.observations.iter().filter(|o| o.flagged).collect();
        s += &format!(
            "\nWith {} accepted, {} observation(s) remain beyond noise{}\n",
            c.candidate.name,
            left.len(),
            if left.is_empty() {
                ".".to_string()
            } else {
                format!(
                    ": {}.",
                    left.iter()
                        .map(|o| format!("`{}` (z {:+.1})", o.id, o.score))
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

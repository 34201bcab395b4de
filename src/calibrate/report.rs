//! Writing a calibration to reports/calibration/<rock>/: params.json (a
//! MicroParams), params_polished.json, a lab-vs-model table like the paper's
//! Table 3 (table.md), the evaluation history, a summary JSON and the SVG plots.

use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use super::driver::{Calibration, ModelProps};
use super::evaluate::EvalRecord;
use super::identify::{identify_all, Identification, MAX_REL_HALF_WIDTH};
use super::measure::Measured;
use super::multires::Correction;
use super::observer::History;
use crate::measured::{LabData, MacroProps, Stat};
use crate::paper;
use crate::params::MicroParams;

/// How the calibration was run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    pub lab_file: String,
    pub resolution: f64,
    /// Brazilian disc diameter / Dmin.
    #[serde(default)]
    pub disc_resolution: f64,
    pub seeds: Vec<u64>,
    /// Cube side and disc diameter of the virtual samples, m.
    #[serde(default)]
    pub cube_side_m: f64,
    #[serde(default)]
    pub disc_diameter_m: f64,
    pub lab_fingerprint: String,
    pub wall_time_s: f64,
    pub tests_computed: usize,
    /// Tests served from the checkpoint an earlier run left.
    pub tests_reused: usize,
    /// Tests served from this run's own earlier results (stages revisit points).
    #[serde(default)]
    pub tests_repeated: usize,
    pub threads: usize,
    pub command: String,
    /// The Slurm waves the target resolution's tests ran in (`--emit-slurm`); None here.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cluster_waves: Option<usize>,
}

/// Everything in one JSON (curves left in the checkpoint and history).
#[derive(Serialize)]
pub struct Summary<'a> {
    pub run: &'a RunInfo,
    pub lab: &'a MacroProps,
    pub calibration: &'a Calibration,
    /// How well the lab data pin each parameter of the sequence (interval, flag).
    pub identification: &'a [Identification],
}

/// The samples a calibration ran on, for params.json.
pub fn provenance(run: &RunInfo) -> crate::params::Provenance {
    crate::params::Provenance {
        resolution: run.resolution,
        disc_resolution: run.disc_resolution,
        radius_ratio: crate::virtual_lab::spec::PAPER_RADIUS_RATIO,
        genesis_version: crate::virtual_lab::genesis::GENESIS_VERSION,
        cube_side_m: run.cube_side_m,
        disc_diameter_m: run.disc_diameter_m,
        seeds: run.seeds.clone(),
        written_by: run.command.clone(),
    }
}

/// Whether a model value matches a lab value in the acceptance sense:
/// within the model's seed-to-seed std or 5 % of the lab value, whichever is larger.
pub fn accepted(lab: f64, m: &Measured) -> bool {
    (m.value - lab).abs() <= m.std.max(0.05 * lab.abs())
}

fn lab_cell(s: Option<&Stat>, d: usize) -> String {
    match s {
        None => "—".into(),
        Some(s) => match s.std {
            Some(sd) => format!("{:.d$} ± {:.d$}", s.mean, sd, d = d),
            None => format!("{:.d$}", s.mean, d = d),
        },
    }
}

fn model_cells(lab: Option<f64>, m: Option<&Measured>, d: usize) -> [String; 2] {
    match (lab, m) {
        (_, None) => ["—".into(), "".into()],
        (None, Some(m)) => [format!("{:.d$} ± {:.d$}", m.value, m.std, d = d), "".into()],
        (Some(l), Some(m)) => [
            format!("{:.d$} ± {:.d$}", m.value, m.std, d = d),
            format!(
                "{:+.1} %{}",
                100.0 * (m.value - l) / l,
                if accepted(l, m) { " ✓" } else { "" }
            ),
        ],
    }
}

/// The lab-vs-model table (Markdown).
pub fn table_md(lab: &LabData, mac: &MacroProps, cal: &Calibration, run: &RunInfo) -> String {
    let mc = mac.mohr_coulomb.as_ref();
    let c_lab = mc.map(|f| Stat {
        mean: f.cohesion_mpa,
        std: f.cohesion_se_mpa,
        n: f.n,
    });
    let phi_lab = mc.map(|f| Stat {
        mean: f.friction_angle_deg,
        std: f.friction_angle_se_deg,
        n: f.n,
    });
    let pol: Option<&ModelProps> = cal.polished.as_ref().map(|p| &p.1);
    let rows: Vec<(
        &str,
        Option<Stat>,
        fn(&ModelProps) -> Option<Measured>,
        usize,
        (f64, usize),
    )> = vec![
        (
            "UCS (MPa)",
            mac.ucs_mpa.clone(),
            |m| Some(m.ucs_mpa),
            2,
            (paper::MODEL_UCS_MPA, 2),
        ),
        (
            "T, Brazilian (MPa)",
            mac.tensile_mpa.clone(),
            |m| m.tensile_mpa,
            2,
            (paper::MODEL_TENSILE_MPA, 2),
        ),
        (
            "c (MPa)",
            c_lab,
            |m| m.cohesion_mpa,
            2,
            (paper::MODEL_COHESION_MPA, 1),
        ),
        (
            "φ (°)",
            phi_lab,
            |m| m.friction_angle_deg,
            1,
            (paper::MODEL_FRICTION_ANGLE_DEG, 0),
        ),
        (
            "E (GPa)",
            mac.youngs_modulus_gpa.clone(),
            |m| Some(m.youngs_modulus_gpa),
            3,
            (paper::MODEL_E_GPA, 2),
        ),
        (
            "ν",
            mac.poisson_ratio.clone(),
            |m| Some(m.poisson_ratio),
            3,
            (paper::MODEL_POISSON, 2),
        ),
    ];
    let mut s = crate::io::report_header(&run.command, run.wall_time_s);
    s += &format!(
        "# Calibration of `{}` against {}\n\n",
        lab.name, run.lab_file
    );
    s += &format!(
        "Virtual samples: cube side / Dmin = {:.1}{}, {} seeds ({:?}); {} tests run{}{}; wall time {:.0} s on {} threads.\n\n",
        run.resolution,
        if cal.targets.tensile_mpa.is_some() {
            format!(", Brazilian disc D/Dmin = {:.1}", run.disc_resolution)
        } else {
            String::new()
        },
        run.seeds.len(), run.seeds, run.tests_computed,
        if run.tests_reused > 0 {
            format!(", {} taken from the checkpoint an earlier run left (`checkpoint.json`)", run.tests_reused)
        } else {
            String::new()
        },
        if run.tests_repeated > 0 {
            format!(", {} repeats of a test already run served from its result", run.tests_repeated)
        } else {
            String::new()
        },
        run.wall_time_s, run.threads
    );
    if let Some(w) = run.cluster_waves {
        s += &format!("The tests at L/Dmin {} ran on a cluster (`--emit-slurm`) as Slurm array tasks, in {w} wave(s); the wall time is the last driver step's.\n\n", run.resolution);
    }
    if let Some(c) = &cal.correction {
        s += &format!(
            "**Calibrated through L/Dmin {}:** the Yang sequence ran at L/Dmin {} (stages below), its result was corrected to L/Dmin {} by {} from the Jacobian measured at L/Dmin {}, and the model column is the verification at L/Dmin {} on fresh seeds {:?}: {}.\n\n",
            c.coarse_resolution,
            c.coarse_resolution,
            run.resolution,
            match c.steps.len().saturating_sub(1) {
                0 => "no step (the coarse result already held there)".to_string(),
                1 => "one Newton step".to_string(),
                n => format!("a Newton step and {} Broyden step(s)", n - 1),
            },
            c.coarse_resolution,
            run.resolution,
            c.verification_seeds,
            if c.verified_all() {
                "every target met".to_string()
            } else {
                let missed: Vec<&str> = c
                    .rows
                    .iter()
                    .zip(&c.verified_matched)
                    .filter(|(_, &m)| !m)
                    .map(|(r, _)| r.target.quantity.label())
                    .collect();
                format!("**missed {}**", missed.join(", "))
            }
        );
    }
    s += &overridden_md(lab);
    s += &format!(
        "Model family: **{}** (`--model {}`).\n\n",
        cal.family.words(),
        cal.family.id()
    );
    s += &limits_md(cal);
    s += "Model values are the mean over seeds ± the seed-to-seed standard deviation; lab values ± their sample standard deviation (c, φ: ± the regression's standard error). ✓: within the model's seed std or 5 % of the lab value, whichever is larger.\n\n";
    s += "| Property | Lab | Model, σ̄c = τ̄c (paper-style) | Error | Model, polished (σ̄c ≠ τ̄c) | Error | Paper's PFC model |\n|---|---|---|---|---|---|---|\n";
    for (name, l, get, d, (paper, paper_d)) in rows {
        let lv = l.as_ref().map(|x| x.mean);
        let [a, ae] = model_cells(lv, get(&cal.model).as_ref(), d);
        let [b, be] = match pol {
            Some(p) => model_cells(lv, get(p).as_ref(), d),
            None => ["—".into(), "".into()],
        };
        s += &format!(
            "| {name} | {} | {a} | {ae} | {b} | {be} | {paper:.paper_d$} |\n",
            lab_cell(l.as_ref(), d)
        );
    }
    s += "\nThe lab c and φ come from a least-squares regression of σ1 on σ3 over the UCS and triaxial tests (the paper states c = 1.9 MPa, φ = 24° for the same data); the model's from the same regression over its virtual UCS and triaxial tests at the lab confinements.\n\n";
    s += "## Micro-parameters\n\n| Parameter | Paper-style | Polished | Paper's Table 4 |\n|---|---|---|---|\n";
    let paper = MicroParams::paper_table4();
    let pp = cal.polished.as_ref().map(|p| &p.0);
    let prow = |name: &str, f: fn(&MicroParams) -> f64, d: usize| -> String {
        format!(
            "| {name} | {:.d$} | {} | {:.d$} |\n",
            f(&cal.params),
            pp.map_or("—".into(), |p| format!("{:.d$}", f(p), d = d)),
            f(&paper),
            d = d
        )
    };
    s += &prow("Ec = Ēc (GPa)", |p| p.contact_modulus_pa / 1e9, 3);
    s += &prow("kr = k̄r", |p| p.contact_stiffness_ratio, 3);
    s += &prow("μ", |p| p.friction, 3);
    if cal.params.rolling_resistance > 0.0 || pp.is_some_and(|p| p.rolling_resistance > 0.0) {
        s += &prow("μr (rolling resistance)", |p| p.rolling_resistance, 3);
    }
    s += &prow("σ̄c mean (MPa)", |p| p.bond_tensile_mean_pa / 1e6, 3);
    s += &prow("τ̄c mean (MPa)", |p| p.bond_shear_mean_pa / 1e6, 3);
    s += &prow(
        "strength std (% of mean)",
        |p| 100.0 * p.bond_tensile_std_pa / p.bond_tensile_mean_pa,
        0,
    );
    s += &format!(
        "\nThe paper's values are for L/Dmin ≈ 59 (103,663 balls); micro-parameters of bonded-particle models depend on the resolution, so these hold for L/Dmin = {:.1}.\n\n",
        run.resolution
    );
    s += &match &cal.correction {
        Some(c) => format!("## Stages (at L/Dmin {})\n\n", c.coarse_resolution),
        None => "## Stages\n\n".to_string(),
    };
    s += "| Stage | Knob | Value | Target | Achieved (± seed std) | Matched | Evaluations | Note |\n|---|---|---|---|---|---|---|---|\n";
    for st in &cal.stages {
        s += &format!(
            "| {} | {} | {:.4} | {:.4} | {:.4} ± {:.4} | {} | {} | {} |\n",
            st.stage,
            st.knob.label(),
            st.value,
            st.target,
            st.achieved.value,
            st.achieved.std,
            if st.matched { "yes" } else { "no" },
            st.probes.len(),
            st.note
        );
    }
    if let Some(c) = &cal.correction {
        s += &correction_md(c, run.resolution);
    }
    let how = match &cal.correction {
        Some(c) => format!(
            "the correction's Jacobian at L/Dmin {}",
            c.coarse_resolution
        ),
        None => "the stage's probes".to_string(),
    };
    s += &identification_md(&identification(cal), &how);
    if !cal.sequence_note.is_empty() {
        s += &format!("\nSequence: {}\n", cal.sequence_note);
    }
    s += &format!("\nPolish: {}\n", cal.polish_note);
    if !mac.tensile_mismatches().is_empty() {
        s += "\nWarning: reported Brazilian σt disagree with 2P/(πDt) by more than 2 % for: ";
        s += &mac
            .tensile_mismatches()
            .iter()
            .map(|c| c.id.clone())
            .collect::<Vec<_>>()
            .join(", ");
        s += "\n";
    }
    s += "\nFiles: `params.json` (paper-style, loadable by `rockfit simulate --params` and `rockfit campaign`), ";
    if cal.polished.is_some() {
        s += "`params_polished.json`, ";
    }
    s += "`summary.json`, `history.csv`/`history.json` (every evaluation), `checkpoint.json` (every virtual test; re-running resumes from it), `sigma1_sigma3.svg`, `stress_strain.svg`.\n";
    s
}

/// The family's limits the calibration ran into, before the table they explain.
fn limits_md(cal: &Calibration) -> String {
    if cal.limits.is_empty() && cal.polished_limits.is_empty() {
        return "Limits: no fitted parameter ended on its search bound and every stage of the sequence matched.\n\n".into();
    }
    let mut s = String::from("**Limits of the family reached:**\n\n");
    for (which, ls) in [
        ("paper-style", &cal.limits),
        ("polished", &cal.polished_limits),
    ] {
        for l in ls.iter() {
            s += &format!(
                "- {which}: {} = {:.4}, {} ({:.4}). {}.\n",
                l.label, l.value, l.kind, l.bound, l.meaning
            );
        }
    }
    s + "\n"
}

/// Each knob's identification: at the corrected resolution from the correction's Jacobian,
/// else from the stages' probes.
fn identification(cal: &Calibration) -> Vec<Identification> {
    match &cal.correction {
        Some(c) => c.identification(),
        None => identify_all(&cal.stages),
    }
}

/// The correction from the coarse resolution: the Jacobian, each step, the verification.
fn correction_md(c: &Correction, fine: f64) -> String {
    let mut s = format!(
        "\n## Correction from L/Dmin {} to L/Dmin {fine}\n\nJacobian at L/Dmin {} (the coarse result and one probe per knob, its value × e^{}; E, UCS and T in ln, so 1 means proportional):\n\n| ∂ / ∂ln |",
        c.coarse_resolution, c.coarse_resolution, super::multires::PROBE_LN_STEP
    );
    for r in &c.rows {
        s += &format!(" {} |", r.knob.label());
    }
    s += &format!("\n|---|{}\n", "---|".repeat(c.rows.len()));
    for (r, row) in c.rows.iter().zip(&c.jacobian) {
        s += &format!("| {} |", r.target.quantity.label());
        for v in row {
            s += &format!(" {v:+.3} |");
        }
        s += "\n";
    }
    s += "\nSteps (the calibration's seeds; ✓ within the stage's band):\n\n| Point | L/Dmin |";
    for r in &c.rows {
        s += &format!(" {} |", r.knob.label());
    }
    for r in &c.rows {
        s += &format!(
            " {} (target {:.4}) |",
            r.target.quantity.label(),
            r.target.value
        );
    }
    s += &format!("\n|---|---|{}\n", "---|".repeat(2 * c.rows.len()));
    let line = |name: &str, res: f64, st: &super::multires::Step| {
        let mut l = format!("| {name} | {res} |");
        for v in &st.knobs {
            l += &format!(" {v:.4} |");
        }
        for (m, ok) in st.measured.iter().zip(&st.matched) {
            l += &format!(
                " {:.4} ± {:.4}{} |",
                m.value,
                m.std,
                if *ok { " ✓" } else { "" }
            );
        }
        l + "\n"
    };
    s += &line("coarse result", c.coarse_resolution, &c.coarse);
    for (k, st) in c.steps.iter().enumerate() {
        let name = if k == 0 {
            "coarse result".to_string()
        } else {
            format!("step {k}")
        };
        s += &line(&name, fine, st);
    }
    if !c.held.is_empty() {
        s += &format!(
            "\nHeld on a search bound in the last step (its own target given up): {}.\n",
            c.held.join(", ")
        );
    }
    s += &format!(
        "\nVerification at L/Dmin {fine} on fresh seeds {:?} (each target measured as its stage measures it: E and ν with unbreakable bonds; the table above holds every check test on the same seeds). Met: within the tolerance ({:.0} %) widened by the fresh seeds' standard error.\n\n| Target | Value | Verified (± seed std) | Off | Standard error | Met |\n|---|---|---|---|---|---|\n",
        c.verification_seeds,
        100.0 * c.rows.first().map_or(0.0, |r| r.target.rel_tol)
    );
    for ((r, m), ok) in c.rows.iter().zip(&c.verified).zip(&c.verified_matched) {
        let t = r.target.value;
        s += &format!(
            "| {} | {t:.4} | {:.4} ± {:.4} | {:+.1} % | {:.1} % | {} |\n",
            r.target.quantity.label(),
            m.value,
            m.std,
            100.0 * (m.value - t) / t,
            100.0 * m.sem / t.abs(),
            if *ok { "yes" } else { "**no**" }
        );
    }
    s
}

/// How well the lab data pin each parameter: interval and flag per knob.
fn identification_md(ids: &[Identification], how: &str) -> String {
    if ids.is_empty() {
        return String::new();
    }
    let mut s = format!(
        "\n## Identification\n\nEach parameter is known to ± (seed standard error of its property) / (the property's sensitivity to it, from {how}); wider than {:.0} % of the value, it is not identified by the lab data.\n\n| Knob | Value | Sensitivity | Interval | Identified |\n|---|---|---|---|---|\n",
        100.0 * MAX_REL_HALF_WIDTH
    );
    for i in ids {
        s += &format!(
            "| {} | {:.4} | {} | ± {:.4} | {} |\n",
            i.knob.label(),
            i.value,
            i.sensitivity
                .map_or("not measured".into(), |k| format!("{k:.4}")),
            i.half_width,
            if i.identified { "yes" } else { "**no**" }
        );
    }
    s
}

/// The plausibility checks of the lab file run with anyway (`--allow-implausible`), as a
/// warning paragraph; empty when there are none.
pub fn overridden_md(lab: &LabData) -> String {
    if lab.overridden.is_empty() {
        return String::new();
    }
    let mut s = "**Implausible lab values, run with `--allow-implausible`:** the lab file holds values outside the ranges of rock (lab_data/README.md, \"Plausible ranges\"); the results rest on them.\n\n".to_string();
    for f in &lab.overridden {
        s += &format!("- {f}\n");
    }
    s + "\n"
}

/// Every file a calibration writes into its folder (checked before it starts).
pub const REPORT_FILES: &[&str] = &[
    "checkpoint.json",
    "params.json",
    "params_polished.json",
    "summary.json",
    "history.json",
    "history.csv",
    "table.md",
    "sigma1_sigma3.svg",
    "stress_strain.svg",
];

/// Write every output file.
pub fn write_report(
    dir: &Path,
    lab: &LabData,
    mac: &MacroProps,
    cal: &Calibration,
    history: &[EvalRecord],
    run: &RunInfo,
) -> Result<()> {
    // Both files say which samples they hold for (`simulate` and `campaign` default to it).
    let stamp = |p: &crate::params::MicroParams| crate::params::MicroParams {
        provenance: Some(provenance(run)),
        ..p.clone()
    };
    crate::io::write_json(&dir.join("params.json"), &stamp(&cal.params))?;
    if let Some((p, _)) = &cal.polished {
        crate::io::write_json(&dir.join("params_polished.json"), &stamp(p))?;
    }
    crate::io::write_json(
        &dir.join("summary.json"),
        &Summary {
            run,
            lab: mac,
            calibration: cal,
            identification: &identification(cal),
        },
    )?;
    crate::io::write_json(&dir.join("history.json"), &history)?;
    crate::io::write_atomic(
        &dir.join("history.csv"),
        History::to_csv(history).as_bytes(),
    )?;
    crate::io::write_atomic(
        &dir.join("table.md"),
        table_md(lab, mac, cal, run).as_bytes(),
    )?;
    super::plots::write_sigma1_sigma3_svg(&dir.join("sigma1_sigma3.svg"), lab, cal)?;
    super::plots::write_stress_strain_svg(&dir.join("stress_strain.svg"), lab, mac, cal)?;
    Ok(())
}

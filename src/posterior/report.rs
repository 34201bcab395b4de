//! The posterior's files: samples.csv (draws with their weights), posterior.json (summary,
//! emulator checks, design, verification, the base params the knobs move), corner.svg and
//! README.md, whose prose is computed from the numbers.

use std::fmt::Write;
use std::path::Path;

use anyhow::Result;

use super::pipeline::Posterior;
use super::summary::{lab_in_band, Summary};

/// What the command tells the report about its run.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RunInfo {
    pub command: String,
    pub wall_time_s: f64,
    pub lab_file: String,
    pub params_file: String,
    pub resolution: f64,
    pub seeds: Vec<u64>,
    pub tests_computed: usize,
    pub tests_reused: usize,
    pub threads: usize,
    /// Where this run's settings differ from the calibration's (said in the report's first lines).
    pub notes: Vec<String>,
    /// The calibration's identification intervals of the knobs, at the same point.
    #[serde(default)]
    pub calibration_intervals: Vec<CalibrationInterval>,
}

/// One knob's interval from the calibration's identification (summary.json beside the
/// params): value ± (seed standard error of its property) / (sensitivity).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CalibrationInterval {
    /// The posterior axis's knob id.
    pub knob: String,
    pub lo: f64,
    pub hi: f64,
    pub identified: bool,
}

/// The identification entries of a calibration's summary.json that speak of the posterior's
/// knobs at their calibrated values (a tied σ̄c = τ̄c speaks of both; entries of another
/// point, such as the polish's, are left out).
pub fn calibration_intervals(
    summary: &serde_json::Value,
    axes: &[super::design::Axis],
) -> Vec<CalibrationInterval> {
    let Some(ids) = summary["identification"].as_array() else {
        return Vec::new();
    };
    axes.iter()
        .filter_map(|a| {
            let k = a.knob.id.as_str();
            ids.iter().find_map(|e| {
                let id = e["knob"].as_str()?;
                let same_knob = id == k
                    || (id == "bond_strength"
                        && matches!(k, "tensile_strength" | "shear_strength"));
                let v = e["value"].as_f64()?;
                let h = e["half_width"].as_f64()?;
                (same_knob && (v - a.point).abs() <= 1e-9 * a.point.abs().max(1e-300)).then(|| {
                    CalibrationInterval {
                        knob: k.to_string(),
                        lo: v - h,
                        hi: v + h,
                        identified: e["identified"].as_bool().unwrap_or(false),
                    }
                })
            })
        })
        .collect()
}

pub(crate) fn sig(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a >= 100.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.4}")
    }
}

/// The draws in the knobs' units, each with weight 1/N (ensemble MCMC draws are equally
/// weighted) and its log posterior density.
pub fn samples_csv(p: &Posterior) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["draw".to_string(), "weight".to_string()];
    header.extend(p.axes.iter().map(|a| a.knob.id.to_string()));
    header.push("log_posterior".into());
    w.write_record(&header).expect("writing to memory");
    let wt = 1.0 / p.chain.samples.len().max(1) as f64;
    for (i, (u, lp)) in p.chain.samples.iter().zip(&p.chain.log_p).enumerate() {
        let mut row = vec![i.to_string(), format!("{wt:e}")];
        row.extend(p.axes.iter().zip(u).map(|(a, x)| a.value(*x).to_string()));
        row.push(lp.to_string());
        w.write_record(&row).expect("writing to memory");
    }
    String::from_utf8(w.into_inner().expect("writing to memory")).expect("UTF-8 fields")
}

pub fn readme(p: &Posterior, sum: &Summary, run: &RunInfo) -> String {
    let mut s = crate::io::report_header(&run.command, run.wall_time_s);
    let st = &p.settings;
    writeln!(s, "# Posterior over the micro-parameters\n").unwrap();
    for n in &run.notes {
        writeln!(s, "**{n}**\n").unwrap();
    }
    writeln!(
        s,
        "Lab file `{}`, calibrated point `{}`; DEM at L/Dmin {}, {} seed(s) per evaluation ({:?}), {} thread(s). \
         {} DEM evaluations: the calibrated point, {} Latin-hypercube design points, {} refinement points where the first posterior lay, {} verification draws \
         ({} tests computed, {} from the checkpoint). The prior is log-uniform on each knob's box; {} draws from {} walkers (acceptance {:.2}).\n",
        run.lab_file, run.params_file, run.resolution, run.seeds.len(), run.seeds, run.threads,
        sum.dem_evaluations, st.design, st.refine, p.verified.len(),
        run.tests_computed, run.tests_reused, sum.draws, st.walkers, sum.acceptance
    )
    .unwrap();
    if !p.skipped.is_empty() {
        writeln!(
            s,
            "Skipped {} design point(s) whose responses could not be read: {}.\n",
            p.skipped.len(),
            p.skipped.join("; ")
        )
        .unwrap();
    }
    let ident: Vec<&str> = sum
        .marginals
        .iter()
        .filter(|m| m.identified)
        .map(|m| m.label.as_str())
        .collect();
    let not: Vec<&str> = sum
        .marginals
        .iter()
        .filter(|m| !m.identified)
        .map(|m| m.label.as_str())
        .collect();
    writeln!(
        s,
        "The lab data identify {} of the {} knobs ({}); {} {} not identified: {} 90 % interval keeps at least {:.0} % of the prior's width in log space.\n",
        ident.len(), sum.marginals.len(),
        if ident.is_empty() { "none".to_string() } else { ident.join(", ") },
        if not.is_empty() { "none".into() } else { not.join(", ") },
        if not.len() == 1 { "is" } else { "are" },
        if not.len() == 1 { "its" } else { "each one's" },
        super::summary::NOT_IDENTIFIED_FRACTION * 100.0
    )
    .unwrap();
    writeln!(s, "## Knobs: calibrated value and 90 % credible interval\n").unwrap();
    writeln!(s, "| knob | calibrated | median | 90 % interval | prior 90 % | width / prior's | identified | calibrated inside |").unwrap();
    writeln!(s, "|---|---|---|---|---|---|---|---|").unwrap();
    for m in &sum.marginals {
        writeln!(
            s,
            "| {} | {} | {} | {} – {} | {} – {} | {:.2} | {} | {} |",
            m.label,
            sig(m.point),
            sig(m.median),
            sig(m.q05),
            sig(m.q95),
            sig(m.prior_q05),
            sig(m.prior_q95),
            m.width_ratio,
            if m.identified { "yes" } else { "**no**" },
            if m.point_inside { "yes" } else { "no" }
        )
        .unwrap();
    }
    if !run.calibration_intervals.is_empty() {
        mode_against_calibration(&mut s, sum, &run.calibration_intervals);
    }
    writeln!(s, "\n## Posterior correlations (log knob values)\n").unwrap();
    write!(s, "| |").unwrap();
    for m in &sum.marginals {
        write!(s, " {} |", m.label).unwrap();
    }
    writeln!(s, "\n|---|{}", "---|".repeat(sum.marginals.len())).unwrap();
    for (m, row) in sum.marginals.iter().zip(&sum.correlations) {
        write!(s, "| {} |", m.label).unwrap();
        for c in row {
            write!(s, " {c:+.2} |").unwrap();
        }
        writeln!(s).unwrap();
    }
    let d = sum.marginals.len();
    let mut strong = Vec::new();
    for i in 0..d {
        for j in i + 1..d {
            let c = sum.correlations[i][j];
            if c.abs() >= 0.5 {
                strong.push(format!(
                    "{} with {} ({c:+.2})",
                    sum.marginals[i].label, sum.marginals[j].label
                ));
            }
        }
    }
    writeln!(
        s,
        "\n{}\n",
        if strong.is_empty() {
            "No pair of knobs correlates by |ρ| ≥ 0.5: none trades off strongly against another."
                .to_string()
        } else {
            format!("Knobs that trade off (|ρ| ≥ 0.5): {}.", strong.join("; "))
        }
    )
    .unwrap();
    writeln!(s, "## Posterior-predictive bands against the lab\n").unwrap();
    writeln!(s, "The band is the {}-seed model mean's 5–95 % range over the draws (emulator variance and seed scatter included); the emulator's leave-one-out error on the design, and the share of DEM-verified draws inside its 90 % band, say how far to trust it.\n", p.n_seeds).unwrap();
    writeln!(s, "| observation | lab ± s.d. | 5 % | median | 95 % | lab inside | emulator LOO RMS (coverage 90 %) | DEM-verified inside 90 % |").unwrap();
    writeln!(s, "|---|---|---|---|---|---|---|---|").unwrap();
    for b in &sum.bands {
        writeln!(
            s,
            "| {} | {} ± {} | {} | {} | {} | {} | {:.3} ({:.0} %) | {} |",
            b.label,
            sig(b.lab),
            sig(b.lab_sd),
            sig(b.q05),
            sig(b.median),
            sig(b.q95),
            if lab_in_band(b) { "yes" } else { "**no**" },
            b.loo_rmse,
            b.loo_coverage_90 * 100.0,
            b.verified_coverage_90.map_or("–".into(), |c| format!(
                "{:.0} % of {}",
                c * 100.0,
                p.verified.len()
            ))
        )
        .unwrap();
    }
    writeln!(s, "\nLOO errors are in the emulated space: ln units (≈ relative error) for UCS, T, c and E; degrees for φ; absolute for ν. The likelihood per observation is Gaussian with variance lab s.d.² (the diagnosis's noise model) + the model's seed scatter of a {}-seed mean + the emulator's variance; c and φ are read off the same peaks as UCS, so the three are not independent and the posterior is somewhat too narrow in strength.\n", p.n_seeds).unwrap();
    writeln!(s, "Files: `samples.csv` (draws, weights, log posterior), `corner.svg` (marginals and pairs), `posterior.json` (all numbers), `checkpoint.json` (every DEM test; a rerun resumes from it).").unwrap();
    s
}

fn mode_against_calibration(s: &mut String, sum: &Summary, ci: &[CalibrationInterval]) {
    writeln!(
        s,
        "\n## Posterior mode against the calibration's identification interval\n"
    )
    .unwrap();
    writeln!(s, "The calibration reports each knob as known to ± (seed standard error of its property) / (the property's sensitivity to it). That interval holds the model's seed scatter only, not the lab's, so it can be far narrower than a credible interval.\n").unwrap();
    writeln!(s, "| knob | calibrated | calibration's interval | identified there | posterior mode | mode inside |").unwrap();
    writeln!(s, "|---|---|---|---|---|---|").unwrap();
    let mut inside = Vec::new();
    let mut outside = Vec::new();
    for c in ci {
        let Some(m) = sum.marginals.iter().find(|m| m.knob == c.knob) else {
            continue;
        };
        let ok = (c.lo..=c.hi).contains(&m.mode);
        if ok { &mut inside } else { &mut outside }.push(m.label.clone());
        writeln!(
            s,
            "| {} | {} | {} – {} | {} | {} | {} |",
            m.label,
            sig(m.point),
            sig(c.lo),
            sig(c.hi),
            if c.identified { "yes" } else { "no" },
            sig(m.mode),
            if ok { "yes" } else { "**no**" }
        )
        .unwrap();
    }
    writeln!(
        s,
        "\nThe mode lies inside the calibration's interval for {} of {} knobs{}{}.",
        inside.len(),
        inside.len() + outside.len(),
        if inside.is_empty() {
            String::new()
        } else {
            format!(" ({})", inside.join(", "))
        },
        if outside.is_empty() {
            String::new()
        } else {
            format!("; outside for {}", outside.join(", "))
        }
    )
    .unwrap();
}

/// Write every file into `dir` (each atomically).
pub fn write(dir: &Path, p: &Posterior, sum: &Summary, run: &RunInfo) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    crate::io::write_atomic(&dir.join("samples.csv"), samples_csv(p).as_bytes())?;
    super::plot::write_corner_svg(&dir.join("corner.svg"), p)?;
    crate::io::write_json(
        &dir.join("posterior.json"),
        &serde_json::json!({
            "summary": sum,
            "settings": p.settings,
            "axes": p.axes,
            // the draws' other fields, so `campaign --posterior` needs no second file
            "base_params": p.base,
            "lab": p.lab,
            "model_var_of_mean": p.model_var,
            "emulator_loo": p.loo,
            "design": p.design,
            "skipped": p.skipped,
            "verified": p.verified,
            "run": run,
        }),
    )?;
    crate::io::write_atomic(&dir.join("README.md"), readme(p, sum, run).as_bytes())?;
    Ok(())
}

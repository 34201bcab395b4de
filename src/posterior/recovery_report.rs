//! The recovery study's files: README.md (its verdict computed from the table), cases.csv
//! (a row per case and knob), recovery.json and each case's synthetic lab file.

use std::fmt::Write;
use std::path::Path;

use anyhow::Result;

use super::recovery::{Study, REQUIRED_COVERAGE, TRUTH_MARGIN};
use super::report::{sig, RunInfo};
use super::Settings;

fn pct(v: f64) -> String {
    format!("{:.1} %", 100.0 * v)
}

fn join(v: &[String]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

pub fn readme(st: &Study, s: &Settings, span: f64, run: &RunInfo) -> String {
    let n = st.cases.len();
    let mut out = crate::io::report_header(&run.command, run.wall_time_s);
    writeln!(out, "# Posterior recovery: {n} synthetic lab files\n").unwrap();
    let sc = &st.scatter;
    writeln!(
        out,
        "Each case is a lab file with the rows of `{}`, made by the engine at L/Dmin {} at knobs drawn by a Latin hypercube from the middle of the prior box (unit coordinates {:.2}–{:.2}), every specimen on a sample seed of its own (case i from seed {} + 100 (i − 1)), so the file's scatter holds the model's seed scatter as a real file holds the rock's. On top, each value is its specimen's times (1 + COV·z), the real file's own scatter where it has one: COV {} for compression peaks, {} for T; E and ν are the UCS specimens' mean, times (1 + {}·z) and + {:.3}·z. \
         The posterior then runs on each file around the same calibrated point `{}` (prior ×/÷ {span}; the calibrated point, {} design points, {} refinement and {} verification evaluations on seeds {:?}). The design is the same for every case, so it is computed once; {} DEM tests computed, {} taken from the checkpoint, {} thread(s).\n",
        run.lab_file,
        run.resolution,
        TRUTH_MARGIN,
        1.0 - TRUTH_MARGIN,
        super::recovery::LAB_SEED,
        pct(sc.strength_cov),
        pct(sc.tensile_cov),
        pct(sc.youngs_modulus_cov),
        sc.poisson_sd,
        run.params_file,
        s.design,
        s.refine,
        s.verify,
        run.seeds,
        run.tests_computed,
        run.tests_reused,
        run.threads
    )
    .unwrap();
    let need = (REQUIRED_COVERAGE * n as f64).ceil() as usize;
    let spare = n - need;
    let ident: Vec<_> = st.knobs.iter().filter(|k| k.identified_by_data).collect();
    let covered: Vec<String> = ident
        .iter()
        .map(|k| format!("{} {} of {n}", k.label, k.covered_in))
        .collect();
    let not: Vec<String> = st
        .knobs
        .iter()
        .filter(|k| !k.identified_by_data)
        .map(|k| {
            format!(
                "{} (identified in {} of {n}{}; median width {:.2} of the prior's)",
                k.label,
                k.identified_in,
                match k.false_precision_in {
                    0 => String::new(),
                    f => format!(", {f} of them narrow and missing the truth"),
                },
                k.median_width_ratio
            )
        })
        .collect();
    let failing: Vec<String> = st
        .knobs
        .iter()
        .filter(|k| !k.passes)
        .map(|k| k.label.clone())
        .collect();
    writeln!(
        out,
        "**{}** The data identify {} of the {} knobs (identified in at least half the cases); their truths lie inside the 90 % interval in: {} (the bar: {need} of {n}). The others are reported as not identified, with a wide posterior: {} (the bar: a narrow interval that misses the truth in at most {spare} of {n}).{}\n",
        if st.accepted() { "Recovered." } else { "Not recovered." },
        ident.len(),
        st.knobs.len(),
        join(&covered),
        join(&not),
        if failing.is_empty() { String::new() } else { format!(" Below the bar: {}.", failing.join(", ")) }
    )
    .unwrap();
    writeln!(out, "## Per knob\n").unwrap();
    writeln!(out, "| knob | identified in | truth inside 90 % | narrow and missing the truth | median width / prior's | the data identify it | meets its bar |").unwrap();
    writeln!(out, "|---|---|---|---|---|---|---|").unwrap();
    for k in &st.knobs {
        writeln!(
            out,
            "| {} | {} of {n} | {} of {n} | {} of {n} | {:.2} | {} | {} |",
            k.label,
            k.identified_in,
            k.covered_in,
            k.false_precision_in,
            k.median_width_ratio,
            if k.identified_by_data { "yes" } else { "no" },
            if k.passes { "yes" } else { "**no**" }
        )
        .unwrap();
    }
    writeln!(
        out,
        "\n## Per case: truth and 90 % interval\n\n✓ the interval holds the truth, ✗ it does not; (n.i.) not identified in that case. \"Lab in band\": lab observations inside their posterior-predictive band widened by the lab scatter.\n"
    )
    .unwrap();
    write!(out, "| case | lab seeds |").unwrap();
    for a in &st.axes {
        write!(out, " {} |", a.knob.label()).unwrap();
    }
    writeln!(out, " lab in band | acceptance |").unwrap();
    writeln!(out, "|---|---|{}---|---|", "---|".repeat(st.axes.len())).unwrap();
    for c in &st.cases {
        let seeds = match (c.lab_seeds.iter().min(), c.lab_seeds.iter().max()) {
            (Some(a), Some(b)) => format!("{} of {a}–{b}", c.lab_seeds.len()),
            _ => "–".into(),
        };
        write!(out, "| {} | {seeds} |", c.case).unwrap();
        for ((m, t), ok) in c.marginals.iter().zip(&c.truth).zip(&c.covered) {
            write!(
                out,
                " {} {} [{}, {}]{} |",
                if *ok { "✓" } else { "✗" },
                sig(*t),
                sig(m.q05),
                sig(m.q95),
                if m.identified { "" } else { " (n.i.)" }
            )
            .unwrap();
        }
        writeln!(
            out,
            " {} of {} | {:.2} |",
            c.bands_holding_lab, c.bands, c.acceptance
        )
        .unwrap();
    }
    writeln!(
        out,
        "\nFiles: `cases.csv` (a row per case and knob: truth, median, interval, mode, identified, covered), `recovery.json` (all numbers), `labs/` (each case's synthetic lab file, readable by every command), `checkpoint.json` (every DEM test; a rerun resumes from it)."
    )
    .unwrap();
    out
}

pub fn cases_csv(st: &Study) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "case",
        "knob",
        "truth",
        "median",
        "q05",
        "q95",
        "mode",
        "width_ratio",
        "identified",
        "covered",
    ])?;
    for c in &st.cases {
        for (j, m) in c.marginals.iter().enumerate() {
            w.write_record([
                c.case.to_string(),
                m.knob.clone(),
                c.truth[j].to_string(),
                m.median.to_string(),
                m.q05.to_string(),
                m.q95.to_string(),
                m.mode.to_string(),
                m.width_ratio.to_string(),
                m.identified.to_string(),
                c.covered[j].to_string(),
            ])?;
        }
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

pub fn write(dir: &Path, st: &Study, s: &Settings, span: f64, run: &RunInfo) -> Result<()> {
    std::fs::create_dir_all(dir.join("labs"))?;
    for c in &st.cases {
        crate::io::write_atomic(
            &dir.join("labs").join(format!("case_{:02}.csv", c.case)),
            c.lab_csv.as_bytes(),
        )?;
    }
    crate::io::write_atomic(&dir.join("cases.csv"), cases_csv(st)?.as_bytes())?;
    crate::io::write_json(
        &dir.join("recovery.json"),
        &serde_json::json!({ "study": st, "settings": s, "span": span, "run": run }),
    )?;
    crate::io::write_atomic(&dir.join("README.md"), readme(st, s, span, run).as_bytes())?;
    Ok(())
}

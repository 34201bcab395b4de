//! The stability studies in reports: their Markdown section, the leave-one-out table
//! of a cross-rock comparison, and the fit report with the stability results added
//! (`criteria` writes fits; this layer, above it, adds what it studied).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;

use super::StabilityReport;
use crate::criteria::report::{f3, write_fit_report};
use crate::criteria::{CriterionKind, FitMode, FitSet, StressTable};
use crate::io::write_json;

/// `criteria`'s fit report with the stability section appended and `stability.json`
/// beside it, when there is a study.
pub fn write_fit_report_with_stability(
    dir: &Path,
    name: &str,
    table: &StressTable,
    fits: &FitSet,
    stability: Option<&StabilityReport>,
    header: &str,
) -> Result<()> {
    if let Some(s) = stability {
        write_json(&dir.join("stability.json"), s)?;
    }
    let appendix = stability.map(markdown).unwrap_or_default();
    write_fit_report(dir, name, table, fits, header, &appendix)
}

/// Leave-one-out prediction RMSE per criterion and data set (empty without any study).
pub fn leave_one_out_table(sets: &[(String, Option<&StabilityReport>)]) -> String {
    let kinds = CriterionKind::ALL;
    let mut s = String::new();
    if sets.iter().any(|x| x.1.is_some()) {
        let _ = writeln!(s, "\nLeave-one-out prediction RMSE (MPa, direct mode):\n");
        let _ = write!(s, "| criterion |");
        for (n, _) in sets {
            let _ = write!(s, " {n} |");
        }
        let _ = write!(s, "\n|---|");
        for _ in sets {
            s.push_str("---:|");
        }
        s.push('\n');
        for k in kinds {
            let _ = write!(s, "| {} |", k.label());
            for (_, st) in sets {
                let v = st.as_ref().map_or(f64::NAN, |st| {
                    StabilityReport::cv_rmse(&st.leave_one_out, k, FitMode::Direct)
                });
                let _ = write!(s, " {} |", f3(v));
            }
            s.push('\n');
        }
    }
    s
}

/// The stability section of a report (in `rockfit fit`'s README and `rockfit stability`'s STABILITY.md).
pub fn markdown(st: &StabilityReport) -> String {
    let mut s = String::new();
    let o = &st.options;
    let _ = writeln!(s, "\n## Stability\n");
    let _ = writeln!(
        s,
        "Refits use a {n}×{n} (c, φ) grid, {b} β values and {st_} Nelder–Mead starts; seed {seed}.\n",
        n = o.fit.grid_n,
        b = o.fit.beta_n,
        st_ = o.fit.starts,
        seed = o.seed
    );
    let _ = writeln!(
        s,
        "### Limited data (the paper's study)\n\nFitted on the lowest {} σ2 of each σ3 level ({} of {} points); \
         fit RMSE on those, prediction RMSE on all points (MPa).\n",
        o.limited_lowest,
        st.limited.rows.len(),
        st.n_points
    );
    let _ = writeln!(
        s,
        "| criterion | fit paper | predict paper | fit direct | predict direct |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|");
    for k in CriterionKind::ALL {
        let g = |m: FitMode| {
            st.limited
                .fits
                .iter()
                .find(|f| f.criterion == k && f.mode == m)
        };
        if g(FitMode::Direct).is_none() && g(FitMode::Paper).is_none() {
            continue;
        }
        let v = |m: FitMode, pred: bool| {
            f3(g(m).map_or(f64::NAN, |f| {
                if pred {
                    f.predict_rmse_mpa
                } else {
                    f.fit_rmse_mpa
                }
            }))
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            k.label(),
            v(FitMode::Paper, false),
            v(FitMode::Paper, true),
            v(FitMode::Direct, false),
            v(FitMode::Direct, true)
        );
    }
    let _ = writeln!(s, "\n### Predictive error and ranking (direct mode)\n");
    let by = st
        .ranking
        .first()
        .map_or("–".to_string(), |r| r.ranked_by.clone());
    let _ = writeln!(s, "Pooled prediction RMSE (MPa) on held-out points; ranked by {by}. *fit rank* is the order by fit RMSE alone.\n");
    let _ = writeln!(s, "| rank | criterion | fit RMSE | leave-one-out | {}-fold | leave-one-σ3-level-out | fit rank |", o.k_folds);
    let _ = writeln!(s, "|---:|---|---:|---:|---:|---:|---:|");
    for r in &st.ranking {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.rank,
            r.criterion.label(),
            f3(r.fit_rmse_mpa),
            f3(r.leave_one_out_rmse_mpa),
            f3(r.k_fold_rmse_mpa),
            f3(r.leave_level_out_rmse_mpa),
            r.fit_rank
        );
    }
    let pflag: usize = st
        .leave_level_out
        .iter()
        .chain(&st.leave_one_out)
        .chain(&st.k_fold)
        .filter(|c| c.mode == FitMode::Direct)
        .map(|c| c.n_flagged)
        .sum();
    if pflag > 0 {
        let _ = writeln!(s, "\n{pflag} held-out predictions (all studies, direct mode) were flagged (no σ1 ≥ σ2; predicted σ2).");
    }
    if !st.bootstrap.is_empty() {
        let _ = writeln!(
            s,
            "\n### Bootstrap ({} resamples, 95 % percentile intervals, direct fits)\n",
            o.bootstrap
        );
        let _ = writeln!(
            s,
            "| criterion | parameter | estimate | median | 2.5 % | 97.5 % |"
        );
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|");
        for p in &st.bootstrap {
            let unit = if p.unit.is_empty() {
                String::new()
            } else {
                format!(" ({})", p.unit)
            };
            let _ = writeln!(
                s,
                "| {} | {}{} | {} | {} | {} | {} |",
                p.criterion.label(),
                p.name,
                unit,
                f3(p.estimate),
                f3(p.median),
                f3(p.lo_2_5),
                f3(p.hi_97_5)
            );
        }
    }
    for n in &st.notes {
        let _ = writeln!(s, "\nNote: {n}");
    }
    s
}

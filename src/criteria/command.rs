//! What `rockfit fit` and `rockfit stability` share over criteria types (both commands live
//! in `stability`, the layer that runs fits and studies together): criterion names, the
//! study options' bounds, reading a table with its warnings, the CSV files of a folder.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};

use super::{CriterionKind, ReadOptions, Sigma2BelowSigma3, StressTable};

/// Criteria named on the command line (all when empty).
pub fn parse_kinds(names: &[String]) -> Result<Vec<CriterionKind>> {
    if names.is_empty() {
        return Ok(CriterionKind::ALL.to_vec());
    }
    let kinds: Vec<CriterionKind> = names
        .iter()
        .map(|n| {
            CriterionKind::from_slug(n.trim()).with_context(|| {
                let all: Vec<&str> = CriterionKind::ALL.iter().map(|k| k.slug()).collect();
                format!(
                    "--criteria: unknown criterion `{n}` (known: {})",
                    all.join(", ")
                )
            })
        })
        .collect::<Result<_>>()?;
    for (i, k) in kinds.iter().enumerate() {
        if kinds[..i].contains(k) {
            bail!(
                "--criteria: `{}` is listed twice (each criterion is fitted once)",
                k.slug()
            );
        }
    }
    Ok(kinds)
}

/// Largest (c, φ) grid per axis: --grid N evaluates every criterion N² times per fit.
pub const MAX_GRID: usize = 500;

/// Read a table, printing its warnings to stderr.
pub fn read_table(path: &std::path::Path, policy: Sigma2BelowSigma3) -> Result<StressTable> {
    let t = StressTable::read_csv(
        path,
        &ReadOptions {
            sigma2_below_sigma3: policy,
            ..Default::default()
        },
    )?;
    for w in &t.warnings {
        eprintln!("warning: {w}");
    }
    Ok(t)
}

/// The `*.csv` files of a folder in name order.
pub fn csv_files_in(dir: &std::path::Path) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot list folder", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x.eq_ignore_ascii_case("csv")))
        .collect();
    v.sort();
    if v.is_empty() {
        bail!("{}: no *.csv files in this folder", dir.display());
    }
    Ok(v)
}

/// The k-fold study needs a row in every fold.
pub fn check_k_folds(k_folds: usize, table: &StressTable) -> Result<()> {
    if k_folds > table.len() {
        bail!(
            "--k-folds {k_folds} is more than the {} rows of {}: a fold would be empty",
            table.len(),
            table.source
        );
    }
    Ok(())
}

/// The options shared by `fit` and `stability`, checked before anything is read or written.
/// (`--bootstrap 0` is valid: no bootstrap.)
pub fn check_study_options(grid: usize, k_folds: usize) -> Result<()> {
    if grid < 2 {
        bail!("--grid must be at least 2, got {grid}");
    }
    if grid > MAX_GRID {
        bail!("--grid {grid} is above {MAX_GRID}: {grid}² points per criterion and fit would run for hours");
    }
    if k_folds < 2 {
        bail!("--k-folds must be at least 2, got {k_folds}");
    }
    Ok(())
}

/// Split `kinds` into those a table of `n` points can test and the rest: a criterion with
/// at least as many parameters as points fits any data exactly (RMSE 0), which says
/// nothing. The message for each left-out criterion is returned for the report.
pub fn testable_kinds(
    kinds: &[CriterionKind],
    n: usize,
    source: &str,
) -> (Vec<CriterionKind>, Vec<String>) {
    let mut ok = Vec::new();
    let mut left_out = Vec::new();
    for &k in kinds {
        let p = k.param_names().len();
        if p >= n {
            left_out.push(format!(
                "{}: {p} parameters and only {n} distinct stress states in {source} (an exact fit with RMSE 0 tests nothing; needs at least {} distinct states)",
                k.label(),
                p + 1
            ));
        } else {
            ok.push(k);
        }
    }
    (ok, left_out)
}

//! Command-line helpers over criteria types, shared by `rockfit fit` and `rockfit
//! stability` (both in `stability`, the layer that runs fits and studies together):
//! criterion names, reading a table with its warnings, the CSV files of a folder.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};

use super::{CriterionKind, ReadOptions, Sigma2BelowSigma3, StressTable};

/// Criteria named on the command line (all when empty).
pub fn parse_kinds(names: &[String]) -> Result<Vec<CriterionKind>> {
    if names.is_empty() {
        return Ok(CriterionKind::ALL.to_vec());
    }
    names
        .iter()
        .map(|n| {
            CriterionKind::from_slug(n.trim()).with_context(|| {
                let all: Vec<&str> = CriterionKind::ALL.iter().map(|k| k.slug()).collect();
                format!("unknown criterion `{n}` (known: {})", all.join(", "))
            })
        })
        .collect()
}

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

//! `rockfit fit`: read one or more σ3, σ2, σ1 tables, fit every criterion in both
//! modes, run the stability studies, and write a report folder per table (plus a
//! comparison README when several tables are given).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};

use super::report::write_comparison;
use super::{
    fit_all, write_fit_report, CriterionKind, FitMode, FitOptions, ReadOptions, Sigma2BelowSigma3,
    StressTable,
};
use crate::stability::{self, StudyOptions};

/// Arguments of `rockfit fit`.
#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// CSV files with columns sigma3_mpa, sigma2_mpa, sigma1_mpa (MPa, compression positive).
    #[arg(required_unless_present = "polyaxial")]
    pub data: Vec<PathBuf>,
    /// A folder of such CSV files (e.g. ../shared/data/polyaxial): every `*.csv` in it,
    /// in name order, is fitted as if named on the command line.
    #[arg(long, value_name = "DIR")]
    pub polyaxial: Option<PathBuf>,
    /// Report folder (with several files: one sub-folder per file and a comparison README).
    #[arg(long)]
    pub out: PathBuf,
    /// What to do with σ2 slightly below σ3 (digitizing error).
    #[arg(long, value_enum, default_value_t = Sigma2BelowSigma3::Clamp)]
    pub sigma2_below_sigma3: Sigma2BelowSigma3,
    /// Points per axis of the (c, φ) grid.
    #[arg(long, default_value_t = 100)]
    pub grid: usize,
    /// Only these criteria (comma-separated slugs, e.g. mohr_coulomb,modified_lade).
    #[arg(long, value_delimiter = ',')]
    pub criteria: Vec<String>,
    /// Skip the stability studies.
    #[arg(long)]
    pub no_stability: bool,
    /// Bootstrap resamples of the stability study.
    #[arg(long, default_value_t = 100)]
    pub bootstrap: usize,
    /// Folds of the k-fold study.
    #[arg(long, default_value_t = 5)]
    pub k_folds: usize,
    /// Seed of the k-fold shuffle and the bootstrap.
    #[arg(long, default_value_t = 20160203)]
    pub seed: u64,
}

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

/// The options shared by `fit` and `stability`, checked before anything is read or written.
/// (`--bootstrap 0` is valid: no bootstrap.)
pub fn check_study_options(grid: usize, k_folds: usize) -> Result<()> {
    if grid < 2 {
        bail!("--grid must be at least 2, got {grid}");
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
                "{}: {p} parameters and only {n} data points in {source} (an exact fit with RMSE 0 tests nothing; needs at least {} points)",
                k.label(),
                p + 1
            ));
        } else {
            ok.push(k);
        }
    }
    (ok, left_out)
}

/// Run `rockfit fit`.
pub fn run(mut args: Args) -> Result<()> {
    let kinds = parse_kinds(&args.criteria)?;
    check_study_options(args.grid, args.k_folds)?;
    if let Some(dir) = &args.polyaxial {
        args.data.extend(csv_files_in(dir)?);
    }
    // Read everything first so a bad file stops the run before any output is written.
    let tables: Vec<StressTable> = args
        .data
        .iter()
        .map(|p| read_table(p, args.sigma2_below_sigma3))
        .collect::<Result<_>>()?;
    for (path, table) in args.data.iter().zip(&tables) {
        if testable_kinds(&kinds, table.len(), "").0.is_empty() {
            bail!("{}: {} data points are too few for every chosen criterion (each needs more points than parameters)", path.display(), table.len());
        }
    }
    let fit_opts = FitOptions {
        kinds: kinds.clone(),
        grid_n: args.grid,
        ..Default::default()
    };
    let mut study_opts = StudyOptions {
        bootstrap: args.bootstrap,
        k_folds: args.k_folds,
        seed: args.seed,
        progress: true,
        ..Default::default()
    };
    study_opts.fit.kinds = kinds;
    let several = tables.len() > 1 || args.polyaxial.is_some();
    let mut done = Vec::new();
    for (path, table) in args.data.iter().zip(tables) {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "data".into());
        let (ok, left_out) =
            testable_kinds(&fit_opts.kinds, table.len(), &path.display().to_string());
        for w in &left_out {
            eprintln!("warning: not fitted: {w}");
        }
        let fit_opts = FitOptions {
            kinds: ok.clone(),
            ..fit_opts.clone()
        };
        let mut study_opts = study_opts.clone();
        study_opts.fit.kinds = ok;
        let t0 = Instant::now();
        let mut fits = fit_all(&table, &fit_opts);
        fits.failures.extend(left_out);
        let dt = t0.elapsed().as_secs_f64();
        eprintln!(
            "{name}: fitted {} criteria in both modes ({}×{} grids) on {} points in {:.3} s",
            fit_opts.kinds.len(),
            args.grid,
            args.grid,
            table.len(),
            dt
        );
        for f in &fits.failures {
            eprintln!("warning: {name}: {f}");
        }
        let stab = if args.no_stability {
            None
        } else {
            let t1 = Instant::now();
            let s = stability::run(&table, &study_opts);
            eprintln!(
                "{name}: stability studies in {:.1} s",
                t1.elapsed().as_secs_f64()
            );
            Some(s)
        };
        let dir = if several {
            args.out.join(&name)
        } else {
            args.out.clone()
        };
        write_fit_report(&dir, &name, &table, &fits, stab.as_ref())?;
        let best = fits
            .fits
            .iter()
            .filter(|f| f.mode == FitMode::Direct)
            .min_by(|a, b| a.rmse_mpa.total_cmp(&b.rmse_mpa))
            .map(|f| format!("{} {:.3} MPa", f.label, f.rmse_mpa))
            .unwrap_or_default();
        eprintln!("{name}: report in {} (best fit: {best})", dir.display());
        done.push((name, table, fits, stab));
    }
    if several {
        // The exact invocation, so the comparison says how to reproduce itself.
        let cmd = format!(
            "cargo run --release -- {}",
            std::env::args().skip(1).collect::<Vec<_>>().join(" ")
        );
        write_comparison(&args.out, &done, &cmd)?;
        eprintln!("comparison in {}", args.out.join("README.md").display());
    }
    Ok(())
}

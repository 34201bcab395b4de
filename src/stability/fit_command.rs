//! The `fit` command: its options and their checks, then read one or more σ3, σ2, σ1
//! tables, fit every criterion in both modes, run the stability studies, and write a report
//! folder per table (plus a comparison README when several tables are given). It lives
//! above `criteria` because it runs the studies too.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Result};

use super::report::{leave_one_out_table, write_fit_report_with_stability};
use super::{StabilityReport, StudyOptions};
use crate::criteria::command::{
    check_study_options, csv_files_in, parse_kinds, read_table, testable_kinds,
};
use crate::criteria::report::{write_comparison, NamedFits};
use crate::criteria::{
    fit_all, CriterionKind, FitMode, FitOptions, Sigma2BelowSigma3, StressTable,
};
use crate::io::report_header;

/// Options of `rockfit fit` (each field is the option of its name; `data` the positional
/// DATA files).
#[derive(Debug, Clone, PartialEq)]
pub struct FitCommandOptions {
    /// CSV files with columns sigma3_mpa, sigma2_mpa, sigma1_mpa (MPa, compression positive).
    pub data: Vec<PathBuf>,
    /// A folder of such CSV files (e.g. ../shared/data/polyaxial): every `*.csv` in it,
    /// in name order, is fitted as if named on the command line.
    pub polyaxial: Option<PathBuf>,
    /// Report folder (with several files: one sub-folder per file and a comparison README).
    pub out: PathBuf,
    /// What to do with σ2 slightly below σ3 (digitizing error).
    pub sigma2_below_sigma3: Sigma2BelowSigma3,
    /// Points per axis of the (c, φ) grid.
    pub grid: usize,
    /// Only these criteria (comma-separated slugs, e.g. mohr_coulomb,modified_lade).
    pub criteria: Vec<String>,
    /// Skip the stability studies.
    pub no_stability: bool,
    /// Bootstrap resamples of the stability study [default: 100].
    pub bootstrap: Option<usize>,
    /// Folds of the k-fold study [default: 5].
    pub k_folds: Option<usize>,
    /// Seed of the k-fold shuffle and the bootstrap [default: 20160203].
    pub seed: Option<u64>,
}

impl Default for FitCommandOptions {
    /// The command's defaults (no tables and `out` empty: every run names them).
    fn default() -> Self {
        FitCommandOptions {
            data: Vec::new(),
            polyaxial: None,
            out: PathBuf::new(),
            sigma2_below_sigma3: Sigma2BelowSigma3::Clamp,
            grid: 100,
            criteria: Vec::new(),
            no_stability: false,
            bootstrap: None,
            k_folds: None,
            seed: None,
        }
    }
}

/// Most bootstrap resamples (each refits every criterion on a grid).
pub const MAX_BOOTSTRAP: usize = 10_000;

/// The report folder name of each table: its file stem, qualified by its parent folders
/// where two stems meet (`a/data.csv`, `b/data.csv` → `a_data`, `b_data`), so no report
/// overwrites another.
pub fn report_names(paths: &[PathBuf]) -> Result<Vec<String>> {
    let stem = |p: &PathBuf, up: usize| -> String {
        let comps: Vec<String> = p
            .with_extension("")
            .components()
            .filter_map(|c| match c {
                std::path::Component::Normal(s) => Some(s.to_string_lossy().to_string()),
                _ => None,
            })
            .collect();
        let from = comps.len().saturating_sub(up + 1);
        comps[from..].join("_")
    };
    let mut names: Vec<String> = paths.iter().map(|p| stem(p, 0)).collect();
    for up in 1..8 {
        let clash: Vec<bool> = names
            .iter()
            .map(|n| names.iter().filter(|m| *m == n).count() > 1)
            .collect();
        if !clash.contains(&true) {
            return Ok(names);
        }
        for (i, p) in paths.iter().enumerate() {
            if clash[i] {
                names[i] = stem(p, up);
            }
        }
    }
    let dup = names
        .iter()
        .find(|n| names.iter().filter(|m| m == n).count() > 1)
        .cloned()
        .unwrap_or_default();
    bail!("two data files would write one report folder `{dup}`: is a file named twice?")
}

/// The options' own checks, before any table is read (messages name the options); the
/// criteria they choose.
pub fn validate(args: &FitCommandOptions) -> Result<Vec<CriterionKind>> {
    // the command line says the same in its own words first
    if args.data.is_empty() && args.polyaxial.is_none() {
        bail!("no stress table: give DATA files or --polyaxial DIR");
    }
    let kinds = parse_kinds(&args.criteria)?;
    if args.no_stability {
        for (set, name) in [
            (args.bootstrap.is_some(), "--bootstrap"),
            (args.k_folds.is_some(), "--k-folds"),
            (args.seed.is_some(), "--seed"),
        ] {
            if set {
                bail!("{name} does not apply with --no-stability (it sets the stability studies)");
            }
        }
    }
    let bootstrap = args.bootstrap.unwrap_or(100);
    if bootstrap > MAX_BOOTSTRAP {
        bail!("--bootstrap {bootstrap} is above {MAX_BOOTSTRAP} resamples");
    }
    check_study_options(args.grid, args.k_folds.unwrap_or(5))?;
    Ok(kinds)
}

/// The checks of the options against one table: some chosen criterion can be fitted to it,
/// and the k-fold study has a row in every fold.
pub fn check_table(
    args: &FitCommandOptions,
    kinds: &[CriterionKind],
    table: &StressTable,
) -> Result<()> {
    if testable_kinds(kinds, table.distinct_states(), "")
        .0
        .is_empty()
    {
        bail!("{}: {} distinct stress states ({} rows) are too few for every chosen criterion (each needs more distinct states than parameters)", table.source, table.distinct_states(), table.len());
    }
    if !args.no_stability {
        crate::criteria::command::check_k_folds(args.k_folds.unwrap_or(5), table)?;
    }
    Ok(())
}

/// Run `rockfit fit`.
pub fn run(args: &FitCommandOptions) -> Result<()> {
    let mut args = args.clone();
    let start = Instant::now();
    // The exact invocation, so every report says how to reproduce itself.
    let cmd = crate::io::regenerate_command();
    let kinds = validate(&args)?;
    let bootstrap = args.bootstrap.unwrap_or(100);
    let k_folds = args.k_folds.unwrap_or(5);
    if let Some(dir) = &args.polyaxial {
        args.data.extend(csv_files_in(dir)?);
    }
    // Read everything first so a bad file stops the run before any output is written.
    let tables: Vec<StressTable> = args
        .data
        .iter()
        .map(|p| read_table(p, args.sigma2_below_sigma3))
        .collect::<Result<_>>()?;
    for table in &tables {
        check_table(&args, &kinds, table)?;
    }
    let names = report_names(&args.data)?;
    let report_files = crate::criteria::report::report_files();
    let report_files: Vec<&str> = report_files.iter().map(String::as_str).collect();
    crate::io::check_out_files(&args.out, &report_files)?;
    crate::io::check_out_files(&args.out, &["rmse_relative_to_mohr_coulomb.svg"])?;
    if tables.len() > 1 || args.polyaxial.is_some() {
        for n in &names {
            crate::io::check_out_files(&args.out.join(n), &report_files)?;
        }
    }
    let fit_opts = FitOptions {
        kinds: kinds.clone(),
        grid_n: args.grid,
        ..Default::default()
    };
    let mut study_opts = StudyOptions {
        bootstrap,
        k_folds,
        seed: args.seed.unwrap_or(20160203),
        progress: true,
        ..Default::default()
    };
    study_opts.fit.kinds = kinds;
    let several = tables.len() > 1 || args.polyaxial.is_some();
    let mut done = Vec::new();
    for ((path, table), name) in args.data.iter().zip(tables).zip(names) {
        let (ok, left_out) = testable_kinds(
            &fit_opts.kinds,
            table.distinct_states(),
            &path.display().to_string(),
        );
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
            let s = super::run(&table, &study_opts);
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
        let header = report_header(&cmd, t0.elapsed().as_secs_f64());
        write_fit_report_with_stability(&dir, &name, &table, &fits, stab.as_ref(), &header)?;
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
        let loo: Vec<(String, Option<&StabilityReport>)> =
            done.iter().map(|d| (d.0.clone(), d.3.as_ref())).collect();
        let sets: Vec<NamedFits> = done
            .iter()
            .map(|d| (d.0.clone(), d.1.clone(), d.2.clone()))
            .collect();
        let header = report_header(&cmd, start.elapsed().as_secs_f64());
        write_comparison(&args.out, &sets, &header, &leave_one_out_table(&loo))?;
        eprintln!("comparison in {}", args.out.join("README.md").display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::report_names;
    use std::path::PathBuf;

    /// Without the command line's parser the library still asks for a table.
    #[test]
    fn a_fit_needs_a_table() {
        let none = super::FitCommandOptions::default();
        let e = super::validate(&none).unwrap_err().to_string();
        assert_eq!(e, "no stress table: give DATA files or --polyaxial DIR");
        let one = super::FitCommandOptions {
            data: vec!["t.csv".into()],
            ..Default::default()
        };
        assert!(super::validate(&one).is_ok());
    }

    /// Two tables of one name get their folders' names; a file named twice is refused.
    #[test]
    fn report_folders_are_unique_per_input_path() {
        let p = |v: &[&str]| v.iter().map(PathBuf::from).collect::<Vec<_>>();
        assert_eq!(report_names(&p(&["x.csv", "y.csv"])).unwrap(), ["x", "y"]);
        assert_eq!(
            report_names(&p(&["a/data.csv", "b/data.csv", "c.csv"])).unwrap(),
            ["a_data", "b_data", "c"]
        );
        assert_eq!(
            report_names(&p(&["r/a/data.csv", "s/a/data.csv"])).unwrap(),
            ["r_a_data", "s_a_data"]
        );
        assert!(report_names(&p(&["t.csv", "t.csv"])).is_err());
    }
}

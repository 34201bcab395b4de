//! The `stability` command: its options and their checks, then the stability studies of
//! every criterion on one σ3, σ2, σ1 table, printed as Markdown and optionally written to a
//! folder.

use std::path::PathBuf;

use anyhow::Result;

use crate::criteria::command::{parse_kinds, read_table};
use crate::criteria::{CriterionKind, Sigma2BelowSigma3, StressTable};
use crate::io::{write_atomic, write_json};

/// Options of `rockfit stability` (each field is the option of its name; `data` the
/// positional DATA).
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityOptions {
    /// CSV file with columns sigma3_mpa, sigma2_mpa, sigma1_mpa.
    pub data: PathBuf,
    /// Folder for stability.json and STABILITY.md (printed to stdout otherwise only).
    pub out: Option<PathBuf>,
    pub sigma2_below_sigma3: Sigma2BelowSigma3,
    /// Lowest σ2 per σ3 level used by the limited-data study [default: 3, the paper's; given
    /// explicitly, it must not exceed the rows of the fullest σ3 level].
    pub limited_lowest: Option<usize>,
    pub k_folds: usize,
    pub bootstrap: usize,
    /// Skip leave-one-out.
    pub no_leave_one_out: bool,
    pub seed: u64,
    /// (c, φ) grid points per axis in each refit.
    pub grid: usize,
    /// Only these criteria (comma-separated slugs).
    pub criteria: Vec<String>,
}

impl Default for StabilityOptions {
    /// The command's defaults (`data` empty: every run names a table).
    fn default() -> Self {
        StabilityOptions {
            data: PathBuf::new(),
            out: None,
            sigma2_below_sigma3: Sigma2BelowSigma3::Clamp,
            limited_lowest: None,
            k_folds: 5,
            bootstrap: 100,
            no_leave_one_out: false,
            seed: 20160203,
            grid: 30,
            criteria: Vec::new(),
        }
    }
}

/// The limited-data study's lowest σ2 rows per σ3 level when none is given (the paper's).
pub const PAPER_LIMITED_LOWEST: usize = 3;

/// The options' own checks, before any table is read (messages name the options); the
/// criteria they choose.
pub fn validate(args: &StabilityOptions) -> Result<Vec<CriterionKind>> {
    crate::criteria::command::check_study_options(args.grid, args.k_folds)?;
    let limited_lowest = args.limited_lowest.unwrap_or(PAPER_LIMITED_LOWEST);
    crate::io::check_count("--limited-lowest", limited_lowest)?;
    let kinds = parse_kinds(&args.criteria)?;
    if args.bootstrap > super::fit_command::MAX_BOOTSTRAP {
        anyhow::bail!(
            "--bootstrap {} is above {} resamples",
            args.bootstrap,
            super::fit_command::MAX_BOOTSTRAP
        );
    }
    Ok(kinds)
}

/// The checks of the options against the table: the chosen criteria it can study, and a
/// message for each it cannot.
pub fn check_table(
    args: &StabilityOptions,
    kinds: &[CriterionKind],
    table: &StressTable,
) -> Result<(Vec<CriterionKind>, Vec<String>)> {
    let (kinds, left_out) =
        crate::criteria::command::testable_kinds(kinds, table.distinct_states(), &table.source);
    if kinds.is_empty() {
        anyhow::bail!(
            "{}: {} distinct stress states are too few for every chosen criterion (each needs more distinct states than parameters)",
            table.source,
            table.distinct_states()
        );
    }
    crate::criteria::command::check_k_folds(args.k_folds, table)?;
    let per_level = {
        let (levels, of) = table.level_of_rows();
        (0..levels.len())
            .map(|l| of.iter().filter(|&&k| k == l).count())
            .max()
            .unwrap_or(0)
    };
    // The paper's default on a small table fits the limited study on every point, as it
    // always did; only a count the user chose is held to the table.
    if let Some(n) = args.limited_lowest.filter(|&n| n > per_level) {
        anyhow::bail!(
            "--limited-lowest {n} is more than the {per_level} rows of the fullest σ3 level of {}: the study would fit on every point",
            table.source
        );
    }
    Ok((kinds, left_out))
}

/// The study options of checked `args` on the criteria `kinds`.
pub fn study_options(args: &StabilityOptions, kinds: Vec<CriterionKind>) -> super::StudyOptions {
    let mut opts = super::StudyOptions {
        limited_lowest: args.limited_lowest.unwrap_or(PAPER_LIMITED_LOWEST),
        k_folds: args.k_folds,
        bootstrap: args.bootstrap,
        leave_one_out: !args.no_leave_one_out,
        seed: args.seed,
        progress: true,
        ..Default::default()
    };
    opts.fit.kinds = kinds;
    opts.fit.grid_n = args.grid;
    opts
}

/// Run `rockfit stability`.
pub fn run(args: &StabilityOptions) -> Result<()> {
    let kinds = validate(args)?;
    let table = read_table(&args.data, args.sigma2_below_sigma3)?;
    // the left-out criteria are said before a table that leaves none is refused
    let (_, left_out) =
        crate::criteria::command::testable_kinds(&kinds, table.distinct_states(), &table.source);
    for w in &left_out {
        eprintln!("warning: not studied: {w}");
    }
    let (kinds, _) = check_table(args, &kinds, &table)?;
    if let Some(dir) = &args.out {
        crate::io::check_out_files(dir, &["stability.json", "STABILITY.md"])?;
    }
    let opts = study_options(args, kinds);
    let t0 = std::time::Instant::now();
    let rep = super::run(&table, &opts);
    let not_studied: String = left_out
        .iter()
        .map(|w| format!("\nNot studied: {w}\n"))
        .collect();
    let command = crate::io::regenerate_command();
    let md = format!(
        "{}# Stability: {}\n{not_studied}{}",
        crate::io::report_header(&command, t0.elapsed().as_secs_f64()),
        table.source,
        super::report::markdown(&rep)
    );
    print!("{md}");
    if let Some(dir) = &args.out {
        write_json(&dir.join("stability.json"), &rep)?;
        write_atomic(&dir.join("STABILITY.md"), md.as_bytes())?;
        eprintln!("stability results in {}", dir.display());
    }
    Ok(())
}

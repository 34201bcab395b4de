//! `rockfit stability`: the stability studies of every criterion on one σ3, σ2, σ1
//! table, printed as Markdown and optionally written to a folder.

use std::path::PathBuf;

use anyhow::Result;

use crate::criteria::cli::{parse_kinds, read_table};
use crate::criteria::Sigma2BelowSigma3;
use crate::io::{write_atomic, write_json};

/// Arguments of `rockfit stability`.
#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// CSV file with columns sigma3_mpa, sigma2_mpa, sigma1_mpa.
    pub data: PathBuf,
    /// Folder for stability.json and STABILITY.md (printed to stdout otherwise only).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Sigma2BelowSigma3::Clamp)]
    pub sigma2_below_sigma3: Sigma2BelowSigma3,
    /// Lowest σ2 per σ3 level used by the limited-data study [default: 3, the paper's; given
    /// explicitly, it must not exceed the rows of the fullest σ3 level].
    #[arg(long)]
    pub limited_lowest: Option<usize>,
    #[arg(long, default_value_t = 5)]
    pub k_folds: usize,
    #[arg(long, default_value_t = 100)]
    pub bootstrap: usize,
    /// Skip leave-one-out.
    #[arg(long)]
    pub no_leave_one_out: bool,
    #[arg(long, default_value_t = 20160203)]
    pub seed: u64,
    /// (c, φ) grid points per axis in each refit.
    #[arg(long, default_value_t = 30)]
    pub grid: usize,
    /// Only these criteria (comma-separated slugs).
    #[arg(long, value_delimiter = ',')]
    pub criteria: Vec<String>,
}

/// The limited-data study's lowest σ2 rows per σ3 level when none is given (the paper's).
pub const PAPER_LIMITED_LOWEST: usize = 3;

/// Run `rockfit stability`.
pub fn run(args: Args) -> Result<()> {
    crate::criteria::cli::check_study_options(args.grid, args.k_folds)?;
    let limited_lowest = args.limited_lowest.unwrap_or(PAPER_LIMITED_LOWEST);
    crate::io::check_count("--limited-lowest", limited_lowest)?;
    let kinds = parse_kinds(&args.criteria)?;
    if args.bootstrap > super::fit_cli::MAX_BOOTSTRAP {
        anyhow::bail!(
            "--bootstrap {} is above {} resamples",
            args.bootstrap,
            super::fit_cli::MAX_BOOTSTRAP
        );
    }
    let table = read_table(&args.data, args.sigma2_below_sigma3)?;
    let (kinds, left_out) = crate::criteria::cli::testable_kinds(
        &kinds,
        table.distinct_states(),
        &args.data.display().to_string(),
    );
    for w in &left_out {
        eprintln!("warning: not studied: {w}");
    }
    if kinds.is_empty() {
        anyhow::bail!(
            "{}: {} distinct stress states are too few for every chosen criterion (each needs more distinct states than parameters)",
            args.data.display(),
            table.distinct_states()
        );
    }
    crate::criteria::cli::check_k_folds(args.k_folds, &table)?;
    let per_level = {
        let (levels, of) = table.level_of_rows();
        (0..levels.len())
            .map(|l| of.iter().filter(|&&k| k == l).count())
            .max()
            .unwrap_or(0)
    };
    // The paper's default on a small table fits the limited study on every point, as it
    // always did; only a count the user chose is held to the table.
    if args.limited_lowest.is_some() && limited_lowest > per_level {
        anyhow::bail!(
            "--limited-lowest {} is more than the {per_level} rows of the fullest σ3 level of {}: the study would fit on every point",
            limited_lowest,
            args.data.display()
        );
    }
    if let Some(dir) = &args.out {
        crate::io::check_out_files(dir, &["stability.json", "STABILITY.md"])?;
    }
    let mut opts = super::StudyOptions {
        limited_lowest,
        k_folds: args.k_folds,
        bootstrap: args.bootstrap,
        leave_one_out: !args.no_leave_one_out,
        seed: args.seed,
        progress: true,
        ..Default::default()
    };
    opts.fit.kinds = kinds;
    opts.fit.grid_n = args.grid;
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

//! `rockfit fit`'s arguments: their syntax, defaults and help; the checks are the
//! library's (`rockfit::stability::fit_command::validate` and `check_table`).

use std::path::PathBuf;

use super::Sigma2BelowSigma3Arg;
use rockfit::stability::fit_command::FitCommandOptions;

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
    #[arg(long, value_enum, default_value_t = Sigma2BelowSigma3Arg::Clamp)]
    pub sigma2_below_sigma3: Sigma2BelowSigma3Arg,
    /// Points per axis of the (c, φ) grid.
    #[arg(long, default_value_t = 100)]
    pub grid: usize,
    /// Only these criteria (comma-separated slugs, e.g. mohr_coulomb,modified_lade).
    #[arg(long, value_delimiter = ',')]
    pub criteria: Vec<String>,
    /// Skip the stability studies.
    #[arg(long)]
    pub no_stability: bool,
    /// Bootstrap resamples of the stability study [default: 100].
    #[arg(long)]
    pub bootstrap: Option<usize>,
    /// Folds of the k-fold study [default: 5].
    #[arg(long)]
    pub k_folds: Option<usize>,
    /// Seed of the k-fold shuffle and the bootstrap [default: 20160203].
    #[arg(long)]
    pub seed: Option<u64>,
}

impl From<Args> for FitCommandOptions {
    fn from(a: Args) -> Self {
        FitCommandOptions {
            data: a.data,
            polyaxial: a.polyaxial,
            out: a.out,
            sigma2_below_sigma3: a.sigma2_below_sigma3.into(),
            grid: a.grid,
            criteria: a.criteria,
            no_stability: a.no_stability,
            bootstrap: a.bootstrap,
            k_folds: a.k_folds,
            seed: a.seed,
        }
    }
}

//! `rockfit stability`'s arguments: their syntax, defaults and help; the checks are the
//! library's (`rockfit::stability::command::validate` and `check_table`).

use std::path::PathBuf;

use super::Sigma2BelowSigma3Arg;
use rockfit::stability::command::StabilityOptions;

/// Arguments of `rockfit stability`.
#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// CSV file with columns sigma3_mpa, sigma2_mpa, sigma1_mpa.
    pub data: PathBuf,
    /// Folder for stability.json and STABILITY.md (printed to stdout otherwise only).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Sigma2BelowSigma3Arg::Clamp)]
    pub sigma2_below_sigma3: Sigma2BelowSigma3Arg,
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

impl From<Args> for StabilityOptions {
    fn from(a: Args) -> Self {
        StabilityOptions {
            data: a.data,
            out: a.out,
            sigma2_below_sigma3: a.sigma2_below_sigma3.into(),
            limited_lowest: a.limited_lowest,
            k_folds: a.k_folds,
            bootstrap: a.bootstrap,
            no_leave_one_out: a.no_leave_one_out,
            seed: a.seed,
            grid: a.grid,
            criteria: a.criteria,
        }
    }
}

//! `rockfit diagnose`'s arguments: their syntax, defaults and help; the checks are the
//! library's (`rockfit::diagnose::command::validate`).

use std::path::PathBuf;

use rockfit::diagnose::command::DiagnoseOptions;
use rockfit::diagnose::select::Select;

/// Arguments of `rockfit diagnose`.
#[derive(clap::Args, Debug, Clone)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Lab data file (format: lab_data/README.md).
    #[arg(long)]
    pub lab: PathBuf,
    /// Folder of the base calibration (its params.json) [default: reports/calibration/<rock>
    /// when it has one, else OUT/base, calibrated there when missing].
    #[arg(long)]
    pub calibration: Option<PathBuf>,
    /// Virtual sample resolution L/Dmin [default: the calibration's (its provenance), else 10].
    #[arg(long, allow_hyphen_values = true)]
    pub resolution: Option<f64>,
    /// Sample seeds per evaluation [default: as many as the calibration used, else 3].
    #[arg(long, allow_hyphen_values = true)]
    pub seeds: Option<usize>,
    /// Sample seeds of each calibration the diagnosis runs (the base when there is none, and
    /// every candidate) [default: as many as the base calibration used, else --seeds].
    #[arg(long, allow_hyphen_values = true)]
    pub calibration_seeds: Option<usize>,
    /// First sample seed (other seeds than the calibration's: the comparison is not scored
    /// on the samples the parameters were fitted to).
    #[arg(long, allow_hyphen_values = true, default_value_t = 101)]
    pub seed: u64,
    /// Output folder [default: reports/diagnosis/<rock>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Which candidate models to calibrate in full and score: auto (those the named causes
    /// and the base calibration's limits nominate), all (every one that can apply, flagged or
    /// not), none (name the causes only).
    #[arg(long, value_enum, default_value_t = SelectArg::Auto)]
    pub select: SelectArg,
    /// Only these candidates (comma-separated ids: strength_ratio, flat_joint,
    /// rolling_resistance, crack_closure, slit_flat_joint) [default: every one the selection
    /// nominates].
    #[arg(long, value_delimiter = ',')]
    pub candidates: Option<Vec<String>>,
    /// Solver iterations per 1-D stage of each candidate's calibration.
    #[arg(long, allow_hyphen_values = true, default_value_t = 10)]
    pub max_iters: u64,
    /// Nelder–Mead iterations of each candidate's polish.
    #[arg(long, allow_hyphen_values = true, default_value_t = 2)]
    pub polish_iters: u64,
    /// Threads, at least 1 (default: all cores).
    #[arg(long, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Sample cache folder (packed geometries).
    #[arg(long, default_value = "cache/samples")]
    pub sample_cache: PathBuf,
    /// Stop with an error after this many newly computed tests (to exercise resuming).
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub max_runs: Option<usize>,
    /// Run past the caps that keep a run within about an hour of CPU (the message gives
    /// the estimate).
    #[arg(long)]
    pub yes: bool,
    #[command(flatten)]
    pub slurm: super::slurm::DiagnoseSlurmArgs,
    #[command(flatten)]
    pub checks: super::LabChecksArgs,
}

impl From<Args> for DiagnoseOptions {
    fn from(a: Args) -> Self {
        DiagnoseOptions {
            lab: a.lab,
            calibration: a.calibration,
            resolution: a.resolution,
            seeds: a.seeds,
            calibration_seeds: a.calibration_seeds,
            seed: a.seed,
            out: a.out,
            select: a.select.into(),
            candidates: a.candidates,
            max_iters: a.max_iters,
            polish_iters: a.polish_iters,
            threads: a.threads,
            sample_cache: a.sample_cache,
            max_runs: a.max_runs,
            yes: a.yes,
            slurm: a.slurm.into(),
            checks: a.checks.into(),
        }
    }
}

/// Which candidates to try.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SelectArg {
    /// Those the named causes and the base's limits nominate.
    Auto,
    /// Every candidate that can apply to the lab file, flagged or not (false-alarm checks).
    All,
    /// None: name the causes only.
    None,
}

impl From<SelectArg> for Select {
    fn from(a: SelectArg) -> Self {
        match a {
            SelectArg::Auto => Select::Auto,
            SelectArg::All => Select::All,
            SelectArg::None => Select::None,
        }
    }
}

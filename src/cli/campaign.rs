//! `rockfit campaign`'s arguments: their syntax, defaults and help; the checks are the
//! library's (`rockfit::campaign::command::validate`).

use std::path::PathBuf;

use rockfit::campaign::command::CampaignCommandOptions;

/// Arguments of `rockfit campaign`.
#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Micro-parameters (MicroParams JSON), or `table4` for the paper's Table 4. Default:
    /// reports/calibration/gaa/params.json when it exists, else Table 4 (said in the report).
    #[arg(long)]
    pub params: Option<String>,
    /// Schedule of (σ3, σ2) states (JSON).
    #[arg(
        long,
        default_value = "experiments/paper_true_triaxial.json",
        conflicts_with = "study"
    )]
    pub schedule: PathBuf,
    /// Run a parameter study spec instead of a schedule (JSON).
    #[arg(long)]
    pub study: Option<PathBuf>,
    /// Run a model-extension reach spec instead of a schedule (JSON, campaign/reach.rs).
    #[arg(long, conflicts_with = "study")]
    pub reach: Option<PathBuf>,
    /// Output folder (report, strengths.csv, checkpoint in runs/).
    #[arg(long)]
    pub out: PathBuf,
    /// Sample resolution L/Dmin (default: the schedule's, else 15; the paper's is 59.26).
    #[arg(long, allow_hyphen_values = true)]
    pub resolution: Option<f64>,
    /// Use the paper's resolution (L/Dmin = 160/2.7).
    #[arg(long, conflicts_with = "resolution")]
    pub paper_resolution: bool,
    /// Seeds per state (default: the schedule's).
    #[arg(long, allow_hyphen_values = true)]
    pub seeds: Option<u64>,
    /// UCS (MPa) for schedules given as fractions of the UCS (default: measured by virtual UCS tests).
    #[arg(long, allow_hyphen_values = true)]
    pub ucs_mpa: Option<f64>,
    /// Worker threads, at least 1 (default: all cores).
    #[arg(long, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Sample cache folder.
    #[arg(long, default_value = "cache/samples")]
    pub cache: PathBuf,
    /// Skip the stability studies.
    #[arg(long)]
    pub no_stability: bool,
    /// Bootstrap resamples of the stability study.
    #[arg(long, allow_hyphen_values = true, default_value_t = 100)]
    pub bootstrap: usize,
    /// Points per axis of the (c, φ) grid of the report fits.
    #[arg(long, allow_hyphen_values = true, default_value_t = 100)]
    pub grid: usize,
    /// Step cap of one test (confinement stages get a quarter). Default 20,000 × L/Dmin: a
    /// state beyond the sample's strength (its servo walls cannot settle) fails in minutes,
    /// not hours; a normal test takes about 2,000 × L/Dmin steps.
    #[arg(long, allow_hyphen_values = true)]
    pub max_steps: Option<u64>,
    /// Loading-rate schedule of every compression test: platens this many times faster
    /// while the sample is elastic, the set rate from the first sign of damage (1 =
    /// constant rate; reports/performance checks the default). Part of each record's key.
    #[arg(long, allow_hyphen_values = true, default_value_t = rockfit::virtual_lab::spec::DEFAULT_FAST_ELASTIC)]
    pub fast_elastic: f64,
    /// Middle stage of the schedule (1 = off; `simulate --mid-rate`). Part of each record's
    /// key.
    #[arg(long, allow_hyphen_values = true, default_value_t = rockfit::virtual_lab::spec::DEFAULT_MID_RATE)]
    pub mid_rate: f64,
    #[command(flatten)]
    pub cluster: super::slurm::ClusterArgs,
    /// A `rockfit posterior` output folder (samples.csv, posterior.json): run the schedule on
    /// the posterior's base point and on thinned posterior draws, and give every strength and
    /// criterion a band (posterior_bands.csv, a README section, banded envelope plots).
    #[arg(long, conflicts_with_all = ["study", "reach", "params"])]
    pub posterior: Option<PathBuf>,
    /// Posterior draws to run, each a whole campaign [default: 8; at most 32].
    #[arg(long, allow_hyphen_values = true)]
    pub posterior_draws: Option<usize>,
    /// Run past the caps that keep a run within about an hour of CPU (the message gives
    /// the estimate).
    #[arg(long)]
    pub yes: bool,
}

impl From<Args> for CampaignCommandOptions {
    fn from(a: Args) -> Self {
        CampaignCommandOptions {
            params: a.params,
            schedule: a.schedule,
            study: a.study,
            reach: a.reach,
            out: a.out,
            resolution: a.resolution,
            paper_resolution: a.paper_resolution,
            seeds: a.seeds,
            ucs_mpa: a.ucs_mpa,
            threads: a.threads,
            cache: a.cache,
            no_stability: a.no_stability,
            bootstrap: a.bootstrap,
            grid: a.grid,
            max_steps: a.max_steps,
            fast_elastic: a.fast_elastic,
            mid_rate: a.mid_rate,
            cluster: a.cluster.into(),
            posterior: a.posterior,
            posterior_draws: a.posterior_draws,
            yes: a.yes,
        }
    }
}

//! `rockfit posterior`'s arguments: their syntax, defaults and help; the work and its checks
//! are the library's (`rockfit::posterior::command`).

use std::path::PathBuf;

use rockfit::posterior::command::Request;
use rockfit::posterior::pipeline::Settings;

/// Arguments of `rockfit posterior`.
#[derive(clap::Args, Debug, Clone)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Lab data file (format: lab_data/README.md).
    #[arg(long)]
    pub lab: PathBuf,
    /// The calibrated micro-parameters (params.json of `rockfit calibrate`).
    #[arg(long)]
    pub params: PathBuf,
    /// Output folder [default: reports/posterior/<rock name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Virtual sample resolution: cube side / Dmin (use the calibration's).
    #[arg(long, default_value_t = rockfit::calibrate::command::DEFAULT_RESOLUTION)]
    pub resolution: f64,
    /// Sample seeds per evaluation (use the calibration's: their scatter is the model noise).
    #[arg(long, default_value_t = 3)]
    pub seeds: usize,
    /// First sample seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Latin-hypercube design points of the emulator (the calibrated point on top).
    #[arg(long, default_value_t = Settings::default().design)]
    pub design: usize,
    /// Refinement points drawn from the first posterior.
    #[arg(long, default_value_t = Settings::default().refine)]
    pub refine: usize,
    /// Posterior draws re-simulated by the DEM as the emulator's check.
    #[arg(long, default_value_t = Settings::default().verify)]
    pub verify: usize,
    /// Prior: each knob log-uniform within ×/÷ this factor of its calibrated value
    /// (cut to the calibration's search ranges).
    #[arg(long, default_value_t = 2.0)]
    pub span: f64,
    /// Ensemble walkers, steps, burn-in steps and thinning of the sampler.
    #[arg(long, default_value_t = Settings::default().walkers)]
    pub walkers: usize,
    #[arg(long, default_value_t = Settings::default().steps)]
    pub steps: usize,
    #[arg(long, default_value_t = Settings::default().burn)]
    pub burn: usize,
    #[arg(long, default_value_t = Settings::default().thin)]
    pub thin: usize,
    /// Seed of the design and the sampler.
    #[arg(long, default_value_t = 1)]
    pub sampler_seed: u64,
    /// Threads, at least 1 (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Ignore (and overwrite) an existing checkpoint.
    #[arg(long)]
    pub fresh: bool,
    /// Sample cache folder (packed geometries).
    #[arg(long, default_value = "cache/samples")]
    pub sample_cache: PathBuf,
    /// Run past the cap that keeps a run within about an hour of CPU (the message gives
    /// the estimate).
    #[arg(long)]
    pub yes: bool,
    /// The recovery study instead: N synthetic lab files made by the engine at knobs drawn
    /// from the prior (other seeds, the lab file's rows and scatter), a posterior on each
    /// around --params, and per knob whether the 90 % intervals hold the truth
    /// [default --out: reports/posterior/<rock name>_recovery].
    #[arg(long, value_name = "N")]
    pub recovery: Option<usize>,
    #[command(flatten)]
    pub checks: super::LabChecksArgs,
    #[command(flatten)]
    pub cluster: super::slurm::WaveSlurmArgs,
}

impl Args {
    /// The library's request of these arguments.
    pub fn request(&self) -> Request {
        Request {
            lab: self.lab.clone(),
            params: self.params.clone(),
            out: self.out.clone(),
            resolution: self.resolution,
            seeds: self.seeds,
            seed: self.seed,
            span: self.span,
            settings: Settings {
                design: self.design,
                refine: self.refine,
                verify: self.verify,
                walkers: self.walkers,
                steps: self.steps,
                burn: self.burn,
                thin: self.thin,
                seed: self.sampler_seed,
            },
            threads: self.threads,
            sample_cache: self.sample_cache.clone(),
            fresh: self.fresh,
            yes: self.yes,
            checks: self.checks.into(),
            recovery: self.recovery,
            slurm: self.cluster.clone().into(),
        }
    }
}

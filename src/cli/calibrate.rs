//! `rockfit calibrate`'s arguments: their syntax, defaults and help; the checks are the
//! library's (`rockfit::calibrate::command::validate`).

use std::path::PathBuf;

use rockfit::calibrate::{CalibrateOptions, Model};

/// Arguments of `rockfit calibrate`.
#[derive(clap::Args, Debug, Clone)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Lab data file (format: lab_data/README.md).
    #[arg(long)]
    pub lab: PathBuf,
    /// Output folder [default: reports/calibration/<rock name>, and
    /// reports/calibration/<rock name>_ldmin<resolution> at another --resolution than 10].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Virtual sample resolution: cube side / Dmin (disc: diameter / Dmin). The paper: 59.3.
    #[arg(long, allow_hyphen_values = true, default_value_t = rockfit::calibrate::command::DEFAULT_RESOLUTION)]
    pub resolution: f64,
    /// Above this resolution the Yang sequence runs at it, and its result is corrected to
    /// --resolution by Newton/Broyden steps from the Jacobian measured there, then verified
    /// on fresh seeds (--resolution 30: minutes instead of hours). At or above --resolution:
    /// the sequence runs at --resolution itself.
    #[arg(long, allow_hyphen_values = true, default_value_t = rockfit::calibrate::command::DEFAULT_RESOLUTION)]
    pub coarse_resolution: f64,
    /// Correction steps at --resolution, at most (each measures the stages' tests there once).
    #[arg(long, allow_hyphen_values = true, default_value_t = rockfit::calibrate::command::DEFAULT_CORRECTIONS)]
    pub corrections: usize,
    /// Sample seeds per evaluation (averaged; their scatter is the model noise).
    #[arg(long, allow_hyphen_values = true, default_value_t = 3)]
    pub seeds: usize,
    /// First sample seed.
    #[arg(long, allow_hyphen_values = true, default_value_t = 1)]
    pub seed: u64,
    /// Relative tolerance of each match (widened to the model noise where larger).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.02)]
    pub tolerance: f64,
    /// Solver iterations per 1-D stage.
    #[arg(long, allow_hyphen_values = true, default_value_t = 10)]
    pub max_iters: u64,
    /// Nelder–Mead iterations of the joint (σ̄c, τ̄c, μ) polish; 0 switches it off.
    /// (2 by default: each iteration costs 1–3 evaluations of UCS, one triaxial and a
    /// Brazilian test on every seed; 4 gave the previous, slower report.)
    #[arg(long, allow_hyphen_values = true, default_value_t = 2)]
    pub polish_iters: u64,
    /// Read φ in stage 5 and the polish from every lab confinement, not only UCS and the
    /// highest confinement (slower; the check stages use every confinement either way).
    #[arg(long)]
    pub friction_all_confinements: bool,
    /// Starting micro-parameters (JSON MicroParams; default the paper's Table 4).
    #[arg(long)]
    pub start: Option<PathBuf>,
    /// Model family to calibrate, with the same stages [default: the start's bond kind,
    /// parallel_bond for Table 4]. flat_joint: Potyondy's flat joints; rolling_resistance:
    /// parallel bonds whose stage 5 fits φ with μr, μ held at the start's; crack_closure:
    /// closing bonds whose closure gap fits the lab UCS curves' toe (needs the curves).
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Axial strain per DEM step (loading rate) of the virtual tests.
    #[arg(long, allow_hyphen_values = true)]
    pub strain_per_step: Option<f64>,
    /// Threads, at least 1 (default: all cores).
    #[arg(long, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Ignore (and overwrite) an existing checkpoint.
    #[arg(long)]
    pub fresh: bool,
    /// Sample cache folder (packed geometries).
    #[arg(long, default_value = "cache/samples")]
    pub sample_cache: PathBuf,
    /// Stop with an error after this many newly computed tests (to exercise resuming).
    #[arg(long, allow_hyphen_values = true, hide = true)]
    pub max_runs: Option<usize>,
    /// Run a --strain-per-step past the quasi-static limit (10× the automatic rate).
    #[arg(long)]
    pub allow_dynamic: bool,
    /// Run past the caps that keep a run within about an hour of CPU (the message gives
    /// the estimate).
    #[arg(long)]
    pub yes: bool,
    #[command(flatten)]
    pub checks: super::LabChecksArgs,
    /// A corrected calibration on a cluster (--resolution above --coarse-resolution).
    #[command(flatten)]
    pub cluster: super::slurm::WaveSlurmArgs,
}

impl From<Args> for CalibrateOptions {
    fn from(a: Args) -> Self {
        CalibrateOptions {
            lab: a.lab,
            out: a.out,
            resolution: a.resolution,
            coarse_resolution: a.coarse_resolution,
            corrections: a.corrections,
            seeds: a.seeds,
            seed: a.seed,
            tolerance: a.tolerance,
            max_iters: a.max_iters,
            polish_iters: a.polish_iters,
            friction_all_confinements: a.friction_all_confinements,
            start: a.start,
            model: a.model.map(Into::into),
            strain_per_step: a.strain_per_step,
            threads: a.threads,
            fresh: a.fresh,
            sample_cache: a.sample_cache,
            max_runs: a.max_runs,
            allow_dynamic: a.allow_dynamic,
            yes: a.yes,
            checks: a.checks.into(),
            slurm: a.cluster.into(),
        }
    }
}

/// A family of the bonded-particle model (`--model`; the library's `Model`, whose ids these are).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum ModelArg {
    /// Parallel bonds (Potyondy & Cundall 2004), the paper's model.
    ParallelBond,
    /// Flat joints (Potyondy 2012): bonded interfaces that keep resisting rotation while
    /// partly broken; lower ν at physical kr and higher T against UCS.
    FlatJoint,
    /// Parallel bonds with rolling resistance μr fitting φ in stage 5, μ held at the start's:
    /// interlocking for steep envelopes, μ kept physical.
    RollingResistance,
    /// Closing bonds: parallel bonds whose compression starts past a closure gap fitted to
    /// the lab curves' toe (after stage 4 in every pass): a crack-closure toe, bonds whole.
    CrackClosure,
    /// Contact bonds over a wide bonding range (Scholtès & Donzé 2013): neighbours within the
    /// range are bonded too, which raises the coordination and the interlocking; τ̄c fits
    /// UCS and σ̄c the Brazilian T in every pass: a steep envelope with μ physical.
    Interlocking,
    /// Flat joints with slits (unbonded, closed elements) over an installation gap, as
    /// Potyondy (2012) built them for Lac du Bonnet granite: the slits carry friction and no
    /// tension, the gap raises the coordination; c̄ fits UCS and σ̄c the Brazilian T in every
    /// pass (hard rock's UCS/T and steep envelope).
    SlitFlatJoint,
}

impl From<ModelArg> for Model {
    fn from(a: ModelArg) -> Self {
        match a {
            ModelArg::ParallelBond => Model::ParallelBond,
            ModelArg::FlatJoint => Model::FlatJoint,
            ModelArg::RollingResistance => Model::RollingResistance,
            ModelArg::CrackClosure => Model::CrackClosure,
            ModelArg::Interlocking => Model::Interlocking,
            ModelArg::SlitFlatJoint => Model::SlitFlatJoint,
        }
    }
}

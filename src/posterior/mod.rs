//! How sure the calibration is: a Bayesian posterior over the stage knobs (Ec, kr, σ̄c, τ̄c,
//! μ) given the lab's UCS, T, c, φ, E and ν, by a Gaussian-process emulator of the DEM
//! trained on one space-filling design (all DEM runs through the calibration's checkpointed
//! evaluator, so a run resumes, or runs on a cluster in waves: `slurm`) and sampled by an
//! affine-invariant ensemble, with DEM re-simulation of posterior draws as the check; and
//! the `rockfit posterior` report.
//!
//! Why an emulator and not GrainLearning-style SMC: SMC spends its DEM budget on one lab
//! file, iteration by iteration (16 × ≤ 5 runs per case); the emulator's design is spent
//! once around the calibrated point and every likelihood (this lab file, the ten synthetic
//! files of the recovery study, a changed noise assumption) is then sampled for free, and
//! its leave-one-out and DEM-verification errors say how far to trust it. Why by hand: the
//! GP crates (friedrich 0.5, egobox-gp) bring their own linear algebra (another nalgebra,
//! ndarray + linfa) for a kernel, a Cholesky and a Nelder–Mead evidence fit that are 200
//! lines on the nalgebra and argmin the crate already uses; an ensemble sampler is 50 lines.

pub mod command;
pub mod design;
pub mod gp;
pub mod likelihood;
pub mod mcmc;
pub mod pipeline;
pub mod plot;
pub mod recovery;
pub mod recovery_report;
pub mod report;
pub mod summary;

/// The posterior's cluster waves are the calibration's (calibrate/waves.rs).
pub use crate::calibrate::waves as slurm;
pub use pipeline::{run, Posterior, Settings};
pub use summary::{summarize, Summary};

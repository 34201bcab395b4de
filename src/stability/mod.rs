//! Stability studies of fitted criteria: the paper's limited-data study, leave-one-σ3-
//! level-out, leave-one-out and k-fold prediction error, bootstrap confidence intervals,
//! and a ranking of the criteria by predictive error. Deterministic for a given seed.
//!
//! API: [`run`]`(&StressTable, &StudyOptions) -> StabilityReport`.

pub mod bootstrap;
pub mod command;
pub mod cross_validation;
pub mod fit_command;
pub mod limited;
pub mod ranking;
pub mod report;

use serde::{Deserialize, Serialize};

use crate::criteria::{CriterionKind, FitMode, FitOptions, StressTable};

pub use bootstrap::ParamInterval;
pub use cross_validation::CvScore;
pub use limited::{LimitedFit, LimitedStudy};
pub use ranking::RankEntry;

/// Options of [`run`].
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StudyOptions {
    /// Fitting options for every refit (a coarser (c, φ) grid than a report fit: the
    /// direct-mode Nelder–Mead refines it anyway).
    pub fit: FitOptions,
    /// Limited-data study: the lowest this many σ2 per σ3 level (paper: 3).
    pub limited_lowest: usize,
    /// Folds of the k-fold study (0 = skip).
    pub k_folds: usize,
    /// Leave-one-out study.
    pub leave_one_out: bool,
    /// Bootstrap resamples (0 = skip).
    pub bootstrap: usize,
    /// Seed of the k-fold shuffle and the bootstrap (ChaCha8).
    pub seed: u64,
    /// Show progress bars.
    pub progress: bool,
}

impl Default for StudyOptions {
    fn default() -> Self {
        Self {
            fit: FitOptions {
                grid_n: 30,
                beta_n: 41,
                starts: 3,
                max_iters: 300,
                keep_maps: false,
                ..Default::default()
            },
            limited_lowest: 3,
            k_folds: 5,
            leave_one_out: true,
            bootstrap: 100,
            seed: 20160203,
            progress: false,
        }
    }
}

/// Everything the stability studies found.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StabilityReport {
    pub source: String,
    pub n_points: usize,
    pub options: StudyOptions,
    pub limited: LimitedStudy,
    pub leave_level_out: Vec<CvScore>,
    pub leave_one_out: Vec<CvScore>,
    pub k_fold: Vec<CvScore>,
    pub bootstrap: Vec<ParamInterval>,
    /// Criteria ordered by predictive error (direct mode), best first.
    pub ranking: Vec<RankEntry>,
    pub notes: Vec<String>,
}

impl StabilityReport {
    /// Pooled prediction RMSE of a criterion in one cross-validation list.
    pub fn cv_rmse(list: &[CvScore], kind: CriterionKind, mode: FitMode) -> f64 {
        list.iter()
            .find(|s| s.criterion == kind && s.mode == mode)
            .map(|s| s.rmse_mpa)
            .unwrap_or(f64::NAN)
    }
}

/// Run every study on `table`.
pub fn run(table: &StressTable, opts: &StudyOptions) -> StabilityReport {
    let mut notes = Vec::new();
    let limited = limited::run(table, opts);
    let (levels, level_of) = table.level_of_rows();
    let leave_level_out = if levels.len() >= 3 {
        let folds: Vec<Vec<usize>> = (0..levels.len())
            .map(|l| (0..table.len()).filter(|&i| level_of[i] == l).collect())
            .collect();
        cross_validation::run(table, &folds, opts, "leave one σ3 level out")
    } else {
        notes.push(format!(
            "leave-one-σ3-level-out skipped: only {} σ3 levels",
            levels.len()
        ));
        Vec::new()
    };
    let leave_one_out = if opts.leave_one_out {
        let folds: Vec<Vec<usize>> = (0..table.len()).map(|i| vec![i]).collect();
        cross_validation::run(table, &folds, opts, "leave one out")
    } else {
        Vec::new()
    };
    let k_fold = if opts.k_folds >= 2 && table.len() >= 2 * opts.k_folds {
        let folds = cross_validation::k_folds(table.len(), opts.k_folds, opts.seed);
        cross_validation::run(table, &folds, opts, "k-fold")
    } else {
        Vec::new()
    };
    let bootstrap = if opts.bootstrap > 0 {
        bootstrap::run(table, opts)
    } else {
        Vec::new()
    };
    let ranking = ranking::rank(table, opts, &leave_level_out, &leave_one_out, &k_fold);
    StabilityReport {
        source: table.source.clone(),
        n_points: table.len(),
        options: opts.clone(),
        limited,
        leave_level_out,
        leave_one_out,
        k_fold,
        bootstrap,
        ranking,
        notes,
    }
}

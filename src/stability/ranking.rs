//! Ranking of the criteria by predictive error (direct mode): leave-one-out RMSE when
//! available, else k-fold, else leave-one-σ3-level-out; the fit RMSE is shown beside it.

use serde::{Deserialize, Serialize};

use super::cross_validation::CvScore;
use super::{StabilityReport, StudyOptions};
use crate::criteria::{fit_all, CriterionKind, FitMode, StressTable};

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RankEntry {
    pub rank: usize,
    pub criterion: CriterionKind,
    pub fit_rmse_mpa: f64,
    pub leave_one_out_rmse_mpa: f64,
    pub k_fold_rmse_mpa: f64,
    pub leave_level_out_rmse_mpa: f64,
    /// Which score the rank is by.
    pub ranked_by: String,
    /// Rank by fit RMSE alone, for comparison.
    pub fit_rank: usize,
}

pub fn rank(
    table: &StressTable,
    opts: &StudyOptions,
    llo: &[CvScore],
    loo: &[CvScore],
    kf: &[CvScore],
) -> Vec<RankEntry> {
    let full = fit_all(table, &opts.fit);
    let d = FitMode::Direct;
    let (by, key): (&str, &[CvScore]) = if !loo.is_empty() {
        ("leave-one-out", loo)
    } else if !kf.is_empty() {
        ("k-fold", kf)
    } else {
        ("leave-one-σ3-level-out", llo)
    };
    let mut e: Vec<RankEntry> = opts
        .fit
        .kinds
        .iter()
        .map(|&k: &CriterionKind| RankEntry {
            rank: 0,
            criterion: k,
            fit_rmse_mpa: full.rmse(k, d),
            leave_one_out_rmse_mpa: StabilityReport::cv_rmse(loo, k, d),
            k_fold_rmse_mpa: StabilityReport::cv_rmse(kf, k, d),
            leave_level_out_rmse_mpa: StabilityReport::cv_rmse(llo, k, d),
            ranked_by: by.to_string(),
            fit_rank: 0,
        })
        .collect();
    let mut by_fit: Vec<usize> = (0..e.len()).collect();
    by_fit.sort_by(|&a, &b| e[a].fit_rmse_mpa.total_cmp(&e[b].fit_rmse_mpa));
    for (r, &i) in by_fit.iter().enumerate() {
        e[i].fit_rank = r + 1;
    }
    let score = |x: &RankEntry| StabilityReport::cv_rmse(key, x.criterion, d);
    e.sort_by(|a, b| {
        score(a)
            .total_cmp(&score(b))
            .then(a.criterion.cmp(&b.criterion))
    });
    for (r, x) in e.iter_mut().enumerate() {
        x.rank = r + 1;
    }
    e
}

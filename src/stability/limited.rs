//! The paper's limited-data study: fit on the lowest few σ2 of each σ3 level, report
//! the fit RMSE on those points and the prediction RMSE on all points.

use serde::{Deserialize, Serialize};

use super::StudyOptions;
use crate::criteria::{fit_all, rmse_of, CriterionKind, FitMode, QuotedParam, StressTable};

/// One criterion and mode in the limited-data study.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LimitedFit {
    pub criterion: CriterionKind,
    pub mode: FitMode,
    pub fit_rmse_mpa: f64,
    pub predict_rmse_mpa: f64,
    pub params: Vec<QuotedParam>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LimitedStudy {
    /// 0-based rows used for fitting.
    pub rows: Vec<usize>,
    pub fits: Vec<LimitedFit>,
}

/// Rows of the lowest `n` σ2 at each σ3 level (ties by file order).
pub fn lowest_sigma2_rows(table: &StressTable, n: usize) -> Vec<usize> {
    let (levels, level_of) = table.level_of_rows();
    let mut rows = Vec::new();
    for l in 0..levels.len() {
        let mut idx: Vec<usize> = (0..table.len()).filter(|&i| level_of[i] == l).collect();
        idx.sort_by(|&a, &b| {
            table.rows[a]
                .sigma2_mpa
                .total_cmp(&table.rows[b].sigma2_mpa)
                .then(a.cmp(&b))
        });
        rows.extend(idx.into_iter().take(n));
    }
    rows.sort();
    rows
}

pub fn run(table: &StressTable, opts: &StudyOptions) -> LimitedStudy {
    let rows = lowest_sigma2_rows(table, opts.limited_lowest);
    let sub = table.subset(&rows);
    let set = fit_all(&sub, &opts.fit);
    let fits = set
        .fits
        .iter()
        .map(|f| LimitedFit {
            criterion: f.criterion,
            mode: f.mode,
            fit_rmse_mpa: f.rmse_mpa,
            predict_rmse_mpa: rmse_of(&f.model, table),
            params: f.params.clone(),
        })
        .collect();
    LimitedStudy { rows, fits }
}

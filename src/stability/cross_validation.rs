//! Cross-validated prediction error: refit without each held-out group (σ3 level,
//! single point or k-fold), predict the held-out σ1, pool the squared errors.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::StudyOptions;
use crate::criteria::{fit_all, CriterionKind, FitMode, StressTable};

/// Pooled prediction RMSE of one criterion and mode over all held-out points.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CvScore {
    pub criterion: CriterionKind,
    pub mode: FitMode,
    pub rmse_mpa: f64,
    pub n_predicted: usize,
    /// Held-out points where the refitted criterion had no σ1 ≥ σ2 (predicted σ2).
    pub n_flagged: usize,
    /// Folds where the criterion could not be refitted (its points are not counted).
    pub n_failed_folds: usize,
}

/// k folds of a seeded shuffle of 0..n.
pub fn k_folds(n: usize, k: usize, seed: u64) -> Vec<Vec<usize>> {
    let mut idx: Vec<usize> = (0..n).collect();
    idx.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let mut folds = vec![Vec::new(); k];
    for (j, i) in idx.into_iter().enumerate() {
        folds[j % k].push(i);
    }
    for f in &mut folds {
        f.sort();
    }
    folds
}

/// Prediction RMSE for each (criterion, mode) with each fold held out in turn.
pub fn run(
    table: &StressTable,
    folds: &[Vec<usize>],
    opts: &StudyOptions,
    what: &str,
) -> Vec<CvScore> {
    let pb = if opts.progress {
        crate::progress::bar(folds.len() as u64, what)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let keys: Vec<(CriterionKind, FitMode)> = opts
        .fit
        .kinds
        .iter()
        .flat_map(|&k| [(k, FitMode::Paper), (k, FitMode::Direct)])
        .collect();
    // Per fold: for each key, (sum of squares, n, flagged, failed).
    let per_fold: Vec<Vec<(f64, usize, usize, usize)>> = folds
        .par_iter()
        .map(|test| {
            let train: Vec<usize> = (0..table.len()).filter(|i| !test.contains(i)).collect();
            let set = fit_all(&table.subset(&train), &opts.fit);
            let out = keys
                .iter()
                .map(|&(k, m)| match set.get(k, m) {
                    Some(f) => {
                        let (mut ss, mut fl) = (0.0, 0);
                        for &i in test {
                            let r = &table.rows[i];
                            let p = f.model.predict(r.sigma2_mpa, r.sigma3_mpa);
                            ss += (p.sigma1_mpa - r.sigma1_mpa).powi(2);
                            fl += p.flagged as usize;
                        }
                        (ss, test.len(), fl, 0)
                    }
                    None => (0.0, 0, 0, 1),
                })
                .collect();
            pb.inc(1);
            out
        })
        .collect();
    pb.finish_and_clear();
    keys.iter()
        .enumerate()
        .map(|(j, &(criterion, mode))| {
            let (mut ss, mut n, mut fl, mut failed) = (0.0, 0, 0, 0);
            for f in &per_fold {
                ss += f[j].0;
                n += f[j].1;
                fl += f[j].2;
                failed += f[j].3;
            }
            CvScore {
                criterion,
                mode,
                rmse_mpa: if n > 0 {
                    (ss / n as f64).sqrt()
                } else {
                    f64::NAN
                },
                n_predicted: n,
                n_flagged: fl,
                n_failed_folds: failed,
            }
        })
        .collect()
}

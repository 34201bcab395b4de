//! Bootstrap of the direct-mode parameters: refit on resamples (rows drawn with
//! replacement, one seeded ChaCha8 stream per resample so threads do not matter)
//! and report percentile confidence intervals of the quoted parameters.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::StudyOptions;
use crate::criteria::{fit_all, CriterionKind, FitMode, StressTable};

/// A 95 % percentile interval of one quoted parameter.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ParamInterval {
    pub criterion: CriterionKind,
    pub name: String,
    pub unit: String,
    /// Value fitted on all data.
    pub estimate: f64,
    pub median: f64,
    pub lo_2_5: f64,
    pub hi_97_5: f64,
    /// Resamples that gave a finite value.
    pub n: usize,
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let x = q * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    if i + 1 < sorted.len() {
        sorted[i] * (1.0 - f) + sorted[i + 1] * f
    } else {
        sorted[i]
    }
}

pub fn run(table: &StressTable, opts: &StudyOptions) -> Vec<ParamInterval> {
    let full = fit_all(table, &opts.fit);
    let n = table.len();
    let pb = if opts.progress {
        crate::progress::bar(opts.bootstrap as u64, "bootstrap")
    } else {
        indicatif::ProgressBar::hidden()
    };
    let samples: Vec<Vec<(CriterionKind, Vec<f64>)>> = (0..opts.bootstrap)
        .into_par_iter()
        .map(|b| {
            let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
            rng.set_stream(b as u64 + 1);
            let idx: Vec<usize> = (0..n).map(|_| rng.gen_range(0..n)).collect();
            let set = fit_all(&table.subset(&idx), &opts.fit);
            pb.inc(1);
            set.fits
                .iter()
                .filter(|f| f.mode == FitMode::Direct)
                .map(|f| (f.criterion, f.params.iter().map(|p| p.value).collect()))
                .collect()
        })
        .collect();
    pb.finish_and_clear();
    let mut out = Vec::new();
    for f in full.fits.iter().filter(|f| f.mode == FitMode::Direct) {
        for (j, p) in f.params.iter().enumerate() {
            let mut v: Vec<f64> = samples
                .iter()
                .filter_map(|s| s.iter().find(|(k, _)| *k == f.criterion).map(|(_, v)| v[j]))
                .filter(|x| x.is_finite())
                .collect();
            v.sort_by(f64::total_cmp);
            out.push(ParamInterval {
                criterion: f.criterion,
                name: p.name.clone(),
                unit: p.unit.clone(),
                estimate: p.value,
                median: quantile(&v, 0.5),
                lo_2_5: quantile(&v, 0.025),
                hi_97_5: quantile(&v, 0.975),
                n: v.len(),
            });
        }
    }
    out
}

//! What the draws say: per knob the median and 90 % credible interval beside the calibrated
//! value and the prior's interval (a posterior nearly as wide as the prior is "not
//! identified"), the posterior correlations, and posterior-predictive bands of every lab
//! observation.

use serde::{Deserialize, Serialize};

use super::gp::Z90;
use super::pipeline::{verified_coverage, Posterior};

/// A knob whose 90 % interval (in log space) is at least this fraction of the prior's is
/// reported as not identified: the data barely narrowed it.
pub const NOT_IDENTIFIED_FRACTION: f64 = 0.7;

/// One knob's marginal, in the knob's unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Marginal {
    pub knob: String,
    pub label: String,
    pub point: f64,
    pub median: f64,
    pub q05: f64,
    pub q95: f64,
    pub prior_q05: f64,
    pub prior_q95: f64,
    /// Width of the 90 % interval over the prior's, in log space.
    pub width_ratio: f64,
    pub identified: bool,
    /// Whether the calibrated value lies in the 90 % interval.
    pub point_inside: bool,
    /// The knob at the draw of highest posterior density.
    #[serde(default)]
    pub mode: f64,
}

/// One lab observation against the posterior predictive of the model's n-seed mean.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Band {
    pub label: String,
    pub lab: f64,
    pub lab_sd: f64,
    pub q05: f64,
    pub median: f64,
    pub q95: f64,
    /// Emulator leave-one-out RMS error and 90 % coverage (emulated space).
    pub loo_rmse: f64,
    pub loo_coverage_90: f64,
    /// Fraction of DEM-verified draws inside the emulator's 90 % band (None: none verified).
    pub verified_coverage_90: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub marginals: Vec<Marginal>,
    /// Pearson correlations of the log knob values, row-major.
    pub correlations: Vec<Vec<f64>>,
    pub bands: Vec<Band>,
    pub draws: usize,
    pub acceptance: f64,
    pub dem_evaluations: usize,
}

/// The q-quantile of sorted values (linear interpolation).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = q * (sorted.len() - 1) as f64;
    let (i, f) = (h.floor() as usize, h - h.floor());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + f * (sorted[j] - sorted[i])
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(|a, b| a.total_cmp(b));
    v
}

pub fn summarize(p: &Posterior) -> Summary {
    let s = &p.chain.samples;
    let d = p.axes.len();
    let best = p
        .chain
        .log_p
        .iter()
        .enumerate()
        .fold(
            (0, f64::NEG_INFINITY),
            |b, (i, &l)| if l > b.1 { (i, l) } else { b },
        )
        .0;
    let marginals = p
        .axes
        .iter()
        .enumerate()
        .map(|(j, a)| {
            let u = sorted(s.iter().map(|x| x[j]).collect());
            let (q05, q95) = (quantile(&u, 0.05), quantile(&u, 0.95));
            let width_ratio = (q95 - q05) / 0.9;
            let (lo, hi) = (a.value(q05), a.value(q95));
            Marginal {
                knob: a.knob.id.clone(),
                label: a.knob.label().to_string(),
                point: a.point,
                median: a.value(quantile(&u, 0.5)),
                q05: lo,
                q95: hi,
                prior_q05: a.value(0.05),
                prior_q95: a.value(0.95),
                width_ratio,
                identified: width_ratio < NOT_IDENTIFIED_FRACTION,
                point_inside: (lo..=hi).contains(&a.point),
                mode: s.get(best).map_or(f64::NAN, |x| a.value(x[j])),
            }
        })
        .collect();
    let n = s.len().max(1) as f64;
    let mean: Vec<f64> = (0..d)
        .map(|j| s.iter().map(|x| x[j]).sum::<f64>() / n)
        .collect();
    let cov = |i: usize, j: usize| {
        s.iter()
            .map(|x| (x[i] - mean[i]) * (x[j] - mean[j]))
            .sum::<f64>()
            / n
    };
    let correlations = (0..d)
        .map(|i| {
            (0..d)
                .map(|j| cov(i, j) / (cov(i, i) * cov(j, j)).sqrt())
                .collect()
        })
        .collect();
    let mut draw = crate::diagnose::noise::normals(p.settings.seed ^ 0x9e37);
    let bands = p
        .lab
        .iter()
        .enumerate()
        .map(|(r, o)| {
            let g = &p.emulators[r];
            let resp = o.response;
            let v = sorted(
                s.iter()
                    .map(|u| {
                        let (m, var) = g.predict(u);
                        resp.from_space(m + (var + p.model_var[r]).sqrt() * draw())
                    })
                    .collect(),
            );
            Band {
                label: resp.label().to_string(),
                lab: o.value,
                lab_sd: o.sd,
                q05: quantile(&v, 0.05),
                median: quantile(&v, 0.5),
                q95: quantile(&v, 0.95),
                loo_rmse: p.loo[r].rmse,
                loo_coverage_90: p.loo[r].coverage_90,
                verified_coverage_90: verified_coverage(&p.verified, r),
            }
        })
        .collect();
    Summary {
        marginals,
        correlations,
        bands,
        draws: s.len(),
        acceptance: p.chain.acceptance,
        dem_evaluations: p.design.len() + p.skipped.len() + p.verified.len(),
    }
}

/// Whether the lab value lies in the band widened by its own scatter (the predictive of a
/// new lab mean, not of the model alone).
pub fn lab_in_band(b: &Band) -> bool {
    b.lab >= b.q05 - Z90 * b.lab_sd && b.lab <= b.q95 + Z90 * b.lab_sd
}

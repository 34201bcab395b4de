//! The numbers the campaign report states beyond the fits: the paper's published values it
//! is compared with, the σ2 effect per σ3 level, the seed noise floor of a state mean, and
//! the rank correlation its answers use. report.rs words them and re-exports them.

use serde::Serialize;

use crate::campaign::campaign::StateResult;
use crate::campaign::runner::Stats;
use crate::campaign::schedule::State;
use crate::criteria::CriterionKind;

/// The paper's (Mehranpour & Kulatilake 2016) published full-data σ1 RMSE, MPa
/// (their table of the criteria's fits). Its Drucker–Prager is a free fit.
pub const PAPER_RMSE_MPA: [(CriterionKind, f64); 8] = [
    (CriterionKind::MohrCoulomb, 0.669),
    (CriterionKind::HoekBrown, 0.664),
    (CriterionKind::ModifiedLade, 0.212),
    (CriterionKind::ModifiedWiebolsCook, 0.304),
    (CriterionKind::MogiLinear, 0.219),
    (CriterionKind::MogiPower, 0.210),
    (CriterionKind::ModifiedMogi, 0.200),
    (CriterionKind::DruckerPragerFree, 0.754),
];
/// The paper's RMSE of a criterion (NaN where it published none).
fn paper_rmse(k: CriterionKind) -> f64 {
    PAPER_RMSE_MPA
        .iter()
        .find(|x| x.0 == k)
        .map_or(f64::NAN, |x| x.1)
}

/// The paper's lowest RMSE over some criteria.
pub(super) fn paper_best(kinds: &[CriterionKind]) -> f64 {
    kinds
        .iter()
        .map(|&k| paper_rmse(k))
        .fold(f64::NAN, f64::min)
}

/// The paper's fitted parameters where it quotes them.
pub const PAPER_PARAMS: [(CriterionKind, &str); 5] = [
    (CriterionKind::ModifiedLade, "c = 1.97 MPa, φ = 20.38°"),
    (
        CriterionKind::ModifiedWiebolsCook,
        "c = 1.82 MPa, φ = 21.88°",
    ),
    (CriterionKind::MogiLinear, "τoct = 0.1718·(σ1+σ3) + 1.7478"),
    (CriterionKind::ModifiedMogi, "β = 0.04"),
    (CriterionKind::DruckerPragerFree, "√J2 = 0.3652·J1 + 2.6377"),
];
/// The paper's limited-data study (lowest three σ2 per σ3 level, 12 of 29 points):
/// (criterion, fit RMSE, prediction RMSE on all 29), MPa. The paper's "Mogi" is compared
/// with Mogi 1971 (linear).
pub const PAPER_LIMITED_MPA: [(CriterionKind, f64, f64); 3] = [
    (CriterionKind::MogiLinear, 0.13, 0.23),
    (CriterionKind::ModifiedLade, 0.16, 0.40),
    (CriterionKind::ModifiedWiebolsCook, 0.17, 0.47),
];
/// The largest strength gain from σ2 the paper saw, %.
pub const PAPER_MAX_SIGMA2_GAIN_PCT: f64 = 25.0;

/// σ2 effect at one σ3 level.
#[derive(Clone, Debug, Serialize)]
pub struct Sigma2Effect {
    pub sigma3_mpa: f64,
    pub base_sigma2_mpa: f64,
    pub base_sigma1_mpa: f64,
    /// (σ2, gain %, ± %) per state of the level, σ2 ascending.
    pub gains: Vec<(f64, f64, f64)>,
    pub max_gain_pct: f64,
    pub max_gain_pm_pct: f64,
    pub sigma2_at_max_mpa: f64,
    /// σ1 falls after its maximum by more than twice the uncertainty (false where the
    /// uncertainty is not measured: one seed).
    pub falls_after_max: bool,
}

/// σ2 effect per σ3 level (base: the lowest σ2 of the level, normally σ2 = σ3).
pub fn sigma2_effects(states: &[StateResult]) -> Vec<Sigma2Effect> {
    let mut levels: Vec<f64> = Vec::new();
    for s in states {
        if !levels.iter().any(|l| (l - s.state.sigma3_mpa).abs() < 1e-6) {
            levels.push(s.state.sigma3_mpa);
        }
    }
    levels.sort_by(f64::total_cmp);
    let mut out = Vec::new();
    for l in levels {
        let mut lv: Vec<&StateResult> = states
            .iter()
            .filter(|s| (s.state.sigma3_mpa - l).abs() < 1e-6)
            .collect();
        lv.sort_by(|a, b| a.state.sigma2_mpa.total_cmp(&b.state.sigma2_mpa));
        let b = lv[0];
        let base = b.sigma1_mpa.mean;
        // Paired by seed: every state of a seed uses the same packing, so the gain's error is
        // the scatter of the per-seed differences, not of the two means independently.
        let gains: Vec<(f64, f64, f64)> = lv
            .iter()
            .map(|s| {
                let diffs: Vec<f64> = s
                    .records
                    .iter()
                    .filter_map(|r| {
                        b.records
                            .iter()
                            .find(|q| q.seed == r.seed)
                            .map(|q| r.peak_mpa - q.peak_mpa)
                    })
                    .collect();
                let pm = if std::ptr::eq(*s, b) {
                    0.0
                } else if diffs.len() >= 2 {
                    100.0 * Stats::of(&diffs).sem() / base
                } else if s.sigma1_mpa.n < 2 && b.sigma1_mpa.n < 2 {
                    // one seed: the uncertainty is not measured, not zero
                    f64::NAN
                } else {
                    100.0 * (s.sigma1_mpa.sem().powi(2) + b.sigma1_mpa.sem().powi(2)).sqrt() / base
                };
                (
                    s.state.sigma2_mpa,
                    100.0 * (s.sigma1_mpa.mean - base) / base,
                    pm,
                )
            })
            .collect();
        let (imax, &(s2max, gmax, pmmax)) = gains
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
            .unwrap();
        let last = gains.last().unwrap();
        let falls = imax + 1 < gains.len() && gmax - last.1 > 2.0 * pmmax.max(last.2);
        out.push(Sigma2Effect {
            sigma3_mpa: l,
            base_sigma2_mpa: b.state.sigma2_mpa,
            base_sigma1_mpa: base,
            gains,
            max_gain_pct: gmax,
            max_gain_pm_pct: pmmax,
            sigma2_at_max_mpa: s2max,
            falls_after_max: falls,
        });
    }
    out
}

/// Seed scatter of σ1: (RMS std per state, noise floor of a state mean after removing each
/// seed's offset common to all states). The same packings are used at every state, so a
/// weak seed is weak everywhere; that common part shifts the whole envelope (absorbed by a
/// criterion's cohesion term) and is not noise in the fit.
pub fn noise_floor(states: &[StateResult]) -> (f64, f64) {
    let n_st = states.len().max(1) as f64;
    let rms_std = (states.iter().map(|r| r.sigma1_mpa.std.powi(2)).sum::<f64>() / n_st).sqrt();
    let mut seeds: Vec<u64> = states
        .iter()
        .flat_map(|s| s.records.iter().map(|r| r.seed))
        .collect();
    seeds.sort();
    seeds.dedup();
    let offset = |seed: u64| {
        let d: Vec<f64> = states
            .iter()
            .filter_map(|s| {
                s.records
                    .iter()
                    .find(|r| r.seed == seed)
                    .map(|r| r.peak_mpa - s.sigma1_mpa.mean)
            })
            .collect();
        d.iter().sum::<f64>() / d.len().max(1) as f64
    };
    let offs: Vec<(u64, f64)> = seeds.iter().map(|&s| (s, offset(s))).collect();
    let (mut ss, mut dof) = (0.0, 0.0);
    for s in states {
        let k = s.records.len();
        if k < 2 {
            continue;
        }
        let e: Vec<f64> = s
            .records
            .iter()
            .map(|r| {
                let o = offs.iter().find(|x| x.0 == r.seed).map_or(0.0, |x| x.1);
                r.peak_mpa - o
            })
            .collect();
        let st = Stats::of(&e);
        ss += st.std.powi(2) * (k - 1) as f64 / k as f64;
        dof += 1.0;
    }
    // Removing one offset per seed from n_states states leaves a factor n/(n−1) of variance.
    let corr = if n_st > 1.0 { n_st / (n_st - 1.0) } else { 1.0 };
    let floor = if dof > 0.0 {
        (corr * ss / dof).sqrt()
    } else {
        f64::NAN
    };
    (rms_std, floor)
}

/// Orientation summary of the crack normals of one state (pooled over seeds).
#[derive(Clone, Debug, Serialize)]
pub struct CrackFabric {
    pub state: State,
    pub tensile: usize,
    pub shear: usize,
    /// Mean squared direction cosines ⟨nx²⟩, ⟨ny²⟩, ⟨nz²⟩ (x = σ3, y = σ2, z = σ1); 1/3 each
    /// for an isotropic fabric.
    pub n2: [f64; 3],
    pub file: String,
}

/// Spearman rank correlation of two equally long lists.
pub(super) fn spearman(a: &[f64], b: &[f64]) -> f64 {
    let rank = |v: &[f64]| {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
        let mut r = vec![0.0; v.len()];
        for (k, &i) in idx.iter().enumerate() {
            r[i] = k as f64;
        }
        r
    };
    let (ra, rb) = (rank(a), rank(b));
    let n = a.len() as f64;
    let d2: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - y).powi(2)).sum();
    1.0 - 6.0 * d2 / (n * (n * n - 1.0))
}

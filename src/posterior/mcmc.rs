//! The sampler: Goodman & Weare's affine-invariant ensemble (stretch move, a = 2), as in
//! emcee. It needs no tuning of a proposal, and its moves follow the correlations (σ̄c with
//! τ̄c, Ec with kr) that make one-at-a-time Metropolis slow. Walkers update in turn from a
//! seeded stream: the same seed gives the same chain on any thread count.

use rand::{Rng, SeedableRng};

/// Stretch scale of the move (emcee's default).
const A: f64 = 2.0;

/// Draws from an ensemble run.
#[derive(Clone, Debug)]
pub struct Chain {
    /// Kept positions (after burn-in, thinned), walker-major within each kept step.
    pub samples: Vec<Vec<f64>>,
    /// Their log densities.
    pub log_p: Vec<f64>,
    /// Accepted moves / proposed moves over the whole run.
    pub acceptance: f64,
}

/// Run `init.len()` walkers (≥ 2 × dimension) for `steps` steps, drop the first `burn`,
/// keep every `thin`-th. `log_p` returns −∞ outside the support.
pub fn ensemble(
    log_p: &dyn Fn(&[f64]) -> f64,
    init: Vec<Vec<f64>>,
    steps: usize,
    burn: usize,
    thin: usize,
    seed: u64,
) -> Chain {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let n = init.len();
    let d = init.first().map_or(0, |w| w.len());
    let mut pos = init;
    let mut lp: Vec<f64> = pos.iter().map(|w| log_p(w)).collect();
    let (mut acc, mut tried) = (0usize, 0usize);
    let mut chain = Chain {
        samples: Vec::new(),
        log_p: Vec::new(),
        acceptance: 0.0,
    };
    for step in 0..steps {
        for k in 0..n {
            let mut j = rng.gen_range(0..n - 1);
            if j >= k {
                j += 1;
            }
            // z ~ g(z) ∝ 1/√z on [1/a, a]
            let z = ((A - 1.0) * rng.gen::<f64>() + 1.0).powi(2) / A;
            let y: Vec<f64> = (0..d)
                .map(|i| pos[j][i] + z * (pos[k][i] - pos[j][i]))
                .collect();
            let ly = log_p(&y);
            let log_ratio = (d as f64 - 1.0) * z.ln() + ly - lp[k];
            tried += 1;
            if ly.is_finite() && rng.gen::<f64>().ln() < log_ratio {
                pos[k] = y;
                lp[k] = ly;
                acc += 1;
            }
        }
        if step >= burn && (step - burn) % thin.max(1) == 0 {
            chain.samples.extend(pos.iter().cloned());
            chain.log_p.extend(lp.iter().cloned());
        }
    }
    chain.acceptance = acc as f64 / tried.max(1) as f64;
    chain
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A correlated 2-D Gaussian (ρ = 0.9, s.d. 1 and 0.2): the chain's mean, covariance and
    /// 90 % coverage of each marginal match the known posterior.
    #[test]
    fn the_sampler_recovers_a_correlated_gaussian() {
        let (m, s, rho) = ([1.0, -2.0], [1.0, 0.2], 0.9);
        let log_p = |x: &[f64]| {
            let a = (x[0] - m[0]) / s[0];
            let b = (x[1] - m[1]) / s[1];
            -(a * a - 2.0 * rho * a * b + b * b) / (2.0 * (1.0 - rho * rho))
        };
        let init: Vec<Vec<f64>> = (0..16)
            .map(|i| vec![3.0 + 0.01 * i as f64, 0.0 - 0.01 * i as f64])
            .collect();
        let c = ensemble(&log_p, init, 3000, 500, 2, 7);
        let n = c.samples.len() as f64;
        let mean: Vec<f64> = (0..2)
            .map(|i| c.samples.iter().map(|x| x[i]).sum::<f64>() / n)
            .collect();
        let cov = |i: usize, j: usize| {
            c.samples
                .iter()
                .map(|x| (x[i] - mean[i]) * (x[j] - mean[j]))
                .sum::<f64>()
                / n
        };
        assert!(
            (mean[0] - 1.0).abs() < 0.1 && (mean[1] + 2.0).abs() < 0.02,
            "{mean:?}"
        );
        assert!((cov(0, 0).sqrt() - 1.0).abs() < 0.1, "{}", cov(0, 0));
        assert!((cov(1, 1).sqrt() - 0.2).abs() < 0.02, "{}", cov(1, 1));
        let r = cov(0, 1) / (cov(0, 0) * cov(1, 1)).sqrt();
        assert!((r - 0.9).abs() < 0.04, "ρ {r}");
        for i in 0..2 {
            let z = crate::posterior::gp::Z90 * s[i];
            let inside = c
                .samples
                .iter()
                .filter(|x| (x[i] - m[i]).abs() <= z)
                .count() as f64;
            assert!((inside / n - 0.9).abs() < 0.03, "coverage {}", inside / n);
        }
        assert!(c.acceptance > 0.2 && c.acceptance < 0.9, "{}", c.acceptance);
    }

    /// Support bounds hold: no draw outside a box the density is zero outside of.
    #[test]
    fn draws_stay_in_the_support() {
        let log_p = |x: &[f64]| {
            if x.iter().all(|v| (0.0..=1.0).contains(v)) {
                0.0
            } else {
                f64::NEG_INFINITY
            }
        };
        let init: Vec<Vec<f64>> = (0..8).map(|i| vec![0.4 + 0.02 * i as f64; 3]).collect();
        let c = ensemble(&log_p, init, 400, 100, 1, 1);
        assert!(c.samples.iter().flatten().all(|v| (0.0..=1.0).contains(v)));
        let m = c.samples.iter().map(|x| x[0]).sum::<f64>() / c.samples.len() as f64;
        assert!((m - 0.5).abs() < 0.06, "{m}");
    }
}

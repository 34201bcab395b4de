//! The emulator: a Gaussian process (squared-exponential ARD kernel on a linear trend) of one
//! DEM response over the unit design cube, its hyperparameters by maximum marginal likelihood
//! (Nelder–Mead), and its closed-form leave-one-out predictions as the honest accuracy check.

use anyhow::{anyhow, bail, Result};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// Range of the fitted length scales, in units of the design cube's side.
const LENGTH_RANGE: (f64, f64) = (0.05, 20.0);
/// Largest nugget variance, as a fraction of the standardized residual variance.
const MAX_NOISE: f64 = 1.0;

/// A fitted Gaussian process y(u) = β₀ + βᵀu + f(u) + ε, f ~ GP(0, s² exp(−½ Σ (Δu/ℓ)²)).
#[derive(Clone, Debug)]
pub struct Gp {
    x: Vec<Vec<f64>>,
    trend: Vec<f64>,
    /// Residuals are divided by this before the GP sees them.
    scale: f64,
    pub length: Vec<f64>,
    /// Signal and nugget variances in standardized units.
    pub signal_var: f64,
    pub noise_var: f64,
    chol: Cholesky<f64, Dyn>,
    alpha: DVector<f64>,
    resid: DVector<f64>,
}

fn trend_at(beta: &[f64], u: &[f64]) -> f64 {
    beta[0] + beta[1..].iter().zip(u).map(|(b, x)| b * x).sum::<f64>()
}

/// Least squares of y on [1, u] (ridge-stabilised: fewer points than knobs stays solvable).
fn fit_trend(x: &[Vec<f64>], y: &[f64]) -> Vec<f64> {
    let d = x[0].len();
    let a = DMatrix::from_fn(
        x.len(),
        d + 1,
        |i, j| if j == 0 { 1.0 } else { x[i][j - 1] },
    );
    let mut ata = a.transpose() * &a;
    for j in 1..=d {
        ata[(j, j)] += 1e-8 * x.len() as f64;
    }
    let aty = a.transpose() * DVector::from_column_slice(y);
    match ata.cholesky() {
        Some(c) => c.solve(&aty).iter().cloned().collect(),
        None => {
            let mut b = vec![0.0; d + 1];
            b[0] = y.iter().sum::<f64>() / y.len() as f64;
            b
        }
    }
}

fn kernel(a: &[f64], b: &[f64], length: &[f64], s2: f64) -> f64 {
    let r2: f64 = a
        .iter()
        .zip(b)
        .zip(length)
        .map(|((p, q), l)| ((p - q) / l).powi(2))
        .sum();
    s2 * (-0.5 * r2).exp()
}

fn gram(x: &[Vec<f64>], length: &[f64], s2: f64, n2: f64) -> DMatrix<f64> {
    let n = x.len();
    DMatrix::from_fn(n, n, |i, j| {
        kernel(&x[i], &x[j], length, s2) + if i == j { n2 } else { 0.0 }
    })
}

/// θ = (ln ℓ₁..ℓ_d, ln s², ln σ²) → (ℓ, s², σ²), held inside the fitting box.
fn unpack(theta: &[f64], d: usize, min_noise: f64) -> (Vec<f64>, f64, f64) {
    let length = theta[..d]
        .iter()
        .map(|t| t.exp().clamp(LENGTH_RANGE.0, LENGTH_RANGE.1))
        .collect();
    let s2 = theta[d].exp().clamp(1e-4, 1e2);
    let floor = min_noise.max(1e-8);
    let n2 = theta[d + 1].exp().clamp(floor, MAX_NOISE.max(floor));
    (length, s2, n2)
}

struct Evidence<'a> {
    x: &'a [Vec<f64>],
    r: DVector<f64>,
    min_noise: f64,
}

impl Evidence<'_> {
    /// Negative log marginal likelihood (up to a constant).
    fn nll(&self, theta: &[f64]) -> f64 {
        let d = self.x[0].len();
        let (l, s2, n2) = unpack(theta, d, self.min_noise);
        let Some(c) = gram(self.x, &l, s2, n2).cholesky() else {
            return 1e12;
        };
        let a = c.solve(&self.r);
        let logdet: f64 = c.l_dirty().diagonal().iter().map(|v| v.ln()).sum::<f64>() * 2.0;
        0.5 * self.r.dot(&a) + 0.5 * logdet
    }
}

impl CostFunction for Evidence<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, t: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.nll(t))
    }
}

impl Gp {
    /// Fit to points `x` (the unit cube) and values `y`; `min_noise_var` is the known noise
    /// variance of each y (seed scatter of a mean), in y's units², a floor under the nugget.
    pub fn fit(x: &[Vec<f64>], y: &[f64], min_noise_var: f64) -> Result<Gp> {
        if x.len() != y.len() || x.len() < 3 {
            bail!("emulator: needs at least 3 design points, got {}", x.len());
        }
        if y.iter().any(|v| !v.is_finite()) {
            bail!("emulator: a design point gave a non-finite response");
        }
        let d = x[0].len();
        let trend = fit_trend(x, y);
        let raw: Vec<f64> = x
            .iter()
            .zip(y)
            .map(|(u, v)| v - trend_at(&trend, u))
            .collect();
        let var = raw.iter().map(|r| r * r).sum::<f64>() / raw.len() as f64;
        // a response the trend explains to within its noise (ln T = ln σ̄c + const) must not
        // blow the noise up to thousands of standardized units
        let scale = match (var + min_noise_var.max(0.0)).sqrt() {
            s if s > 0.0 => s,
            _ => 1.0,
        };
        let r = DVector::from_iterator(raw.len(), raw.iter().map(|v| v / scale));
        let ev = Evidence {
            x,
            r: r.clone(),
            min_noise: min_noise_var / (scale * scale),
        };
        // Several starts: the evidence of 20–60 points is often bimodal in ℓ.
        let mut best: Option<(f64, Vec<f64>)> = None;
        for l0 in [0.3f64, 1.0, 3.0] {
            let mut t0 = vec![l0.ln(); d];
            t0.push(0.0);
            t0.push((ev.min_noise.max(1e-4)).ln());
            let mut simplex = vec![t0.clone()];
            for k in 0..t0.len() {
                let mut v = t0.clone();
                v[k] += 0.7;
                simplex.push(v);
            }
            let solver = NelderMead::new(simplex)
                .with_sd_tolerance(1e-5)
                .map_err(|e| anyhow!("{e}"))?;
            let ev_k = Evidence {
                x,
                r: r.clone(),
                min_noise: ev.min_noise,
            };
            let res = Executor::new(ev_k, solver)
                .configure(|s| s.max_iters(400))
                .run()
                .map_err(|e| anyhow!("emulator fit: {e}"))?;
            let st = res.state();
            if let Some(p) = st.get_best_param() {
                let c = st.get_best_cost();
                if best.as_ref().is_none_or(|b| c < b.0) {
                    best = Some((c, p.clone()));
                }
            }
        }
        let theta = best
            .ok_or_else(|| anyhow!("emulator fit found no hyperparameters"))?
            .1;
        let (length, signal_var, noise_var) = unpack(&theta, d, ev.min_noise);
        let chol = gram(x, &length, signal_var, noise_var)
            .cholesky()
            .ok_or_else(|| anyhow!("emulator: covariance not positive definite"))?;
        let alpha = chol.solve(&r);
        Ok(Gp {
            x: x.to_vec(),
            trend,
            scale,
            length,
            signal_var,
            noise_var,
            chol,
            alpha,
            resid: r,
        })
    }

    /// Mean and variance of the smooth response at u (the nugget excluded: what a
    /// many-seed mean would read), in y's units.
    pub fn predict(&self, u: &[f64]) -> (f64, f64) {
        let k = DVector::from_iterator(
            self.x.len(),
            self.x
                .iter()
                .map(|xi| kernel(xi, u, &self.length, self.signal_var)),
        );
        let mean = k.dot(&self.alpha);
        let v = self
            .chol
            .l_dirty()
            .solve_lower_triangular(&k)
            .unwrap_or(k.clone());
        let var = (self.signal_var - v.dot(&v)).max(0.0);
        (
            trend_at(&self.trend, u) + self.scale * mean,
            self.scale * self.scale * var,
        )
    }

    /// Nugget variance in y's units² (the fitted noise of one training value).
    pub fn noise_var(&self) -> f64 {
        self.noise_var * self.scale * self.scale
    }

    /// Leave-one-out predictions (mean, variance of the held-out *value*, nugget included)
    /// at every training point, by the closed form μ₋ᵢ = yᵢ − αᵢ/[K⁻¹]ᵢᵢ, σ²₋ᵢ = 1/[K⁻¹]ᵢᵢ
    /// (hyperparameters and trend as fitted on all points).
    pub fn loo(&self) -> Vec<(f64, f64)> {
        let n = self.x.len();
        let kinv = self.chol.inverse();
        (0..n)
            .map(|i| {
                let kii = kinv[(i, i)];
                let m = self.resid[i] - self.alpha[i] / kii;
                (
                    trend_at(&self.trend, &self.x[i]) + self.scale * m,
                    self.scale * self.scale / kii,
                )
            })
            .collect()
    }
}

/// How well the leave-one-out predictions hold: RMS error, and the fraction of held-out
/// values inside their 90 % predictive band (≈ 0.9 when the emulator's variance is honest).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LooCheck {
    pub rmse: f64,
    pub coverage_90: f64,
    /// RMS of the standardized LOO errors (≈ 1 when honest).
    pub rms_z: f64,
}

pub fn loo_check(gp: &Gp, y: &[f64]) -> LooCheck {
    let loo = gp.loo();
    let n = y.len() as f64;
    let (mut se, mut inside, mut z2) = (0.0, 0.0, 0.0);
    for ((m, v), yi) in loo.iter().zip(y) {
        let e = yi - m;
        se += e * e;
        let z = e / v.sqrt();
        z2 += z * z;
        if z.abs() <= Z90 {
            inside += 1.0;
        }
    }
    LooCheck {
        rmse: (se / n).sqrt(),
        coverage_90: inside / n,
        rms_z: (z2 / n).sqrt(),
    }
}

/// The two-sided 90 % standard-normal quantile.
pub const Z90: f64 = 1.6448536269514722;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::posterior::design::latin_hypercube;

    fn f(u: &[f64]) -> f64 {
        (3.0 * u[0]).sin() + 2.0 * u[1] * u[1] + 0.5 * u[0] * u[1]
    }

    /// A smooth 2-D function from 30 Latin-hypercube points: held-out error within 3 % of
    /// its range, and the LOO check says about as much as the held-out error does.
    #[test]
    fn the_emulator_reproduces_a_smooth_function_and_its_loo_is_honest() {
        let x = latin_hypercube(30, 2, 5);
        let y: Vec<f64> = x.iter().map(|u| f(u)).collect();
        let gp = Gp::fit(&x, &y, 1e-10).unwrap();
        let test = latin_hypercube(200, 2, 99);
        let mut se = 0.0;
        let mut inside = 0;
        for u in &test {
            let (m, v) = gp.predict(u);
            se += (m - f(u)).powi(2);
            if (m - f(u)).abs() <= Z90 * (v + gp.noise_var()).sqrt() + 1e-9 {
                inside += 1;
            }
        }
        let rmse = (se / test.len() as f64).sqrt();
        assert!(rmse < 0.03 * 2.8, "held-out rmse {rmse}");
        let c = loo_check(&gp, &y);
        assert!(
            c.rmse < 4.0 * rmse.max(1e-4) && c.rmse > 0.25 * rmse,
            "loo rmse {} vs held-out {rmse}",
            c.rmse
        );
        assert!(c.coverage_90 >= 0.7, "{c:?}");
        assert!(inside as f64 / test.len() as f64 >= 0.75, "{inside}/200");
        // A clearly worse emulator (5 points) is reported as such by its own LOO.
        let x5 = latin_hypercube(5, 2, 5);
        let y5: Vec<f64> = x5.iter().map(|u| f(u)).collect();
        let c5 = loo_check(&Gp::fit(&x5, &y5, 1e-10).unwrap(), &y5);
        assert!(c5.rmse > 2.0 * c.rmse, "{c5:?} vs {c:?}");
    }

    /// Noisy values: the nugget absorbs the noise and the mean stays on the function.
    #[test]
    fn the_nugget_takes_the_noise() {
        let x = latin_hypercube(40, 2, 3);
        let mut draw = crate::diagnose::noise::normals(4);
        let y: Vec<f64> = x.iter().map(|u| f(u) + 0.05 * draw()).collect();
        let gp = Gp::fit(&x, &y, 0.0025).unwrap();
        assert!(gp.noise_var() >= 0.0025 * 0.999);
        let (m, _) = gp.predict(&[0.5, 0.5]);
        assert!((m - f(&[0.5, 0.5])).abs() < 0.05, "{m}");
    }
}

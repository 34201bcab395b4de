//! Robust bracketed root solve for σ1 given (σ2, σ3): scan upward from σ1 = σ2 to
//! bracket the first sign change of a criterion's excess, then Illinois regula falsi.
//! Where no σ1 ≥ σ2 reaches failure the prediction is σ2 and the point is flagged.

use serde::{Deserialize, Serialize};

/// σ1 predicted by a criterion for one (σ2, σ3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    pub sigma1_mpa: f64,
    /// True when no σ1 ≥ σ2 satisfies the criterion; then `sigma1_mpa` = σ2.
    pub flagged: bool,
}

/// Solve `excess(σ1) = 0` for the smallest σ1 ≥ σ2 where the excess turns from
/// negative (inside the envelope) to non-negative (at or beyond failure).
/// NaN or infinite excess counts as beyond failure (outside the criterion's domain).
pub fn solve_sigma1(excess: impl Fn(f64) -> f64, sigma2_mpa: f64, sigma3_mpa: f64) -> Prediction {
    let f = |x: f64| {
        let v = excess(x);
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    let flagged = Prediction {
        sigma1_mpa: sigma2_mpa,
        flagged: true,
    };
    let scale = sigma2_mpa.abs().max(sigma3_mpa.abs()).max(1.0);
    let mut lo = sigma2_mpa;
    let mut flo = f(lo);
    if flo == 0.0 {
        // Touching at σ1 = σ2 (e.g. a power law through the origin): failure only if the
        // excess does not drop below zero just above.
        let probe = lo + 1e-9 * scale;
        let fp = f(probe);
        if fp >= 0.0 {
            return Prediction {
                sigma1_mpa: lo,
                flagged: false,
            };
        }
        lo = probe;
        flo = fp;
    }
    if flo > 0.0 {
        return flagged;
    }
    let mut step = 0.05 * scale;
    let limit = sigma2_mpa + 1e6 * scale;
    let (mut hi, mut fhi);
    loop {
        hi = lo + step;
        fhi = f(hi);
        if fhi >= 0.0 {
            break;
        }
        lo = hi;
        flo = fhi;
        step *= 1.4;
        if hi > limit {
            return flagged;
        }
    }
    if fhi == 0.0 {
        return Prediction {
            sigma1_mpa: hi,
            flagged: false,
        };
    }
    // Illinois: regula falsi that halves the stale end's value so both ends move.
    let tol = 1e-12 * scale.max(hi.abs());
    let mut side = 0i8;
    for it in 0..200 {
        if hi - lo <= tol {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let mut x = if fhi.is_finite() && it % 8 != 7 {
            hi - fhi * (hi - lo) / (fhi - flo)
        } else {
            mid
        };
        if !(x > lo && x < hi) {
            x = mid;
        }
        let fx = f(x);
        if fx == 0.0 {
            return Prediction {
                sigma1_mpa: x,
                flagged: false,
            };
        }
        if fx > 0.0 {
            hi = x;
            fhi = fx;
            if side == 1 {
                flo *= 0.5;
            }
            side = 1;
        } else {
            lo = x;
            flo = fx;
            if side == -1 && fhi.is_finite() {
                fhi *= 0.5;
            }
            side = -1;
        }
    }
    Prediction {
        sigma1_mpa: 0.5 * (lo + hi),
        flagged: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_linear_and_nonlinear_roots() {
        let p = solve_sigma1(|s1| s1 - 10.0 - 3.0 * 2.0, 4.0, 2.0);
        assert!(!p.flagged && (p.sigma1_mpa - 16.0).abs() < 1e-9);
        let p = solve_sigma1(|s1| s1 * s1 - 1e4, 0.0, 0.0);
        assert!(!p.flagged && (p.sigma1_mpa - 100.0).abs() < 1e-9);
        // Domain edge (NaN beyond 50) acts as failure at the edge.
        let p = solve_sigma1(|s1| if s1 > 50.0 { f64::NAN } else { -1.0 }, 1.0, 0.0);
        assert!(!p.flagged && (p.sigma1_mpa - 50.0).abs() < 1e-6);
    }

    #[test]
    fn flags_when_already_failed_at_sigma2() {
        let p = solve_sigma1(|s1| s1 - 5.0, 8.0, 1.0);
        assert!(p.flagged && p.sigma1_mpa == 8.0);
    }
}

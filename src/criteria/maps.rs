//! RMSE landscapes: σ1 RMSE over a (c, φ) grid for modified Lade and modified
//! Wiebols–Cook (the paper's Figs. 26 and 28, and its grid search), and RMSE
//! against β for the modified Mogi (Fig. 32).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::invariants::tau_oct;
use super::model::{rmse_of, CriterionKind, Model};
use super::mogi::{Mogi, MogiG};
use super::regression;
use super::table::StressTable;

/// σ1 RMSE (MPa) on a regular (c, φ) grid; `rmse_mpa[i_phi * c.len() + i_c]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RmseMap {
    pub criterion: CriterionKind,
    pub c_mpa: Vec<f64>,
    pub phi_deg: Vec<f64>,
    pub rmse_mpa: Vec<f64>,
    pub best_c_mpa: f64,
    pub best_phi_deg: f64,
    pub best_rmse_mpa: f64,
}

/// The (c, φ) box searched: c up to 2.5× the Mohr–Coulomb c (or half the largest σ1),
/// φ up to 1.5× the Mohr–Coulomb φ (30°–75°).
pub fn grid_box(table: &StressTable, mc_c_phi: Option<(f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let s1_max = table
        .rows
        .iter()
        .map(|r| r.sigma1_mpa)
        .fold(0.0f64, f64::max)
        .max(1e-3);
    let (c_hi, phi_hi) = match mc_c_phi {
        Some((c, phi)) if c > 0.0 && phi > 0.0 && c.is_finite() && phi.is_finite() => {
            ((2.5 * c).min(s1_max), (1.5 * phi).clamp(30.0, 75.0))
        }
        _ => (0.5 * s1_max, 60.0),
    };
    ((c_hi / 100.0, c_hi), (phi_hi / 100.0, phi_hi))
}

fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![lo];
    }
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// RMSE on an n×n (c, φ) grid for a (c, φ) criterion.
pub fn rmse_map(
    kind: CriterionKind,
    table: &StressTable,
    c_range: (f64, f64),
    phi_range: (f64, f64),
    n: usize,
) -> RmseMap {
    let c = linspace(c_range.0, c_range.1, n);
    let phi = linspace(phi_range.0, phi_range.1, n);
    let rmse: Vec<f64> = phi
        .par_iter()
        .flat_map_iter(|&p| {
            c.iter()
                .map(|&cc| {
                    kind.model(&[cc, p])
                        .map(|m| rmse_of(&m, table))
                        .unwrap_or(f64::INFINITY)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let (mut bi, mut bv) = (0, f64::INFINITY);
    for (i, v) in rmse.iter().enumerate() {
        if *v < bv {
            bv = *v;
            bi = i;
        }
    }
    RmseMap {
        criterion: kind,
        best_c_mpa: c[bi % c.len()],
        best_phi_deg: phi[bi / c.len()],
        best_rmse_mpa: bv,
        c_mpa: c,
        phi_deg: phi,
        rmse_mpa: rmse,
    }
}

/// σ1 RMSE of the modified Mogi (linear g) against β, with (a, b) regressed for each β.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BetaCurve {
    pub beta: Vec<f64>,
    pub a: Vec<f64>,
    pub b_mpa: Vec<f64>,
    pub rmse_mpa: Vec<f64>,
    pub best_index: usize,
}

/// The paper's way: for each β on [0, 1], regress τoct on σ1 + βσ2 + σ3, then score by σ1 RMSE.
pub fn beta_curve(table: &StressTable, n: usize) -> BetaCurve {
    let beta = linspace(0.0, 1.0, n.max(2));
    let tau: Vec<f64> = table
        .rows
        .iter()
        .map(|r| tau_oct(r.sigma1_mpa, r.sigma2_mpa, r.sigma3_mpa))
        .collect();
    let per: Vec<(f64, f64, f64)> = beta
        .par_iter()
        .map(|&bt| {
            let x: Vec<f64> = table
                .rows
                .iter()
                .map(|r| r.sigma1_mpa + bt * r.sigma2_mpa + r.sigma3_mpa)
                .collect();
            match regression::line(&x, &tau) {
                Some((b, a)) => {
                    let m = Model::Mogi(Mogi {
                        g: MogiG::Linear { a, b_mpa: b },
                        beta: bt,
                    });
                    (a, b, rmse_of(&m, table))
                }
                None => (f64::NAN, f64::NAN, f64::INFINITY),
            }
        })
        .collect();
    let mut best_index = 0;
    for (i, p) in per.iter().enumerate() {
        if p.2 < per[best_index].2 {
            best_index = i;
        }
    }
    BetaCurve {
        beta,
        a: per.iter().map(|p| p.0).collect(),
        b_mpa: per.iter().map(|p| p.1).collect(),
        rmse_mpa: per.iter().map(|p| p.2).collect(),
        best_index,
    }
}

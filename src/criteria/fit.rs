//! Fitting every criterion to a stress table in two modes: *paper* (the regressions
//! and (c, φ) grid search of Mehranpour & Kulatilake, grid refined by Nelder–Mead) and
//! *direct* (Nelder–Mead on σ1 RMSE from several starts seeded by the paper fit).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::drucker_prager::DruckerPrager;
use super::hoek_brown::HoekBrown;
use super::invariants::{c_phi_from_c0_q, mean_stress, sqrt_j2, tau_oct};
use super::maps::{beta_curve, grid_box, rmse_map, BetaCurve, RmseMap};
pub use super::model::rmse_of;
use super::model::{CriterionKind, Model};
use super::mogi::{Mogi, MogiG};
use super::mohr_coulomb::MohrCoulomb;
use super::nelder_mead::{default_steps, minimize};
use super::regression;
use super::table::StressTable;
use super::QuotedParam;

/// How a criterion was fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FitMode {
    Paper,
    Direct,
}

impl FitMode {
    pub fn label(self) -> &'static str {
        match self {
            FitMode::Paper => "paper",
            FitMode::Direct => "direct",
        }
    }
}

/// Options of [`fit_all`].
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FitOptions {
    /// Criteria to fit (default: all).
    pub kinds: Vec<CriterionKind>,
    /// Points per axis of the (c, φ) grid for modified Lade and Wiebols–Cook (paper: 100).
    pub grid_n: usize,
    /// β values on [0, 1] for the modified Mogi curve.
    pub beta_n: usize,
    /// Nelder–Mead starts in direct mode (the paper fit is always one of them).
    pub starts: usize,
    /// Nelder–Mead iterations per start.
    pub max_iters: u64,
    /// Keep the RMSE maps and β curve in the result.
    pub keep_maps: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            kinds: CriterionKind::ALL.to_vec(),
            grid_n: 100,
            beta_n: 101,
            starts: 5,
            max_iters: 400,
            keep_maps: true,
        }
    }
}

/// One row's prediction under a fitted criterion.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct PointFit {
    pub sigma1_pred_mpa: f64,
    pub residual_mpa: f64,
    /// No σ1 ≥ σ2 satisfies the criterion here; predicted σ1 = σ2.
    pub flagged: bool,
}

/// A criterion fitted in one mode.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CriterionFit {
    pub criterion: CriterionKind,
    pub label: String,
    pub mode: FitMode,
    /// How the parameters were found.
    pub method: String,
    pub model: Model,
    pub params: Vec<QuotedParam>,
    pub equation: String,
    pub rmse_mpa: f64,
    pub n_points: usize,
    /// 0-based rows where no σ1 ≥ σ2 exists (predicted σ2).
    pub flagged_rows: Vec<usize>,
    pub points: Vec<PointFit>,
}

/// All fits for one table.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FitSet {
    pub source: String,
    pub n_points: usize,
    pub fits: Vec<CriterionFit>,
    pub lade_map: Option<RmseMap>,
    pub wiebols_cook_map: Option<RmseMap>,
    pub beta_curve: Option<BetaCurve>,
    /// Criteria that could not be fitted, with the reason.
    pub failures: Vec<String>,
}

impl FitSet {
    pub fn get(&self, kind: CriterionKind, mode: FitMode) -> Option<&CriterionFit> {
        self.fits
            .iter()
            .find(|f| f.criterion == kind && f.mode == mode)
    }

    /// RMSE of a criterion in a mode (NaN when absent).
    pub fn rmse(&self, kind: CriterionKind, mode: FitMode) -> f64 {
        self.get(kind, mode).map(|f| f.rmse_mpa).unwrap_or(f64::NAN)
    }
}

/// A fit record with per-point predictions.
pub fn evaluate(
    kind: CriterionKind,
    mode: FitMode,
    method: &str,
    model: Model,
    table: &StressTable,
) -> CriterionFit {
    let points: Vec<PointFit> = table
        .rows
        .iter()
        .map(|r| {
            let p = model.predict(r.sigma2_mpa, r.sigma3_mpa);
            PointFit {
                sigma1_pred_mpa: p.sigma1_mpa,
                residual_mpa: p.sigma1_mpa - r.sigma1_mpa,
                flagged: p.flagged,
            }
        })
        .collect();
    let n = points.len();
    let rmse =
        (points.iter().map(|p| p.residual_mpa.powi(2)).sum::<f64>() / n.max(1) as f64).sqrt();
    CriterionFit {
        criterion: kind,
        label: kind.label().to_string(),
        mode,
        method: method.to_string(),
        params: model.quoted(),
        equation: model.equation(),
        model,
        rmse_mpa: rmse,
        n_points: n,
        flagged_rows: points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.flagged)
            .map(|(i, _)| i)
            .collect(),
        points,
    }
}

/// σ1 RMSE as a function of a criterion's parameter vector (huge outside its domain).
fn cost(kind: CriterionKind, table: &StressTable) -> impl Fn(&[f64]) -> f64 + '_ {
    move |p: &[f64]| match kind.model(p) {
        Some(m) => {
            let r = rmse_of(&m, table);
            if r.is_finite() {
                r
            } else {
                1e30
            }
        }
        None => 1e30,
    }
}

fn col(table: &StressTable, f: impl Fn(f64, f64, f64) -> f64) -> Vec<f64> {
    table
        .rows
        .iter()
        .map(|r| f(r.sigma1_mpa, r.sigma2_mpa, r.sigma3_mpa))
        .collect()
}

/// Paper-mode Mohr–Coulomb: σ1 on σ3 by least squares.
fn paper_mohr_coulomb(table: &StressTable) -> Option<MohrCoulomb> {
    let (c0, q) = regression::line(&col(table, |_, _, s3| s3), &col(table, |s1, _, _| s1))?;
    MohrCoulomb::from_params(&[c0, q])
}

/// Paper-mode Hoek–Brown: (σ1 − σ3)² = σc² + mi·σc·σ3 by least squares (Hoek's linearisation).
fn paper_hoek_brown(table: &StressTable) -> Option<HoekBrown> {
    let (i, s) = regression::line(
        &col(table, |_, _, s3| s3),
        &col(table, |s1, _, s3| (s1 - s3).powi(2)),
    )?;
    if i <= 0.0 {
        return None;
    }
    let sc = i.sqrt();
    HoekBrown::from_params(&[sc, s / sc])
}

/// Parameters of a paper-mode fit and how they were found; None when the regression is degenerate.
fn paper_fit(
    kind: CriterionKind,
    table: &StressTable,
    opts: &FitOptions,
    mc: Option<MohrCoulomb>,
) -> Option<(Model, String, Option<RmseMap>, Option<BetaCurve>)> {
    let tau = col(table, tau_oct);
    let x13 = col(table, |s1, _, s3| s1 + s3);
    Some(match kind {
        CriterionKind::MohrCoulomb => (
            Model::MohrCoulomb(mc?),
            "least squares σ1 on σ3".into(),
            None,
            None,
        ),
        CriterionKind::HoekBrown => (
            Model::HoekBrown(paper_hoek_brown(table)?),
            "least squares (σ1−σ3)² on σ3".into(),
            None,
            None,
        ),
        CriterionKind::MogiLinear => {
            let (b, a) = regression::line(&x13, &tau)?;
            (
                Model::Mogi(Mogi {
                    g: MogiG::Linear { a, b_mpa: b },
                    beta: 0.0,
                }),
                "least squares τoct on σ1+σ3".into(),
                None,
                None,
            )
        }
        CriterionKind::MogiPower => {
            let (a, n) = regression::power(&x13, &tau)?;
            (
                Model::Mogi(Mogi {
                    g: MogiG::Power { a, n },
                    beta: 0.0,
                }),
                "log–log least squares τoct on σ1+σ3".into(),
                None,
                None,
            )
        }
        CriterionKind::ModifiedMogi => {
            let curve = beta_curve(table, opts.beta_n);
            let i = curve.best_index;
            if !curve.rmse_mpa[i].is_finite() {
                return None;
            }
            let m = Model::Mogi(Mogi {
                g: MogiG::Linear {
                    a: curve.a[i],
                    b_mpa: curve.b_mpa[i],
                },
                beta: curve.beta[i],
            });
            let how = format!(
                "least squares τoct on σ1+βσ2+σ3 for {} β on [0, 1]; β of least σ1 RMSE",
                curve.beta.len()
            );
            (m, how, None, Some(curve))
        }
        CriterionKind::DruckerPragerFree => {
            let (k, alpha) = regression::line(&col(table, mean_stress), &col(table, sqrt_j2))?;
            (
                Model::DruckerPrager(DruckerPrager { k_mpa: k, alpha }),
                "least squares √J2 on J1".into(),
                None,
                None,
            )
        }
        CriterionKind::DruckerPragerInscribed | CriterionKind::DruckerPragerCircumscribed => {
            let (c, phi) = mc?.c_phi();
            (
                kind.model(&[c, phi])?,
                "from the paper-mode Mohr–Coulomb c, φ".into(),
                None,
                None,
            )
        }
        CriterionKind::ModifiedLade | CriterionKind::ModifiedWiebolsCook => {
            let (cr, pr) = grid_box(table, mc.map(|m| m.c_phi()));
            let map = rmse_map(kind, table, cr, pr, opts.grid_n);
            if !map.best_rmse_mpa.is_finite() {
                return None;
            }
            let x0 = [map.best_c_mpa, map.best_phi_deg];
            let steps = [
                (cr.1 - cr.0) / opts.grid_n as f64,
                (pr.1 - pr.0) / opts.grid_n as f64,
            ];
            let (p, _) = minimize(&cost(kind, table), &x0, &steps, opts.max_iters);
            let how = format!("{n}×{n} grid over c ∈ [{:.3}, {:.3}] MPa, φ ∈ [{:.2}, {:.2}]°, refined by Nelder–Mead", cr.0, cr.1, pr.0, pr.1, n = opts.grid_n);
            (kind.model(&p)?, how, Some(map), None)
        }
    })
}

/// A rough valid start when a paper regression is degenerate (e.g. a single σ3 level).
fn fallback_start(kind: CriterionKind, table: &StressTable, mc: Option<MohrCoulomb>) -> Vec<f64> {
    let n = table.rows.len().max(1) as f64;
    let s1 = table.rows.iter().map(|r| r.sigma1_mpa).sum::<f64>() / n;
    let s3 = table.rows.iter().map(|r| r.sigma3_mpa).sum::<f64>() / n;
    let mc = mc.unwrap_or(MohrCoulomb {
        c0_mpa: (s1 - 3.0 * s3).max(0.1 * s1.abs().max(1e-3)),
        q: 3.0,
    });
    let (c, phi) = c_phi_from_c0_q(mc.c0_mpa, mc.q);
    let (c, phi) = (c.max(1e-3), phi.clamp(5.0, 60.0));
    match kind {
        CriterionKind::MohrCoulomb => vec![mc.c0_mpa, mc.q],
        CriterionKind::HoekBrown => vec![mc.c0_mpa.abs().max(1e-3), (2.0 * (mc.q - 1.0)).max(0.5)],
        CriterionKind::ModifiedLade
        | CriterionKind::ModifiedWiebolsCook
        | CriterionKind::DruckerPragerInscribed
        | CriterionKind::DruckerPragerCircumscribed => vec![c, phi],
        CriterionKind::MogiLinear => vec![0.2, 0.2 * mc.c0_mpa],
        CriterionKind::MogiPower => vec![0.5, 0.8],
        CriterionKind::ModifiedMogi => vec![0.2, 0.2 * mc.c0_mpa, 0.1],
        CriterionKind::DruckerPragerFree => {
            let dp = DruckerPrager::circumscribed(c, phi);
            vec![dp.k_mpa, dp.alpha]
        }
    }
}

/// Direct mode: Nelder–Mead on σ1 RMSE from the seed and perturbed copies of it.
fn direct_fit(
    kind: CriterionKind,
    table: &StressTable,
    opts: &FitOptions,
    seeds: &[Vec<f64>],
) -> Option<Vec<f64>> {
    let f = cost(kind, table);
    let mut starts: Vec<Vec<f64>> = seeds.to_vec();
    let base = seeds.first()?.clone();
    for j in 1..opts.starts.max(1) {
        // Deterministic sign patterns of ±25 % (and ±0.1 for β) around the seed.
        let p: Vec<f64> = base
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let sign = if (j >> (i % 8)) & 1 == 1 { 1.0 } else { -1.0 };
                let scale = 0.25 * (1.0 + (j / 4) as f64 * 0.5);
                if kind == CriterionKind::ModifiedMogi && i == 2 {
                    (v + sign * 0.1 * scale * 4.0).clamp(0.0, 1.0)
                } else {
                    v * (1.0 + sign * scale)
                }
            })
            .collect();
        starts.push(p);
    }
    let results: Vec<(Vec<f64>, f64)> = starts
        .iter()
        .map(|x0| {
            let (mut p, mut fp) = minimize(&f, x0, &default_steps(x0, 0.02), opts.max_iters);
            // Restarts from the optimum shake off a collapsed simplex (narrow valleys such
            // as the a–n valley of the power law).
            for _ in 0..4 {
                let (q, fq) = minimize(&f, &p, &default_steps(&p, 0.005), opts.max_iters);
                let gain = fp - fq;
                p = q;
                fp = fq;
                if gain <= 1e-9 * fp {
                    break;
                }
            }
            (p, fp)
        })
        .collect();
    results
        .into_iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|r| r.0)
}

/// Fit every criterion of `opts.kinds` in both modes.
pub fn fit_all(table: &StressTable, opts: &FitOptions) -> FitSet {
    let mc = paper_mohr_coulomb(table);
    let per: Vec<(
        Vec<CriterionFit>,
        Option<RmseMap>,
        Option<BetaCurve>,
        Option<String>,
    )> = opts
        .kinds
        .par_iter()
        .map(|&kind| {
            let mut out = Vec::new();
            let mut failure = None;
            let (map, curve);
            let paper = paper_fit(kind, table, opts, mc);
            let seed = match &paper {
                Some((m, how, mp, cv)) => {
                    out.push(evaluate(kind, FitMode::Paper, how, *m, table));
                    map = mp.clone();
                    curve = cv.clone();
                    kind.vector(m)
                }
                None => {
                    failure = Some(format!(
                        "{}: paper-mode regression degenerate on these data",
                        kind.label()
                    ));
                    map = None;
                    curve = None;
                    fallback_start(kind, table, mc)
                }
            };
            let mut seeds = vec![seed];
            if matches!(
                kind,
                CriterionKind::ModifiedLade | CriterionKind::ModifiedWiebolsCook
            ) {
                seeds.push(fallback_start(kind, table, mc));
            }
            match direct_fit(kind, table, opts, &seeds).and_then(|p| kind.model(&p)) {
                Some(m) => {
                    let how = format!(
                        "Nelder–Mead on σ1 RMSE from {} starts seeded by the paper fit",
                        opts.starts.max(1) + seeds.len() - 1
                    );
                    let mut d = evaluate(kind, FitMode::Direct, &how, m, table);
                    if let Some(p) = out.first() {
                        // The paper fit is one of the starts and Nelder–Mead keeps its best
                        // vertex, so this only triggers on round-off; keep the paper
                        // parameters then, which makes "never worse" hold by construction.
                        if d.rmse_mpa > p.rmse_mpa {
                            d = evaluate(
                                kind,
                                FitMode::Direct,
                                "paper fit kept (no start improved on it)",
                                p.model,
                                table,
                            );
                        }
                        assert!(
                            d.rmse_mpa <= p.rmse_mpa + 1e-9 * (1.0 + p.rmse_mpa),
                            "direct fit of {} worse than paper fit ({} > {})",
                            kind.label(),
                            d.rmse_mpa,
                            p.rmse_mpa
                        );
                    }
                    out.push(d);
                }
                None => {
                    failure = Some(format!(
                        "{}: direct fit found no valid parameters",
                        kind.label()
                    ))
                }
            }
            (out, map, curve, failure)
        })
        .collect();
    let mut set = FitSet {
        source: table.source.clone(),
        n_points: table.rows.len(),
        fits: Vec::new(),
        lade_map: None,
        wiebols_cook_map: None,
        beta_curve: None,
        failures: Vec::new(),
    };
    for (kind, (fits, map, curve, failure)) in opts.kinds.iter().zip(per) {
        set.fits.extend(fits);
        if opts.keep_maps {
            match kind {
                CriterionKind::ModifiedLade => set.lade_map = map,
                CriterionKind::ModifiedWiebolsCook => set.wiebols_cook_map = map,
                CriterionKind::ModifiedMogi => set.beta_curve = curve,
                _ => {}
            }
        }
        set.failures.extend(failure);
    }
    set
}

//! The criteria as one data type: which criterion (`CriterionKind`), a fitted
//! instance (`Model`), its parameter vector for the optimisers, and σ1 prediction.

use serde::{Deserialize, Serialize};

use super::drucker_prager::DruckerPrager;
use super::hoek_brown::HoekBrown;
use super::invariants::{mean_stress, sqrt_j2, tau_oct};
use super::modified_lade::ModifiedLade;
use super::modified_wiebols_cook::ModifiedWiebolsCook;
use super::mogi::{Mogi, MogiG};
use super::mohr_coulomb::MohrCoulomb;
use super::solve::{solve_sigma1, Prediction};
use super::table::StressTable;
use super::QuotedParam;

/// Every criterion rockfit fits. Modified Mogi uses the linear g with a fitted β.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CriterionKind {
    MohrCoulomb,
    HoekBrown,
    ModifiedLade,
    ModifiedWiebolsCook,
    MogiLinear,
    MogiPower,
    ModifiedMogi,
    DruckerPragerFree,
    DruckerPragerInscribed,
    DruckerPragerCircumscribed,
}

impl CriterionKind {
    pub const ALL: [CriterionKind; 10] = [
        CriterionKind::MohrCoulomb,
        CriterionKind::HoekBrown,
        CriterionKind::ModifiedLade,
        CriterionKind::ModifiedWiebolsCook,
        CriterionKind::MogiLinear,
        CriterionKind::MogiPower,
        CriterionKind::ModifiedMogi,
        CriterionKind::DruckerPragerFree,
        CriterionKind::DruckerPragerInscribed,
        CriterionKind::DruckerPragerCircumscribed,
    ];

    /// Human name for tables and plots.
    pub fn label(self) -> &'static str {
        match self {
            CriterionKind::MohrCoulomb => "Mohr–Coulomb",
            CriterionKind::HoekBrown => "Hoek–Brown",
            CriterionKind::ModifiedLade => "modified Lade",
            CriterionKind::ModifiedWiebolsCook => "modified Wiebols–Cook",
            CriterionKind::MogiLinear => "Mogi 1971 (linear)",
            CriterionKind::MogiPower => "Mogi 1971 (power)",
            CriterionKind::ModifiedMogi => "modified Mogi (β)",
            CriterionKind::DruckerPragerFree => "Drucker–Prager (free)",
            CriterionKind::DruckerPragerInscribed => "Drucker–Prager (inscribed)",
            CriterionKind::DruckerPragerCircumscribed => "Drucker–Prager (circumscribed)",
        }
    }

    /// File-name slug.
    pub fn slug(self) -> &'static str {
        match self {
            CriterionKind::MohrCoulomb => "mohr_coulomb",
            CriterionKind::HoekBrown => "hoek_brown",
            CriterionKind::ModifiedLade => "modified_lade",
            CriterionKind::ModifiedWiebolsCook => "modified_wiebols_cook",
            CriterionKind::MogiLinear => "mogi_linear",
            CriterionKind::MogiPower => "mogi_power",
            CriterionKind::ModifiedMogi => "modified_mogi",
            CriterionKind::DruckerPragerFree => "drucker_prager_free",
            CriterionKind::DruckerPragerInscribed => "drucker_prager_inscribed",
            CriterionKind::DruckerPragerCircumscribed => "drucker_prager_circumscribed",
        }
    }

    pub fn from_slug(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.slug() == s)
    }

    /// Names of the optimiser's parameter vector.
    pub fn param_names(self) -> &'static [&'static str] {
        match self {
            CriterionKind::MohrCoulomb => &["C0_mpa", "q"],
            CriterionKind::HoekBrown => &["sigma_c_mpa", "mi"],
            CriterionKind::ModifiedLade | CriterionKind::ModifiedWiebolsCook => {
                &["c_mpa", "phi_deg"]
            }
            CriterionKind::DruckerPragerInscribed | CriterionKind::DruckerPragerCircumscribed => {
                &["c_mpa", "phi_deg"]
            }
            CriterionKind::MogiLinear => &["a", "b_mpa"],
            CriterionKind::MogiPower => &["a", "n"],
            CriterionKind::ModifiedMogi => &["a", "b_mpa", "beta"],
            CriterionKind::DruckerPragerFree => &["k_mpa", "alpha"],
        }
    }

    /// The optimiser's parameter vector of a model of this kind (inverse of [`Self::model`]).
    pub fn vector(self, m: &Model) -> Vec<f64> {
        match (self, m) {
            (
                CriterionKind::ModifiedMogi,
                Model::Mogi(Mogi {
                    g: MogiG::Linear { a, b_mpa },
                    beta,
                }),
            ) => {
                vec![*a, *b_mpa, *beta]
            }
            _ => m.params(),
        }
    }

    /// Whether the criterion depends on σ2 at all.
    pub fn uses_sigma2(self) -> bool {
        !matches!(self, CriterionKind::MohrCoulomb | CriterionKind::HoekBrown)
    }

    /// The model for a parameter vector, or None outside the valid domain.
    pub fn model(self, p: &[f64]) -> Option<Model> {
        if p.iter().any(|x| !x.is_finite()) {
            return None;
        }
        Some(match self {
            CriterionKind::MohrCoulomb => Model::MohrCoulomb(MohrCoulomb::from_params(p)?),
            CriterionKind::HoekBrown => Model::HoekBrown(HoekBrown::from_params(p)?),
            CriterionKind::ModifiedLade => Model::ModifiedLade(ModifiedLade::from_params(p)?),
            CriterionKind::ModifiedWiebolsCook => {
                Model::ModifiedWiebolsCook(ModifiedWiebolsCook::from_params(p)?)
            }
            CriterionKind::MogiLinear => Model::Mogi(Mogi {
                g: MogiG::Linear {
                    a: p[0],
                    b_mpa: p[1],
                },
                beta: 0.0,
            }),
            CriterionKind::MogiPower => {
                if p[0] <= 0.0 {
                    return None;
                }
                Model::Mogi(Mogi {
                    g: MogiG::Power { a: p[0], n: p[1] },
                    beta: 0.0,
                })
            }
            CriterionKind::ModifiedMogi => {
                if !(0.0..=1.0).contains(&p[2]) {
                    return None;
                }
                Model::Mogi(Mogi {
                    g: MogiG::Linear {
                        a: p[0],
                        b_mpa: p[1],
                    },
                    beta: p[2],
                })
            }
            CriterionKind::DruckerPragerFree => {
                Model::DruckerPrager(DruckerPrager::from_params(p)?)
            }
            CriterionKind::DruckerPragerInscribed | CriterionKind::DruckerPragerCircumscribed => {
                let (c, phi) = (p[0], p[1]);
                if !(c > 0.0 && phi > 0.0 && phi < 89.0) {
                    return None;
                }
                let inscribed = self == CriterionKind::DruckerPragerInscribed;
                let cone = if inscribed {
                    DruckerPrager::inscribed(c, phi)
                } else {
                    DruckerPrager::circumscribed(c, phi)
                };
                Model::DruckerPragerFromCPhi {
                    inscribed,
                    c_mpa: c,
                    phi_deg: phi,
                    cone,
                }
            }
        })
    }
}

/// A criterion with its parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "criterion", rename_all = "snake_case")]
pub enum Model {
    MohrCoulomb(MohrCoulomb),
    HoekBrown(HoekBrown),
    ModifiedLade(ModifiedLade),
    ModifiedWiebolsCook(ModifiedWiebolsCook),
    Mogi(Mogi),
    DruckerPrager(DruckerPrager),
    /// Drucker–Prager inscribed in (or circumscribed about) the Mohr–Coulomb (c, φ) pyramid.
    DruckerPragerFromCPhi {
        inscribed: bool,
        c_mpa: f64,
        phi_deg: f64,
        cone: DruckerPrager,
    },
}

impl Model {
    /// Excess of the failure function: negative inside the envelope, ≥ 0 at or beyond failure.
    pub fn excess(&self, s1: f64, s2: f64, s3: f64) -> f64 {
        match self {
            Model::MohrCoulomb(m) => m.excess(s1, s2, s3),
            Model::HoekBrown(m) => m.excess(s1, s2, s3),
            Model::ModifiedLade(m) => m.excess(s1, s2, s3),
            Model::ModifiedWiebolsCook(m) => m.excess(s1, s2, s3),
            Model::Mogi(m) => m.excess(s1, s2, s3),
            Model::DruckerPrager(m) => m.excess(s1, s2, s3),
            Model::DruckerPragerFromCPhi { cone, .. } => cone.excess(s1, s2, s3),
        }
    }

    /// σ1 at failure for (σ2, σ3) by the bracketed root solve (σ2 and flagged where none exists).
    pub fn predict(&self, sigma2_mpa: f64, sigma3_mpa: f64) -> Prediction {
        let (s2, s3) = (sigma2_mpa, sigma3_mpa);
        // Constants hoisted out of the solver's loop where the criterion has costly ones.
        match self {
            Model::ModifiedLade(m) => {
                let (s, eta) = (m.s_mpa(), m.eta());
                solve_sigma1(
                    |s1| {
                        let (a1, a2, a3) = (s1 + s, s2 + s, s3 + s);
                        if a1 <= 0.0 || a2 <= 0.0 || a3 <= 0.0 {
                            return f64::INFINITY;
                        }
                        (a1 + a2 + a3).powi(3) / (a1 * a2 * a3) - 27.0 - eta
                    },
                    s2,
                    s3,
                )
            }
            Model::ModifiedWiebolsCook(m) => {
                let (a, b, c) = m.abc(s3);
                solve_sigma1(
                    |s1| {
                        let j1 = mean_stress(s1, s2, s3);
                        sqrt_j2(s1, s2, s3) - a - b * j1 - c * j1 * j1
                    },
                    s2,
                    s3,
                )
            }
            Model::Mogi(m) => {
                let m = *m;
                solve_sigma1(
                    |s1| tau_oct(s1, s2, s3) - m.g(s1 + m.beta * s2 + s3),
                    s2,
                    s3,
                )
            }
            _ => solve_sigma1(|s1| self.excess(s1, s2, s3), s2, s3),
        }
    }

    /// The parameter vector (for a β = 0 Mogi, the two of g; see [`CriterionKind::vector`]).
    pub fn params(&self) -> Vec<f64> {
        match self {
            Model::MohrCoulomb(m) => m.params(),
            Model::HoekBrown(m) => m.params(),
            Model::ModifiedLade(m) => m.params(),
            Model::ModifiedWiebolsCook(m) => m.params(),
            Model::Mogi(m) => match (m.g, m.beta) {
                (MogiG::Linear { a, b_mpa }, beta) if beta != 0.0 => vec![a, b_mpa, beta],
                (MogiG::Linear { a, b_mpa }, _) => vec![a, b_mpa],
                (MogiG::Power { a, n }, _) => vec![a, n],
            },
            Model::DruckerPrager(m) => m.params(),
            Model::DruckerPragerFromCPhi { c_mpa, phi_deg, .. } => vec![*c_mpa, *phi_deg],
        }
    }

    /// Parameters in the forms people quote.
    pub fn quoted(&self) -> Vec<QuotedParam> {
        match self {
            Model::MohrCoulomb(m) => m.quoted(),
            Model::HoekBrown(m) => m.quoted(),
            Model::ModifiedLade(m) => m.quoted(),
            Model::ModifiedWiebolsCook(m) => m.quoted(),
            Model::Mogi(m) => m.quoted(),
            Model::DruckerPrager(m) => m.quoted(),
            Model::DruckerPragerFromCPhi {
                c_mpa,
                phi_deg,
                cone,
                ..
            } => {
                let mut v = vec![
                    QuotedParam::new("c", *c_mpa, "MPa"),
                    QuotedParam::new("phi", *phi_deg, "deg"),
                ];
                v.extend(cone.quoted());
                v
            }
        }
    }

    /// The fitted equation as text.
    pub fn equation(&self) -> String {
        match self {
            Model::MohrCoulomb(m) => m.equation(),
            Model::HoekBrown(m) => m.equation(),
            Model::ModifiedLade(m) => m.equation(),
            Model::ModifiedWiebolsCook(m) => m.equation(),
            Model::Mogi(m) => m.equation(),
            Model::DruckerPrager(m) => m.equation(),
            Model::DruckerPragerFromCPhi { cone, .. } => cone.equation(),
        }
    }
}

/// σ1 RMSE (MPa) of a model on a table; flagged points count with σ1 = σ2.
pub fn rmse_of(model: &Model, table: &StressTable) -> f64 {
    if table.rows.is_empty() {
        return f64::NAN;
    }
    let mut ss = 0.0;
    for r in &table.rows {
        let p = model.predict(r.sigma2_mpa, r.sigma3_mpa);
        ss += (p.sigma1_mpa - r.sigma1_mpa).powi(2);
    }
    (ss / table.rows.len() as f64).sqrt()
}

//! Intact-rock failure criteria, stress-state tables and fitting. Knows nothing of
//! DEM: it fits any σ1, σ2, σ3 table (MPa, compression positive), measured or simulated.
//!
//! # Library API (what `rockfit fit` and the campaign call; the stability studies, the
//! layer above, add their section with `stability::report::write_fit_report_with_stability`)
//!
//! ```no_run
//! use rockfit::criteria::{fit_all, write_fit_report, FitOptions, ReadOptions, StressTable};
//! let table = StressTable::read_csv("rock.csv".as_ref(), &ReadOptions::default())?;
//! // or StressTable::from_triples("campaign", &[(s3, s2, s1), ...])
//! let fits = fit_all(&table, &FitOptions::default());          // every criterion, both modes
//! let header = rockfit::io::report_header("rockfit fit rock.csv --out reports/rock", 0.3);
//! write_fit_report("reports/rock".as_ref(), "rock", &table, &fits, &header, "")?;
//! # Ok::<(), anyhow::Error>(())
//! ```
//!
//! * [`StressTable`] — rows (σ3, σ2, σ1, optional id, source line) + reading warnings;
//!   [`StressTable::read_csv`] with [`ReadOptions`] (clamp or refuse σ2 slightly below σ3).
//! * [`CriterionKind`] — the ten fitted forms; [`Model`] — one with parameters:
//!   [`Model::predict`]`(σ2, σ3)` → [`Prediction`] (σ1, `flagged` when no σ1 ≥ σ2 exists,
//!   then σ1 = σ2), [`Model::quoted`] (c and φ, C0 and q, σc and mi, a and b or n, α and k).
//! * [`fit_all`] → [`FitSet`]: a [`CriterionFit`] per criterion and [`FitMode`] (paper,
//!   direct) with RMSE, per-point predictions and flagged rows, plus the (c, φ) RMSE maps
//!   and the modified-Mogi β curve. [`FitSet::get`]`(kind, mode)`.
//! * [`write_fit_report`] — `fits.json`, `README.md`, SVG plots and map data in a folder.

pub mod command;
pub mod drucker_prager;
pub mod fit;
pub mod hoek_brown;
pub mod invariants;
pub mod maps;
pub mod model;
pub mod modified_lade;
pub mod modified_wiebols_cook;
pub mod mogi;
pub mod mohr_coulomb;
pub mod nelder_mead;
pub mod plot;
pub mod regression;
pub mod report;
pub mod solve;
pub mod table;

pub use fit::{evaluate, fit_all, rmse_of, CriterionFit, FitMode, FitOptions, FitSet, PointFit};
pub use maps::{BetaCurve, RmseMap};
pub use model::{CriterionKind, Model};
pub use report::{colmenares_zoback_finding, write_fit_report, Sigma2Comparison, Sigma2Verdict};
pub use solve::Prediction;
pub use table::{ReadOptions, Sigma2BelowSigma3, StressRow, StressTable, TableError};

use serde::{Deserialize, Serialize};

/// A parameter in the form people quote it (name, value, unit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QuotedParam {
    pub name: String,
    pub value: f64,
    pub unit: String,
}

impl QuotedParam {
    pub fn new(name: &str, value: f64, unit: &str) -> Self {
        Self {
            name: name.to_string(),
            value,
            unit: unit.to_string(),
        }
    }
}

/// The symbol a quoted parameter is written with (φ for `phi`, σc for `sigma_c`, …).
pub fn symbol(name: &str) -> &str {
    match name {
        "phi" => "φ",
        "sigma_c" => "σc",
        "alpha" => "α",
        "beta" => "β",
        "eta" => "η",
        other => other,
    }
}

/// "c = 1.97 MPa, φ = 20.38°"-style text of quoted parameters.
pub fn format_params(p: &[QuotedParam]) -> String {
    p.iter()
        .map(|q| {
            let name = symbol(&q.name);
            match q.unit.as_str() {
                "" => format!("{name} = {:.4}", q.value),
                "deg" => format!("{name} = {:.2}°", q.value),
                u => format!("{name} = {:.4} {u}", q.value),
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

//! The catalogue of causes: each a measurable signature in the flagged observations and the
//! model extension that answers it (ids used verbatim in diagnosis.json), and the naming of
//! the causes that hold for one comparison.

use serde::{Deserialize, Serialize};

use super::compare::Observation;
use crate::params::MicroParams;

/// Cause ids, as diagnosis.json writes them.
pub const CAUSE_IDS: [&str; 6] = [
    "crack_closure",
    "strength_ratio",
    "interlocking",
    "intermediate_stress",
    "elastic_ratio",
    "none",
];

/// Highest UCS/T bonded spheres reach with σ̄c ≠ τ̄c at physical kr (reports/extensions:
/// 7.1 for the base model, ≤ 6.7 for every extension measured there); a lab ratio above it
/// needs interlocking, not another strength ratio.
pub const UCS_OVER_T_BONDED_MAX: f64 = 8.0;

/// kr below which the base calibration's contacts are not physical (shear springs stiffer
/// than normal ones), and the bound the calibration's kr search stops at.
pub const KR_PHYSICAL_MIN: f64 = 1.0;

/// One catalogue entry: what it looks like and what answers it.
pub struct CatalogueEntry {
    pub id: &'static str,
    pub signature: &'static str,
    pub extension: &'static str,
}

pub const CATALOGUE: [CatalogueEntry; 5] = [
    CatalogueEntry {
        id: "crack_closure",
        signature: "a measured curve's initial tangent (0–10 % of peak) is well below its E50 while the model's is not: the lab toe ratio is flagged low",
        extension: "closing bonds (`crack_closure`): parallel bonds across microcracks whose compression starts past a closure gap, fitted to the toe with the bonds whole",
    },
    CatalogueEntry {
        id: "strength_ratio",
        signature: "T or UCS/T flagged while the lab UCS/T is within what bonded spheres reach (≤ 8)",
        extension: "σ̄c ≠ τ̄c (the base family's polish) and flat joints (another base family)",
    },
    CatalogueEntry {
        id: "interlocking",
        signature: "the envelope is steeper than the model's (φ or the highest-confinement peak flagged high), or UCS/T flagged above what bonded spheres reach (> 8)",
        extension: "rolling resistance (μr fits φ, μ held), flat joints, and slit flat joints where the lab UCS/T is above 10",
    },
    CatalogueEntry {
        id: "intermediate_stress",
        signature: "the σ2 effect of the true-triaxial rows (σ1 over the conventional envelope at the same σ3) flagged against the model's",
        extension: "flat joints (another base family)",
    },
    CatalogueEntry {
        id: "elastic_ratio",
        signature: "ν flagged with kr already at its physical bound (lab ν below the model's at kr ≤ 1), or the calibration reached ν only with kr < 1",
        extension: "flat joints (bending-resistant interfaces lower ν at physical kr; kr refitted by stage 2)",
    },
];

/// A cause that holds, with the observations that show it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NamedCause {
    pub id: String,
    pub evidence: Vec<String>,
    /// The signature as it was seen, in words.
    pub why: String,
}

fn flagged<'a>(obs: &'a [Observation], kind: &str) -> Vec<&'a Observation> {
    obs.iter().filter(|o| o.flagged && o.kind == kind).collect()
}

/// Name every cause whose signature the flagged observations show (empty: none).
pub fn name_causes(obs: &[Observation], base: &MicroParams) -> Vec<NamedCause> {
    let mut out = Vec::new();
    let ids = |v: &[&Observation]| v.iter().map(|o| o.id.clone()).collect::<Vec<_>>();
    // crack closure: lab toe well below the model's
    let toe: Vec<&Observation> = flagged(obs, "toe_ratio")
        .into_iter()
        .filter(|o| o.measured < o.simulated)
        .collect();
    if !toe.is_empty() {
        out.push(NamedCause {
            id: "crack_closure".into(),
            evidence: ids(&toe),
            why: format!(
                "{} measured curve(s) start soft (toe ratio {}) where the model's start at ≈ E50 ({})",
                toe.len(),
                toe.iter().map(|o| format!("{:.2}", o.measured)).collect::<Vec<_>>().join(", "),
                toe.iter().map(|o| format!("{:.2}", o.simulated)).collect::<Vec<_>>().join(", ")
            ),
        });
    }
    // strength ratio / interlocking from T and UCS/T
    let ratio = obs.iter().find(|o| o.kind == "ucs_over_t");
    let t_flags: Vec<&Observation> = flagged(obs, "tensile_mean")
        .into_iter()
        .chain(flagged(obs, "ucs_over_t"))
        .collect();
    let mut interlock: Vec<&Observation> = Vec::new();
    if !t_flags.is_empty() {
        let lab_ratio = ratio.map_or(f64::NAN, |r| r.measured);
        if lab_ratio > UCS_OVER_T_BONDED_MAX {
            interlock.extend(t_flags.iter().copied());
        } else {
            out.push(NamedCause {
                id: "strength_ratio".into(),
                evidence: ids(&t_flags),
                why: format!(
                    "T against UCS is off (lab UCS/T {:.1}, model {:.1}) but within what σ̄c ≠ τ̄c can reach (≤ {UCS_OVER_T_BONDED_MAX})",
                    lab_ratio,
                    ratio.map_or(f64::NAN, |r| r.simulated)
                ),
            });
        }
    }
    // interlocking: envelope steeper than the model's
    interlock.extend(
        flagged(obs, "friction_angle")
            .into_iter()
            .filter(|o| o.measured > o.simulated),
    );
    let s3_max = obs
        .iter()
        .filter(|o| o.kind == "triaxial")
        .filter_map(|o| o.sigma3_mpa)
        .fold(f64::NAN, f64::max);
    let high: Vec<&Observation> = flagged(obs, "triaxial")
        .into_iter()
        .filter(|o| o.sigma3_mpa == Some(s3_max) && o.measured > o.simulated)
        .collect();
    let ucs_ok = obs
        .iter()
        .filter(|o| o.kind == "ucs_mean")
        .all(|o| !o.flagged);
    if ucs_ok {
        interlock.extend(high);
    }
    if !interlock.is_empty() {
        out.push(NamedCause {
            id: "interlocking".into(),
            evidence: ids(&interlock),
            why: "the measured strength grows with confinement faster than bonded spheres allow (or UCS/T is beyond their reach)".into(),
        });
    }
    // intermediate stress
    let s2 = flagged(obs, "sigma2_gain");
    if !s2.is_empty() {
        out.push(NamedCause {
            id: "intermediate_stress".into(),
            evidence: ids(&s2),
            why: format!(
                "σ2 raises the measured strength by {:+.0} % over the conventional envelope, the model's by {:+.0} %",
                s2[0].measured * 100.0,
                s2[0].simulated * 100.0
            ),
        });
    }
    // elastic ratio
    let nu = flagged(obs, "poisson_ratio");
    let at_floor = base.contact_stiffness_ratio <= KR_PHYSICAL_MIN * 1.05;
    let unreachable: Vec<&Observation> = nu
        .iter()
        .copied()
        .filter(|o| o.measured < o.simulated && at_floor)
        .collect();
    if !unreachable.is_empty() {
        out.push(NamedCause {
            id: "elastic_ratio".into(),
            evidence: ids(&unreachable),
            why: format!(
                "measured ν {:.3} is below the model's {:.3} with kr already at its physical bound ({:.2})",
                unreachable[0].measured, unreachable[0].simulated, base.contact_stiffness_ratio
            ),
        });
    } else if base.contact_stiffness_ratio < KR_PHYSICAL_MIN {
        out.push(NamedCause {
            id: "elastic_ratio".into(),
            evidence: obs
                .iter()
                .filter(|o| o.kind == "poisson_ratio")
                .map(|o| o.id.clone())
                .collect(),
            why: format!(
                "the calibration reached ν only with kr = {:.2} < 1 (shear springs stiffer than normal ones)",
                base.contact_stiffness_ratio
            ),
        });
    }
    out
}

/// Flagged observations no cause accounts for.
pub fn unexplained<'a>(obs: &'a [Observation], causes: &[NamedCause]) -> Vec<&'a Observation> {
    obs.iter()
        .filter(|o| o.flagged && !causes.iter().any(|c| c.evidence.contains(&o.id)))
        .collect()
}

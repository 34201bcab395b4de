//! Where a calibration ran into its family's limits: a fitted parameter that ended on its
//! search bound, or a stage that missed its target, and what that says about the model.
//! The calibration report prints them; the diagnosis reads them as evidence for candidates.

use serde::{Deserialize, Serialize};

use super::driver::StageReport;
use super::plan::Plan;
use crate::params::MicroParams;

/// One limit the calibration reached.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limit {
    /// The knob's id (`stiffness_ratio`, `friction`, …) or the stage's quantity for a miss.
    pub knob: String,
    pub label: String,
    /// "lower bound", "upper bound" or "target missed".
    pub kind: String,
    pub value: f64,
    /// The bound it sits on, or the target it missed.
    pub bound: f64,
    /// What it means, in words.
    pub meaning: String,
}

impl Limit {
    pub fn on_lower_bound(&self, knob: &str) -> bool {
        self.knob == knob && self.kind == "lower bound"
    }
    pub fn on_upper_bound(&self, knob: &str) -> bool {
        self.knob == knob && self.kind == "upper bound"
    }
}

/// A fitted value within this fraction of a search bound counts as on it (GAA's base: kr
/// 1.000 on 1; μ 2.95 on 3).
pub const ON_BOUND_FRACTION: f64 = 0.02;

fn meaning(knob: &str, lower: bool) -> String {
    match (knob, lower) {
        ("stiffness_ratio", true) => "ν is reached only with shear springs as stiff as normal ones (kr = k̄r at 1): a lower ν lies beyond this family's elastic range, and the other parameters may have bent to make up for it (at kr = 1 Brazilian discs break in shear, so T stays low whatever σ̄c is); `rockfit diagnose` tries the flat-joint family".into(),
        ("friction", false) => "φ is reached only with μ at its bound: the envelope is steeper than sliding friction gives; interlocking (rolling resistance, `--model rolling_resistance`) or grain shape is the physical route".into(),
        ("rolling_resistance", false) => "φ is reached only with μr at its bound: steeper than rolling resistance gives".into(),
        ("closure_gap_ratio", false) => "the toe is reached only with the widest closure gaps searched: the lab's toe is deeper than closing bonds give at this resolution".into(),
        ("closure_gap_ratio", true) => "the toe needs no closure gap: the lab's curves start as stiff as the parallel bond's".into(),
        (_, true) => "the fitted value sits on its search range's lower end: the target may lie below what this family reaches".into(),
        (_, false) => "the fitted value sits on its search range's upper end: the target may lie beyond what this family reaches".into(),
    }
}

/// Limits of `p` against the plan's stages, and the last report of each stage that missed.
pub fn limits(plan: &Plan, p: &MicroParams, reports: &[StageReport]) -> Vec<Limit> {
    let mut out = Vec::new();
    for s in plan.fitted_stages() {
        let v = s.knob.get(p);
        let (lo, hi) = s.range;
        let near = |b: f64| (v - b).abs() <= ON_BOUND_FRACTION * b.abs().max(1e-9);
        let side = if near(lo) {
            Some(true)
        } else if near(hi) {
            Some(false)
        } else {
            None
        };
        if let Some(lower) = side {
            out.push(Limit {
                knob: s.knob.id.clone(),
                label: s.knob.label().to_string(),
                kind: if lower { "lower bound" } else { "upper bound" }.into(),
                value: v,
                bound: if lower { lo } else { hi },
                meaning: meaning(&s.knob.id, lower),
            });
        }
    }
    // a stage's last run decides whether its target was reached
    let mut last: Vec<&StageReport> = Vec::new();
    for r in reports.iter().rev() {
        if !last.iter().any(|l| l.quantity == r.quantity) {
            last.push(r);
        }
    }
    for r in last.into_iter().rev().filter(|r| !r.matched) {
        out.push(Limit {
            knob: format!("{:?}", r.quantity).to_lowercase(),
            label: r.quantity.label().to_string(),
            kind: "target missed".into(),
            value: r.achieved.value,
            bound: r.target,
            meaning: format!(
                "stage {} ended at {:.4} against {:.4}: {}",
                r.stage,
                r.achieved.value,
                r.target,
                if r.note.is_empty() {
                    "outside the match band"
                } else {
                    &r.note
                }
            ),
        });
    }
    out
}

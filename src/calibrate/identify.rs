//! Whether the lab data pin each calibrated parameter: the seed scatter of the matched
//! property divided by the property's sensitivity to the parameter (measured from the
//! stage's own probes) is the interval the parameter is known to; a parameter whose
//! interval is wide is reported as not identified rather than as found (in table.md and
//! summary.json).

use serde::{Deserialize, Serialize};

use super::driver::StageReport;
use super::knob::Knob;

/// Relative half-width of the interval above which a parameter counts as not identified.
pub const MAX_REL_HALF_WIDTH: f64 = 0.10;

/// How well one calibrated parameter is pinned by its lab property.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Identification {
    pub knob: Knob,
    /// The calibrated value (the knob's unit).
    pub value: f64,
    /// ∂(property)/∂(knob) by the secant through the two probes nearest the value;
    /// None when the stage left fewer than two probes at distinct values.
    pub sensitivity: Option<f64>,
    /// Standard error over seeds of the property at the value.
    pub scatter: f64,
    /// The parameter is known to value ± half_width (infinite without a sensitivity).
    pub half_width: f64,
    /// half_width ≤ MAX_REL_HALF_WIDTH · |value|.
    pub identified: bool,
}

impl Identification {
    /// The interval [value − half_width, value + half_width].
    pub fn interval(&self) -> (f64, f64) {
        (self.value - self.half_width, self.value + self.half_width)
    }
}

/// The secant slope through the two probes nearest `x` (distinct abscissae).
fn sensitivity(stage: &StageReport) -> Option<f64> {
    let mut probes: Vec<_> = stage.probes.iter().collect();
    probes.sort_by(|a, b| {
        (a.x - stage.value)
            .abs()
            .total_cmp(&(b.x - stage.value).abs())
    });
    let a = probes.first()?;
    let b = probes.iter().find(|p| p.x != a.x)?;
    Some((b.measured.value - a.measured.value) / (b.x - a.x))
}

/// One parameter's identification from the stages that moved it: the value and scatter
/// of the last, the sensitivity of the last that probed at two values.
pub fn identify(knob: Knob, stages: &[StageReport]) -> Option<Identification> {
    let mine: Vec<&StageReport> = stages.iter().filter(|s| s.knob == knob).collect();
    let last = mine.last()?;
    let slope = mine.iter().rev().find_map(|s| sensitivity(s));
    let scatter = last.achieved.sem;
    let half_width = match slope {
        Some(k) if k != 0.0 && k.is_finite() => scatter / k.abs(),
        _ => f64::INFINITY,
    };
    Some(Identification {
        knob,
        value: last.value,
        sensitivity: slope,
        scatter,
        half_width,
        identified: half_width <= MAX_REL_HALF_WIDTH * last.value.abs(),
    })
}

/// Every knob the stages moved, in stage order.
pub fn identify_all(stages: &[StageReport]) -> Vec<Identification> {
    let mut knobs: Vec<Knob> = Vec::new();
    for s in stages {
        if !knobs.contains(&s.knob) {
            knobs.push(s.knob.clone());
        }
    }
    knobs
        .into_iter()
        .filter_map(|k| identify(k, stages))
        .collect()
}

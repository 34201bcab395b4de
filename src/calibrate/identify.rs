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
    /// ∂(property)/∂(knob) by the secant through the nearest two probes whose property
    /// values differ by more than the scatter allows (`sensitivity`);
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

/// Secant slopes of one stage's probes: (through the pair nearest the stage's value whose
/// property values differ by more than twice `noise`, the seed standard error there;
/// through the widest pair). Probes closer than the noise give a slope of noise: the last
/// φ(μ) stage of tests/calibrate_recovery.rs probed μ 0.2322 and 0.2346 and read 160°/unit
/// where its first stage's bracket (μ 0.17–0.60) read 15–18°, so the interval came out
/// 9× too narrow and missed the truth.
fn sensitivity(stage: &StageReport, noise: f64) -> (Option<f64>, Option<f64>) {
    let p = &stage.probes;
    let mut best: Option<(f64, f64)> = None; // (distance from the value, slope)
    let mut widest: Option<(f64, f64)> = None; // (span, slope)
    for (k, a) in p.iter().enumerate() {
        for b in &p[k + 1..] {
            let dx = b.x - a.x;
            if dx == 0.0 {
                continue;
            }
            let dy = b.measured.value - a.measured.value;
            let slope = dy / dx;
            if dy.abs() > 2.0 * noise {
                let d = (a.x - stage.value).abs().max((b.x - stage.value).abs());
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, slope));
                }
            }
            if widest.is_none_or(|(w, _)| dx.abs() > w) {
                widest = Some((dx.abs(), slope));
            }
        }
    }
    (best.map(|b| b.1), widest.map(|w| w.1))
}

/// One parameter's identification from the stages that moved it: the value and scatter
/// of the last; the sensitivity of the last stage with a pair of probes apart by more than
/// the noise, else of the last that probed at two values.
pub fn identify(knob: Knob, stages: &[StageReport]) -> Option<Identification> {
    let mine: Vec<&StageReport> = stages.iter().filter(|s| s.knob == knob).collect();
    let last = mine.last()?;
    let scatter = last.achieved.sem;
    let slopes: Vec<_> = mine.iter().map(|s| sensitivity(s, scatter)).collect();
    let slope = (slopes.iter().rev().find_map(|s| s.0)).or(slopes.iter().rev().find_map(|s| s.1));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::measure::Measured;
    use crate::calibrate::problems::{Probe, Quantity};

    fn m(value: f64, sem: f64) -> Measured {
        Measured {
            value,
            std: sem * 3f64.sqrt(),
            sem,
        }
    }

    fn stage(probes: &[(f64, f64)], value: f64, sem: f64) -> StageReport {
        StageReport {
            stage: "5 φ".into(),
            knob: Knob::friction(),
            quantity: Quantity::FrictionAngle,
            target: 27.0,
            value,
            achieved: m(27.0, sem),
            matched: true,
            probes: probes
                .iter()
                .map(|&(x, y)| Probe {
                    x,
                    measured: m(y, sem),
                    residual: 0.0,
                })
                .collect(),
            note: String::new(),
        }
    }

    /// φ = 22.7 + 18 μ with a seed error of 1.1°: two probes 0.0024 apart whose values
    /// differ by noise (0.39°) read a slope of 162; a pair spanning the bracket reads 17–18.
    #[test]
    fn the_secant_skips_probes_closer_than_the_noise() {
        let phi = |mu: f64| 22.7 + 18.0 * mu;
        let s = stage(
            &[
                (0.17, phi(0.17)),
                (0.60, phi(0.60)),
                (0.2322, 26.90),
                (0.2346, 26.90 + 0.388),
            ],
            0.2346,
            1.1,
        );
        let id = identify(Knob::friction(), &[s]).unwrap();
        let k = id.sensitivity.unwrap();
        assert!((k - 18.0).abs() < 1.5, "slope {k}");
        assert!((id.half_width - 1.1 / k).abs() < 1e-12);
        assert!(
            !id.identified,
            "±{} on μ 0.23 is wider than 10 %",
            id.half_width
        );
        // An earlier stage's qualifying pair is preferred to the last stage's noisy one.
        let early = stage(&[(0.17, phi(0.17)), (0.50, phi(0.50))], 0.21, 1.1);
        let late = stage(&[(0.2322, 26.90), (0.2346, 27.29)], 0.2346, 1.1);
        let id = identify(Knob::friction(), &[early, late.clone()]).unwrap();
        assert!((id.sensitivity.unwrap() - 18.0).abs() < 1e-9);
        // With no pair beyond the noise anywhere, the widest pair is used.
        let id = identify(Knob::friction(), &[late]).unwrap();
        assert!((id.sensitivity.unwrap() - 0.39 / 0.0024).abs() < 1e-6);
    }
}

//! Campaign schedules: the (σ3, σ2) states of a true-triaxial campaign as JSON, given in MPa
//! or as fractions of the calibrated UCS, parsed strictly (unknown keys, σ2 < σ3 and negative
//! stresses are errors that name the file, the level and the field).

use std::path::Path;

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

/// How the stress numbers of a schedule are expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StressUnit {
    /// Megapascals.
    #[default]
    Mpa,
    /// Fractions of the UCS of the calibrated model (the paper's 0.2·UCS steps).
    UcsFraction,
}

/// One σ3 level: its σ2 values either listed or as `sigma2_count` steps of `sigma2_step`
/// starting at σ2 = σ3.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Level {
    pub sigma3: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma2: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma2_step: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma2_count: Option<usize>,
}

/// A schedule file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub unit: StressUnit,
    /// Seeds per state (packings seed_base, seed_base + 1, …); the CLI may override.
    #[serde(default = "default_seeds")]
    pub seeds: u64,
    #[serde(default = "default_seed_base")]
    pub seed_base: u64,
    /// Sample resolution L/Dmin; the CLI may override (None: the virtual_lab default).
    #[serde(default)]
    pub resolution: Option<f64>,
    /// Cube side, mm (default 160, the paper's).
    #[serde(default = "default_side_mm")]
    pub side_mm: f64,
    /// States whose crack normals get a stereonet, as (σ3, σ2 − σ3) in the schedule's unit.
    #[serde(default)]
    pub stereonets: Vec<[f64; 2]>,
    pub levels: Vec<Level>,
}

fn default_seeds() -> u64 {
    2
}
fn default_seed_base() -> u64 {
    1
}
fn default_side_mm() -> f64 {
    160.0
}

/// One stress state, MPa.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct State {
    pub sigma3_mpa: f64,
    pub sigma2_mpa: f64,
}

impl State {
    /// File-name-safe label, e.g. `s3_1.128_s2_2.256`.
    pub fn label(&self) -> String {
        format!("s3_{:.3}_s2_{:.3}", self.sigma3_mpa, self.sigma2_mpa)
    }
}

/// Round to 1e-9 MPa so that step sums (0.1 + 0.2) do not leave representation noise in labels.
fn tidy(v: f64) -> f64 {
    (v * 1e9).round() / 1e9
}

impl Schedule {
    /// Read and check a schedule file; errors name the file (and line/column for JSON errors).
    pub fn read(path: &Path) -> Result<Schedule> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading schedule {}", path.display()))?;
        Self::parse(&path.display().to_string(), &text)
    }

    /// Parse and check schedule text; `file` names the source in errors.
    pub fn parse(file: &str, text: &str) -> Result<Schedule> {
        // a UTF-8 byte-order mark (Windows editors) is no JSON value
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let s: Schedule =
            serde_json::from_str(text).with_context(|| format!("schedule {file}: invalid"))?;
        s.validate()
            .map_err(|e| anyhow::anyhow!("schedule {file}: {e}"))?;
        Ok(s)
    }

    /// Check the schedule; the message names the level and the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.name.trim().is_empty() {
            return Err("field `name` must not be empty".into());
        }
        if self.levels.is_empty() {
            return Err("field `levels` is empty".into());
        }
        if self.seeds == 0 {
            return Err("field `seeds` must be at least 1".into());
        }
        if !(self.side_mm.is_finite() && self.side_mm > 0.0) {
            return Err(format!(
                "field `side_mm` must be positive, got {}",
                self.side_mm
            ));
        }
        if let Some(r) = self.resolution {
            if !(r.is_finite() && (3.0..=200.0).contains(&r)) {
                return Err(format!("field `resolution` must be in [3, 200], got {r}"));
            }
            crate::virtual_lab::spec::check_working_resolution("field `resolution`", r)?;
        }
        let nonneg = |what: String, v: f64| -> Result<(), String> {
            if !v.is_finite() || v < 0.0 {
                Err(format!("{what} must be a non-negative stress, got {v}"))
            } else {
                Ok(())
            }
        };
        for (i, l) in self.levels.iter().enumerate() {
            let at = format!("levels[{i}] (σ3 = {})", l.sigma3);
            nonneg(format!("levels[{i}].sigma3"), l.sigma3)?;
            match (&l.sigma2, l.sigma2_step, l.sigma2_count) {
                (Some(list), None, None) => {
                    if list.is_empty() {
                        return Err(format!("{at}: `sigma2` is empty"));
                    }
                    for (j, &s2) in list.iter().enumerate() {
                        nonneg(format!("{at}: sigma2[{j}]"), s2)?;
                        if s2 < l.sigma3 {
                            return Err(format!(
                                "{at}: sigma2[{j}] = {s2} is below σ3 = {} (need σ2 ≥ σ3)",
                                l.sigma3
                            ));
                        }
                    }
                }
                (None, Some(step), Some(count)) => {
                    if !(step.is_finite() && step > 0.0) {
                        return Err(format!("{at}: `sigma2_step` must be positive, got {step}"));
                    }
                    if count == 0 {
                        return Err(format!("{at}: `sigma2_count` must be at least 1"));
                    }
                }
                _ => {
                    return Err(format!(
                    "{at}: give either `sigma2` (a list) or both `sigma2_step` and `sigma2_count`"
                ))
                }
            }
        }
        for (i, st) in self.stereonets.iter().enumerate() {
            nonneg(format!("stereonets[{i}][0] (σ3)"), st[0])?;
            nonneg(format!("stereonets[{i}][1] (σ2 − σ3)"), st[1])?;
        }
        if self.seed_base.checked_add(self.seeds).is_none() {
            return Err(format!(
                "fields `seed_base` {} + `seeds` {} overflow (the seeds would wrap to 0)",
                self.seed_base, self.seeds
            ));
        }
        // counted before any state is made: a count of a million is refused, not expanded
        let n: usize = self
            .levels
            .iter()
            .map(|l| {
                l.sigma2
                    .as_ref()
                    .map_or(l.sigma2_count.unwrap_or(0), |v| v.len())
            })
            .fold(0, usize::saturating_add);
        if n > MAX_STATES {
            return Err(format!(
                "the levels give {n} states, more than {MAX_STATES} (each is a true-triaxial test on every seed); lower `sigma2_count` or split the campaign"
            ));
        }
        let tagged: Vec<(usize, State)> = self
            .levels
            .iter()
            .enumerate()
            .flat_map(|(i, l)| self.level_states(l, 1.0).into_iter().map(move |a| (i, a)))
            .collect();
        check_labels(&tagged)
    }

    /// Whether the stresses need the calibrated UCS.
    pub fn needs_ucs(&self) -> bool {
        self.unit == StressUnit::UcsFraction
    }

    /// Warnings for confining stresses beyond 10× the model's UCS (`ucs`; a fraction schedule
    /// is held to 10 itself, as its UCS is measured when it runs), naming the largest.
    pub fn confinement_warnings(
        &self,
        ucs: Option<&crate::params::ucs_estimate::UcsEstimate>,
    ) -> Vec<String> {
        use crate::params::ucs_estimate::{confinement_warning, CONFINEMENT_OVER_UCS};
        let states = self.states(1.0);
        let max = |f: fn(&State) -> f64| states.iter().map(f).fold(f64::NAN, f64::max);
        let mut out = vec![];
        for (what, v) in [
            ("sigma3", max(|s| s.sigma3_mpa)),
            ("sigma2", max(|s| s.sigma2_mpa)),
        ] {
            if self.needs_ucs() {
                if v > CONFINEMENT_OVER_UCS {
                    out.push(format!(
                        "warning: {}: {what} {v} × UCS is beyond {CONFINEMENT_OVER_UCS}× the UCS (is it in MPa, not in fractions of the UCS?)",
                        self.name
                    ));
                }
            } else if let Some(w) = ucs
                .and_then(|u| confinement_warning(&format!("{}: largest {what}", self.name), v, u))
            {
                out.push(w);
            }
        }
        out
    }

    /// The states in MPa, in schedule order; `ucs_mpa` scales fractions (ignored for MPa).
    pub fn states(&self, ucs_mpa: f64) -> Vec<State> {
        self.levels
            .iter()
            .flat_map(|l| self.level_states(l, ucs_mpa))
            .collect()
    }

    fn level_states(&self, l: &Level, ucs_mpa: f64) -> Vec<State> {
        let k = if self.needs_ucs() { ucs_mpa } else { 1.0 };
        let s2: Vec<f64> = match (&l.sigma2, l.sigma2_step, l.sigma2_count) {
            (Some(list), _, _) => list.clone(),
            (None, Some(step), Some(n)) => (0..n).map(|j| l.sigma3 + j as f64 * step).collect(),
            _ => Vec::new(),
        };
        s2.into_iter()
            .map(|v| State {
                sigma3_mpa: tidy(l.sigma3 * k),
                sigma2_mpa: tidy(v * k),
            })
            .collect()
    }

    /// The stereonet states in MPa (σ3, σ2).
    pub fn stereonet_states(&self, ucs_mpa: f64) -> Vec<State> {
        let k = if self.needs_ucs() { ucs_mpa } else { 1.0 };
        self.stereonets
            .iter()
            .map(|&[s3, d]| State {
                sigma3_mpa: tidy(s3 * k),
                sigma2_mpa: tidy((s3 + d) * k),
            })
            .collect()
    }
}

/// Most states a schedule may give (a campaign of them runs for days on a workstation).
pub const MAX_STATES: usize = 10_000;

/// Each state once, and each under its own label: two states whose labels (and so their
/// records and files) would be one are refused. `states`: (level index, state).
pub fn check_labels(states: &[(usize, State)]) -> Result<(), String> {
    let mut seen: std::collections::HashMap<String, (usize, State)> =
        std::collections::HashMap::with_capacity(states.len());
    for &(i, a) in states {
        if let Some(&(first, b)) = seen.get(&a.label()) {
            let other = if first == i {
                "again".to_string()
            } else {
                format!("as levels[{first}] does")
            };
            return Err(if b == a {
                format!(
                    "levels[{i}] gives state σ3 = {}, σ2 = {} {other}; each state is run once",
                    a.sigma3_mpa, a.sigma2_mpa
                )
            } else {
                format!(
                    "levels[{i}]: states σ3 = {}, σ2 = {} and σ3 = {}, σ2 = {} share the label `{}` (labels keep 0.001 MPa), so their records would overwrite each other; space σ2 by at least 0.001 MPa",
                    b.sigma3_mpa, b.sigma2_mpa, a.sigma3_mpa, a.sigma2_mpa, a.label()
                )
            });
        }
        seen.insert(a.label(), (i, a));
    }
    Ok(())
}

/// Check a UCS used to scale a fractional schedule.
pub fn check_ucs(ucs_mpa: f64) -> Result<()> {
    if !(ucs_mpa.is_finite() && ucs_mpa > 0.0) {
        bail!("the UCS used to scale the schedule must be positive, got {ucs_mpa} MPa");
    }
    Ok(())
}

//! The extension step: for a named cause, switch on the extension that answers it, refit its
//! parameter (argmin Brent over one knob, E and UCS kept by proportional rescaling of Ec and
//! the bond strengths), and score the gain on the observations the fit did not use.

use std::collections::BTreeSet;
use std::sync::Mutex;

use anyhow::{anyhow, Result};
use argmin::core::{CostFunction, Executor};
use argmin::solver::brent::BrentOpt;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::compare::{observe, LabView, Observation};
use crate::calibrate::observer::StageBar;
use crate::calibrate::problems::set_strengths;
use crate::calibrate::{Evaluator, VirtualTest};
use crate::interrupt::Interrupted;
use crate::measured::CompressionKind;
use crate::params::MicroParams;

/// How the knob value maps onto MicroParams fields.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Transform {
    /// Every field in `fields` set to x.
    Set,
    /// σ̄c = x·τ̄c (std 25 % of each); the rescaling then sets their level.
    TensileOverShear,
}

/// An extension: the switches it turns on and the one knob refitted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Extension {
    pub cause: String,
    pub name: String,
    /// Fixed MicroParams fields the extension sets (by serde name).
    pub switch: Vec<(String, Value)>,
    pub knob: String,
    pub fields: Vec<String>,
    pub transform: Transform,
    pub range: (f64, f64),
}

/// The extension that answers `cause` (see causes::CATALOGUE).
pub fn extension_for(cause: &str) -> Option<Extension> {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let e = match cause {
        "crack_closure" => Extension {
            cause: cause.into(),
            name: "gapped contacts".into(),
            // gaps up to 0.002 R̃ (reports/extensions: toe 0.61 at 30 %, 0.40 at 60 %)
            switch: vec![("gapped_contact_max_ratio".into(), Value::from(0.002))],
            knob: "gapped_contact_fraction".into(),
            fields: s(&["gapped_contact_fraction"]),
            transform: Transform::Set,
            range: (0.05, 0.7),
        },
        "strength_ratio" => Extension {
            cause: cause.into(),
            name: "σ̄c ≠ τ̄c".into(),
            switch: vec![],
            knob: "σ̄c / τ̄c".into(),
            fields: s(&["bond_tensile_mean_pa", "bond_shear_mean_pa"]),
            transform: Transform::TensileOverShear,
            range: (0.25, 4.0),
        },
        "interlocking" => Extension {
            cause: cause.into(),
            name: "rolling resistance".into(),
            switch: vec![],
            knob: "rolling_resistance".into(),
            fields: s(&["rolling_resistance"]),
            transform: Transform::Set,
            range: (0.0, 0.5),
        },
        "intermediate_stress" => Extension {
            cause: cause.into(),
            name: "flat joints".into(),
            switch: vec![("bond_kind".into(), Value::from("flat_joint"))],
            knob: "fj_friction_angle_deg".into(),
            fields: s(&["fj_friction_angle_deg"]),
            transform: Transform::Set,
            range: (0.0, 45.0),
        },
        "elastic_ratio" => Extension {
            cause: cause.into(),
            name: "flat joints, kr refitted".into(),
            switch: vec![("bond_kind".into(), Value::from("flat_joint"))],
            knob: "kr = k̄r".into(),
            fields: s(&["contact_stiffness_ratio", "bond_stiffness_ratio"]),
            transform: Transform::Set,
            range: (1.0, 4.0),
        },
        _ => return None,
    };
    Some(e)
}

fn with_fields(p: &MicroParams, kv: &[(String, Value)]) -> Result<MicroParams> {
    let mut v = serde_json::to_value(p)?;
    let obj = v
        .as_object_mut()
        .ok_or_else(|| anyhow!("params not an object"))?;
    for (k, x) in kv {
        if !obj.contains_key(k) {
            return Err(anyhow!("`{k}` is not a micro-parameter"));
        }
        obj.insert(k.clone(), x.clone());
    }
    Ok(serde_json::from_value(v)?)
}

impl Extension {
    /// `base` with the extension switched on and its knob at x (before rescaling).
    pub fn params_at(&self, base: &MicroParams, x: f64) -> Result<MicroParams> {
        let mut p = with_fields(base, &self.switch)?;
        match self.transform {
            Transform::Set => {
                let kv: Vec<(String, Value)> = self
                    .fields
                    .iter()
                    .map(|f| (f.clone(), Value::from(x)))
                    .collect();
                p = with_fields(&p, &kv)?;
            }
            Transform::TensileOverShear => {
                let t = p.bond_shear_mean_pa / 1e6;
                set_strengths(&mut p, x * t, t);
            }
        }
        Ok(p)
    }
    /// The knob's value in the base model (the search starts from the base's behaviour).
    pub fn base_value(&self, base: &MicroParams) -> f64 {
        match self.transform {
            Transform::TensileOverShear => base.bond_tensile_mean_pa / base.bond_shear_mean_pa,
            Transform::Set => serde_json::to_value(base)
                .ok()
                .and_then(|v| v.get(&self.fields[0]).and_then(Value::as_f64))
                .unwrap_or(f64::NAN),
        }
    }
}

/// Keep the lab's E and UCS: one UCS evaluation at `p`, then Ec = Ēc and both bond strengths
/// scaled by lab / model (E ∝ Ec and UCS ∝ strength hold to first order).
pub fn rescale(eval: &Evaluator, view: &LabView, p: &MicroParams) -> Result<MicroParams> {
    let s = eval.evaluate(p, &[VirtualTest::ucs()])?;
    let mut q = p.clone();
    if let (Some(e), Some(me)) = (&view.macros.youngs_modulus_gpa, &s[0].youngs_modulus_gpa) {
        let f = e.mean / me.mean;
        if f.is_finite() && f > 0.0 {
            q.contact_modulus_pa *= f;
            q.bond_modulus_pa *= f;
        }
    }
    if let Some(u) = &view.macros.ucs_mpa {
        let f = u.mean / s[0].peak_mpa.mean;
        if f.is_finite() && f > 0.0 {
            let (t, c) = (q.bond_tensile_mean_pa / 1e6, q.bond_shear_mean_pa / 1e6);
            set_strengths(&mut q, t * f, c * f);
        }
    }
    Ok(q)
}

/// Which lab rows fit the extension (the rest is held out), and the split in words.
pub fn fit_rows(cause: &str, view: &LabView) -> (BTreeSet<String>, String) {
    let lab = &view.lab;
    let even = |v: Vec<String>| -> Vec<String> { v.into_iter().step_by(2).collect() };
    let (rows, words): (Vec<String>, String) = match cause {
        "crack_closure" => {
            let ucs: Vec<String> = view
                .curves
                .iter()
                .filter(|c| c.test == VirtualTest::ucs())
                .map(|c| format!("curve:{}", c.row))
                .collect();
            if view.curves.iter().any(|c| c.test != VirtualTest::ucs()) {
                (ucs, "fit on the UCS curves' toe; held out: the confined curves and every other observation".into())
            } else {
                (
                    even(view.curves.iter().map(|c| format!("curve:{}", c.row)).collect()),
                    "fit on every other UCS curve (1st, 3rd, …); held out: the remaining curves and every other observation".into(),
                )
            }
        }
        "strength_ratio" => (
            even(lab.brazilian.iter().map(|b| b.id.clone()).collect()),
            "fit on every other Brazilian disc (1st, 3rd, …); held out: the other discs, the confined tests and the curves".into(),
        ),
        "interlocking" => {
            let max = lab
                .triaxial_tests()
                .map(|t| t.sigma3_mpa)
                .fold(f64::NAN, f64::max);
            (
                lab.triaxial_tests()
                    .filter(|t| t.sigma3_mpa == max)
                    .map(|t| t.id.clone())
                    .collect(),
                format!("fit on the triaxial tests at the highest confinement (σ3 = {max} MPa); held out: the lower confinements, the Brazilian discs and the curves"),
            )
        }
        "intermediate_stress" => (
            even(
                lab.compression
                    .iter()
                    .filter(|t| t.kind == CompressionKind::TrueTriaxial)
                    .map(|t| t.id.clone())
                    .collect(),
            ),
            "fit on every other true-triaxial row; held out: the other true-triaxial rows and every other observation".into(),
        ),
        "elastic_ratio" => (
            vec!["nu".into()],
            "fit on ν; held out: every other observation (strengths, T, curves)".into(),
        ),
        _ => (vec![], String::new()),
    };
    (rows.into_iter().collect(), words)
}

/// Rows the rescaling fits in every extension: the UCS rows and E.
pub fn rescale_rows(view: &LabView) -> BTreeSet<String> {
    let mut s: BTreeSet<String> = view.lab.ucs_tests().map(|t| t.id.clone()).collect();
    s.insert("E".into());
    s
}

/// Gain on the held-out observations, before vs after, with its seed uncertainty.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gain {
    pub metric: String,
    pub before: f64,
    pub after: f64,
    /// Standard error of before − after from the paired per-seed differences.
    pub uncertainty: f64,
    pub held_out: Vec<String>,
}

/// What one extension did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExtensionResult {
    pub extension: Extension,
    /// The extension's parameters as refitted (knob, switches, rescaled Ec and strengths).
    pub params: serde_json::Map<String, Value>,
    pub full_params: MicroParams,
    pub knob_value: f64,
    pub split: String,
    pub fit_ids: Vec<String>,
    pub fit_before: f64,
    pub fit_after: f64,
    pub gain: Option<Gain>,
    pub accepted: bool,
    pub note: String,
    pub observations: Vec<Observation>,
    pub probes: Vec<(f64, f64)>,
}

fn sum_z2(obs: &[&Observation]) -> f64 {
    obs.iter()
        .map(|o| {
            if o.score.is_finite() {
                o.score * o.score
            } else {
                100.0
            }
        })
        .sum()
}

struct FitProblem<'a> {
    eval: &'a Evaluator<'a>,
    view: &'a LabView,
    base: MicroParams,
    ext: Extension,
    fit_rows: BTreeSet<String>,
    probes: Mutex<Vec<(f64, f64, MicroParams)>>,
}

impl FitProblem<'_> {
    fn fit_obs<'o>(&self, obs: &'o [Observation]) -> Vec<&'o Observation> {
        obs.iter()
            .filter(|o| o.rows.iter().all(|r| self.fit_rows.contains(r)))
            .collect()
    }
    fn probe(&self, x: f64) -> Result<(f64, MicroParams)> {
        let p = rescale(self.eval, self.view, &self.ext.params_at(&self.base, x)?)?;
        let stats = self.eval.evaluate(&p, &self.view.tests)?;
        let obs = observe(self.view, &stats);
        let j = sum_z2(&self.fit_obs(&obs));
        self.probes.lock().unwrap().push((x, j, p.clone()));
        Ok((j, p))
    }
}

impl CostFunction for &FitProblem<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, x: &f64) -> Result<f64, argmin::core::Error> {
        Ok(self.probe(*x)?.0)
    }
}

/// Switch on the extension for `cause`, refit its knob on the fit rows (at most `iters`
/// Brent iterations) and score base vs extended on the held-out observations.
pub fn extend(
    eval: &Evaluator,
    view: &LabView,
    base: &MicroParams,
    base_obs: &[Observation],
    cause: &str,
    iters: u64,
) -> Result<ExtensionResult> {
    let ext = extension_for(cause).ok_or_else(|| anyhow!("no extension for cause {cause}"))?;
    let (cause_rows, split) = fit_rows(cause, view);
    let mut rows = cause_rows.clone();
    rows.extend(rescale_rows(view));
    let pb = FitProblem {
        eval,
        view,
        base: base.clone(),
        ext: ext.clone(),
        fit_rows: rows.clone(),
        probes: Mutex::new(Vec::new()),
    };
    let stage = format!("extend {cause}: {}", ext.name);
    eval.set_stage(&stage);
    let bar = StageBar::new(iters + 1, &stage);
    // start where the base model sits (clamped into the range), then Brent on the range
    let x0 = ext.base_value(base).clamp(ext.range.0, ext.range.1);
    pb.probe(x0)?;
    bar.step();
    let mut note = String::new();
    if iters > 0 {
        let solver = BrentOpt::new(ext.range.0, ext.range.1);
        let res = Executor::new(&pb, solver)
            .configure(|s| s.max_iters(iters))
            .add_observer(
                bar.for_solver(),
                argmin::core::observers::ObserverMode::Always,
            )
            .run();
        if let Err(e) = res {
            if Interrupted::is(&e) {
                return Err(e);
            }
            note = format!("Brent stopped: {e}; ");
        }
    }
    drop(bar);
    let probes = pb.probes.lock().unwrap().clone();
    let (x, _, p) = probes
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .cloned()
        .ok_or_else(|| anyhow!("no probe evaluated"))?;
    let stats = eval.evaluate(&p, &view.tests)?;
    let after = observe(view, &stats);
    // held out: observations sharing no row with the fit (the rescaling's rows included)
    let held: Vec<&Observation> = base_obs
        .iter()
        .filter(|o| !o.rows.iter().any(|r| rows.contains(r)) && o.score.is_finite())
        .collect();
    let fit_ids: Vec<String> = pb.fit_obs(base_obs).iter().map(|o| o.id.clone()).collect();
    let fit_before = sum_z2(&pb.fit_obs(base_obs));
    let fit_after = sum_z2(&pb.fit_obs(&after));
    let gain = if held.is_empty() {
        note += "no observation is left to hold out: the gain cannot be measured";
        None
    } else {
        let n = base_obs.first().map_or(0, |o| o.per_seed.len());
        let pair: Vec<(&Observation, &Observation)> = held
            .iter()
            .filter_map(|b| after.iter().find(|a| a.id == b.id).map(|a| (*b, a)))
            .collect();
        let z2 = |sim: f64, o: &Observation| ((sim - o.measured) / o.noise).powi(2);
        let before: f64 = pair.iter().map(|(b, _)| z2(b.simulated, b)).sum();
        let aft: f64 = pair.iter().map(|(b, a)| z2(a.simulated, b)).sum();
        let d: Vec<f64> = (0..n)
            .map(|s| {
                pair.iter()
                    .map(|(b, a)| z2(b.per_seed[s], b) - z2(a.per_seed[s], b))
                    .filter(|v| v.is_finite())
                    .sum()
            })
            .collect();
        let unc = crate::stats::mean_std(&d)
            .and_then(|m| m.1)
            .map_or(f64::NAN, |s| s / (n as f64).sqrt());
        Some(Gain {
            metric: "sum of z² over the held-out observations (z with the base model's noise)"
                .into(),
            before,
            after: aft,
            uncertainty: unc,
            held_out: pair.iter().map(|(b, _)| b.id.clone()).collect(),
        })
    };
    let accepted = gain.as_ref().map_or(false, |g| {
        let d = g.before - g.after;
        g.uncertainty.is_finite() && d > 0.0 && d > 2.0 * g.uncertainty
    });
    if let Some(g) = &gain {
        let d = g.before - g.after;
        note += &if accepted {
            format!(
                "accepted: held-out Σz² fell by {d:.1} ± {:.1}",
                g.uncertainty
            )
        } else if !g.uncertainty.is_finite() {
            "rejected: one seed gives no uncertainty of the gain".to_string()
        } else {
            format!(
                "tried and rejected: held-out Σz² changed by {:+.1} ± {:.1} (needs a fall beyond 2 standard errors)",
                -d, g.uncertainty
            )
        };
    }
    let mut params = serde_json::Map::new();
    let pv = serde_json::to_value(&p)?;
    let mut keys: Vec<String> = ext.switch.iter().map(|(k, _)| k.clone()).collect();
    keys.extend(ext.fields.iter().cloned());
    keys.extend(
        [
            "contact_modulus_pa",
            "bond_modulus_pa",
            "bond_tensile_mean_pa",
            "bond_shear_mean_pa",
        ]
        .map(String::from),
    );
    keys.dedup();
    for k in keys {
        if let Some(v) = pv.get(&k) {
            params.insert(k, v.clone());
        }
    }
    Ok(ExtensionResult {
        extension: ext,
        params,
        full_params: p,
        knob_value: x,
        split,
        fit_ids,
        fit_before,
        fit_after,
        gain,
        accepted,
        note,
        observations: after,
        probes: probes.iter().map(|(x, j, _)| (*x, *j)).collect(),
    })
}

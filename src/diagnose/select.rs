//! Model selection: every candidate that can answer what the comparison flagged, or what the
//! base calibration's limits show, is calibrated in full by `calibrate`'s own stages (into
//! OUT/candidates/<id>/, checkpointed), re-simulated on the diagnosis's seeds and scored on
//! every lab row by an AIC-penalised Gaussian log-likelihood with its seed uncertainty; the
//! best beyond noise is accepted. It must not touch the comparison or the noise model.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use super::causes::{NamedCause, KR_PHYSICAL_MIN};
use super::compare::{LabView, Observation};
use crate::calibrate::limits::ON_BOUND_FRACTION;
use crate::calibrate::{Calibration, DriverConfig, Limit, Model};
use crate::params::{LawKind, MicroParams};

/// Observation kinds the likelihood sums: each lab measurement once. Means, UCS/T, c, φ and
/// the σ2 effect are functions of these rows; counting them too would count a row twice.
pub const ROW_KINDS: [&str; 9] = [
    "ucs",
    "triaxial",
    "true_triaxial",
    "brazilian",
    "youngs_modulus",
    "poisson_ratio",
    "toe_ratio",
    "peak_strain",
    "curve_modulus",
];

/// Akaike's penalty per fitted parameter: −2 log L rises by 2 for each parameter a model
/// needs beyond the base's, so an extra knob that only fits noise earns nothing.
pub const AIC_PENALTY_PER_PARAMETER: f64 = 2.0;
/// A candidate is accepted when its penalised gain exceeds this many standard errors.
pub const ACCEPT_STANDARD_ERRORS: f64 = 2.0;

/// Lab UCS/T above which slit flat joints are tried for `interlocking`: every other family
/// tops out at 9.2 (reports/extensions: initial cracks 20 %; reports/hard_rock: contact bonds
/// 8.8), slit flat joints reach 11.1; below it flat joints and rolling resistance answer the
/// steep envelope for less (each candidate costs a full calibration).
pub const SLIT_FLAT_JOINT_MIN_UCS_OVER_T: f64 = 10.0;

/// A candidate model: a family calibrated in full, taken at its polished result when the
/// calibration has one (σ̄c ≠ τ̄c), else at its paper-style result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    pub id: String,
    pub name: String,
    pub model: Model,
    pub polished: bool,
    /// Cause ids it answers (causes.rs).
    pub answers: Vec<String>,
}

/// Every candidate the catalogue has, for a base of family `base`.
pub fn catalogue(base: Model) -> Vec<Candidate> {
    let c = |id: &str, name: String, model, answers: &[&str]| Candidate {
        id: id.into(),
        name,
        model,
        polished: true,
        answers: answers.iter().map(|s| s.to_string()).collect(),
    };
    vec![
        c(
            "strength_ratio",
            format!("σ̄c ≠ τ̄c ({}, polished)", base.words()),
            base,
            &["strength_ratio"],
        ),
        c(
            "flat_joint",
            "flat joints (another base family)".into(),
            Model::FlatJoint,
            &[
                "strength_ratio",
                "elastic_ratio",
                "intermediate_stress",
                "interlocking",
            ],
        ),
        c(
            "rolling_resistance",
            "rolling resistance (μr fits φ, μ held)".into(),
            Model::RollingResistance,
            &["interlocking"],
        ),
        c(
            "crack_closure",
            "closing bonds (the closure gap fits the toe)".into(),
            Model::CrackClosure,
            &["crack_closure"],
        ),
        c(
            "slit_flat_joint",
            "slit flat joints over an installation gap (c̄ fits UCS, σ̄c fits T)".into(),
            Model::SlitFlatJoint,
            &["interlocking"],
        ),
    ]
}

/// A candidate chosen for refitting, and why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Nomination {
    pub candidate: Candidate,
    pub reasons: Vec<String>,
}

/// Which candidates to try.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Select {
    /// Those the named causes and the base's limits nominate.
    Auto,
    /// Every candidate that can apply to the lab file, flagged or not (false-alarm checks).
    All,
    /// None: name the causes only.
    None,
}

impl Select {
    /// Every selection, in the order `--select` lists them.
    pub const ALL: [Select; 3] = [Select::Auto, Select::All, Select::None];

    pub fn id(self) -> &'static str {
        match self {
            Select::Auto => "auto",
            Select::All => "all",
            Select::None => "none",
        }
    }

    /// The selection of an id, or a message naming `--select` and the ids.
    pub fn from_id(id: &str) -> Result<Select, String> {
        Select::ALL
            .into_iter()
            .find(|s| s.id() == id)
            .ok_or_else(|| format!("--select: unknown selection `{id}` (one of: auto, all, none)"))
    }
}

/// Limits read off the base parameters where no calibration summary says them: kr on the
/// physical floor, μ on the calibration's upper bound.
pub fn limits_of_params(p: &MicroParams) -> Vec<Limit> {
    let mut v = Vec::new();
    let mu_max = DriverConfig::default().friction_range.1;
    if p.contact_stiffness_ratio <= KR_PHYSICAL_MIN * (1.0 + ON_BOUND_FRACTION) {
        v.push(Limit {
            knob: "stiffness_ratio".into(),
            label: "kr = k̄r".into(),
            kind: "lower bound".into(),
            value: p.contact_stiffness_ratio,
            bound: KR_PHYSICAL_MIN,
            meaning: "kr on its physical floor".into(),
        });
    }
    if p.friction >= (1.0 - ON_BOUND_FRACTION) * mu_max {
        v.push(Limit {
            knob: "friction".into(),
            label: "μ".into(),
            kind: "upper bound".into(),
            value: p.friction,
            bound: mu_max,
            meaning: "μ on the calibration's upper bound".into(),
        });
    }
    v
}

/// The candidates to refit: those answering a named cause or a limit of the base (or every
/// applicable one with `Select::All`), less those the base already is or the lab file cannot
/// inform; the second list says what was left out and why.
pub fn nominate(
    causes: &[NamedCause],
    limits: &[Limit],
    base: &MicroParams,
    view: &LabView,
    select: Select,
) -> (Vec<Nomination>, Vec<String>) {
    let family = Model::of(base);
    let mut out: Vec<Nomination> = Vec::new();
    let mut skipped = Vec::new();
    if select == Select::None {
        return (out, skipped);
    }
    for cand in catalogue(family) {
        let mut reasons = Vec::new();
        for c in causes {
            if cand.answers.contains(&c.id) {
                reasons.push(format!("answers `{}`", c.id));
            }
        }
        for l in limits {
            let hit = (l.on_lower_bound("stiffness_ratio") && cand.model == Model::FlatJoint)
                || (l.on_upper_bound("friction")
                    && matches!(
                        cand.model,
                        Model::FlatJoint | Model::RollingResistance | Model::SlitFlatJoint
                    ));
            if hit {
                reasons.push(format!(
                    "the base calibration's {} = {:.3} sits on its {} ({})",
                    l.label, l.value, l.kind, l.bound
                ));
            }
        }
        if select == Select::All && reasons.is_empty() {
            reasons.push("every applicable candidate (--select all)".into());
        }
        if reasons.is_empty() {
            continue;
        }
        let why_not = if cand.id == "strength_ratio"
            && base.bond_tensile_mean_pa != base.bond_shear_mean_pa
        {
            Some("the base has σ̄c ≠ τ̄c already")
        } else if cand.model == Model::FlatJoint && family == Model::FlatJoint {
            Some("the base is a flat-joint model already")
        } else if cand.model == Model::RollingResistance && base.rolling_resistance > 0.0 {
            Some("the base has rolling resistance already")
        } else if cand.model == Model::CrackClosure && family == Model::CrackClosure {
            Some("the base has closing bonds already")
        } else if cand.model == Model::CrackClosure && base.bond_kind != LawKind::Parallel {
            Some("closing bonds are parallel bonds, and the base is not")
        } else if cand.model == Model::CrackClosure
            && !view.lab.ucs_tests().any(|t| t.curve.is_some())
        {
            Some("no UCS curves: the closure gap fits their toe")
        } else if cand.model == Model::SlitFlatJoint && family == Model::SlitFlatJoint {
            Some("the base has slit flat joints already")
        } else if cand.model == Model::SlitFlatJoint && view.lab.brazilian.is_empty() {
            Some("no Brazilian rows: σ̄c fits T")
        } else if cand.model == Model::SlitFlatJoint
            && lab_ucs_over_t(view).is_some_and(|r| r < SLIT_FLAT_JOINT_MIN_UCS_OVER_T)
        {
            Some("the lab's UCS/T is within the reach of the other families (below 10)")
        } else if cand.polished && cand.model == family && view.lab.brazilian.is_empty() {
            Some("no Brazilian rows: the polish that frees σ̄c ≠ τ̄c fits T")
        } else if cand.model == Model::RollingResistance
            && view.lab.triaxial_tests().next().is_none()
        {
            Some("no triaxial rows: μr fits φ")
        } else {
            None
        };
        match why_not {
            Some(w) => skipped.push(format!(
                "{} ({}): not tried: {w}",
                cand.id,
                reasons.join("; ")
            )),
            None => out.push(Nomination {
                candidate: cand,
                reasons,
            }),
        }
    }
    (out, skipped)
}

/// The lab's mean UCS over its mean Brazilian T (the lab file's macro properties); None
/// without either.
fn lab_ucs_over_t(view: &LabView) -> Option<f64> {
    Some(view.macros.ucs_mpa.as_ref()?.mean / view.macros.tensile_mpa.as_ref()?.mean)
}

/// Where and how the candidates are calibrated.
pub struct RefitSetup {
    pub lab: PathBuf,
    /// Candidates go to DIR/<id>/.
    pub dir: PathBuf,
    pub resolution: f64,
    pub seeds: usize,
    pub first_seed: u64,
    pub max_iters: u64,
    pub polish_iters: u64,
    pub threads: Option<usize>,
    pub sample_cache: PathBuf,
    pub max_runs: Option<usize>,
    /// The lab file's plausibility checks (`--allow-implausible` passes on to each refit).
    pub checks: crate::measured::LabChecks,
    /// The base calibration's folder, its calibration and resolution (`read_summary`), when
    /// it has a summary: its polish is the base family's full refit with σ̄c ≠ τ̄c, taken as
    /// it is.
    pub base: Option<(PathBuf, Calibration, f64)>,
}

/// One candidate's full recalibration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Refit {
    pub params: MicroParams,
    /// Its calibration folder (or the base's, reused).
    pub folder: String,
    pub used_polished: bool,
    pub limits: Vec<Limit>,
    /// Stages of its sequence that missed their target.
    pub missed: Vec<String>,
    /// Wall time of the calibration run that computed it (0: the base's polish, reused).
    pub wall_time_s: f64,
}

/// The calibration in a folder's summary.json, with its resolution.
pub fn read_summary(dir: &Path) -> Option<(Calibration, f64)> {
    let v: serde_json::Value = crate::io::read_json(&dir.join("summary.json")).ok()?;
    let cal: Calibration = serde_json::from_value(v.get("calibration")?.clone()).ok()?;
    let res = v.get("run")?.get("resolution")?.as_f64()?;
    Some((cal, res))
}

fn pick(cand: &Candidate, cal: &Calibration) -> (MicroParams, bool, Vec<Limit>) {
    match (&cal.polished, cand.polished) {
        (Some((p, _)), true) => (p.clone(), true, cal.polished_limits.clone()),
        _ => (cal.params.clone(), false, cal.limits.clone()),
    }
}

/// The `rockfit calibrate` arguments of `cand`'s full refit; None where the base
/// calibration's polish is the candidate, taken as it is.
pub fn calibrate_args(
    cand: &Candidate,
    setup: &RefitSetup,
) -> Option<crate::calibrate::command::CalibrateOptions> {
    if let Some((_, cal, res)) = &setup.base {
        let same = cal.family == cand.model
            && (res - setup.resolution).abs() < 1e-9
            && cand.polished
            && cal.polished.is_some();
        if same {
            return None;
        }
    }
    Some(crate::calibrate::command::CalibrateOptions {
        lab: setup.lab.clone(),
        out: Some(setup.dir.join(&cand.id)),
        resolution: setup.resolution,
        seeds: setup.seeds,
        seed: setup.first_seed,
        tolerance: 0.02,
        coarse_resolution: crate::calibrate::command::DEFAULT_RESOLUTION,
        corrections: crate::calibrate::command::DEFAULT_CORRECTIONS,
        slurm: Default::default(),
        max_iters: setup.max_iters,
        polish_iters: if cand.polished { setup.polish_iters } else { 0 },
        friction_all_confinements: false,
        start: None,
        model: Some(cand.model),
        strain_per_step: None,
        allow_dynamic: false,
        // the diagnosis held its seeds to the cap (or was told --yes)
        yes: true,
        threads: setup.threads,
        fresh: false,
        sample_cache: setup.sample_cache.clone(),
        max_runs: setup.max_runs,
        checks: setup.checks,
    })
}

/// `a` as the command line after `rockfit calibrate` (threads and the hidden test limit
/// left out): what a Slurm task runs, and the same calibration as `refit`'s, key for key.
pub fn calibrate_argv(a: &crate::calibrate::command::CalibrateOptions) -> Vec<String> {
    let mut v: Vec<String> = vec!["--lab".into(), a.lab.display().to_string()];
    if let Some(o) = &a.out {
        v.extend(["--out".into(), o.display().to_string()]);
    }
    for (k, x) in [
        ("--resolution", a.resolution.to_string()),
        ("--seeds", a.seeds.to_string()),
        ("--seed", a.seed.to_string()),
        ("--tolerance", a.tolerance.to_string()),
        ("--max-iters", a.max_iters.to_string()),
        ("--polish-iters", a.polish_iters.to_string()),
        ("--sample-cache", a.sample_cache.display().to_string()),
    ] {
        v.extend([k.to_string(), x]);
    }
    if let Some(m) = a.model {
        v.extend(["--model".into(), m.id().into()]);
    }
    if let Some(s) = &a.start {
        v.extend(["--start".into(), s.display().to_string()]);
    }
    if let Some(r) = a.strain_per_step {
        v.extend(["--strain-per-step".into(), r.to_string()]);
    }
    if a.allow_dynamic {
        v.push("--allow-dynamic".into());
    }
    if a.yes {
        v.push("--yes".into());
    }
    if a.friction_all_confinements {
        v.push("--friction-all-confinements".into());
    }
    if a.fresh {
        v.push("--fresh".into());
    }
    if a.checks.allow_implausible {
        v.push("--allow-implausible".into());
    }
    v
}

/// Calibrate `cand` in full (or take the base calibration's polish for the base family).
pub fn refit(cand: &Candidate, setup: &RefitSetup) -> Result<Refit> {
    let Some(args) = calibrate_args(cand, setup) else {
        let (bd, cal, _) = setup.base.as_ref().expect("a reused polish has a base");
        let (params, used_polished, limits) = pick(cand, cal);
        return Ok(Refit {
            params,
            folder: bd.display().to_string(),
            used_polished,
            limits,
            missed: Vec::new(),
            wall_time_s: 0.0,
        });
    };
    let out = args.out.clone().expect("a candidate's folder");
    let (cal, run) = crate::calibrate::command::run_calibration(&args, false)
        .with_context(|| format!("calibrating candidate {}", cand.id))?;
    let (params, used_polished, limits) = pick(cand, &cal);
    let missed = cal
        .limits
        .iter()
        .filter(|l| l.kind == "target missed")
        .map(|l| l.meaning.clone())
        .collect();
    Ok(Refit {
        params,
        folder: out.display().to_string(),
        used_polished,
        limits,
        missed,
        // the run that computed it (a rerun from its checkpoint keeps that report)
        wall_time_s: run.wall_time_s,
    })
}

/// The likelihood-ratio score of a candidate against the base on the lab rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Score {
    pub metric: String,
    /// Observation ids summed.
    pub rows: Vec<String>,
    /// Σz² of the base and of the candidate (z with the shared noise).
    pub base_sum: f64,
    pub candidate_sum: f64,
    /// base_sum − candidate_sum: twice the log-likelihood ratio.
    pub gain: f64,
    /// Fitted parameters beyond the base's.
    pub extra_parameters: i64,
    pub penalty: f64,
    /// gain − penalty.
    pub net: f64,
    /// Standard deviation of the gain over draws of both models' means within their seed
    /// error (rows read off one virtual test drawn together).
    pub uncertainty: f64,
    /// The net gain's lower bound at ACCEPT_STANDARD_ERRORS (its 2.3 % quantile over the
    /// draws): positive when the candidate is better beyond the seeds' noise.
    pub lower_bound: f64,
}

impl Score {
    /// Beyond noise: the penalised gain's lower bound above zero.
    pub fn beyond_noise(&self) -> bool {
        self.net > 0.0 && self.lower_bound > 0.0
    }
}

/// Draws of the model means for the gain's seed error.
pub const SCORE_DRAWS: usize = 4000;

/// Per-row terms shared by base and candidate: (base, candidate, noise).
fn terms<'a>(
    base: &'a [Observation],
    cand: &'a [Observation],
) -> Vec<(&'a Observation, &'a Observation, f64)> {
    base.iter()
        .filter(|b| ROW_KINDS.contains(&b.kind.as_str()))
        .filter_map(|b| cand.iter().find(|c| c.id == b.id).map(|c| (b, c)))
        .filter(|(b, c)| b.simulated.is_finite() && c.simulated.is_finite())
        .filter_map(|(b, c)| {
            let n = b.per_seed.len().max(1) as f64;
            let var = b.lab_sd * b.lab_sd + 0.5 * (b.model_sd.powi(2) + c.model_sd.powi(2)) / n;
            (var > 0.0).then(|| (b, c, var.sqrt()))
        })
        .collect()
}

/// Index of each row's virtual test on one side: rows with the very same per-seed values
/// (five discs of one Brazilian test) share one, and their model mean moves together.
fn groups(obs: &[&Observation]) -> Vec<usize> {
    let mut keys: Vec<Vec<u64>> = Vec::new();
    obs.iter()
        .map(|o| {
            let k: Vec<u64> = o.per_seed.iter().map(|v| v.to_bits()).collect();
            match keys.iter().position(|x| *x == k) {
                Some(i) => i,
                None => {
                    keys.push(k);
                    keys.len() - 1
                }
            }
        })
        .collect()
}

/// Gain of `cand` over `base` (observations of the same view on the same seeds) with
/// `k_base` and `k_cand` fitted parameters.
pub fn score(base: &[Observation], cand: &[Observation], k_base: usize, k_cand: usize) -> Score {
    let t = terms(base, cand);
    let z2 = |o: &Observation, shift: f64, noise: f64| {
        ((o.simulated + shift - o.measured) / noise).powi(2)
    };
    let base_sum: f64 = t.iter().map(|(b, _, s)| z2(b, 0.0, *s)).sum();
    let cand_sum: f64 = t.iter().map(|(_, c, s)| z2(c, 0.0, *s)).sum();
    let extra = k_cand as i64 - k_base as i64;
    let penalty = AIC_PENALTY_PER_PARAMETER * extra as f64;
    let gain = base_sum - cand_sum;
    // the seed error of each model mean, drawn per virtual test; Σz² is quadratic in them, so
    // the draws, not a linearisation, say how far the gain could fall (a linearisation at a
    // base z of 5.7 put zero within 2 errors of a gain the base could not reach)
    let bs: Vec<&Observation> = t.iter().map(|x| x.0).collect();
    let cs: Vec<&Observation> = t.iter().map(|x| x.1).collect();
    let (gb, gc) = (groups(&bs), groups(&cs));
    let sem = |o: &Observation| o.model_sd / (o.per_seed.len().max(1) as f64).sqrt();
    let nb = gb.iter().max().map_or(0, |m| m + 1);
    let nc = gc.iter().max().map_or(0, |m| m + 1);
    let mut draw = super::noise::normals(0x5C0E);
    let mut nets: Vec<f64> = (0..SCORE_DRAWS)
        .map(|_| {
            let eb: Vec<f64> = (0..nb).map(|_| draw()).collect();
            let ec: Vec<f64> = (0..nc).map(|_| draw()).collect();
            t.iter()
                .enumerate()
                .map(|(i, (b, c, s))| z2(b, eb[gb[i]] * sem(b), *s) - z2(c, ec[gc[i]] * sem(c), *s))
                .sum::<f64>()
                - penalty
        })
        .collect();
    let sd = crate::stats::mean_std(&nets)
        .and_then(|m| m.1)
        .unwrap_or(f64::NAN);
    nets.sort_by(f64::total_cmp);
    // one-sided 2σ: the 2.28 % quantile
    let q = 1.0 - 0.5 * (1.0 + erf(ACCEPT_STANDARD_ERRORS / std::f64::consts::SQRT_2));
    let lower = nets
        .get(((q * nets.len() as f64) as usize).min(nets.len().saturating_sub(1)))
        .copied()
        .unwrap_or(f64::NAN);
    Score {
        metric: "Σz² over every lab row (UCS, triaxial and true-triaxial peaks, Brazilian discs, E, ν, curve shapes), z = (model − lab) / sqrt(s_lab² + mean model seed variance / n), base minus candidate, less 2 per extra fitted parameter (AIC)".into(),
        rows: t.iter().map(|(b, _, _)| b.id.clone()).collect(),
        base_sum,
        candidate_sum: cand_sum,
        gain,
        extra_parameters: extra,
        penalty,
        net: gain - penalty,
        uncertainty: sd,
        lower_bound: lower,
    }
}

/// The error function (Abramowitz & Stegun 7.1.26, |error| < 1.5e-7): enough for a quantile.
fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let y = 1.0
        - (((((1.061_405_429 * t - 1.453_152_027) * t) + 1.421_413_741) * t - 0.284_496_736) * t
            + 0.254_829_592)
            * t
            * (-x * x).exp();
    y.copysign(x)
}

/// Fitted parameters of a parameter set as the Yang plan calibrates it: 4, and one more
/// when σ̄c ≠ τ̄c.
pub fn fitted_parameters(p: &MicroParams) -> usize {
    Model::of(p).fitted_parameters(p.bond_tensile_mean_pa != p.bond_shear_mean_pa)
}

/// What one candidate did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CandidateResult {
    pub candidate: Candidate,
    pub reasons: Vec<String>,
    pub refit: Refit,
    pub score: Score,
    /// 1: best penalised gain.
    pub rank: usize,
    pub accepted: bool,
    /// Every observation re-simulated with it on the diagnosis's seeds.
    pub observations: Vec<Observation>,
}

/// Rank by penalised gain and accept the best when it is beyond noise.
pub fn rank(results: &mut [CandidateResult]) -> Option<usize> {
    results.sort_by(|a, b| b.score.net.total_cmp(&a.score.net));
    for (i, r) in results.iter_mut().enumerate() {
        r.rank = i + 1;
        r.accepted = false;
    }
    let best = results.first_mut()?;
    if best.score.beyond_noise() {
        best.accepted = true;
        Some(0)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(id: &str, kind: &str, measured: f64, per_seed: Vec<f64>, lab_sd: f64) -> Observation {
        let m = per_seed.iter().sum::<f64>() / per_seed.len() as f64;
        let sd = crate::stats::mean_std(&per_seed).unwrap().1.unwrap_or(0.0);
        Observation {
            id: id.into(),
            kind: kind.into(),
            label: id.into(),
            unit: "MPa".into(),
            measured,
            lab_sd,
            lab_source: String::new(),
            simulated: m,
            per_seed,
            model_sd: sd,
            noise: 1.0,
            score: 0.0,
            flagged: false,
            rows: vec![id.into()],
            sigma3_mpa: None,
        }
    }

    /// Five discs read one Brazilian test: the candidate that brings T to the lab gains
    /// Σ(z_b² − z_c²) over the discs; derived measures are not summed again; a row within
    /// noise on both sides changes the gain by almost nothing.
    #[test]
    fn the_gain_sums_rows_once_and_groups_rows_of_one_test() {
        assert!((erf(2.0 / std::f64::consts::SQRT_2) - 0.954_499_7).abs() < 1e-6);
        let lab_t = [1.1, 1.2, 1.3, 1.2, 1.2];
        let mut base = Vec::new();
        let mut cand = Vec::new();
        for (i, t) in lab_t.iter().enumerate() {
            base.push(obs(
                &format!("B{i}"),
                "brazilian",
                *t,
                vec![0.7, 0.75, 0.8],
                0.1,
            ));
            cand.push(obs(
                &format!("B{i}"),
                "brazilian",
                *t,
                vec![1.15, 1.2, 1.25],
                0.1,
            ));
        }
        base.push(obs(
            "tensile_mean",
            "tensile_mean",
            1.2,
            vec![0.7, 0.75, 0.8],
            0.05,
        ));
        cand.push(obs(
            "tensile_mean",
            "tensile_mean",
            1.2,
            vec![1.15, 1.2, 1.25],
            0.05,
        ));
        base.push(obs("U", "ucs", 5.0, vec![5.1, 5.0, 4.9], 0.4));
        cand.push(obs("U", "ucs", 5.0, vec![5.0, 5.1, 4.95], 0.4));
        let s = score(&base, &cand, 4, 5);
        assert_eq!(s.rows.len(), 6, "{:?}", s.rows);
        let noise = (0.01f64 + 0.05f64.powi(2) / 3.0).sqrt();
        let want: f64 = lab_t
            .iter()
            .map(|t| ((0.75 - t) / noise).powi(2) - ((1.2 - t) / noise).powi(2))
            .sum();
        assert!((s.gain - want).abs() < 0.05, "{} vs {want}", s.gain);
        assert_eq!(s.penalty, 2.0);
        // the discs move together: to first order their error is the sum of their
        // derivatives times one sem, for each side
        let sem = 0.05 / 3f64.sqrt();
        let d_b: f64 = lab_t.iter().map(|t| 2.0 * (0.75 - t) / noise / noise).sum();
        let d_c: f64 = lab_t.iter().map(|t| 2.0 * (1.2 - t) / noise / noise).sum();
        let lin = ((d_b * sem).powi(2) + (d_c * sem).powi(2)).sqrt();
        assert!(
            (s.uncertainty / lin - 1.0).abs() < 0.15,
            "{} vs {lin}",
            s.uncertainty
        );
        assert!(s.beyond_noise() && s.lower_bound < s.net, "{s:?}");
        // the same model as candidate: no gain, the penalty makes it a loss
        let same = score(&base, &base, 4, 5);
        assert!(same.gain.abs() < 1e-12 && !same.beyond_noise());
        // a gain the base can only lose by an error far beyond its seed scatter is accepted
        // even when a linearisation would put zero within two errors: one ν at z 5.7
        let nu_b = vec![obs(
            "nu",
            "poisson_ratio",
            0.072,
            vec![0.188, 0.167, 0.2, 0.31],
            0.009,
        )];
        let nu_c = vec![obs(
            "nu",
            "poisson_ratio",
            0.072,
            vec![0.079, 0.078, 0.081, 0.109],
            0.009,
        )];
        let s = score(&nu_b, &nu_c, 4, 4);
        assert!(s.gain > 20.0 && s.uncertainty > 0.4 * s.gain, "{s:?}");
        assert!(s.beyond_noise(), "{s:?}");
    }
}

#[cfg(test)]
mod nominate_tests {
    use super::*;
    use crate::measured::{read_checked, LabChecks};

    fn view(file: &str) -> LabView {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        LabView::new(&read_checked(&path, LabChecks::default()).unwrap())
    }

    fn interlocking() -> Vec<NamedCause> {
        vec![NamedCause {
            id: "interlocking".into(),
            evidence: vec![],
            why: String::new(),
        }]
    }

    fn ids(n: &[Nomination]) -> Vec<&str> {
        n.iter().map(|n| n.candidate.id.as_str()).collect()
    }

    #[test]
    fn slit_flat_joints_are_tried_on_hard_rock_only() {
        let base = MicroParams::paper_table4();
        let granite = view("lab_data/ldb_granite.csv");
        assert!(lab_ucs_over_t(&granite).unwrap() > SLIT_FLAT_JOINT_MIN_UCS_OVER_T);
        let (n, _) = nominate(&interlocking(), &[], &base, &granite, Select::Auto);
        assert_eq!(
            ids(&n),
            ["flat_joint", "rolling_resistance", "slit_flat_joint"]
        );
        let gaa = view("lab_data/gaa.csv");
        let r = lab_ucs_over_t(&gaa).unwrap();
        assert!((4.0..5.0).contains(&r), "GAA UCS/T {r}");
        for select in [Select::Auto, Select::All] {
            let (n, skipped) = nominate(&interlocking(), &[], &base, &gaa, select);
            assert!(!ids(&n).contains(&"slit_flat_joint"));
            assert!(
                skipped
                    .iter()
                    .any(|s| s.starts_with("slit_flat_joint") && s.contains("UCS/T")),
                "{skipped:?}"
            );
        }
        // a slit flat-joint base is not offered itself again
        let slit = Model::SlitFlatJoint.start(&base);
        let (n, skipped) = nominate(&interlocking(), &[], &slit, &granite, Select::Auto);
        assert!(!ids(&n).contains(&"slit_flat_joint"));
        assert!(skipped
            .iter()
            .any(|s| s.contains("slit flat joints already")));
    }
}

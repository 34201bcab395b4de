//! The posterior run: the DEM on a Latin-hypercube design through the checkpointed
//! evaluator, one emulator per response, the ensemble sampler on the emulated likelihood,
//! refinement points where the posterior lies (DEM again, emulators refitted, sampled
//! again), then DEM re-simulation of a thinned set of posterior draws as the check.

use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};

use super::design::{farthest, latin_hypercube, params_at, Axis};
use super::gp::{loo_check, Gp, LooCheck, Z90};
use super::likelihood::{lab_observations, log_normal, responses, LabObs, Response};
use super::mcmc::{ensemble, Chain};
use crate::calibrate::evaluate::{Evaluator, NotYetRun};
use crate::calibrate::virtual_tests::VirtualTest;
use crate::diagnose::compare::LabView;
use crate::params::MicroParams;

/// How much DEM and sampling the run spends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Latin-hypercube design points (the calibrated point comes on top).
    pub design: usize,
    /// Refinement points drawn from the first posterior.
    pub refine: usize,
    /// Posterior draws re-simulated by the DEM.
    pub verify: usize,
    pub walkers: usize,
    pub steps: usize,
    pub burn: usize,
    pub thin: usize,
    /// Seed of the design and the sampler.
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            design: 40,
            refine: 12,
            verify: 8,
            walkers: 32,
            steps: 3000,
            burn: 1000,
            thin: 10,
            seed: 1,
        }
    }
}

/// One DEM evaluation of the design: its unit point and each response (emulated space)
/// with its one-seed scatter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignPoint {
    pub u: Vec<f64>,
    pub values: Vec<f64>,
    pub seed_sd: Vec<f64>,
    /// "calibrated", "design", "refine".
    pub role: String,
}

/// A posterior draw re-simulated by the DEM against the emulator's prediction there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verified {
    pub u: Vec<f64>,
    /// DEM value, emulator mean and the s.d. of their difference, per response (emulated space).
    pub dem: Vec<f64>,
    pub emulated: Vec<f64>,
    pub sd: Vec<f64>,
}

/// Everything the run found.
pub struct Posterior {
    /// The calibrated point the knobs move (every other field of a draw is this one's).
    pub base: MicroParams,
    pub axes: Vec<Axis>,
    pub lab: Vec<LabObs>,
    pub n_seeds: usize,
    pub design: Vec<DesignPoint>,
    /// Design points whose responses could not be read (no envelope, say), skipped.
    pub skipped: Vec<String>,
    /// Variance of an n-seed mean per response (emulated space): the model's seed scatter.
    pub model_var: Vec<f64>,
    pub emulators: Vec<Gp>,
    pub loo: Vec<LooCheck>,
    pub chain: Chain,
    pub verified: Vec<Verified>,
    pub settings: Settings,
}

impl Posterior {
    pub fn responses(&self) -> Vec<Response> {
        self.lab.iter().map(|o| o.response).collect()
    }

    /// Log posterior at unit point u (uniform prior on the box in log knob space).
    pub fn log_density(&self, u: &[f64]) -> f64 {
        log_density(&self.emulators, &self.lab, &self.model_var, u)
    }
}

fn log_density(gps: &[Gp], lab: &[LabObs], model_var: &[f64], u: &[f64]) -> f64 {
    if u.iter().any(|x| !(0.0..=1.0).contains(x)) {
        return f64::NEG_INFINITY;
    }
    gps.iter()
        .zip(lab)
        .zip(model_var)
        .map(|((g, o), mv)| {
            let (m, v) = g.predict(u);
            let r = o.response;
            let lab_sd = r.sd_to_space(o.sd, o.value);
            log_normal(r.to_space(o.value), m, lab_sd * lab_sd + mv + v)
        })
        .sum()
}

/// Run `tests` at unit point u; None (with the reason) when a response cannot be read.
fn evaluate(
    eval: &Evaluator,
    base: &MicroParams,
    axes: &[Axis],
    tests: &[VirtualTest],
    which: &[Response],
    u: &[f64],
) -> Result<std::result::Result<(Vec<f64>, Vec<f64>), String>> {
    let stats = eval.evaluate(&params_at(base, axes, u), tests)?;
    Ok(match responses(&stats, which) {
        Ok(v) => Ok(v.into_iter().unzip()),
        Err(e) => Err(format!("{e:#}")),
    })
}

fn fit_all(
    design: &[DesignPoint],
    n_resp: usize,
    n_seeds: usize,
) -> Result<(Vec<Gp>, Vec<LooCheck>, Vec<f64>)> {
    let x: Vec<Vec<f64>> = design.iter().map(|p| p.u.clone()).collect();
    let (mut gps, mut loos, mut mv) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..n_resp {
        let y: Vec<f64> = design.iter().map(|p| p.values[r]).collect();
        // pooled one-seed scatter over the design: a floor under each point's own, which
        // from 2–3 seeds can come out near zero by chance
        let sd2 = design.iter().map(|p| p.seed_sd[r].powi(2)).sum::<f64>() / design.len() as f64;
        let of_mean = sd2 / n_seeds.max(1) as f64;
        let gp = Gp::fit(&x, &y, of_mean)?;
        loos.push(loo_check(&gp, &y));
        // one seed shows no scatter: the nugget the emulator fitted stands for it
        mv.push(of_mean.max(gp.noise_var()));
        gps.push(gp);
    }
    Ok((gps, loos, mv))
}

fn sample(
    gps: &[Gp],
    lab: &[LabObs],
    mv: &[f64],
    design: &[DesignPoint],
    s: &Settings,
    seed: u64,
) -> Chain {
    let lp = |u: &[f64]| log_density(gps, lab, mv, u);
    // start the walkers in a small ball around the best design point
    let start = design
        .iter()
        .map(|p| (lp(&p.u), &p.u))
        .fold((f64::NEG_INFINITY, &design[0].u), |b, c| {
            if c.0 > b.0 {
                c
            } else {
                b
            }
        })
        .1
        .clone();
    let ball = latin_hypercube(s.walkers, start.len(), seed ^ 0xba11);
    let init = ball
        .iter()
        .map(|b| {
            start
                .iter()
                .zip(b)
                .map(|(x, e)| (x + 0.04 * (e - 0.5)).clamp(1e-6, 1.0 - 1e-6))
                .collect()
        })
        .collect();
    ensemble(&lp, init, s.steps, s.burn, s.thin, seed)
}

/// A plan-only evaluation's missing tests are planned, not an error: None then.
fn plan<T>(r: Result<T>) -> Result<Option<T>> {
    match r {
        Err(e) if NotYetRun::is(&e) => Ok(None),
        r => r.map(Some),
    }
}

fn note(msg: &str) {
    if crate::progress::enabled() {
        eprintln!("{msg}");
    }
}

/// Every `k`-th of `n` evenly: indices of a thinned set.
pub fn thinned(n: usize, k: usize) -> Vec<usize> {
    if n == 0 || k == 0 {
        return Vec::new();
    }
    (0..k.min(n))
        .map(|i| (2 * i + 1) * n / (2 * k.min(n)))
        .collect()
}

/// The whole run. `base` is the calibrated point; `lab_view` the lab file as the diagnosis
/// reads it; `tests` the virtual tests of one evaluation (UCS, the lab's confinements, the
/// Brazilian disc).
pub fn run(
    eval: &Evaluator,
    lab_view: &LabView,
    base: &MicroParams,
    axes: Vec<Axis>,
    tests: &[VirtualTest],
    s: &Settings,
) -> Result<Posterior> {
    let d = axes.len();
    if s.walkers < 2 * d {
        bail!(
            "--walkers must be at least twice the {d} knobs, got {}",
            s.walkers
        );
    }
    if s.burn >= s.steps {
        bail!("burn-in {} must be below the {} steps", s.burn, s.steps);
    }
    let n_seeds = eval.seeds().len();
    let u0: Vec<f64> = axes.iter().map(|a| a.unit(a.point)).collect();
    eval.set_stage("posterior: calibrated point");
    let design_u = latin_hypercube(s.design, d, s.seed);
    let stats0 = match eval.evaluate(&params_at(base, &axes, &u0), tests) {
        // a plan-only run (a cluster wave): the design does not depend on this point's
        // readings, so its tests go into the same wave
        Err(e) if NotYetRun::is(&e) => {
            for u in &design_u {
                plan(eval.evaluate(&params_at(base, &axes, u), tests))?;
            }
            return Err(e.context("posterior: the calibrated point and the design"));
        }
        r => r?,
    };
    let lab = lab_observations(lab_view, &stats0);
    if lab.is_empty() {
        bail!(
            "the lab file gives none of UCS, T, c, φ, E, ν with a scatter: nothing to condition on"
        );
    }
    let which: Vec<Response> = lab.iter().map(|o| o.response).collect();
    let mut design = Vec::new();
    let mut skipped = Vec::new();
    // a plan-only run lists every missing test of a stage before it stops
    let missing = std::cell::Cell::new(false);
    let mut add = |u: Vec<f64>, role: &str, design: &mut Vec<DesignPoint>| -> Result<()> {
        match evaluate(eval, base, &axes, tests, &which, &u) {
            Ok(Ok((values, seed_sd))) => design.push(DesignPoint {
                u,
                values,
                seed_sd,
                role: role.into(),
            }),
            Ok(Err(e)) => skipped.push(format!("{role} point {u:.3?}: {e}")),
            Err(e) if NotYetRun::is(&e) => missing.set(true),
            Err(e) => return Err(e),
        }
        Ok(())
    };
    let stage_done = |stage: &str| -> Result<()> {
        if missing.get() {
            return Err(anyhow::Error::new(NotYetRun).context(format!("posterior: {stage}")));
        }
        Ok(())
    };
    add(u0.clone(), "calibrated", &mut design)?;
    eval.set_stage("posterior: design");
    for (i, u) in design_u.into_iter().enumerate() {
        note(&format!("posterior: design point {}/{}", i + 1, s.design));
        add(u, "design", &mut design)?;
    }
    stage_done("design")?;
    if design.len() < d + 2 {
        bail!(
            "only {} design points gave every response (skipped: {}); widen --design or narrow --span",
            design.len(),
            skipped.join("; ")
        );
    }
    let (mut gps, mut loo, mut mv) = fit_all(&design, which.len(), n_seeds)?;
    let mut chain = sample(&gps, &lab, &mv, &design, s, s.seed);
    if s.refine > 0 {
        eval.set_stage("posterior: refine");
        let cands: Vec<Vec<f64>> = thinned(chain.samples.len(), 400)
            .into_iter()
            .map(|i| chain.samples[i].clone())
            .collect();
        let taken: Vec<Vec<f64>> = design.iter().map(|p| p.u.clone()).collect();
        for (i, u) in farthest(&cands, &taken, s.refine).into_iter().enumerate() {
            note(&format!(
                "posterior: refinement point {}/{}",
                i + 1,
                s.refine
            ));
            add(u, "refine", &mut design)?;
        }
        stage_done("refine")?;
        (gps, loo, mv) = fit_all(&design, which.len(), n_seeds)?;
        chain = sample(&gps, &lab, &mv, &design, s, s.seed + 1);
    }
    eval.set_stage("posterior: verification");
    let mut verified = Vec::new();
    for (i, k) in thinned(chain.samples.len(), s.verify)
        .into_iter()
        .enumerate()
    {
        note(&format!("posterior: verifying draw {}/{}", i + 1, s.verify));
        let u = chain.samples[k].clone();
        let Some(read) = plan(evaluate(eval, base, &axes, tests, &which, &u))? else {
            missing.set(true);
            continue;
        };
        if let Ok((dem, _)) = read {
            let (emulated, sd): (Vec<f64>, Vec<f64>) = gps
                .iter()
                .zip(&mv)
                .map(|(g, m)| {
                    let (mean, var) = g.predict(&u);
                    (mean, (var + m).sqrt())
                })
                .unzip();
            verified.push(Verified {
                u,
                dem,
                emulated,
                sd,
            });
        }
    }
    stage_done("verification")?;
    Ok(Posterior {
        base: base.clone(),
        axes,
        lab,
        n_seeds,
        design,
        skipped,
        model_var: mv,
        emulators: gps,
        loo,
        chain,
        verified,
        settings: s.clone(),
    })
}

/// Fraction of the verified draws whose DEM response lies in the emulator's 90 % band.
pub fn verified_coverage(v: &[Verified], r: usize) -> Option<f64> {
    (!v.is_empty()).then(|| {
        v.iter()
            .filter(|x| (x.dem[r] - x.emulated[r]).abs() <= Z90 * x.sd[r])
            .count() as f64
            / v.len() as f64
    })
}

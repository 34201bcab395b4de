//! The Yang et al. (2015) calibration sequence as a driver over argmin solvers:
//! (1) Ec = Ēc for E and (2) kr = k̄r for ν with unbreakable bonds, (3) repeated
//! until both hold; (4) σ̄c = τ̄c for UCS; (5) μ for φ; (6) Brazilian T checked,
//! then a Nelder–Mead polish over (σ̄c, τ̄c, μ), kept apart from the paper-style result.
//! The sequence itself is a `Plan` (plan.rs); this file runs plans with argmin solvers.

use anyhow::{anyhow, bail, Result};
use argmin::core::{Executor, State};
use argmin::solver::brent::BrentRoot;
use argmin::solver::neldermead::NelderMead;
use serde::{Deserialize, Serialize};
use std::sync::Mutex;

pub use super::config::{friction_tests, full_tests, DriverConfig, Targets};
use super::evaluate::{Evaluator, TestStats};
use super::knob::{set_strengths, Knob};
use super::limits::{limits, Limit};
use super::measure::{self, Measured};
use super::model::Model;
use super::observer::StageBar;
use super::plan::{Plan, Simplex, Stage, Start, FRICTION_RELAXATION_SLOPE};
use super::problems::{MatchProblem, Probe, Quantity, SimplexProblem};
use super::virtual_tests::VirtualTest;
use crate::interrupt::Interrupted;
use crate::params::MicroParams;

/// What one stage did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageReport {
    pub stage: String,
    pub knob: Knob,
    pub quantity: Quantity,
    pub target: f64,
    pub value: f64,
    pub achieved: Measured,
    /// Within max(tolerance, noise).
    pub matched: bool,
    pub probes: Vec<Probe>,
    pub note: String,
}

/// Model macro properties at one parameter set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelProps {
    pub ucs_mpa: Measured,
    pub youngs_modulus_gpa: Measured,
    pub poisson_ratio: Measured,
    pub tensile_mpa: Option<Measured>,
    pub friction_angle_deg: Option<Measured>,
    pub cohesion_mpa: Option<Measured>,
    /// The evaluation's raw statistics (curves inside), for plots.
    pub tests: Vec<TestStats>,
}

/// The result of a calibration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    pub targets: Targets,
    /// The paper-style result (σ̄c = τ̄c).
    pub params: MicroParams,
    pub model: ModelProps,
    pub stages: Vec<StageReport>,
    /// Polish result (σ̄c ≠ τ̄c allowed), when run.
    pub polished: Option<(MicroParams, ModelProps)>,
    pub polish_note: String,
    /// How the sequence (1)–(5) ended (empty when E and ν held after a full pass).
    #[serde(default)]
    pub sequence_note: String,
    /// The model family calibrated (`--model`).
    #[serde(default)]
    pub family: Model,
    /// Where the paper-style result ran into the family's limits (limits.rs).
    #[serde(default)]
    pub limits: Vec<Limit>,
    /// The same for the polished result.
    #[serde(default)]
    pub polished_limits: Vec<Limit>,
    /// How a coarse calibration was corrected to this resolution (multires.rs); None when
    /// the sequence ran at it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub correction: Option<super::multires::Correction>,
}

/// Read every model property off a full evaluation.
pub fn model_props(stats: Vec<TestStats>) -> Result<ModelProps> {
    let mc = measure::mohr_coulomb(&stats).ok();
    Ok(ModelProps {
        ucs_mpa: measure::ucs(&stats)?,
        youngs_modulus_gpa: measure::youngs_modulus(&stats)?,
        poisson_ratio: measure::poisson_ratio(&stats)?,
        tensile_mpa: measure::tensile(&stats).ok(),
        friction_angle_deg: mc.map(|m| m.0),
        cohesion_mpa: mc.map(|m| m.1),
        tests: stats,
    })
}

/// Solve residual(x) = 0 for a quantity increasing in x (decreasing: `increasing` false,
/// the toe ratio in the closure gap): proportional steps until the root is bracketed, then
/// argmin's Brent root finder.
fn solve_1d(
    problem: &MatchProblem,
    x0: f64,
    range: (f64, f64),
    increasing: bool,
    max_iters: u64,
    stage: &str,
) -> Result<StageReport> {
    let clamp = |x: f64| x.clamp(range.0, range.1);
    let target = problem.target;
    // the bar counts bracketing probes (at most 7), then the root finder's iterations
    let bar = StageBar::new(7 + max_iters, stage);
    let p0 = problem.probe(clamp(x0))?;
    bar.step();
    let mut note = String::new();
    let mut bracket: Option<(f64, f64)> = None;
    if p0.residual != 0.0 {
        let mut last = p0.clone();
        let mut prev: Option<Probe> = None;
        for _ in 0..6 {
            // next guess: proportional scaling, or a secant through the last two probes, overshooting a little
            let ratio = target.value / last.measured.value;
            let mut x = match &prev {
                Some(pv)
                    if (last.measured.value - pv.measured.value).abs()
                        > 1e-12 * target.value.abs() =>
                {
                    let slope = (last.measured.value - pv.measured.value) / (last.x - pv.x);
                    last.x + (target.value - last.measured.value) / slope
                }
                _ if ratio.is_finite() && ratio > 0.0 && increasing => last.x * ratio,
                _ if ratio.is_finite() && ratio > 0.0 => last.x / ratio,
                _ => {
                    last.x
                        * if (last.residual < 0.0) == increasing {
                            2.0
                        } else {
                            0.5
                        }
                }
            };
            if prev.is_some() && last.x > 0.0 {
                // a secant through two noisy probes can shoot far past the root (GAA stage 5:
                // μ 0.53 → 0.10 for a root at 0.30, one wasted 12-test probe): at most ×/÷ 2.5
                x = x.clamp(last.x / 2.5, last.x * 2.5);
            }
            let dir = if (last.residual < 0.0) == increasing {
                1.0
            } else {
                -1.0
            };
            if !x.is_finite() || (x - last.x) * dir <= 0.0 {
                x = last.x * if dir > 0.0 { 1.5 } else { 1.0 / 1.5 }; // non-monotone noise: step on
            }
            // the first step trusts the guess (exact for E ∝ Ec); later ones overshoot to bracket
            let over = if prev.is_none() { 1.0 } else { 1.1 };
            x = clamp(last.x + over * (x - last.x));
            if x == last.x {
                note = format!(
                    "{} not reachable within {:?}",
                    target.quantity.label(),
                    range
                );
                break;
            }
            let p = problem.probe(x)?;
            bar.step();
            if p.residual == 0.0 {
                break;
            }
            if p.residual * last.residual < 0.0 {
                bracket = Some((last.x.min(p.x), last.x.max(p.x)));
                break;
            }
            prev = Some(last);
            last = p;
        }
    }
    if let Some((a, b)) = bracket {
        let solver = BrentRoot::new(a, b, 0.01 * b.abs());
        let res = Executor::new(ProblemRef(problem), solver)
            .configure(|s| s.max_iters(max_iters))
            .add_observer(
                bar.for_solver(),
                argmin::core::observers::ObserverMode::Always,
            )
            .run();
        if let Err(e) = res {
            if Interrupted::is(&e) {
                return Err(e);
            }
            note = format!("Brent root finder stopped: {e}");
        }
    }
    let best = problem
        .best()
        .ok_or_else(|| anyhow!("no probe evaluated"))?;
    let matched = best.residual == 0.0;
    if !matched && note.is_empty() {
        note = format!(
            "closest: {:.4} vs target {:.4}",
            best.measured.value, target.value
        );
    }
    Ok(StageReport {
        stage: stage.to_string(),
        knob: problem.knob.clone(),
        quantity: target.quantity,
        target: target.value,
        value: best.x,
        achieved: best.measured,
        matched,
        probes: problem.probes.lock().unwrap().clone(),
        note,
    })
}

/// argmin takes its problem by value; this lends it one the driver keeps.
struct ProblemRef<'p, 'a>(&'p MatchProblem<'a>);

impl argmin::core::CostFunction for ProblemRef<'_, '_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, x: &f64) -> Result<f64, argmin::core::Error> {
        self.0.cost(x)
    }
}

struct SimplexRef<'p, 'a>(&'p SimplexProblem<'a>);

impl argmin::core::CostFunction for SimplexRef<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        self.0.cost(x)
    }
}

/// The plan `calibrate` runs: the Yang et al. sequence, adapted to the model family.
pub fn plan(targets: &Targets, cfg: &DriverConfig) -> Result<Plan> {
    let mut plan = Plan::yang(targets, cfg);
    cfg.model.adapt(&mut plan, targets, cfg)?;
    Ok(plan)
}

/// Run the Yang et al. sequence and the polish (`Plan::yang`).
pub fn calibrate(eval: &Evaluator, targets: &Targets, cfg: &DriverConfig) -> Result<Calibration> {
    let plan = plan(targets, cfg)?;
    let mut cal = run_plan(eval, targets, &plan, &cfg.start)?;
    cal.family = cfg.model;
    Ok(cal)
}

/// Runs a plan's stages on an evaluator.
struct Runner<'a> {
    eval: &'a Evaluator<'a>,
    plan: &'a Plan,
    stages: Vec<StageReport>,
}

impl Runner<'_> {
    /// p with bonds too strong to break.
    fn strong(&self, p: &MicroParams) -> MicroParams {
        let mut q = p.clone();
        let s = self.plan.elastic_strength_mpa;
        set_strengths(&mut q, s, s);
        q
    }

    /// One 1-D solve from x0; moves p to the stage's best value.
    fn solve(&mut self, p: &mut MicroParams, s: &Stage, name: &str, x0: f64) -> Result<()> {
        self.eval.set_stage(name);
        let base = if s.strong_bonds {
            self.strong(p)
        } else {
            p.clone()
        };
        let pr = MatchProblem {
            eval: self.eval,
            base,
            knob: s.knob.clone(),
            tests: s.tests.clone(),
            target: s.target,
            probes: Mutex::new(Vec::new()),
        };
        let r = solve_1d(&pr, x0, s.range, s.increasing, self.plan.max_iters, name)?;
        s.knob.apply(p, r.value);
        self.stages.push(r);
        Ok(())
    }

    /// Whether every stage's target holds at p (one evaluation per distinct test set).
    fn hold(&self, p: &MicroParams, stages: &[&Stage], name: &str) -> Result<bool> {
        self.eval.set_stage(name);
        let mut last: Option<(bool, &[VirtualTest], Vec<TestStats>)> = None;
        for s in stages {
            let stats = match last.take() {
                Some((strong, tests, stats)) if strong == s.strong_bonds && tests == s.tests => {
                    stats
                }
                _ => {
                    let q = if s.strong_bonds {
                        self.strong(p)
                    } else {
                        p.clone()
                    };
                    self.eval.evaluate(&q, &s.tests)?
                }
            };
            if s.target.residual(&s.target.quantity.read(&stats)?) != 0.0 {
                return Ok(false);
            }
            last = Some((s.strong_bonds, &s.tests, stats));
        }
        Ok(true)
    }

    fn holds(&self, p: &MicroParams, s: &Stage, name: &str) -> Result<bool> {
        self.hold(p, &[s], name)
    }

    /// (1)–(2) repeated until (3) the first elastic match still holds after the others.
    fn elastic(&mut self, p: &mut MicroParams, round: &mut usize) -> Result<()> {
        let plan = self.plan;
        for _ in 0..plan.max_elastic_rounds.max(1) {
            *round += 1;
            for s in &plan.elastic {
                let x0 = s.knob.get(p);
                self.solve(p, s, &format!("{} (round {round})", s.name), x0)?;
            }
            match plan.elastic.first() {
                Some(first) if !self.holds(p, first, "3 check E")? => {}
                _ => break,
            }
        }
        Ok(())
    }

    /// Whether every elastic match still holds at p.
    fn elastic_hold(&self, p: &MicroParams, name: &str) -> Result<bool> {
        let stages: Vec<&Stage> = self.plan.elastic.iter().collect();
        self.hold(p, &stages, name)
    }

    /// The stage's first value. A jump to the target's guess scales both bond strengths by
    /// the same factor first, so a family whose knob is one of them (interlocking: τ̄c) keeps
    /// its σ̄c/τ̄c instead of probing a granite's τ̄c beside the start's σ̄c.
    fn start(&self, p: &mut MicroParams, s: &Stage, first: bool) -> f64 {
        match s.start {
            Start::TargetTimes(f) if first && !usable(s.knob.get(p), s.target.value * f) => {
                let guess = s.target.value * f;
                let k = guess / s.knob.get(p);
                if k.is_finite() && k > 0.0 {
                    set_strengths(
                        p,
                        k * p.bond_tensile_mean_pa * 1e-6,
                        k * p.bond_shear_mean_pa * 1e-6,
                    );
                }
                guess
            }
            _ => s.knob.get(p),
        }
    }
}

/// Whether a start's strength is a usable first guess beside the target's: within a factor
/// of 10 of it. The elastic stages' "very high" strength is not one, nor the paper's 4.25 MPa
/// for a granite (target guess 151 MPa, lab_data/ldb_granite.csv): a probe there is wasted,
/// and before the prestress relief (virtual_lab/specimen.rs) its sample fell apart.
fn usable(start: f64, guess: f64) -> bool {
    (0.1 * guess..=10.0 * guess).contains(&start)
}

/// Run a plan from `start`.
pub fn run_plan(
    eval: &Evaluator,
    targets: &Targets,
    plan: &Plan,
    start: &MicroParams,
) -> Result<Calibration> {
    let mut p = start.clone();
    let mut run = Runner {
        eval,
        plan,
        stages: Vec::new(),
    };
    let mut round = 0;
    let mut sequence_note = String::new();
    // μ and the strengths feed back on E and ν (slip at contacts): the whole
    // sequence is repeated until E and ν still hold after (4)–(5)
    let mut consistent = false;
    let mut mu_pass: Option<(f64, f64)> = None; // (μ into stage 5, μ it solved) of the last pass
    for pass in 1..=plan.max_passes.max(1) {
        let mut mu_relaxed = false;
        run.elastic(&mut p, &mut round)?;

        // (4) bond strength for UCS, (5) friction for φ, (4) again if (5) moved UCS off
        for sub in 1..=2 {
            let s = &plan.strength;
            let x0 = run.start(&mut p, s, pass == 1 && sub == 1);
            run.solve(&mut p, s, &format!("{} (pass {pass}.{sub})", s.name), x0)?;
            if sub == 1 {
                for e in &plan.pass_extra {
                    let x0 = e.knob.get(&p);
                    run.solve(&mut p, e, &format!("{} (pass {pass})", e.name), x0)?;
                }
            }
            let Some(f) = &plan.friction else {
                break;
            };
            if sub == 2 {
                break;
            }
            let mu_in = f.knob.get(&p);
            run.solve(&mut p, f, &format!("{} (pass {pass})", f.name), mu_in)?;
            let solved = f.knob.get(&p);
            // μ ↦ (stages 1–5) ↦ μ' is a fixed-point map whose passes oscillate (φ
            // depends on kr, ν on μ through contact slip); a secant on the last two
            // passes (Aitken) damps the oscillation instead of waiting it out
            let (lo, hi) = FRICTION_RELAXATION_SLOPE;
            let relaxed = match mu_pass {
                Some((in0, out0)) if (mu_in - in0).abs() > 1e-9 * mu_in.abs() => {
                    let slope = ((solved - out0) / (mu_in - in0)).clamp(lo, hi);
                    (mu_in + (solved - mu_in) / (1.0 - slope)).clamp(f.range.0, f.range.1)
                }
                _ => solved,
            };
            f.knob.apply(&mut p, relaxed);
            mu_relaxed = (relaxed - solved).abs() > 1e-3 * solved.abs();
            mu_pass = Some((mu_in, solved));
            if run.holds(&p, s, &format!("{} (pass {pass})", f.name))? {
                break;
            }
        }

        // do E and ν still hold at the final μ?
        if !mu_relaxed && run.elastic_hold(&p, &format!("check E, ν (pass {pass})"))? {
            consistent = true;
            break;
        }
    }
    if !consistent {
        // μ moved E or ν off in the last pass: close with (1)–(4) at the final μ, so the
        // paper-style result always reproduces E, ν and UCS together (φ is then what it is)
        run.elastic(&mut p, &mut round)?;
        let s = &plan.strength;
        let x0 = s.knob.get(&p);
        run.solve(&mut p, s, &format!("{} (closing)", s.name), x0)?;
        let hold = run.elastic_hold(&p, "check E, ν (closing)")?;
        sequence_note = format!(
            "E or ν no longer held after {} passes of (1)–(5): closed with (1)–(4) at the final μ{}",
            plan.max_passes.max(1),
            if hold { "" } else { "; E or ν still off after closing" }
        );
    }
    for s in &plan.extra {
        let x0 = s.knob.get(&p);
        run.solve(&mut p, s, &s.name, x0)?;
    }

    let seq_limits = limits(plan, &p, &run.stages);
    // (6) the full picture at the paper-style result, Brazilian included
    eval.set_stage("6 check");
    let model = model_props(eval.evaluate(&p, &plan.check_tests)?)?;

    let mut polished = None;
    let polish_note = match &plan.polish {
        None => plan.no_polish_note.clone(),
        Some(pol) => {
            let mut q = p.clone();
            for round in 1..=pol.rounds {
                for s in &pol.stages {
                    let x0 = s.knob.get(&q);
                    run.solve(&mut q, s, &format!("{} (round {round})", s.name), x0)?;
                }
            }
            let (note, best) = simplex(eval, &pol.simplex, &p, &q)?;
            if let Some((x, j)) = best {
                let q = {
                    let mut b = p.clone();
                    for (k, &v) in pol.simplex.knobs.iter().zip(&x) {
                        k.apply(&mut b, v);
                    }
                    b
                };
                eval.set_stage(&format!("{} check", pol.simplex.name));
                let m = model_props(eval.evaluate(&q, &plan.check_tests)?)?;
                polished = Some((q, m));
                note + &format!("; best sum of squared relative misses {j:.4}")
            } else {
                note
            }
        }
    };
    if run.stages.is_empty() {
        bail!("no stage ran");
    }
    let polished_limits = match &polished {
        // bounds only: the polish's misses show in the report's table row by row
        Some((q, _)) => limits(plan, q, &[]),
        None => Vec::new(),
    };
    Ok(Calibration {
        targets: targets.clone(),
        params: p,
        model,
        stages: run.stages,
        polished,
        polish_note,
        sequence_note,
        family: Model::of(start),
        limits: seq_limits,
        polished_limits,
        correction: None,
    })
}

/// Nelder–Mead over the simplex stage's knobs from their values at `from` (on `base`):
/// the solver's note and the best (x, cost) it evaluated.
fn simplex(
    eval: &Evaluator,
    s: &Simplex,
    base: &MicroParams,
    from: &MicroParams,
) -> Result<(String, Option<(Vec<f64>, f64)>)> {
    let pp = SimplexProblem {
        eval,
        base: base.clone(),
        knobs: s.knobs.clone(),
        bounds: s.bounds.clone(),
        tests: s.tests.clone(),
        targets: s.targets.clone(),
        probes: Mutex::new(Vec::new()),
    };
    let x0: Vec<f64> = s.knobs.iter().map(|k| k.get(from)).collect();
    let mut simplex = vec![x0.clone()];
    for (i, f) in s.step_factors.iter().enumerate() {
        let mut v = x0.clone();
        v[i] *= f;
        simplex.push(v);
    }
    eval.set_stage(&s.name);
    let solver = NelderMead::new(simplex).with_sd_tolerance(1e-4)?;
    let bar = StageBar::new(s.iters, &s.name);
    let res = Executor::new(SimplexRef(&pp), solver)
        .configure(|st| st.max_iters(s.iters))
        .add_observer(bar, argmin::core::observers::ObserverMode::Always)
        .run();
    let note = match res {
        Err(e) if Interrupted::is(&e) => return Err(e),
        Err(e) => format!("Nelder–Mead stopped: {e}"),
        Ok(r) => format!(
            "Nelder–Mead: {:?} after {} iterations",
            r.state().get_termination_status(),
            r.state().get_iter()
        ),
    };
    let best = pp
        .probes
        .lock()
        .unwrap()
        .iter()
        .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap())
        .map(|(x, j, _)| (x.clone(), *j));
    Ok((note, best))
}

#[cfg(test)]
mod tests {
    //! The driver's logic on a closed-form stand-in for the DEM lab (the
    //! DEM-backed recovery test is tests/calibrate_recovery.rs): smooth monotone
    //! laws with seed noise, so the sequence must find the known parameters.
    use super::*;
    use crate::calibrate::plan::PAPER_STRENGTH_TO_UCS;
    use crate::calibrate::problems::Target;
    use crate::calibrate::store::Store;
    use crate::calibrate::virtual_tests::{Outcome, VirtualLab};
    use crate::measured::Curve;
    use crate::virtual_lab::TestSpec;

    struct ClosedForm;

    fn noise(seed: u64) -> f64 {
        [0.01, -0.008, 0.004, -0.006][(seed % 4) as usize]
    }

    impl VirtualLab for ClosedForm {
        fn run(&self, p: &MicroParams, test: &VirtualTest, seed: u64) -> anyhow::Result<Outcome> {
            let ec = p.contact_modulus_pa / 1e9;
            let kr = p.contact_stiffness_ratio;
            let s = p.bond_tensile_mean_pa / 1e6;
            let t = p.bond_shear_mean_pa / 1e6;
            let mu = p.friction;
            let e = 0.9 * ec / (0.8 + 0.1 * kr);
            let nu = 0.3 * (kr - 1.0) / (kr + 1.5);
            let ucs = 0.6 * s.min(1.2 * t) + 0.5 * t * mu.sqrt();
            let q = 1.5 + 1.2 * mu;
            let peak = match test {
                VirtualTest::Elastic => 1e9,
                // rolling resistance stands in for an extension only T feels (0 in Table 4)
                VirtualTest::Test(TestSpec::Brazilian) => 0.3 * s * (1.0 + p.rolling_resistance),
                VirtualTest::Test(t) => ucs + q * t.sigma3_mpa(),
            } * (1.0 + noise(seed));
            let curve = Curve {
                axial_strain: vec![0.0, 0.001],
                axial_stress_mpa: vec![0.0, 1.0],
                lateral_strain: None,
            };
            Ok(Outcome {
                peak_mpa: peak,
                youngs_modulus_gpa: Some(e * (1.0 + noise(seed + 1))),
                poisson_ratio: Some(nu * (1.0 + noise(seed + 2))),
                cracks_tension: 0,
                cracks_shear: 0,
                steps: 0,
                wall_s: 0.0,
                stop: "strain_limit".into(),
                curve,
            })
        }
        fn fingerprint(&self) -> String {
            "closed-form".into()
        }
        fn resolution(&self) -> f64 {
            1.0
        }
    }

    #[test]
    fn sequence_finds_the_parameters_of_a_closed_form_lab() {
        let lab = ClosedForm;
        let store = Store::open(None).unwrap();
        let eval = Evaluator::new(&lab, &store, vec![1, 2, 3]);
        let truth: (f64, f64, f64, f64) = (2.0, 3.0, 4.0, 0.5); // Ec GPa, kr, σ̄c = τ̄c MPa, μ
        let e = 0.9 * truth.0 / (0.8 + 0.1 * truth.1);
        let nu = 0.3 * (truth.1 - 1.0) / (truth.1 + 1.5);
        let ucs = 0.6 * truth.2 + 0.5 * truth.2 * truth.3.sqrt();
        let q: f64 = 1.5 + 1.2 * truth.3;
        let phi = (2.0 * q.sqrt().atan()).to_degrees() - 90.0;
        let targets = Targets {
            youngs_modulus_gpa: e,
            poisson_ratio: nu,
            ucs_mpa: ucs,
            friction_angle_deg: Some(phi),
            tensile_mpa: Some(0.3 * truth.2 * 1.3),
            confinements_mpa: vec![0.5, 1.0, 1.5],
            toe_ratio: None,
        };
        let cfg = DriverConfig {
            rel_tol: 0.005,
            ..DriverConfig::default()
        };
        let cal = calibrate(&eval, &targets, &cfg).unwrap();
        for s in &cal.stages {
            eprintln!(
                "{} x={:.4} probes={} {}",
                s.stage,
                s.value,
                s.probes.len(),
                s.note
            );
        }
        eprintln!("{}", cal.polish_note);
        let p = &cal.params;
        assert!(
            (p.contact_modulus_pa / 1e9 / truth.0 - 1.0).abs() < 0.03,
            "{p:?}"
        );
        assert!(
            (p.contact_stiffness_ratio / truth.1 - 1.0).abs() < 0.05,
            "{p:?}"
        );
        assert!(
            (p.bond_tensile_mean_pa / 1e6 / truth.2 - 1.0).abs() < 0.05,
            "{p:?}"
        );
        assert!((p.friction / truth.3 - 1.0).abs() < 0.1, "{p:?}");
        assert_eq!(p.bond_tensile_mean_pa, p.bond_shear_mean_pa);
        assert!(cal.stages.iter().all(|s| s.matched), "{:#?}", cal.stages);
        // the polish frees σ̄c ≠ τ̄c and gets T closer than the paper-style result
        let (pp, pm) = cal.polished.as_ref().unwrap();
        let t = targets.tensile_mpa.unwrap();
        let miss = |m: &ModelProps| (m.tensile_mpa.unwrap().value - t).abs();
        assert!(
            miss(pm) < miss(&cal.model),
            "{} vs {}",
            miss(pm),
            miss(&cal.model)
        );
        assert_ne!(pp.bond_tensile_mean_pa, pp.bond_shear_mean_pa);
    }

    /// A rock 35× stronger than the start (a granite from Table 4): stage 4 starts from
    /// 0.755 × UCS, not from the start's 4.25 MPa, and
    /// the sequence still finds the parameters; a start near the target keeps its strength.
    #[test]
    fn a_strength_start_far_from_the_rock_starts_from_the_target_guess() {
        let lab = ClosedForm;
        let store = Store::open(None).unwrap();
        let eval = Evaluator::new(&lab, &store, vec![1, 2, 3]);
        let (ec, kr, sc, mu): (f64, f64, f64, f64) = (60.0, 3.0, 150.0, 0.5);
        let ucs = 0.6 * sc + 0.5 * sc * mu.sqrt();
        let q: f64 = 1.5 + 1.2 * mu;
        let targets = Targets {
            youngs_modulus_gpa: 0.9 * ec / (0.8 + 0.1 * kr),
            poisson_ratio: 0.3 * (kr - 1.0) / (kr + 1.5),
            ucs_mpa: ucs,
            friction_angle_deg: Some((2.0 * q.sqrt().atan()).to_degrees() - 90.0),
            tensile_mpa: None,
            confinements_mpa: vec![5.0, 10.0],
            toe_ratio: None,
        };
        let cfg = DriverConfig {
            rel_tol: 0.005,
            ..DriverConfig::default()
        };
        let first_strength = |cal: &Calibration| {
            let s = cal
                .stages
                .iter()
                .find(|s| s.stage.starts_with("4 UCS"))
                .unwrap();
            s.probes[0].x
        };
        let cal = calibrate(&eval, &targets, &cfg).unwrap();
        assert_eq!(first_strength(&cal), PAPER_STRENGTH_TO_UCS * ucs);
        let p = &cal.params;
        assert!(
            (p.bond_tensile_mean_pa / 1e6 / sc - 1.0).abs() < 0.05,
            "{p:?}"
        );
        assert!(
            (p.contact_modulus_pa / 1e9 / ec - 1.0).abs() < 0.03,
            "{p:?}"
        );
        // Table 4's 4.25 MPa beside a 5.6 MPa rock (guess 4.2): kept.
        let near = Targets {
            ucs_mpa: 5.6,
            ..targets
        };
        let cal = calibrate(&eval, &near, &cfg).unwrap();
        assert_eq!(first_strength(&cal), 4.25);
    }

    /// A ν below what kr ≥ 1 gives: kr ends on its floor, the ν stage misses, and the
    /// calibration records both as limits of the family.
    #[test]
    fn a_target_beyond_the_family_ends_on_a_bound_and_is_recorded_as_a_limit() {
        let lab = ClosedForm;
        let store = Store::open(None).unwrap();
        let eval = Evaluator::new(&lab, &store, vec![1, 2, 3]);
        // ν = 0.3 (kr − 1)/(kr + 1.5) is 0 at kr = 1: a lab ν of −0.05 needs kr ≈ 0.6
        let targets = Targets {
            youngs_modulus_gpa: 2.0,
            poisson_ratio: -0.05,
            ucs_mpa: 4.0,
            friction_angle_deg: None,
            tensile_mpa: None,
            confinements_mpa: vec![],
            toe_ratio: None,
        };
        let cal = calibrate(&eval, &targets, &DriverConfig::default()).unwrap();
        assert!(
            (cal.params.contact_stiffness_ratio - 1.0).abs() < 1e-9,
            "{:?}",
            cal.params
        );
        let kr = cal
            .limits
            .iter()
            .find(|l| l.on_lower_bound("stiffness_ratio"))
            .unwrap_or_else(|| panic!("{:#?}", cal.limits));
        assert_eq!(kr.bound, 1.0);
        assert!(kr.meaning.contains("flat-joint"), "{}", kr.meaning);
        assert!(
            cal.limits
                .iter()
                .any(|l| l.kind == "target missed" && l.label == "ν"),
            "{:#?}",
            cal.limits
        );
        assert_eq!(cal.family, Model::ParallelBond);
        // a reachable calibration records none
        let fine = Targets {
            poisson_ratio: 0.1,
            ..targets
        };
        let cal = calibrate(&eval, &fine, &DriverConfig::default()).unwrap();
        assert!(cal.limits.is_empty(), "{:#?}", cal.limits);
    }

    #[test]
    fn an_appended_stage_fits_an_extension_parameter_after_the_sequence() {
        let lab = ClosedForm;
        let store = Store::open(None).unwrap();
        let eval = Evaluator::new(&lab, &store, vec![1, 2, 3]);
        // truth: Ec 2 GPa, kr 3, σ̄c = τ̄c 4 MPa, μ 0.5, and the hidden extension at 0.4
        let (ec, kr, s, mu, rr) = (2.0, 3.0, 4.0, 0.5_f64, 0.4);
        let q = 1.5 + 1.2 * mu;
        let targets = Targets {
            youngs_modulus_gpa: 0.9 * ec / (0.8 + 0.1 * kr),
            poisson_ratio: 0.3 * (kr - 1.0) / (kr + 1.5),
            ucs_mpa: 0.6 * s + 0.5 * s * mu.sqrt(),
            friction_angle_deg: Some((2.0 * q.sqrt().atan()).to_degrees() - 90.0),
            tensile_mpa: Some(0.3 * s * (1.0 + rr)),
            confinements_mpa: vec![0.5, 1.0, 1.5],
            toe_ratio: None,
        };
        let cfg = DriverConfig {
            rel_tol: 0.005,
            polish_iters: 0,
            ..DriverConfig::default()
        };
        let mut plan = Plan::yang(&targets, &cfg);
        assert!(plan.polish.is_none());
        let knob = Knob::field("rolling_resistance").unwrap();
        let t = Target {
            quantity: Quantity::Tensile,
            value: targets.tensile_mpa.unwrap(),
            rel_tol: cfg.rel_tol,
            within_noise: true,
        };
        plan.push_extra(Stage {
            name: "8 rolling resistance for T".into(),
            knob: knob.clone(),
            target: t,
            tests: vec![VirtualTest::brazilian()],
            range: (0.0, 2.0),
            strong_bonds: false,
            start: Start::Current,
            increasing: true,
        })
        .unwrap();
        let mut start = cfg.start.clone();
        start.rolling_resistance = 0.1;
        let cal = run_plan(&eval, &targets, &plan, &start).unwrap();
        let last = cal.stages.last().unwrap();
        assert_eq!(last.knob, knob);
        assert!(last.matched, "{last:?}");
        assert!(
            (cal.params.rolling_resistance / rr - 1.0).abs() < 0.05,
            "{:?}",
            cal.params
        );
        // the sequence before it is the paper's
        assert!((cal.params.bond_tensile_mean_pa / 1e6 / s - 1.0).abs() < 0.05);
        assert!(plan
            .clone()
            .push_extra(Stage {
                tests: vec![],
                ..plan.extra[0].clone()
            })
            .is_err());
    }
}

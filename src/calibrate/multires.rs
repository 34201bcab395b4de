//! Calibration at a fine resolution through a coarse one: the Yang sequence runs at the
//! coarse L/Dmin, where a Jacobian of the fitted stages' properties in their knobs is
//! measured (one probe per knob); Newton, then Broyden, steps from it correct the point at
//! the target L/Dmin; fresh seeds verify it. Owns the correction only: the sequence is
//! driver.rs's, the tables report.rs's.

use anyhow::{bail, Result};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::driver::{model_props, Calibration, StageReport};
use super::evaluate::{Evaluator, NotYetRun};
use super::identify::{Identification, MAX_REL_HALF_WIDTH};
use super::knob::{set_strengths, Knob};
use super::limits::limits;
use super::measure::Measured;
use super::plan::{Plan, Stage, TestCount};
use super::problems::{Quantity, Target};
use super::virtual_tests::{VirtualLab, VirtualTest};
use crate::params::MicroParams;

/// The history's stage names of the evaluations at the target resolution start so (the
/// projection of `rockfit bench --project-calibration` tells them from the coarse ones).
pub const CORRECTION_STAGE: &str = "correction";
pub const VERIFICATION_STAGE: &str = "verification";

/// ln-knob offset of the coarse probes (+16 %): on the calibration's own seeds (the same
/// packings) a difference this size stands well above the seed noise and stays linear.
pub const PROBE_LN_STEP: f64 = 0.15;
/// Largest ln-knob change of one step (a factor of 2). A knob asked to move further moves
/// this far and the others are solved around it: GAA's φ at L/Dmin 30 asked μ to grow
/// more than 2× from a weak coarse ∂φ/∂μ, and shortening the whole step with it left E and
/// UCS 26 % and 15 % high after it.
pub const MAX_LN_STEP: f64 = std::f64::consts::LN_2;

/// One fitted knob and the target its stage matches.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub knob: Knob,
    pub target: Target,
}

/// One point of the correction at the target resolution, on the calibration's seeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// The knobs' values, in the rows' order.
    pub knobs: Vec<f64>,
    pub measured: Vec<Measured>,
    pub matched: Vec<bool>,
}

/// What the correction did, for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Correction {
    pub coarse_resolution: f64,
    pub coarse_disc_resolution: f64,
    pub rows: Vec<Row>,
    /// The coarse result's knobs and properties (coarse samples, calibration seeds).
    pub coarse: Step,
    /// ∂g(property i)/∂ln(knob j) at the coarse resolution, g = ln for E, UCS and T (they
    /// scale with the knobs), the value itself for ν, φ and the toe ratio.
    pub jacobian: Vec<Vec<f64>>,
    /// Step 0 is the coarse result on the fine samples.
    pub steps: Vec<Step>,
    /// Knobs the last step held on a search bound (their own targets then given up).
    pub held: Vec<String>,
    /// Fresh seeds of the verification, and the rows' properties there, each measured as its
    /// stage measures it (the report's table holds every check test on the same seeds).
    pub verification_seeds: Vec<u64>,
    pub verified: Vec<Measured>,
    pub verified_matched: Vec<bool>,
}

impl Correction {
    /// Every target met on the fresh seeds.
    pub fn verified_all(&self) -> bool {
        self.verified_matched.iter().all(|&m| m)
    }

    /// Each knob known to ± (the verification's seed standard error of its property) / (the
    /// property's sensitivity to it from the coarse Jacobian, at the corrected point).
    pub fn identification(&self) -> Vec<Identification> {
        let last = self.steps.last().unwrap_or(&self.coarse);
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let x = last.knobs[i];
                let y = self.verified[i].value;
                let dg = self.jacobian[i][i];
                let k = if log_scaled(r.target.quantity) {
                    dg * y / x
                } else {
                    dg / x
                };
                let half_width = if k != 0.0 && k.is_finite() {
                    self.verified[i].sem / k.abs()
                } else {
                    f64::INFINITY
                };
                Identification {
                    knob: r.knob.clone(),
                    value: x,
                    sensitivity: k.is_finite().then_some(k),
                    scatter: self.verified[i].sem,
                    half_width,
                    identified: half_width <= MAX_REL_HALF_WIDTH * x.abs(),
                }
            })
            .collect()
    }
}

fn log_scaled(q: Quantity) -> bool {
    matches!(
        q,
        Quantity::YoungsModulus | Quantity::Ucs | Quantity::Tensile
    )
}

fn g(q: Quantity, v: f64) -> Result<f64> {
    if !log_scaled(q) {
        return Ok(v);
    }
    if !(v > 0.0 && v.is_finite()) {
        bail!(
            "{} came out {v}: the correction needs it positive",
            q.label()
        );
    }
    Ok(v.ln())
}

/// The rows' properties at p, each from its stage's own tests (bonds unbreakable for the
/// elastic stages, as the sequence measures them).
/// Whether fresh seeds confirm a target: within its tolerance widened by their standard
/// error. The steps matched the calibration seeds' mean, which itself sits up to its
/// standard error off the model's; a second seed set scatters as much again, so the
/// calibration's own band (the larger of the two) would fail a point that meets the target
/// (the closed-form lab of tests/calibrate_multires.rs: 0.76 % off at a 0.5 % tolerance,
/// its fresh seeds' standard error 0.37 %).
pub fn verified_within(t: &Target, m: &Measured) -> bool {
    let noise = if t.within_noise { m.sem } else { 0.0 };
    (m.value - t.value).abs() <= t.rel_tol * t.value.abs() + noise
}

/// On a plan-only evaluator every stage's missing tests are listed before it fails, so
/// that one cluster wave holds the whole measurement.
fn measure(eval: &Evaluator, plan: &Plan, stages: &[&Stage], p: &MicroParams) -> Result<Step> {
    let mut measured = Vec::new();
    let mut missing = None;
    for s in stages {
        let mut q = p.clone();
        if s.strong_bonds {
            let x = plan.elastic_strength_mpa;
            set_strengths(&mut q, x, x);
        }
        match eval.evaluate(&q, &s.tests) {
            Ok(stats) => measured.push(s.target.quantity.read(&stats)?),
            Err(e) if NotYetRun::is(&e) => missing = Some(e),
            Err(e) => return Err(e),
        }
    }
    if let Some(e) = missing {
        return Err(e);
    }
    Ok(Step {
        knobs: stages.iter().map(|s| s.knob.get(p)).collect(),
        matched: stages
            .iter()
            .zip(&measured)
            .map(|(s, m)| s.target.residual(m) == 0.0)
            .collect(),
        measured,
    })
}

fn gvec(stages: &[&Stage], m: &[Measured]) -> Result<DVector<f64>> {
    let v: Result<Vec<f64>> = stages
        .iter()
        .zip(m)
        .map(|(s, m)| g(s.target.quantity, m.value))
        .collect();
    Ok(DVector::from_vec(v?))
}

fn lnx(x: &[f64]) -> DVector<f64> {
    DVector::from_iterator(x.len(), x.iter().map(|v| v.ln()))
}

/// The Newton step from x for residual r = g(target) − g(measured) under Jacobian j, within
/// the search ranges: a knob whose step leaves its range is held on the bound, one whose
/// step is longer than `MAX_LN_STEP` moves that far; either's own row is given up and the
/// others are re-solved around it. Returns the new knobs and those held on a bound.
pub fn newton_step(
    j: &DMatrix<f64>,
    r: &DVector<f64>,
    x: &[f64],
    ranges: &[(f64, f64)],
) -> (Vec<f64>, Vec<usize>) {
    let n = x.len();
    let mut held: Vec<(usize, f64)> = Vec::new(); // (knob, its fixed ln change)
    let mut on_bound: Vec<usize> = Vec::new();
    loop {
        let free: Vec<usize> = (0..n).filter(|k| held.iter().all(|h| h.0 != *k)).collect();
        let mut d = vec![0.0; n];
        for &(k, dk) in &held {
            d[k] = dk;
        }
        if !free.is_empty() {
            let rr = DVector::from_fn(free.len(), |a, _| {
                r[free[a]]
                    - held
                        .iter()
                        .map(|&(k, dk)| j[(free[a], k)] * dk)
                        .sum::<f64>()
            });
            let jr = DMatrix::from_fn(free.len(), free.len(), |a, b| j[(free[a], free[b])]);
            let svd = jr.svd(true, true);
            let eps = 1e-6 * svd.singular_values.max();
            let sol = svd
                .solve(&rr, eps)
                .unwrap_or_else(|_| DVector::zeros(free.len()));
            for (a, &k) in free.iter().enumerate() {
                d[k] = sol[a];
            }
        }
        // the knob whose step, capped, leaves its range; else the longest past the cap
        let out = free.iter().find_map(|&k| {
            let v = x[k] * d[k].clamp(-MAX_LN_STEP, MAX_LN_STEP).exp();
            let (lo, hi) = ranges[k];
            (v < lo)
                .then(|| (k, (lo / x[k]).ln()))
                .or((v > hi).then(|| (k, (hi / x[k]).ln())))
        });
        let long = || {
            free.iter()
                .filter(|&&k| d[k].abs() > MAX_LN_STEP)
                .max_by(|&&a, &&b| d[a].abs().total_cmp(&d[b].abs()))
                .map(|&k| (k, MAX_LN_STEP.copysign(d[k])))
        };
        match (out, long()) {
            (Some(h), _) => {
                on_bound.push(h.0);
                held.push(h);
            }
            (None, Some(h)) => held.push(h),
            (None, None) => {
                let xs = (0..n).map(|k| x[k] * d[k].exp()).collect();
                return (xs, on_bound);
            }
        }
    }
}

/// Broyden's rank-one update of j from a step dx (ln knobs) and the change dg it made.
fn broyden(j: &mut DMatrix<f64>, dx: &DVector<f64>, dg: &DVector<f64>) {
    let n2 = dx.norm_squared();
    if n2 > 0.0 {
        let u = (dg - &*j * dx) / n2;
        *j += u * dx.transpose();
    }
}

/// Correct a coarse calibration to the fine lab: the Jacobian at the coarse result on the
/// evaluator's (coarse) lab, then at most `max_steps` steps on `fine`, then the check tests
/// on `verify_seeds`. The evaluator ends on the fine lab and the verification seeds;
/// `coarse_disc_resolution` is the coarse lab's disc D/Dmin, for the report. `plan_fine`:
/// the fine tests are planned, not run (a cluster driver: `NotYetRun` at the first
/// measurement the checkpoint lacks).
#[allow(clippy::too_many_arguments)]
pub fn correct<'a>(
    eval: &mut Evaluator<'a>,
    coarse_disc_resolution: f64,
    fine: &'a dyn VirtualLab,
    plan: &Plan,
    coarse: Calibration,
    max_steps: usize,
    verify_seeds: Vec<u64>,
    plan_fine: bool,
) -> Result<Calibration> {
    let stages = plan.fitted_stages();
    let coarse_resolution = eval.lab().resolution();
    let at_coarse = format!("L/Dmin {coarse_resolution}");
    let at_fine = format!("L/Dmin {}", fine.resolution());
    let mut p = coarse.params.clone();

    eval.set_stage(&format!("J base at {at_coarse}"));
    let base = measure(eval, plan, &stages, &p)?;
    let g0 = gvec(&stages, &base.measured)?;
    let n = stages.len();
    let mut jac = DMatrix::zeros(n, n);
    for (k, s) in stages.iter().enumerate() {
        let x = s.knob.get(&p);
        let h = if x * PROBE_LN_STEP.exp() > s.range.1 {
            -PROBE_LN_STEP
        } else {
            PROBE_LN_STEP
        };
        let mut q = p.clone();
        s.knob.apply(&mut q, x * h.exp());
        eval.set_stage(&format!("J {} at {at_coarse}", s.knob.label()));
        let m = measure(eval, plan, &stages, &q)?;
        let gk = gvec(&stages, &m.measured)?;
        jac.set_column(k, &((gk - &g0) / h));
    }
    let jacobian: Vec<Vec<f64>> = (0..n)
        .map(|i| jac.row(i).iter().copied().collect())
        .collect();
    let ranges: Vec<(f64, f64)> = stages.iter().map(|s| s.range).collect();
    let targets = DVector::from_vec(
        stages
            .iter()
            .map(|s| g(s.target.quantity, s.target.value))
            .collect::<Result<Vec<f64>>>()?,
    );

    eval.set_lab(fine);
    if plan_fine {
        eval.set_plan_only();
    }
    let mut steps: Vec<Step> = Vec::new();
    let mut held = Vec::new();
    for k in 0..=max_steps {
        eval.set_stage(&format!("{CORRECTION_STAGE} {k} at {at_fine}"));
        let m = measure(eval, plan, &stages, &p)?;
        let gm = gvec(&stages, &m.measured)?;
        if let Some(prev) = steps.last() {
            let dx = lnx(&m.knobs) - lnx(&prev.knobs);
            broyden(&mut jac, &dx, &(&gm - gvec(&stages, &prev.measured)?));
        }
        let done = m.matched.iter().all(|&b| b);
        let x = m.knobs.clone();
        steps.push(m);
        if done || k == max_steps {
            break;
        }
        // a row already within its band asks for no change: the step keeps it there (to
        // first order) instead of chasing its seed noise
        let r = DVector::from_fn(n, |i, _| {
            if steps[k].matched[i] {
                0.0
            } else {
                targets[i] - gm[i]
            }
        });
        let (next, h) = newton_step(&jac, &r, &x, &ranges);
        held = h.iter().map(|&i| stages[i].knob.id.clone()).collect();
        if next.iter().zip(&x).all(|(a, b)| (a / b - 1.0).abs() < 1e-9) {
            break; // every knob held where it is: nothing more to gain
        }
        for (s, &v) in stages.iter().zip(&next) {
            s.knob.apply(&mut p, v);
        }
    }

    eval.set_seeds(verify_seeds.clone());
    // each target re-measured as its stage measures it (E and ν with unbreakable bonds:
    // GAA's ν read off the UCS test instead came out 0.002 higher on the same seeds), and
    // every check test for the report's table; one cluster wave holds both
    eval.set_stage(&format!("{VERIFICATION_STAGE} at {at_fine} (fresh seeds)"));
    let again = measure(eval, plan, &stages, &p);
    let stats = eval.evaluate(&p, &plan.check_tests);
    let (again, stats) = match (again, stats) {
        (Err(e), _) | (_, Err(e)) => return Err(e),
        (Ok(a), Ok(s)) => (a, s),
    };
    let verified = again.measured;
    let verified_matched: Vec<bool> = stages
        .iter()
        .zip(&verified)
        .map(|(s, m)| verified_within(&s.target, m))
        .collect();
    let reports: Vec<StageReport> = stages
        .iter()
        .zip(&verified)
        .zip(&verified_matched)
        .map(|((s, m), &ok)| StageReport {
            stage: format!("{VERIFICATION_STAGE} at {at_fine}"),
            knob: s.knob.clone(),
            quantity: s.target.quantity,
            target: s.target.value,
            value: s.knob.get(&p),
            achieved: *m,
            matched: ok,
            probes: Vec::new(),
            note: "on fresh seeds".into(),
        })
        .collect();
    let correction = Correction {
        coarse_resolution,
        coarse_disc_resolution,
        rows: stages
            .iter()
            .map(|s| Row {
                knob: s.knob.clone(),
                target: s.target,
            })
            .collect(),
        coarse: base,
        jacobian,
        steps,
        held,
        verification_seeds: verify_seeds,
        verified,
        verified_matched,
    };
    Ok(Calibration {
        limits: limits(plan, &p, &reports),
        model: model_props(stats)?,
        params: p,
        polished: None,
        polish_note: format!(
            "not run: the polish (σ̄c ≠ τ̄c for T) is not corrected from {at_coarse} to {at_fine}; calibrate at --resolution {coarse_resolution} for it"
        ),
        polished_limits: Vec::new(),
        correction: Some(correction),
        ..coarse
    })
}

/// The tests of one measurement of the rows on one seed: each distinct test of the fitted
/// stages once (a UCS test both the strength and the friction stage read runs once).
pub fn measure_tests(plan: &Plan) -> TestCount {
    let mut seen: Vec<(bool, VirtualTest)> = Vec::new();
    for s in plan.fitted_stages() {
        for t in &s.tests {
            if !seen.contains(&(s.strong_bonds, *t)) {
                seen.push((s.strong_bonds, *t));
            }
        }
    }
    let tests: Vec<VirtualTest> = seen.into_iter().map(|(_, t)| t).collect();
    TestCount::of(&tests)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jac(rows: &[[f64; 3]]) -> DMatrix<f64> {
        DMatrix::from_fn(3, 3, |i, j| rows[i][j])
    }

    /// g = J·ln x + b: one Newton step from any x lands on the target.
    #[test]
    fn a_linear_response_is_met_in_one_step() {
        let j = jac(&[[1.0, -0.2, 0.0], [0.0, 0.1, 0.0], [0.0, 0.24, 1.0]]);
        let g = |x: &[f64]| &j * lnx(x);
        let truth = [0.8, 1.3, 5.0];
        let x0 = [1.0, 1.0, 6.0];
        let r = g(&truth) - g(&x0);
        let wide = [(0.01, 100.0); 3];
        let (x, held) = newton_step(&j, &r, &x0, &wide);
        assert!(held.is_empty());
        for (a, b) in x.iter().zip(truth) {
            assert!((a / b - 1.0).abs() < 1e-9, "{x:?}");
        }
    }

    /// A knob asked past its bound stays on it, its own row is given up and the others
    /// still meet theirs given where it stands.
    #[test]
    fn a_knob_past_its_bound_is_held_and_the_others_solved_around_it() {
        let j = jac(&[[1.0, -0.2, 0.0], [0.0, 0.1, 0.0], [0.0, 0.24, 1.0]]);
        let g = |x: &[f64]| &j * lnx(x);
        let x0 = [1.0, 1.2, 6.0];
        let want = g(&[0.8, 0.9, 5.0]); // kr 0.9 lies below its bound 1
        let ranges = [(0.01, 100.0), (1.0, 10.0), (0.01, 100.0)];
        let (x, held) = newton_step(&j, &(&want - g(&x0)), &x0, &ranges);
        assert_eq!(held, vec![1]);
        assert!((x[1] - 1.0).abs() < 1e-12, "{x:?}");
        let got = g(&x);
        for i in [0, 2] {
            assert!((got[i] - want[i]).abs() < 1e-9, "row {i}: {got} vs {want}");
        }
    }

    /// A knob asked to move more than a factor of 2 moves that far, and the others meet
    /// their rows given where it stands (not shortened with it).
    #[test]
    fn a_long_step_is_capped_and_the_others_solved_around_it() {
        let j = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 1.0]);
        let r = DVector::from_vec(vec![3.0, 0.0, 0.2]);
        let (x, held) = newton_step(&j, &r, &[1.0; 3], &[(1e-6, 1e6); 3]);
        assert!(held.is_empty(), "no bound was reached: {held:?}");
        let d = lnx(&x);
        assert!((d[0] - MAX_LN_STEP).abs() < 1e-12, "{d}");
        assert!((d[1] + 0.5 * MAX_LN_STEP).abs() < 1e-12, "{d}");
        assert!((d[2] - 0.2).abs() < 1e-12, "{d}");
        // a bound beyond the capped step does not stop it there: μ 0.21 asked for ×14
        // with its bound at 3 moves ×2
        let (x, held) = newton_step(&j, &r, &[1.0; 3], &[(1e-6, 14.0), (1e-6, 1e6), (1e-6, 1e6)]);
        assert!(held.is_empty(), "{held:?}");
        assert!((x[0] - 2.0).abs() < 1e-12, "{x:?}");
    }

    /// After Broyden's update the Jacobian reproduces the step it saw (the secant condition).
    #[test]
    fn broyden_meets_the_secant_condition() {
        let mut j = DMatrix::<f64>::identity(2, 2);
        let dx = DVector::from_vec(vec![0.1, -0.05]);
        let dg = DVector::from_vec(vec![0.13, 0.02]);
        broyden(&mut j, &dx, &dg);
        assert!((&j * &dx - &dg).norm() < 1e-12);
    }
}

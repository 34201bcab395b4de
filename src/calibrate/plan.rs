//! The calibration sequence as data: each stage names its knob, target, virtual tests,
//! search range and start; `Plan::yang` builds the paper's sequence and callers (the
//! diagnosis) append stages for an extension's parameters. driver.rs runs a plan.

use anyhow::{bail, Result};

use super::config::{friction_tests, full_tests, DriverConfig, Targets};
use super::knob::Knob;
use super::problems::{Quantity, Target};
use super::virtual_tests::VirtualTest;
use crate::params::MicroParams;
use crate::virtual_lab::cost::{TestKind, Tests};

/// The paper's σ̄c / UCS (Table 4 against Table 3): the first strength guess when the
/// start holds no usable strength.
pub const PAPER_STRENGTH_TO_UCS: f64 = 0.755;
/// Clamp of the secant slope in the Aitken relaxation of μ between passes: a noisy
/// slope near 1 would throw μ out of its range.
pub const FRICTION_RELAXATION_SLOPE: (f64, f64) = (-3.0, 0.5);

/// Where a 1-D stage starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// The knob's current value.
    Current,
    /// factor × target on the first pass when the knob holds no usable guess (more than a
    /// factor of 10 from it: the elastic stages' "very high" strength, or a start made for
    /// another rock), else the current value.
    TargetTimes(f64),
}

/// One 1-D stage: move `knob` within `range` until `target` holds on `tests`.
#[derive(Clone, Debug)]
pub struct Stage {
    /// Stage label ("1 E"); the driver adds the round or pass.
    pub name: String,
    pub knob: Knob,
    pub target: Target,
    pub tests: Vec<VirtualTest>,
    pub range: (f64, f64),
    /// Evaluate with bonds too strong to break (the elastic stages).
    pub strong_bonds: bool,
    pub start: Start,
    /// The target rises with the knob (false: falls, as the toe ratio with the gap).
    pub increasing: bool,
}

/// A joint Nelder–Mead stage over several knobs.
#[derive(Clone, Debug)]
pub struct Simplex {
    pub name: String,
    pub knobs: Vec<Knob>,
    /// Physical box per knob (open below, closed above).
    pub bounds: Vec<(f64, f64)>,
    /// The starting simplex: the start, then each knob in turn times its factor.
    pub step_factors: Vec<f64>,
    pub targets: Vec<Target>,
    pub tests: Vec<VirtualTest>,
    pub iters: u64,
}

/// The polish after the paper-style result: alternating 1-D solves, then a simplex.
#[derive(Clone, Debug)]
pub struct Polish {
    pub rounds: usize,
    pub stages: Vec<Stage>,
    pub simplex: Simplex,
}

/// A whole calibration.
#[derive(Clone, Debug)]
pub struct Plan {
    /// (1)–(2) on unbreakable bonds, repeated until (3) the first stage's match still holds.
    pub elastic: Vec<Stage>,
    pub max_elastic_rounds: usize,
    /// Bond strength standing for "unbreakable", MPa.
    pub elastic_strength_mpa: f64,
    /// (4) strength for UCS.
    pub strength: Stage,
    /// (5) friction for φ, None without triaxial data; then (4) again if UCS moved off.
    pub friction: Option<Stage>,
    /// Passes of (1)–(5), repeated while the elastic matches drift.
    pub max_passes: usize,
    /// Stages solved in every pass right after (4): a family's parameter that moves E and
    /// UCS (the closure gap for the toe), so that the passes re-match them after it.
    pub pass_extra: Vec<Stage>,
    /// Stages appended after (1)–(5), run once on the paper-style result (an extension's
    /// parameters, say); they change the paper-style result.
    pub extra: Vec<Stage>,
    /// (6) the tests of the full picture.
    pub check_tests: Vec<VirtualTest>,
    pub polish: Option<Polish>,
    /// Why there is no polish, when there is none.
    pub no_polish_note: String,
    /// Solver iterations per 1-D stage.
    pub max_iters: u64,
}

impl Plan {
    /// The stages that fit a knob to a target, the first of each knob's: (1)–(2), (4), (5),
    /// then the family's own (the polish aside).
    pub fn fitted_stages(&self) -> Vec<&Stage> {
        let mut out: Vec<&Stage> = Vec::new();
        let all = self.elastic.iter().chain([&self.strength]);
        let all = all.chain(self.friction.iter()).chain(&self.pass_extra);
        for s in all.chain(&self.extra) {
            if !out.iter().any(|o| o.knob.id == s.knob.id) {
                out.push(s);
            }
        }
        out
    }
}

fn target(q: Quantity, value: f64, cfg: &DriverConfig) -> Target {
    Target {
        quantity: q,
        value,
        rel_tol: cfg.rel_tol,
        within_noise: cfg.within_noise,
    }
}

fn stage(name: &str, knob: Knob, t: Target, tests: Vec<VirtualTest>, range: (f64, f64)) -> Stage {
    Stage {
        name: name.into(),
        knob,
        target: t,
        tests,
        range,
        strong_bonds: false,
        start: Start::Current,
        increasing: true,
    }
}

impl Plan {
    /// The Yang et al. (2015) sequence for these targets, then the polish.
    pub fn yang(t: &Targets, cfg: &DriverConfig) -> Plan {
        let elastic = |name: &str, knob, q, value, range| Stage {
            strong_bonds: true,
            ..stage(
                name,
                knob,
                target(q, value, cfg),
                vec![VirtualTest::Elastic],
                range,
            )
        };
        let t_ucs = target(Quantity::Ucs, t.ucs_mpa, cfg);
        let friction_tests = friction_tests(t, cfg.friction_all_confinements);
        let friction = t.friction_angle_deg.map(|phi| {
            let t_phi = target(Quantity::FrictionAngle, phi, cfg);
            stage(
                "5 φ",
                Knob::friction(),
                t_phi,
                friction_tests.clone(),
                cfg.friction_range,
            )
        });
        let (polish, no_polish_note) = match t.tensile_mpa {
            None => (
                None,
                "no Brazilian tests in the lab file: no polish".to_string(),
            ),
            Some(_) if cfg.polish_iters == 0 => {
                (None, "polish switched off (--polish-iters 0)".to_string())
            }
            Some(tensile) => (Some(Self::polish(t, tensile, cfg)), String::new()),
        };
        Plan {
            elastic: vec![
                elastic(
                    "1 E",
                    Knob::modulus(),
                    Quantity::YoungsModulus,
                    t.youngs_modulus_gpa,
                    cfg.modulus_range_gpa,
                ),
                elastic(
                    "2 ν",
                    Knob::stiffness_ratio(),
                    Quantity::PoissonRatio,
                    t.poisson_ratio,
                    cfg.ratio_range,
                ),
            ],
            max_elastic_rounds: cfg.max_elastic_rounds,
            elastic_strength_mpa: cfg.elastic_strength_mpa,
            strength: Stage {
                start: Start::TargetTimes(PAPER_STRENGTH_TO_UCS),
                ..stage(
                    "4 UCS",
                    Knob::bond_strength(),
                    t_ucs,
                    vec![VirtualTest::ucs()],
                    cfg.strength_range_mpa,
                )
            },
            friction,
            max_passes: cfg.max_passes,
            pass_extra: Vec::new(),
            extra: Vec::new(),
            check_tests: full_tests(t),
            polish,
            no_polish_note,
            max_iters: cfg.max_iters,
        }
    }

    /// Free σ̄c ≠ τ̄c and μ to match UCS, T and φ together. First alternate 1-D solves: σ̄c
    /// for T on the Brazilian test (tension-driven), then τ̄c for UCS (with kr ≥ 1 the
    /// UCS-peak cracks are largely shear), twice; a joint simplex from ~5 % steps cannot
    /// move both strengths by the 20–40 % that matching T and UCS together asks (it
    /// stopped at UCS +18 %). Then the simplex from there, φ joining the misses.
    fn polish(t: &Targets, tensile_mpa: f64, cfg: &DriverConfig) -> Polish {
        let t_ucs = target(Quantity::Ucs, t.ucs_mpa, cfg);
        let t_t = target(Quantity::Tensile, tensile_mpa, cfg);
        let mut targets = vec![t_ucs, t_t];
        if let Some(phi) = t.friction_angle_deg {
            targets.push(target(Quantity::FrictionAngle, phi, cfg));
        }
        let mut tests = friction_tests(t, cfg.friction_all_confinements);
        tests.push(VirtualTest::brazilian());
        let r = cfg.strength_range_mpa;
        Polish {
            rounds: 2,
            stages: vec![
                stage(
                    "7 polish σ̄c for T",
                    Knob::tensile_strength(),
                    t_t,
                    vec![VirtualTest::brazilian()],
                    r,
                ),
                stage(
                    "7 polish τ̄c for UCS",
                    Knob::shear_strength(),
                    t_ucs,
                    vec![VirtualTest::ucs()],
                    r,
                ),
            ],
            simplex: Simplex {
                name: "7 polish".into(),
                knobs: vec![
                    Knob::tensile_strength(),
                    Knob::shear_strength(),
                    Knob::friction(),
                ],
                bounds: vec![(0.0, f64::INFINITY), (0.0, f64::INFINITY), (0.0, 5.0)],
                step_factors: vec![1.05, 1.05, 1.15],
                targets,
                tests,
                iters: cfg.polish_iters,
            },
        }
    }

    /// Append a stage run after (1)–(5) (an extension's parameter, say).
    pub fn push_extra(&mut self, s: Stage) -> Result<()> {
        if s.range.0 > s.range.1 || !s.range.0.is_finite() || !s.range.1.is_finite() {
            bail!("stage {}: range {:?} is not an interval", s.name, s.range);
        }
        if s.tests.is_empty() {
            bail!(
                "stage {}: no virtual tests to measure its target on",
                s.name
            );
        }
        self.extra.push(s);
        Ok(())
    }
}

/// Virtual tests by kind, which the run-size cap prices apart (a Brazilian disc runs at
/// its own resolution and costs several UCS tests).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TestCount {
    by_kind: [u64; TestKind::ALL.len()],
}

impl TestCount {
    pub fn of(tests: &[VirtualTest]) -> TestCount {
        let mut n = TestCount::default();
        for t in tests {
            n.by_kind[t.cost_kind() as usize] += 1;
        }
        n
    }
    pub fn times(self, k: u64) -> TestCount {
        TestCount {
            by_kind: self.by_kind.map(|n| n.saturating_mul(k)),
        }
    }
    pub fn plus(self, o: TestCount) -> TestCount {
        let mut n = self;
        for (a, b) in n.by_kind.iter_mut().zip(o.by_kind) {
            *a = a.saturating_add(b);
        }
        n
    }
    pub fn total(self) -> u64 {
        self.by_kind.iter().fold(0u64, |a, &n| a.saturating_add(n))
    }
    /// Brazilian tests (on discs).
    pub fn discs(self) -> u64 {
        self.by_kind[TestKind::Brazilian as usize]
    }
    /// Estimated CPU seconds of these tests on cubes at L/Dmin `cube` and discs at D/Dmin
    /// `disc`, under `params`'s law (the run-size cap's price).
    pub fn cpu_s(self, cube: f64, disc: f64, params: &MicroParams) -> f64 {
        TestKind::ALL
            .iter()
            .map(|&k| {
                let res = if k == TestKind::Brazilian { disc } else { cube };
                Tests::new(self.by_kind[k as usize], k, res, params).cpu_s()
            })
            .sum()
    }
}

/// How far each loop of a plan runs, for counting its tests.
#[derive(Clone, Copy)]
struct Reach {
    /// Evaluations of a 1-D stage (`None`: its bound, 7 bracketing probes, the root
    /// finder's two ends and `max_iters` iterations).
    solve: Option<u64>,
    /// Elastic rounds and passes (`None`: the plan's limits).
    rounds: Option<usize>,
    passes: Option<usize>,
    /// Evaluations per simplex iteration (a shrink costs knobs + 2, a reflection one).
    simplex_per_iter: Option<u64>,
}

impl Plan {
    /// At most how many virtual tests, per seed, `driver::run_plan` runs: every stage,
    /// pass, round and check at its limit; the simplex its start and at most knobs + 2
    /// evaluations an iteration (a shrink). A bound, so a run that asks for `--yes` cannot
    /// outlast it.
    pub fn max_tests(&self) -> TestCount {
        self.tests(Reach {
            solve: None,
            rounds: None,
            passes: None,
            simplex_per_iter: None,
        })
    }

    /// How many virtual tests, per seed, a calibration of this plan usually runs, for the
    /// run-size cap's estimate: a 1-D stage 2 evaluations (most start at the value the
    /// previous pass left), two elastic rounds, two passes, a simplex iteration one
    /// evaluation. On 3 seeds it counts 276 (GAA), 282 (granite) and 294 (granite, slit
    /// flat joints) against the 258, 231 and 297 evaluations the committed calibrations
    /// made (their table.md; a test checks).
    pub fn typical_tests(&self) -> TestCount {
        self.tests(Reach {
            solve: Some(2),
            rounds: Some(2),
            passes: Some(2),
            simplex_per_iter: Some(1),
        })
    }

    fn tests(&self, r: Reach) -> TestCount {
        let evals = r
            .solve
            .unwrap_or_else(|| self.max_iters.saturating_add(7 + 2));
        let solve = |s: &Stage| TestCount::of(&s.tests).times(evals);
        let sum = |v: &[Stage], f: &dyn Fn(&Stage) -> TestCount| {
            v.iter().fold(TestCount::default(), |a, s| a.plus(f(s)))
        };
        let elastic_hold = sum(&self.elastic, &|s| TestCount::of(&s.tests));
        let first = self
            .elastic
            .first()
            .map_or(TestCount::default(), |s| TestCount::of(&s.tests));
        // a usual run never goes past the plan's limits
        let capped = |v: Option<usize>, limit: usize| v.map_or(limit, |v| v.min(limit)).max(1);
        let rounds = capped(r.rounds, self.max_elastic_rounds);
        let elastic = sum(&self.elastic, &solve).plus(first).times(rounds as u64);
        let mut pass = elastic
            .plus(solve(&self.strength))
            .plus(sum(&self.pass_extra, &solve))
            .plus(elastic_hold);
        if let Some(f) = &self.friction {
            pass = pass
                .plus(solve(f))
                .plus(TestCount::of(&self.strength.tests))
                .plus(solve(&self.strength));
        }
        let closing = elastic.plus(solve(&self.strength)).plus(elastic_hold);
        let check = TestCount::of(&self.check_tests);
        let passes = capped(r.passes, self.max_passes);
        let mut n = pass
            .times(passes as u64)
            .plus(closing)
            .plus(sum(&self.extra, &solve))
            .plus(check);
        if let Some(p) = &self.polish {
            let k = p.simplex.knobs.len() as u64;
            let per_iter = r.simplex_per_iter.unwrap_or(k + 2);
            let evals = (k + 1).saturating_add(p.simplex.iters.saturating_mul(per_iter));
            n = n
                .plus(sum(&p.stages, &solve).times(p.rounds as u64))
                .plus(TestCount::of(&p.simplex.tests).times(evals))
                .plus(check);
        }
        n
    }
}

//! One evaluation of the cost function's model: a set of virtual tests at one
//! parameter point, each on every sample seed, run in parallel (rayon, results
//! in fixed seed order), served from the checkpoint where already done.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::{anyhow, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::store::{key, Store};
use super::virtual_tests::{Outcome, VirtualLab, VirtualTest};
use crate::interrupt::Interrupted;
use crate::params::MicroParams;

/// Mean, seed-to-seed standard deviation and the values themselves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeedStats {
    pub mean: f64,
    /// Sample standard deviation over seeds (`crate::stats::mean_std`; one seed: no
    /// scatter known, stored as 0 so that the noise band is the tolerance alone).
    pub std: f64,
    pub values: Vec<f64>,
}

impl SeedStats {
    pub fn of(values: Vec<f64>) -> SeedStats {
        let (mean, std) = crate::stats::mean_std(&values).unwrap_or((f64::NAN, None));
        SeedStats {
            mean,
            std: std.unwrap_or(0.0),
            values,
        }
    }
    /// Standard error of the mean: the noise of `mean` as an estimate.
    pub fn sem(&self) -> f64 {
        self.std / (self.values.len().max(1) as f64).sqrt()
    }
}

/// One test at one parameter point, over all seeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestStats {
    pub test: VirtualTest,
    pub peak_mpa: SeedStats,
    pub youngs_modulus_gpa: Option<SeedStats>,
    pub poisson_ratio: Option<SeedStats>,
    pub outcomes: Vec<Outcome>,
}

impl TestStats {
    fn from_outcomes(test: VirtualTest, outcomes: Vec<Outcome>) -> TestStats {
        let opt = |f: fn(&Outcome) -> Option<f64>| -> Option<SeedStats> {
            let v: Option<Vec<f64>> = outcomes.iter().map(f).collect();
            v.map(SeedStats::of)
        };
        TestStats {
            peak_mpa: SeedStats::of(outcomes.iter().map(|o| o.peak_mpa).collect()),
            youngs_modulus_gpa: opt(|o| o.youngs_modulus_gpa),
            poisson_ratio: opt(|o| o.poisson_ratio),
            test,
            outcomes,
        }
    }
}

/// Runs tests through the checkpoint and tells the observers.
pub struct Evaluator<'a> {
    lab: &'a dyn VirtualLab,
    store: &'a Store,
    seeds: Vec<u64>,
    observers: Vec<&'a dyn EvalObserver>,
    stage: Mutex<String>,
    evaluations: AtomicUsize,
    /// Tests actually run (not served from the checkpoint).
    pub computed: AtomicUsize,
    /// Served from the checkpoint an earlier run left.
    pub reused: AtomicUsize,
    /// Served from a test computed earlier in this run (stages revisit points).
    pub repeated: AtomicUsize,
    /// Stop with an error after this many computed tests (simulates an interruption in tests).
    pub max_computed: Option<usize>,
    /// Plan only (a cluster wave): a test not in the checkpoint is listed here, not run.
    planned: Option<Mutex<Vec<PlannedTest>>>,
}

/// A test a plan-only evaluation found missing: what a cluster task must run, and the
/// checkpoint key its outcome goes under.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannedTest {
    pub key: String,
    pub params: MicroParams,
    pub test: VirtualTest,
    pub seed: u64,
}

/// The error of a plan-only evaluation that met a test not yet in the checkpoint.
#[derive(Debug, thiserror::Error)]
#[error("a test is not in the checkpoint yet (planned for the cluster)")]
pub struct NotYetRun;

impl NotYetRun {
    /// Whether `e` (or its cause) is a plan-only evaluation's missing test.
    pub fn is(e: &anyhow::Error) -> bool {
        e.chain().any(|c| c.is::<NotYetRun>())
    }
}

impl<'a> Evaluator<'a> {
    pub fn new(lab: &'a dyn VirtualLab, store: &'a Store, seeds: Vec<u64>) -> Self {
        Evaluator {
            lab,
            store,
            seeds,
            observers: Vec::new(),
            stage: Mutex::new(String::new()),
            evaluations: AtomicUsize::new(0),
            computed: AtomicUsize::new(0),
            reused: AtomicUsize::new(0),
            repeated: AtomicUsize::new(0),
            max_computed: None,
            planned: None,
        }
    }

    /// Run nothing: every test missing from the checkpoint is listed (see `planned`) and
    /// its evaluation fails with `NotYetRun`.
    pub fn plan_only(mut self) -> Self {
        self.planned = Some(Mutex::new(Vec::new()));
        self
    }

    /// From now on run nothing, as `plan_only` (a corrected calibration's cluster driver
    /// computes its coarse stages and plans the fine ones).
    pub fn set_plan_only(&mut self) {
        self.planned.get_or_insert_with(|| Mutex::new(Vec::new()));
    }

    /// The tests a plan-only evaluator found missing, each once, in the order met.
    pub fn planned(&self) -> Vec<PlannedTest> {
        let Some(m) = &self.planned else {
            return Vec::new();
        };
        let mut seen = std::collections::HashSet::new();
        m.lock()
            .unwrap()
            .iter()
            .filter(|t| seen.insert(t.key.clone()))
            .cloned()
            .collect()
    }
    /// Run the next evaluations on another lab (a resolution), counters and observers kept.
    pub fn set_lab(&mut self, lab: &'a dyn VirtualLab) {
        self.lab = lab;
    }
    /// Run the next evaluations on other seeds (a verification's fresh ones).
    pub fn set_seeds(&mut self, seeds: Vec<u64>) {
        self.seeds = seeds;
    }
    pub fn add_observer(&mut self, o: &'a dyn EvalObserver) {
        self.observers.push(o);
    }
    pub fn set_stage(&self, stage: &str) {
        *self.stage.lock().unwrap() = stage.to_string();
    }
    pub fn seeds(&self) -> &[u64] {
        &self.seeds
    }
    pub fn lab(&self) -> &dyn VirtualLab {
        self.lab
    }

    /// Run every test on every seed at `params`.
    pub fn evaluate(&self, params: &MicroParams, tests: &[VirtualTest]) -> Result<Vec<TestStats>> {
        params
            .validate()
            .map_err(|e| anyhow!("calibration proposed invalid micro-parameters: {e}"))?;
        let fp = self.lab.fingerprint();
        let jobs: Vec<(usize, u64)> = (0..tests.len())
            .flat_map(|t| self.seeds.iter().map(move |&s| (t, s)))
            .collect();
        let results: Vec<Result<(Outcome, bool)>> = jobs
            .par_iter()
            .map(|&(t, seed)| {
                let k = key(params, &tests[t], seed, &fp);
                if let Some(o) = self.store.get(&k) {
                    if self.store.from_earlier_run(&k) {
                        self.reused.fetch_add(1, Ordering::SeqCst);
                    } else {
                        self.repeated.fetch_add(1, Ordering::SeqCst);
                    }
                    return Ok((o, false));
                }
                if let Some(m) = &self.planned {
                    m.lock().unwrap().push(PlannedTest {
                        key: k,
                        params: params.clone(),
                        test: tests[t],
                        seed,
                    });
                    return Err(NotYetRun.into());
                }
                if let Some(max) = self.max_computed {
                    if self.computed.fetch_add(1, Ordering::SeqCst) >= max {
                        return Err(Interrupted { max_computed: max }.into());
                    }
                } else {
                    self.computed.fetch_add(1, Ordering::SeqCst);
                }
                let o = self.lab.run(params, &tests[t], seed).map_err(|e| {
                    anyhow!(
                        "virtual {} test (seed {seed}) failed: {e:#}",
                        tests[t].label()
                    )
                })?;
                self.store.put(k, o.clone())?;
                Ok((o, true))
            })
            .collect();
        let mut per_test: Vec<Vec<Outcome>> = vec![Vec::new(); tests.len()];
        let (mut new, mut old) = (0, 0);
        for (r, &(t, _)) in results.into_iter().zip(&jobs) {
            let (o, fresh) = r?;
            if fresh {
                new += 1
            } else {
                old += 1
            }
            per_test[t].push(o);
        }
        let stats: Vec<TestStats> = tests
            .iter()
            .cloned()
            .zip(per_test)
            .map(|(t, o)| TestStats::from_outcomes(t, o))
            .collect();
        let index = self.evaluations.fetch_add(1, Ordering::SeqCst);
        let rec = EvalRecord {
            index,
            stage: self.stage.lock().unwrap().clone(),
            params: params.clone(),
            tests: stats.iter().map(TestSummary::of).collect(),
            computed: new,
            reused: old,
        };
        for o in &self.observers {
            o.observe(&rec);
        }
        Ok(stats)
    }
}

/// Seed statistics of one test in a history record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestSummary {
    pub test: VirtualTest,
    pub peak_mpa: f64,
    pub peak_std_mpa: f64,
    pub youngs_modulus_gpa: Option<f64>,
    pub youngs_modulus_std_gpa: Option<f64>,
    pub poisson_ratio: Option<f64>,
    pub poisson_ratio_std: Option<f64>,
}

impl TestSummary {
    pub fn of(s: &TestStats) -> TestSummary {
        TestSummary {
            test: s.test.clone(),
            peak_mpa: s.peak_mpa.mean,
            peak_std_mpa: s.peak_mpa.std,
            youngs_modulus_gpa: s.youngs_modulus_gpa.as_ref().map(|v| v.mean),
            youngs_modulus_std_gpa: s.youngs_modulus_gpa.as_ref().map(|v| v.std),
            poisson_ratio: s.poisson_ratio.as_ref().map(|v| v.mean),
            poisson_ratio_std: s.poisson_ratio.as_ref().map(|v| v.std),
        }
    }
}

/// One evaluation: a parameter point and what its tests gave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalRecord {
    pub index: usize,
    pub stage: String,
    pub params: MicroParams,
    pub tests: Vec<TestSummary>,
    /// Test runs computed now, and served from the checkpoint.
    pub computed: usize,
    pub reused: usize,
}

/// Told about every evaluation as it finishes.
pub trait EvalObserver: Sync {
    fn observe(&self, record: &EvalRecord);
}

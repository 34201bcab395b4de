//! Observers of the calibration: the evaluation history (every parameter
//! point with its test results, written to history.csv/json) and a progress
//! bar per stage that follows the argmin solver's iterations.

use std::sync::Mutex;

use argmin::core::observers::Observe;
use argmin::core::{Error, State, KV};

use super::evaluate::{EvalObserver, EvalRecord};

/// Keeps every evaluation, in order.
#[derive(Default)]
pub struct History {
    pub records: Mutex<Vec<EvalRecord>>,
}

impl EvalObserver for History {
    fn observe(&self, record: &EvalRecord) {
        self.records.lock().unwrap().push(record.clone());
    }
}

impl History {
    pub fn snapshot(&self) -> Vec<EvalRecord> {
        self.records.lock().unwrap().clone()
    }

    /// One CSV row per (evaluation, test).
    pub fn to_csv(records: &[EvalRecord]) -> String {
        let mut s = String::from(
            "eval,stage,contact_modulus_gpa,stiffness_ratio,bond_tensile_mpa,bond_shear_mpa,friction,test,peak_mpa,peak_std_mpa,e_gpa,e_std_gpa,nu,nu_std,computed,reused\n",
        );
        let o = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.5}"));
        for r in records {
            let p = &r.params;
            for t in &r.tests {
                s += &format!(
                    "{},{},{:.5},{:.5},{:.5},{:.5},{:.5},{},{:.5},{:.5},{},{},{},{},{},{}\n",
                    r.index,
                    r.stage,
                    p.contact_modulus_pa / 1e9,
                    p.contact_stiffness_ratio,
                    p.bond_tensile_mean_pa / 1e6,
                    p.bond_shear_mean_pa / 1e6,
                    p.friction,
                    t.test.label(),
                    t.peak_mpa,
                    t.peak_std_mpa,
                    o(t.youngs_modulus_gpa),
                    o(t.youngs_modulus_std_gpa),
                    o(t.poisson_ratio),
                    o(t.poisson_ratio_std),
                    r.computed,
                    r.reused
                );
            }
        }
        s
    }
}

/// A progress bar over one stage: its bracketing probes, then the argmin
/// solver's iterations (as an argmin observer, offset by the probes before it).
pub struct StageBar {
    pub bar: indicatif::ProgressBar,
    /// Steps done before the solver started.
    pub offset: u64,
    /// Whether dropping this handle finishes the bar (false for the solver's copy).
    owner: bool,
}

impl StageBar {
    pub fn new(len: u64, stage: &str) -> Self {
        StageBar {
            bar: crate::progress::bar(len, stage),
            offset: 0,
            owner: true,
        }
    }
    /// Mark one step done outside the solver (a bracketing probe).
    pub fn step(&self) {
        self.bar.inc(1);
    }
    /// A handle for the solver: positions continue after the steps so far.
    pub fn for_solver(&self) -> StageBar {
        StageBar {
            bar: self.bar.clone(),
            offset: self.bar.position(),
            owner: false,
        }
    }
}

impl<I: State> Observe<I> for StageBar {
    fn observe_iter(&mut self, state: &I, _kv: &KV) -> Result<(), Error> {
        self.bar.set_position(self.offset + state.get_iter());
        Ok(())
    }
}

impl Drop for StageBar {
    fn drop(&mut self) {
        if self.owner {
            self.bar.finish_and_clear();
        }
    }
}

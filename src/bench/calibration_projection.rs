//! A calibration's cost projected to another resolution (`rockfit bench --project-calibration`):
//! a multi-resolution calibration's measured run, its tests at the target resolution counted
//! from its history, scaled per test as the measured whole tests of reports/performance scale.
//! Reads a calibration folder; runs no test.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Context, Result};

use crate::calibrate::evaluate::EvalRecord;
use crate::calibrate::multires::{CORRECTION_STAGE, VERIFICATION_STAGE};
use crate::io::duration_text;
use crate::virtual_lab::cost::{test_cpu_s, TestKind};

/// Per-test CPU time grows as (L/Dmin)^4.4 above L/Dmin 30: reports/performance's whole UCS
/// tests took 45 s CPU at L/Dmin 30 and 15 min 12 s at 59.3 (ln(912/45)/ln(59.3/30) = 4.41).
pub const MEASURED_EXPONENT: f64 = 4.41;

/// reports/performance's whole UCS test at L/Dmin 59.3 (Table 4's parameters): 15 min 12 s CPU.
const MEASURED_UCS_59_CPU_S: f64 = 912.0;

/// What a calibration cost and would cost at `to_resolution`.
#[derive(Debug, Clone)]
pub struct Projection {
    pub from_resolution: f64,
    pub coarse_resolution: f64,
    pub to_resolution: f64,
    pub wall_s: f64,
    pub threads: f64,
    /// Computed tests at the target resolution by kind, and their steps (correction steps
    /// and the verification: one Slurm wave each).
    pub target_tests: BTreeMap<String, u64>,
    pub waves: usize,
    pub coarse_tests: u64,
    /// CPU of the coarse stages, priced by the run-size cap's model at the coarse resolution.
    pub coarse_cpu_s: f64,
    /// The run's CPU (wall × threads, an upper bound) less the coarse stages'.
    pub target_cpu_s: f64,
    /// The cap's model's price of the target tests at the measured resolution: it splits
    /// the measured CPU between the kinds.
    pub model_target_cpu_s: BTreeMap<String, f64>,
}

/// The kind's name in the projection's table (the history's own tag).
fn name(kind: TestKind) -> &'static str {
    match kind {
        TestKind::Elastic => "elastic",
        TestKind::Ucs => "ucs",
        TestKind::Triaxial => "triaxial",
        TestKind::TrueTriaxial => "true_triaxial",
        TestKind::Brazilian => "brazilian",
    }
}

/// Read a corrected calibration's summary.json and history.json.
pub fn read(dir: &Path, to_resolution: f64) -> Result<Projection> {
    let load = |name: &str| -> Result<serde_json::Value> {
        let p = dir.join(name);
        let t = std::fs::read_to_string(&p).with_context(|| format!("{}", p.display()))?;
        serde_json::from_str(&t).with_context(|| format!("{}: not JSON", p.display()))
    };
    let summary = load("summary.json")?;
    let history: Vec<EvalRecord> = serde_json::from_value(load("history.json")?)
        .with_context(|| format!("{}/history.json: not a calibration history", dir.display()))?;
    let num = |v: &serde_json::Value, what: &str| {
        v.as_f64()
            .with_context(|| format!("{}/summary.json: no number {what}", dir.display()))
    };
    let run = &summary["run"];
    let from = num(&run["resolution"], "run.resolution")?;
    let disc_from = num(&run["disc_resolution"], "run.disc_resolution")?;
    let correction = &summary["calibration"]["correction"];
    if correction.is_null() {
        bail!(
            "{}: a calibration run at its resolution directly (no correction from a coarse one); project a multi-resolution one",
            dir.display()
        );
    }
    let coarse = num(
        &correction["coarse_resolution"],
        "calibration.correction.coarse_resolution",
    )?;
    let coarse_disc = num(
        &correction["coarse_disc_resolution"],
        "calibration.correction.coarse_disc_resolution",
    )?;
    if !(to_resolution.is_finite() && to_resolution > from && to_resolution <= 200.0) {
        bail!("--to-resolution must be above the calibration's L/Dmin {from} and at most 200, got {to_resolution}");
    }
    let mut target_tests = BTreeMap::new();
    let mut model_target_cpu_s = BTreeMap::new();
    let mut stages = Vec::new();
    let (mut coarse_tests, mut coarse_cpu_s) = (0u64, 0.0);
    // An evaluation counts the tests it computed, not which: a test of these parameters run
    // before on the same samples (resolution and seeds: coarse, target, fresh target seeds)
    // was served from its result, so the computed ones are the first-seen.
    let mut seen = std::collections::HashSet::new();
    for e in &history {
        let verification = e.stage.starts_with(VERIFICATION_STAGE);
        let at_target = e.stage.starts_with(CORRECTION_STAGE) || verification;
        let samples = if verification {
            "fresh"
        } else if at_target {
            "target"
        } else {
            "coarse"
        };
        let fresh: Vec<TestKind> = e
            .tests
            .iter()
            .filter(|t| {
                seen.insert((
                    samples,
                    serde_json::to_string(&(&e.params, &t.test)).unwrap_or_default(),
                ))
            })
            .map(|t| t.test.cost_kind())
            .collect();
        if fresh.is_empty() || e.computed == 0 {
            continue;
        }
        let n = (e.computed / fresh.len()) as u64;
        for kind in fresh {
            let disc = kind == TestKind::Brazilian;
            if at_target {
                if !stages.contains(&e.stage.as_str()) {
                    stages.push(e.stage.as_str());
                }
                *target_tests.entry(name(kind).to_string()).or_insert(0) += n;
                let r = if disc { disc_from } else { from };
                *model_target_cpu_s
                    .entry(name(kind).to_string())
                    .or_insert(0.0) += n as f64 * test_cpu_s(kind, r, 1.0);
            } else {
                coarse_tests += n;
                let r = if disc { coarse_disc } else { coarse };
                coarse_cpu_s += n as f64 * test_cpu_s(kind, r, 1.0);
            }
        }
    }
    let wall_s = num(&run["wall_time_s"], "run.wall_time_s")?;
    let threads = num(&run["threads"], "run.threads")?;
    Ok(Projection {
        from_resolution: from,
        coarse_resolution: coarse,
        to_resolution,
        wall_s,
        threads,
        target_tests,
        waves: stages.len(),
        coarse_tests,
        coarse_cpu_s,
        target_cpu_s: (wall_s * threads - coarse_cpu_s).max(0.0),
        model_target_cpu_s,
    })
}

impl Projection {
    /// Per-test growth from the measured resolution to the projected one.
    pub fn scale(&self) -> f64 {
        (self.to_resolution / self.from_resolution).powf(MEASURED_EXPONENT)
    }
    /// Projected CPU of the target tests, by kind (the measured CPU split as the model prices them).
    pub fn projected_by_kind(&self) -> BTreeMap<String, f64> {
        let model: f64 = self.model_target_cpu_s.values().sum();
        self.model_target_cpu_s
            .iter()
            .map(|(k, m)| (k.clone(), self.target_cpu_s * m / model * self.scale()))
            .collect()
    }
    pub fn projected_cpu_s(&self) -> f64 {
        self.coarse_cpu_s + self.target_cpu_s * self.scale()
    }
    /// With a core per test: the coarse stages on `threads` cores, then each wave as long
    /// as its longest test.
    pub fn cluster_wall_s(&self) -> f64 {
        let longest = self
            .projected_by_kind()
            .iter()
            .map(|(k, s)| s / self.target_tests[k] as f64)
            .fold(0.0, f64::max);
        self.coarse_cpu_s / self.threads + self.waves as f64 * longest
    }

    pub fn markdown(&self, source: &Path, header: &str) -> String {
        let mut s = String::from(header);
        let _ = writeln!(
            s,
            "# Calibration at L/Dmin {} projected from `{}`\n",
            self.to_resolution,
            source.display()
        );
        let total: u64 = self.target_tests.values().sum();
        let _ = writeln!(
            s,
            "The measured run: a calibration at L/Dmin {} through L/Dmin {}, {} wall on {} threads \
             (≤ {} CPU). Its coarse stages ran {} tests (≈ {} CPU as the run-size cap prices them), \
             so its {} tests at L/Dmin {} in {} waves (each correction step, then the verification) \
             took ≤ {} CPU.\n",
            self.from_resolution,
            self.coarse_resolution,
            duration_text(self.wall_s),
            self.threads,
            duration_text(self.wall_s * self.threads),
            self.coarse_tests,
            duration_text(self.coarse_cpu_s),
            total,
            self.from_resolution,
            self.waves,
            duration_text(self.target_cpu_s)
        );
        let _ = writeln!(
            s,
            "At L/Dmin {} the same steps cost {:.1}× per test ((L/Dmin)^{MEASURED_EXPONENT}, the \
             whole UCS tests of reports/performance from L/Dmin 30 to 59.3), the coarse stages \
             unchanged:\n",
            self.to_resolution,
            self.scale()
        );
        let _ = writeln!(
            s,
            "| tests | count | projected CPU per test | projected CPU |\n|---|---:|---:|---:|"
        );
        for (k, cpu) in self.projected_by_kind() {
            let n = self.target_tests[&k];
            let _ = writeln!(
                s,
                "| {k} at L/Dmin {} | {n} | {} | {} |",
                self.to_resolution,
                duration_text(cpu / n as f64),
                duration_text(cpu)
            );
        }
        let _ = writeln!(
            s,
            "| coarse stages at L/Dmin {} | {} | | {} |\n",
            self.coarse_resolution,
            self.coarse_tests,
            duration_text(self.coarse_cpu_s)
        );
        let _ = writeln!(
            s,
            "**Projected: {} CPU**, at best {} on {} cores of its own; on a cluster with a core \
             per test (`--emit-slurm`), about **{} wall** ({} waves, each as long as its longest test).",
            duration_text(self.projected_cpu_s()),
            duration_text(self.projected_cpu_s() / self.threads),
            self.threads,
            duration_text(self.cluster_wall_s()),
            self.waves
        );
        if let (Some(cpu), Some(n)) = (
            self.projected_by_kind().get("ucs"),
            self.target_tests.get("ucs"),
        ) {
            let _ = writeln!(
                s,
                "\nCheck: a UCS test projected to {} CPU at L/Dmin {}; reports/performance measured {} \
                 for one at L/Dmin 59.3 on Table 4's parameters ({:.2}×). The measured CPU is wall × threads, \
                 so the projection errs high where a core idled.",
                duration_text(cpu / *n as f64),
                self.to_resolution,
                duration_text(MEASURED_UCS_59_CPU_S),
                cpu / *n as f64 / MEASURED_UCS_59_CPU_S
            );
        }
        let _ = writeln!(
            s,
            "\nIt assumes the target resolution needs as many correction steps as the measured one. \
             Run it with `rockfit calibrate --lab LAB --resolution {} --emit-slurm DIR` (or `--yes` on one machine).",
            self.to_resolution
        );
        s
    }
}

/// Write the projection report into `out/README.md`.
pub fn run(dir: &Path, to_resolution: f64, out: &Path) -> Result<()> {
    let t0 = std::time::Instant::now();
    let p = read(dir, to_resolution)?;
    crate::io::check_out_files(out, &["README.md"])?;
    let header =
        crate::io::report_header(&crate::io::regenerate_command(), t0.elapsed().as_secs_f64());
    let md = p.markdown(dir, &header);
    crate::io::write_atomic(&out.join("README.md"), md.as_bytes())?;
    eprintln!(
        "projected: {} CPU at L/Dmin {to_resolution}; report in {}",
        duration_text(p.projected_cpu_s()),
        out.join("README.md").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run of 1 h wall on 2 threads whose coarse stages the model prices at 10 min: the
    /// target tests took 110 min, and at twice the resolution each costs 2^4.41 times more.
    #[test]
    fn the_target_phase_scales_and_the_coarse_one_does_not() {
        let mut p = Projection {
            from_resolution: 30.0,
            coarse_resolution: 10.0,
            to_resolution: 60.0,
            wall_s: 3600.0,
            threads: 2.0,
            target_tests: BTreeMap::from([("ucs".into(), 10), ("triaxial".into(), 10)]),
            waves: 2,
            coarse_tests: 50,
            coarse_cpu_s: 600.0,
            target_cpu_s: 6600.0,
            model_target_cpu_s: BTreeMap::from([("ucs".into(), 100.0), ("triaxial".into(), 300.0)]),
        };
        let k = 2f64.powf(MEASURED_EXPONENT);
        assert!((p.projected_cpu_s() - (600.0 + 6600.0 * k)).abs() < 1e-6);
        let by = p.projected_by_kind();
        assert!((by["triaxial"] / by["ucs"] - 3.0).abs() < 1e-12);
        // coarse on 2 cores, then 2 waves of the longest test (a triaxial: 0.75 of the phase / 10)
        let longest = 6600.0 * k * 0.75 / 10.0;
        assert!((p.cluster_wall_s() - (300.0 + 2.0 * longest)).abs() < 1e-6);
        p.to_resolution = 30.0;
        assert!((p.scale() - 1.0).abs() < 1e-12);
    }
}

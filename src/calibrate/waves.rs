//! A command on a cluster, in waves (the posterior, a corrected calibration): the driver job
//! gathers the tasks' records into the checkpoint and runs the command without computing
//! the tests it sends out; those it still misses (the posterior's design, refinement and
//! verification; a calibration's correction steps and verification) become the next wave,
//! a job array of one test per task, and the driver again after it. The last driver step
//! writes the report.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

use crate::calibrate::evaluate::PlannedTest;
use crate::calibrate::store::key;
use crate::calibrate::virtual_tests::Outcome;
use crate::calibrate::{Store, VirtualLab};
use crate::campaign::slurm::{
    own_args, sh, sh_line, without_options, write_scripts, SlurmResources,
};

/// Cluster options of `rockfit posterior` and `rockfit calibrate`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlurmOptions {
    /// Write the driver and the test scripts into DIR (<command>.sbatch, tests.sbatch,
    /// submit.sh) and exit; nothing is computed.
    pub emit_slurm: Option<PathBuf>,
    /// What the emitted scripts run: one driver step over the folder DIR, or with `task`
    /// one test of its wave.
    pub wave: Option<PathBuf>,
    /// Run test I of the wave in `wave` and store its record there.
    pub task: Option<usize>,
    pub resources: SlurmResources,
    /// At most this many array tasks at once.
    pub slurm_throttle: Option<usize>,
}

impl SlurmOptions {
    pub fn active(&self) -> bool {
        self.emit_slurm.is_some() || self.wave.is_some()
    }

    /// The modes exclude each other; `--task` needs `--wave`; the script options need
    /// `--emit-slurm` (the command line refuses the same first).
    pub fn validate(&self) -> Result<()> {
        if self.emit_slurm.is_some() && self.wave.is_some() {
            bail!("--emit-slurm and --wave exclude each other: --wave is what the emitted scripts run");
        }
        if self.task.is_some() && self.wave.is_none() {
            bail!("--task needs --wave (the folder of the emitted scripts)");
        }
        if self.emit_slurm.is_none() {
            if let Some(name) = self.resources.first_set() {
                bail!("{name} applies only with --emit-slurm");
            }
            if self.slurm_throttle.is_some() {
                bail!("--slurm-throttle applies only with --emit-slurm");
            }
        }
        if self.resources.slurm_cpus == 0 || self.slurm_throttle == Some(0) {
            bail!("--slurm-cpus and --slurm-throttle must be at least 1");
        }
        Ok(())
    }
}

/// The tests of one wave, as the driver planned them.
#[derive(Debug, Serialize, Deserialize)]
pub struct Wave {
    /// 1 for the first wave, then counting up.
    pub wave: usize,
    pub tasks: Vec<PlannedTest>,
}

/// One task's result: the checkpoint key and the outcome that goes under it.
#[derive(Debug, Serialize, Deserialize)]
struct Record {
    key: String,
    outcome: Outcome,
}

const WAVE: &str = "wave.json";
/// The number of tasks of the pending wave, for the driver script's `--array`.
const COUNT: &str = "wave.count";
const RECORDS: &str = "records";

/// The pending wave in `dir`, if any.
pub fn pending(dir: &Path) -> Result<Option<Wave>> {
    let p = dir.join(WAVE);
    if !p.exists() {
        return Ok(None);
    }
    crate::io::read_json(&p).map(Some)
}

/// Put every record in `dir/records` that the checkpoint lacks into it; how many were new.
pub fn gather(dir: &Path, store: &Store) -> Result<usize> {
    let rec_dir = dir.join(RECORDS);
    if !rec_dir.exists() {
        return Ok(0);
    }
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&rec_dir)
        .with_context(|| format!("reading {}", rec_dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    let mut new = Vec::new();
    for p in paths {
        let r: Record = crate::io::read_json(&p)
            .with_context(|| format!("a task's record; delete {} to rerun it", p.display()))?;
        if store.get(&r.key).is_none() {
            new.push((r.key, r.outcome));
        }
    }
    let n = new.len();
    store.put_all(new)?;
    Ok(n)
}

/// After a plan-only run that missed `planned`: write them as the next wave (or, with none
/// missing, remove the wave files). Returns the wave written.
pub fn write_wave(dir: &Path, planned: Vec<PlannedTest>) -> Result<Option<usize>> {
    let last = pending(dir)?.map_or(0, |w| w.wave);
    if planned.is_empty() {
        remove_files(&[dir.join(WAVE), dir.join(COUNT)])?;
        return Ok(None);
    }
    let n = planned.len();
    let wave = Wave {
        wave: last + 1,
        tasks: planned,
    };
    // the count first: a driver script that sees the wave reads a count that matches it
    crate::io::write_store_entry(&dir.join(COUNT), format!("{n}\n").as_bytes())?;
    crate::io::write_store_json(&dir.join(WAVE), &wave)?;
    Ok(Some(wave.wave))
}

fn remove_files(paths: &[PathBuf]) -> Result<()> {
    for p in paths.iter().filter(|p| p.exists()) {
        std::fs::remove_file(p).with_context(|| format!("removing {}", p.display()))?;
    }
    Ok(())
}

/// `--fresh` with `--emit-slurm`: the checkpoint, the records and the pending wave go, so
/// that the first driver step starts over.
pub fn forget(dir: &Path, checkpoint: &Path) -> Result<()> {
    remove_files(&[checkpoint.to_path_buf(), dir.join(WAVE), dir.join(COUNT)])?;
    let rec = dir.join(RECORDS);
    if rec.exists() {
        std::fs::remove_dir_all(&rec).with_context(|| format!("removing {}", rec.display()))?;
    }
    Ok(())
}

/// Run task `i` of the wave in `dir` on `lab` and store its record. The key is computed
/// again: a task run with other arguments or another build than the driver's is refused.
pub fn run_task(dir: &Path, i: usize, lab: &dyn VirtualLab) -> Result<()> {
    let Some(w) = pending(dir)? else {
        bail!(
            "{}: no wave is pending (the driver job writes it)",
            dir.join(WAVE).display()
        );
    };
    let Some(t) = w.tasks.get(i) else {
        bail!("--task {i}: wave {} has {} tasks", w.wave, w.tasks.len());
    };
    let k = key(&t.params, &t.test, t.seed, &lab.fingerprint());
    if k != t.key {
        bail!(
            "task {i} of wave {}: its inputs differ from the driver's (other arguments, lab file or rockfit build); run submit.sh again to plan the wave afresh",
            w.wave
        );
    }
    let outcome = lab.run(&t.params, &t.test, t.seed).with_context(|| {
        format!(
            "task {i} of wave {}: virtual {} test (seed {})",
            w.wave,
            t.test.label(),
            t.seed
        )
    })?;
    let path = dir.join(RECORDS).join(format!("{}_{i}.json", w.wave));
    crate::io::write_store_json(&path, &Record { key: k, outcome })
}

/// Write the driver (`<command>.sbatch`), the test array and submit.sh into `dir` for
/// `rockfit <command>` (posterior, calibrate). `out` holds the logs.
pub fn emit(c: &SlurmOptions, dir: &Path, out: &Path, command: &str) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let here = std::path::absolute(dir)?;
    let cwd = std::env::current_dir().context("current folder")?;
    let exe = std::env::current_exe().context("path of the rockfit executable")?;
    let logs = std::path::absolute(out)?.join("logs");
    let head = c.resources.head(&cwd);
    let gen = format!(
        "# Written by `rockfit {command} ... --emit-slurm {}`; regenerate rather than edit.",
        dir.display()
    );
    let rockfit = format!("ROCKFIT=\"${{ROCKFIT:-{}}}\"", exe.display());
    let args = sh_line(&without_options(
        &own_args(command),
        &["--emit-slurm", "--threads", "--wave", "--task"],
        &["--fresh"],
    ));
    let run = format!(
        "\"$ROCKFIT\" {command} {args} --wave {} --threads \"${{SLURM_CPUS_PER_TASK:-1}}\"",
        sh(&here.display().to_string())
    );
    let throttle = c.slurm_throttle.map_or(String::new(), |m| format!("%{m}"));
    let q = |name: &str| sh(&here.join(name).display().to_string());
    let driver = format!(
        "#!/bin/bash\n{gen}\n# One driver step: gather the records, then submit the next wave and this step after it, or write the report.\n#SBATCH --job-name=rockfit-{command}\n#SBATCH --output={logs}/{command}.%j.log\n{head}set -eu\n{rockfit}\n{run}\nif [ -f {wave} ]; then\n    n=\"$(cat {count})\"\n    job=\"$(sbatch --parsable --array=0-$((n - 1)){throttle} {tests})\"\n    echo \"wave of $n tests: job ${{job%%;*}}\"\n    next=\"$(sbatch --parsable --dependency=afterok:${{job%%;*}} {driver})\"\n    echo \"next driver step: job ${{next%%;*}}\"\nfi\n",
        logs = logs.display(),
        wave = q(WAVE),
        count = q(COUNT),
        tests = q("tests.sbatch"),
        driver = q(&format!("{command}.sbatch")),
    );
    let tests = format!(
        "#!/bin/bash\n{gen}\n# One virtual test of the pending wave per array task (the driver gives --array).\n#SBATCH --job-name=rockfit-{command}-tests\n#SBATCH --output={logs}/test-%a.%A.log\n{head}set -eu\n{rockfit}\nexec {run} --task \"$SLURM_ARRAY_TASK_ID\"\n",
        logs = logs.display()
    );
    let submit = format!(
        "#!/usr/bin/env bash\n{gen}\n# Start rockfit {command}: the first driver step plans the first wave. After a failed task, run this again: finished tests are kept.\nset -euo pipefail\nmkdir -p {logs}\njob=\"$(sbatch --parsable {driver})\"\necho \"{command} driver: job ${{job%%;*}}\"\n",
        logs = sh(&logs.display().to_string()),
        driver = q(&format!("{command}.sbatch")),
    );
    write_scripts(
        dir,
        &[
            (&format!("{command}.sbatch"), driver),
            ("tests.sbatch", tests),
            ("submit.sh", submit),
        ],
    )
}

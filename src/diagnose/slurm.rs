//! The diagnosis on a cluster: the nominated candidates' full calibrations as a Slurm job
//! array (one `rockfit calibrate` per task, into the folder and checkpoint the local refit
//! uses), then the diagnosis again as a job after them, resuming from those checkpoints.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use crate::campaign::slurm::{own_args, sh_line, without_options, write_scripts, SlurmResources};

/// Cluster options of `rockfit diagnose`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlurmOptions {
    /// Write the candidates' calibrations as a Slurm job array into DIR (candidates.sbatch,
    /// diagnose.sbatch, submit.sh) instead of running them here, after the comparison; the
    /// diagnosis job then scores them from their checkpoints. No report is written now.
    pub emit_slurm: Option<PathBuf>,
    pub resources: SlurmResources,
}

impl SlurmOptions {
    /// The script options need `--emit-slurm` (the command line refuses the same first).
    pub fn validate(&self) -> Result<()> {
        if self.emit_slurm.is_none() {
            if let Some(name) = self.resources.first_set() {
                bail!("{name} applies only with --emit-slurm");
            }
        }
        Ok(())
    }
}

/// Write the job array of `jobs` ((candidate id, `rockfit calibrate` arguments)) into `dir`.
pub fn emit(
    c: &SlurmOptions,
    dir: &Path,
    out: &Path,
    jobs: &[(String, Vec<String>)],
) -> Result<()> {
    if jobs.is_empty() {
        bail!("no candidate needs a calibration: run the diagnosis without --emit-slurm");
    }
    if c.resources.slurm_cpus == 0 {
        bail!("--slurm-cpus must be at least 1");
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let cwd = std::env::current_dir().context("current folder")?;
    let exe = std::env::current_exe().context("path of the rockfit executable")?;
    let logs = std::path::absolute(out)?.join("logs");
    let head = c.resources.head(&cwd);
    let gen = format!(
        "# Written by `rockfit diagnose ... --emit-slurm {}`; regenerate rather than edit.",
        dir.display()
    );
    let rockfit = format!("ROCKFIT=\"${{ROCKFIT:-{}}}\"", exe.display());
    let threads = "--threads \"${SLURM_CPUS_PER_TASK:-1}\"";
    let mut cases = String::new();
    for (i, (id, argv)) in jobs.iter().enumerate() {
        let line = sh_line(argv);
        let _ = writeln!(
            cases,
            "    {i}) exec \"$ROCKFIT\" calibrate {line} {threads} ;;  # {id}"
        );
    }
    let candidates = format!(
        "#!/bin/bash\n{gen}\n# One candidate's full calibration per array task, into the folder the diagnosis reads.\n#SBATCH --job-name=rockfit-candidates\n#SBATCH --array=0-{last}\n#SBATCH --output={logs}/candidate-%a.%A.log\n{head}set -eu\n{rockfit}\ncase \"$SLURM_ARRAY_TASK_ID\" in\n{cases}    *) echo \"no candidate task $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n",
        last = jobs.len() - 1,
        logs = logs.display()
    );
    // the diagnosis job reruns this one's arguments less the cluster ones and `--threads`
    // (the job's own CPUs)
    let dargs = sh_line(&without_options(
        &own_args("diagnose"),
        &["--emit-slurm", "--threads"],
        &[],
    ));
    let diagnose = format!(
        "#!/bin/bash\n{gen}\n# The diagnosis again: the comparison and the candidates' calibrations come from their checkpoints.\n#SBATCH --job-name=rockfit-diagnose\n#SBATCH --output={logs}/diagnose.%j.log\n{head}set -eu\n{rockfit}\nexec \"$ROCKFIT\" diagnose {dargs} {threads}\n",
        logs = logs.display()
    );
    let submit = format!(
        "#!/usr/bin/env bash\n{gen}\n# Submit the {n} candidate calibration(s), then the diagnosis after them.\nset -euo pipefail\nhere=\"$(cd \"$(dirname \"$0\")\" && pwd)\"\nmkdir -p {logs}\njob=\"$(sbatch --parsable \"$here/candidates.sbatch\")\"\necho \"candidates: job ${{job%%;*}}\"\nafter=\"$(sbatch --parsable --dependency=afterok:${{job%%;*}} \"$here/diagnose.sbatch\")\"\necho \"diagnosis: job ${{after%%;*}}\"\n",
        n = jobs.len(),
        logs = logs.display()
    );
    write_scripts(
        dir,
        &[
            ("candidates.sbatch", candidates),
            ("diagnose.sbatch", diagnose),
            ("submit.sh", submit),
        ],
    )
}

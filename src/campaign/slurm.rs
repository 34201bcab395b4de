//! Campaigns and studies on a cluster: the run's tests as a numbered task list, one test per
//! `--task I` (its record written atomically into the shared `runs/` store), `--collect`
//! building the report from stored records only, and the Slurm job-array scripts around them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde_json::json;

use super::campaign::{state_jobs, CampaignOptions};
use super::runner::{
    job_key, key_diff, key_inputs, load, load_failure, record_path, run_jobs_soft, Job,
    RunnerOptions, TestRecord,
};
use super::schedule::{check_ucs, Schedule};
use crate::params::MicroParams;

/// Cluster options of `rockfit campaign`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClusterOptions {
    /// Write a Slurm job array of this run into DIR (tasks.json, campaign.sbatch,
    /// collect.sbatch, submit.sh) and exit; nothing is computed.
    pub emit_slurm: Option<PathBuf>,
    /// Run only test I (0-based) of the run's task list and store its record; no report.
    pub task: Option<usize>,
    /// Build strengths.csv, the fits and the report from stored records only; lists missing
    /// and failed tasks (with their log lines) and fails if any record is missing or stale.
    pub collect: bool,
    /// Print the tasks without a valid stored record as a Slurm array list (e.g. `3,7-9`).
    pub list_missing: bool,
    pub resources: SlurmResources,
    /// At most this many array tasks at once (`--array=0-(N-1)%M`; default: all).
    pub slurm_throttle: Option<usize>,
}

/// What each job of the emitted scripts asks of the cluster (part of the cluster
/// options of `campaign` and `diagnose`; every one needs `--emit-slurm`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SlurmResources {
    /// Slurm partition (default: the cluster's default partition).
    pub slurm_partition: Option<String>,
    /// Slurm account to charge (default: the user's default account).
    pub slurm_account: Option<String>,
    /// Time limit of one task (a test, or a candidate's calibration), e.g. `02:00:00`
    /// (default: the partition's).
    pub slurm_time: Option<String>,
    /// Memory of one task, e.g. `4G` (default: the partition's).
    pub slurm_mem: Option<String>,
    /// CPUs (threads) of one task.
    pub slurm_cpus: usize,
}

/// A Slurm time limit in one of sbatch's formats: `M`, `M:S`, `H:M:S`, `D-H`, `D-H:M`,
/// `D-H:M:S`, or `UNLIMITED`/`INFINITE` (`2h` or `90min` is not one of them).
pub fn slurm_time(s: &str) -> Result<String, String> {
    let num = |x: &str| !x.is_empty() && x.len() <= 6 && x.bytes().all(|b| b.is_ascii_digit());
    let (days, rest) = match s.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, s),
    };
    let parts: Vec<&str> = rest.split(':').collect();
    let nonzero = |x: &str| x.bytes().any(|b| b != b'0');
    let ok = matches!(s, "UNLIMITED" | "INFINITE" | "unlimited" | "infinite")
        || (days.map_or(true, num)
            && parts.len() <= 3
            && parts.iter().all(|p| num(p))
            && (days.is_some_and(nonzero) || parts.iter().any(|p| nonzero(p))));
    if ok {
        Ok(s.to_string())
    } else {
        Err(format!(
            "`{s}` is no Slurm time: use minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS (e.g. 02:00:00 for two hours)"
        ))
    }
}

/// A Slurm memory size: a positive whole number with an optional unit K, M, G or T
/// (megabytes without one), as sbatch `--mem` takes it (`4 GB` or `4.5G` is not).
pub fn slurm_mem(s: &str) -> Result<String, String> {
    let digits = s.trim_end_matches(['K', 'M', 'G', 'T', 'k', 'm', 'g', 't']);
    let unit_len = s.len() - digits.len();
    let ok = unit_len <= 1
        && !digits.is_empty()
        && digits.bytes().all(|b| b.is_ascii_digit())
        && digits.bytes().any(|b| b != b'0');
    if ok {
        Ok(s.to_string())
    } else {
        Err(format!(
            "`{s}` is no Slurm memory size: a whole number with an optional unit K, M, G or T and no space (e.g. 4G, 500M)"
        ))
    }
}

impl Default for SlurmResources {
    /// Nothing asked of the cluster but one CPU per task (`--slurm-cpus`' default).
    fn default() -> Self {
        SlurmResources {
            slurm_partition: None,
            slurm_account: None,
            slurm_time: None,
            slurm_mem: None,
            slurm_cpus: 1,
        }
    }
}

impl SlurmResources {
    /// The `#SBATCH` lines every script of a run shares: partition, account, time and memory
    /// where given, then the CPUs per task and the working folder `cwd`.
    pub(crate) fn head(&self, cwd: &Path) -> String {
        let mut head = String::new();
        for (opt, v) in [
            ("partition", &self.slurm_partition),
            ("account", &self.slurm_account),
            ("time", &self.slurm_time),
            ("mem", &self.slurm_mem),
        ] {
            if let Some(v) = v {
                let _ = writeln!(head, "#SBATCH --{opt}={v}");
            }
        }
        let _ = writeln!(head, "#SBATCH --cpus-per-task={}", self.slurm_cpus);
        let _ = writeln!(head, "#SBATCH --chdir={}", cwd.display());
        head
    }
}

impl SlurmResources {
    /// The first resource option set away from its default, for "needs --emit-slurm".
    pub(crate) fn first_set(&self) -> Option<&'static str> {
        let d = SlurmResources::default();
        [
            (self.slurm_partition.is_some(), "--slurm-partition"),
            (self.slurm_account.is_some(), "--slurm-account"),
            (self.slurm_time.is_some(), "--slurm-time"),
            (self.slurm_mem.is_some(), "--slurm-mem"),
            (self.slurm_cpus != d.slurm_cpus, "--slurm-cpus"),
        ]
        .into_iter()
        .find_map(|(set, name)| set.then_some(name))
    }
}

impl ClusterOptions {
    pub(crate) fn active(&self) -> bool {
        self.emit_slurm.is_some() || self.task.is_some() || self.collect || self.list_missing
    }

    /// The modes exclude each other and the script options need `--emit-slurm` (the command
    /// line refuses the same in its own words first).
    pub fn validate(&self) -> Result<()> {
        let modes: Vec<&str> = [
            (self.emit_slurm.is_some(), "--emit-slurm"),
            (self.task.is_some(), "--task"),
            (self.collect, "--collect"),
            (self.list_missing, "--list-missing"),
        ]
        .into_iter()
        .filter_map(|(set, name)| set.then_some(name))
        .collect();
        if let [a, b, ..] = modes[..] {
            bail!("{a} cannot be used with {b}");
        }
        if self.emit_slurm.is_none() {
            let throttle = self.slurm_throttle.map(|_| "--slurm-throttle");
            if let Some(name) = self.resources.first_set().or(throttle) {
                bail!("{name} applies only with --emit-slurm");
            }
        }
        Ok(())
    }
}

/// The tests of one run in task order, with the store their records go to.
pub struct TaskList {
    pub name: String,
    pub jobs: Vec<Job>,
    pub runner: RunnerOptions,
}

impl TaskList {
    fn store(&self) -> &Path {
        self.runner
            .checkpoint_dir
            .as_deref()
            .expect("cluster runs have a store")
    }
    fn key(&self, i: usize) -> String {
        job_key(&self.jobs[i], &self.runner.run)
    }
}

/// The task list of a campaign: every state on every seed. A schedule in fractions of the UCS
/// needs `--ucs-mpa`, since the states (and so the tasks) depend on it.
pub fn campaign_tasks(
    params: &MicroParams,
    schedule: &Schedule,
    opts: &CampaignOptions,
    runner: &RunnerOptions,
) -> Result<TaskList> {
    let k = if schedule.needs_ucs() {
        let u = opts.ucs_mpa.with_context(|| {
            format!(
                "schedule {} is in fractions of the UCS: its cluster task list needs the UCS up front; pass --ucs-mpa (e.g. the mean of `rockfit simulate ucs --seeds N`)",
                schedule.name
            )
        })?;
        check_ucs(u)?;
        u
    } else {
        1.0
    };
    Ok(TaskList {
        name: schedule.name.clone(),
        jobs: state_jobs(params, schedule, opts, k),
        runner: runner.clone(),
    })
}

/// The task list of a parameter study: value × test × seed.
pub fn study_tasks(
    spec: &super::sweeps::StudySpec,
    base: &MicroParams,
    resolution: Option<f64>,
    runner: &RunnerOptions,
) -> Result<TaskList> {
    Ok(TaskList {
        name: spec.name.clone(),
        jobs: super::sweeps::study_jobs(spec, base, resolution)?.0,
        runner: runner.clone(),
    })
}

/// Handle the cluster options. Returns true when the command is done (`--emit-slurm`,
/// `--task`, `--list-missing`); with `--collect` it checks the store, switches `runner` to
/// stored records only and returns false, so the normal report code runs on the store.
pub fn intercept(
    c: &ClusterOptions,
    tasks: impl FnOnce(&RunnerOptions) -> Result<TaskList>,
    runner: &mut RunnerOptions,
    out: &Path,
) -> Result<bool> {
    if !c.active() {
        return Ok(false);
    }
    let t = tasks(runner)?;
    if let Some(dir) = &c.emit_slurm {
        emit(c, &t, out, dir)?;
        return Ok(true);
    }
    if let Some(i) = c.task {
        run_task(&t, i)?;
        return Ok(true);
    }
    let st = statuses(&t);
    if c.list_missing {
        let idx: Vec<usize> = (0..st.len()).filter(|&i| st[i].missing()).collect();
        println!("{}", array_list(&idx));
        return Ok(true);
    }
    collect_check(&t, &st, out)?;
    runner.stored_only = true;
    Ok(false)
}

/// What the store holds for one task.
enum Status {
    Stored,
    Failed(String),
    Missing,
    /// A record of other inputs: where its key differs.
    Stale(Vec<String>),
    Unreadable(String),
}

impl Status {
    /// No valid outcome stored (a failure is an outcome: the same inputs fail again).
    fn missing(&self) -> bool {
        matches!(
            self,
            Status::Missing | Status::Stale(_) | Status::Unreadable(_)
        )
    }
}

fn statuses(t: &TaskList) -> Vec<Status> {
    (0..t.jobs.len())
        .map(|i| {
            let (job, key) = (&t.jobs[i], t.key(i));
            if load(t.store(), job, &key).is_some() {
                return Status::Stored;
            }
            if let Some(e) = load_failure(t.store(), job, &key) {
                return Status::Failed(e);
            }
            let p = record_path(t.store(), &job.label);
            match std::fs::read_to_string(&p) {
                Err(_) => Status::Missing,
                Ok(text) => match serde_json::from_str::<TestRecord>(&text) {
                    Ok(r) => Status::Stale(key_diff(&r.key, &key)),
                    Err(e) => Status::Unreadable(format!("{}: {e}", p.display())),
                },
            }
        })
        .collect()
}

/// `[0, 1, 2, 5, 7, 8]` → `0-2,5,7-8` (a Slurm `--array` list).
fn array_list(idx: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut k = 0;
    while k < idx.len() {
        let mut e = k;
        while e + 1 < idx.len() && idx[e + 1] == idx[e] + 1 {
            e += 1;
        }
        parts.push(if e == k {
            idx[k].to_string()
        } else {
            format!("{}-{}", idx[k], idx[e])
        });
        k = e + 1;
    }
    parts.join(",")
}

fn run_task(t: &TaskList, i: usize) -> Result<()> {
    let n = t.jobs.len();
    if i >= n {
        bail!("--task {i}: {} has {n} tasks (0 to {})", t.name, n - 1);
    }
    let job = &t.jobs[i];
    let (res, counts) = run_jobs_soft(std::slice::from_ref(job), &t.runner)?;
    let path = record_path(t.store(), &job.label);
    match res.into_iter().next().expect("one job") {
        Ok(_) if counts.reused == 1 => eprintln!(
            "task {i}/{n} {}: already stored in {}; nothing computed",
            job.label,
            path.display()
        ),
        Ok(r) => eprintln!(
            "task {i}/{n} {}: peak {:.4} MPa, {} steps, {:.1} s; stored in {}",
            job.label,
            r.peak_mpa,
            r.steps,
            r.wall_time_s,
            path.display()
        ),
        Err(e) => bail!(
            "task {i}/{n} {}: test failed (stored as failed): {e}",
            job.label
        ),
    }
    Ok(())
}

/// The newest log of task `i` under `<out>/logs/` (`task-I.log` or `task-I.<job>.log`) and
/// its last lines.
fn log_tail(out: &Path, i: usize) -> Option<(PathBuf, Vec<String>)> {
    let newest = std::fs::read_dir(out.join("logs"))
        .ok()?
        .flatten()
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n == format!("task-{i}.log")
                || (n.starts_with(&format!("task-{i}.")) && n.ends_with(".log"))
        })
        .max_by_key(|e| e.metadata().and_then(|m| m.modified()).ok())?
        .path();
    let text = std::fs::read_to_string(&newest).ok()?;
    let lines: Vec<String> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(String::from)
        .collect();
    let tail = lines[lines.len().saturating_sub(4)..].to_vec();
    Some((newest, tail))
}

fn collect_check(t: &TaskList, st: &[Status], out: &Path) -> Result<()> {
    let n = st.len();
    let count = |f: fn(&Status) -> bool| st.iter().filter(|s| f(s)).count();
    let stored = count(|s| matches!(s, Status::Stored));
    let failed = count(|s| matches!(s, Status::Failed(_)));
    let bad = count(Status::missing);
    eprintln!(
        "collect {}: {n} tasks: {stored} stored, {failed} failed, {bad} without a valid record",
        t.name
    );
    // The first 20 in detail: enough to see the pattern of a mass failure.
    let shown = st
        .iter()
        .enumerate()
        .filter(|(_, s)| !matches!(s, Status::Stored));
    for (k, (i, s)) in shown.enumerate() {
        if k == 20 {
            eprintln!("  … and {} more", n - stored - 20);
            break;
        }
        let what = match s {
            Status::Stored => unreachable!(),
            Status::Failed(e) => format!("failed (left out of its mean): {e}"),
            Status::Missing => "missing (never finished: killed, cancelled, or not run)".into(),
            Status::Stale(d) => format!(
                "refused: its record was made with other inputs (stored → now): {}",
                d.join("; ")
            ),
            Status::Unreadable(e) => format!("refused: unreadable record {e}"),
        };
        let mut msg = format!("  task {i} {}: {what}", t.jobs[i].label);
        if !matches!(s, Status::Stale(_)) {
            match log_tail(out, i) {
                Some((p, lines)) => {
                    let _ = write!(msg, "\n    log {}:", p.display());
                    for l in lines {
                        let _ = write!(msg, "\n      {l}");
                    }
                }
                None => {
                    let _ = write!(
                        msg,
                        "\n    no log of task {i} under {} (a task cancelled before it started has none)",
                        out.join("logs").display()
                    );
                }
            }
        }
        eprintln!("{msg}");
    }
    if bad > 0 {
        let idx: Vec<usize> = (0..n).filter(|&i| st[i].missing()).collect();
        bail!(
            "collect {}: {bad} of {n} tasks have no valid record ({}); nothing written. Run them (`submit.sh --missing`, or `rockfit campaign ... --task I`) and collect again",
            t.name,
            array_list(&idx)
        );
    }
    Ok(())
}

/// Quote one word for a POSIX shell.
pub(crate) fn sh(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_./=:,+-@%".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// Write each (file name, text) of a run's scripts into `dir`, executable.
pub(crate) fn write_scripts(dir: &Path, scripts: &[(&str, String)]) -> Result<()> {
    for (name, text) in scripts {
        let p = dir.join(name);
        crate::io::write_atomic(&p, text.as_bytes())?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755))?;
        }
    }
    Ok(())
}

/// `args` quoted for the shell (`sh`) and joined by spaces: a command line of a script.
pub(crate) fn sh_line(args: &[String]) -> String {
    args.iter().map(|a| sh(a)).collect::<Vec<_>>().join(" ")
}

/// The arguments of `rockfit <subcommand>` as given: those after the subcommand (global
/// flags such as --quiet may stand before it).
pub(crate) fn own_args(subcommand: &str) -> Vec<String> {
    std::env::args()
        .skip(1)
        .skip_while(|a| a != subcommand)
        .skip(1)
        .collect()
}

/// `raw` less the options `valued` (with their value, `--x v` or `--x=v`), every
/// `--slurm-*` option (valued) and the flags `flags`: what a job of the emitted scripts reruns.
pub(crate) fn without_options(raw: &[String], valued: &[&str], flags: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    let mut it = raw.iter();
    while let Some(a) = it.next() {
        let name = a.split('=').next().unwrap_or(a);
        if valued.contains(&name) || name.starts_with("--slurm-") {
            if !a.contains('=') {
                it.next();
            }
            continue;
        }
        if flags.contains(&name) {
            continue;
        }
        out.push(a.clone());
    }
    out
}

/// The user's campaign arguments without the cluster options and `--threads` (tasks get
/// theirs from Slurm); `--params` made explicit, so that a calibration finishing later does
/// not change the inputs of tasks still queued.
fn task_args(raw: &[String]) -> Vec<String> {
    let mut out = without_options(
        raw,
        &["--emit-slurm", "--threads", "--task"],
        &["--collect", "--list-missing"],
    );
    if !out
        .iter()
        .any(|a| a == "--params" || a.starts_with("--params="))
    {
        let p = if Path::new(super::CALIBRATED_PARAMS).exists() {
            super::CALIBRATED_PARAMS
        } else {
            "table4"
        };
        out.extend(["--params".to_string(), p.to_string()]);
    }
    out
}

fn emit(c: &ClusterOptions, t: &TaskList, out: &Path, dir: &Path) -> Result<()> {
    let n = t.jobs.len();
    if n == 0 {
        bail!("{}: no tasks", t.name);
    }
    if c.resources.slurm_cpus == 0 || c.slurm_throttle == Some(0) {
        bail!("--slurm-cpus and --slurm-throttle must be at least 1");
    }
    let cwd = std::env::current_dir().context("current folder")?;
    let exe = std::env::current_exe().context("path of the rockfit executable")?;
    let out_abs = std::path::absolute(out)?;
    let logs = out_abs.join("logs");
    let args = task_args(&own_args("campaign"));
    let argline = sh_line(&args);
    let store = std::path::absolute(t.store())?;
    let tasks: Vec<serde_json::Value> = (0..n)
        .map(|i| {
            let key = t.key(i);
            json!({
                "index": i,
                "label": t.jobs[i].label,
                "record": record_path(&store, &t.jobs[i].label),
                "inputs": key_inputs(&key),
                "key": key,
            })
        })
        .collect();
    crate::io::write_json(
        &dir.join("tasks.json"),
        &json!({
            "name": t.name,
            "n_tasks": n,
            "chdir": cwd,
            "rockfit": exe,
            "args": args,
            "tasks": tasks,
        }),
    )?;
    let throttle = c.slurm_throttle.unwrap_or(n);
    let head = c.resources.head(&cwd);
    let run = format!(
        "ROCKFIT=\"${{ROCKFIT:-{}}}\"\nexec \"$ROCKFIT\" campaign {argline} --threads \"${{SLURM_CPUS_PER_TASK:-1}}\"",
        exe.display()
    );
    let gen = format!(
        "# Written by `rockfit campaign ... --emit-slurm {}`; regenerate rather than edit.",
        dir.display()
    );
    let campaign = format!(
        "#!/bin/bash\n{gen}\n# One virtual test per array task; its record goes atomically into {store}.\n#SBATCH --job-name=rockfit-{name}\n#SBATCH --array=0-{last}%{throttle}\n#SBATCH --output={logs}/task-%a.%A.log\n{head}set -eu\n{run} --task \"$SLURM_ARRAY_TASK_ID\"\n",
        store = store.display(),
        name = t.name,
        last = n - 1,
        logs = logs.display(),
    );
    let collect = format!(
        "#!/bin/bash\n{gen}\n# Strengths, fits and report from the stored records only; fails listing missing tasks.\n#SBATCH --job-name=rockfit-{name}-collect\n#SBATCH --output={logs}/collect.%j.log\n{head}set -eu\n{run} --collect\n",
        name = t.name,
        logs = logs.display(),
    );
    let submit = format!(
        r#"#!/usr/bin/env bash
{gen}
# usage: submit.sh            submit the {n}-task array and the collect job after it
#        submit.sh --missing  resubmit only the tasks without a valid record, then collect
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
ROCKFIT="${{ROCKFIT:-{exe}}}"
mkdir -p {logs}
array=(--array=0-{last}%{throttle})
if [ "${{1:-}}" = --missing ]; then
    missing="$(cd {cwd} && "$ROCKFIT" campaign {argline} --list-missing)"
    if [ -z "$missing" ]; then
        echo "no task is missing; submitting the collect job only"
        collect="$(sbatch --parsable "$here/collect.sbatch")"
        echo "collect job: ${{collect%%;*}}"
        exit 0
    fi
    array=(--array="$missing%{throttle}")
    echo "resubmitting tasks $missing"
elif [ -n "${{1:-}}" ]; then
    echo "usage: $0 [--missing]" >&2
    exit 2
fi
job="$(sbatch --parsable "${{array[@]}}" "$here/campaign.sbatch")"
job="${{job%%;*}}"
echo "array job: $job"
collect="$(sbatch --parsable --dependency=afterany:$job "$here/collect.sbatch")"
echo "collect job: ${{collect%%;*}}"
echo "logs: {logs}"
"#,
        exe = sh(&exe.display().to_string()),
        logs = sh(&logs.display().to_string()),
        cwd = sh(&cwd.display().to_string()),
        last = n - 1,
    );
    crate::io::write_atomic(&dir.join("campaign.sbatch"), campaign.as_bytes())?;
    crate::io::write_atomic(&dir.join("collect.sbatch"), collect.as_bytes())?;
    let sub = dir.join("submit.sh");
    crate::io::write_atomic(&sub, submit.as_bytes())?;
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&sub, std::fs::Permissions::from_mode(0o755))
        .with_context(|| format!("making {} executable", sub.display()))?;
    std::fs::create_dir_all(&logs).with_context(|| format!("creating {}", logs.display()))?;
    if n > 1000 {
        eprintln!("warning: {n} tasks exceed Slurm's default MaxArraySize (1001); ask your admins or split the run");
    }
    let d = dir.display();
    eprintln!(
        "{}: {n} tasks written to {d}/tasks.json\n  submit:   {d}/submit.sh            (array of {n}, at most {throttle} at once, then the collect job)\n  resubmit: {d}/submit.sh --missing  (only tasks without a valid record)\n  collect:  runs by itself after the array; report in {}",
        t.name,
        out_abs.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without the command line's parser the library refuses what it would: two modes at
    /// once, a script option without `--emit-slurm`.
    #[test]
    fn cluster_modes_exclude_each_other_and_script_options_need_emit() {
        assert!(ClusterOptions::default().validate().is_ok());
        let two = ClusterOptions {
            task: Some(3),
            collect: true,
            ..Default::default()
        };
        let e = two.validate().unwrap_err().to_string();
        assert_eq!(e, "--task cannot be used with --collect");
        let mut lone = ClusterOptions::default();
        lone.resources.slurm_mem = Some("4G".into());
        let e = lone.validate().unwrap_err().to_string();
        assert_eq!(e, "--slurm-mem applies only with --emit-slurm");
        lone.emit_slurm = Some("d".into());
        assert!(lone.validate().is_ok());
    }

    #[test]
    fn array_lists_compress_runs() {
        assert_eq!(array_list(&[]), "");
        assert_eq!(array_list(&[3]), "3");
        assert_eq!(array_list(&[0, 1, 2, 5, 7, 8]), "0-2,5,7-8");
    }

    #[test]
    fn task_args_drop_cluster_options_and_pin_params() {
        let raw: Vec<String> = [
            "--schedule",
            "s.json",
            "--emit-slurm",
            "d",
            "--slurm-time=1:00:00",
            "--slurm-cpus",
            "2",
            "--threads",
            "4",
            "--out",
            "o",
        ]
        .map(String::from)
        .to_vec();
        let a = task_args(&raw);
        assert_eq!(&a[..4], ["--schedule", "s.json", "--out", "o"]);
        assert_eq!(a[4], "--params");
        let raw: Vec<String> = ["--params=table4", "--collect"].map(String::from).to_vec();
        assert_eq!(task_args(&raw), ["--params=table4"]);
    }

    #[test]
    fn shell_quoting() {
        assert_eq!(sh("a/b.json"), "a/b.json");
        assert_eq!(sh("it's x"), r"'it'\''s x'");
        assert_eq!(sh(""), "''");
    }
}

#[cfg(test)]
mod format_tests {
    use super::{slurm_mem, slurm_time};

    /// sbatch's own formats pass; the ways people write hours and gigabytes do not.
    #[test]
    fn slurm_time_and_memory_in_sbatch_formats() {
        for ok in [
            "30",
            "30:00",
            "02:00:00",
            "1-0",
            "1-12",
            "1-12:30",
            "2-00:00:00",
            "UNLIMITED",
        ] {
            assert!(slurm_time(ok).is_ok(), "{ok}");
        }
        for bad in [
            "2h", "90min", "0", "00:00:00", "1:2:3:4", "", "-1", "1.5", "2 h",
        ] {
            assert!(slurm_time(bad).is_err(), "{bad}");
        }
        for ok in ["4000", "4G", "500M", "1T", "16g"] {
            assert!(slurm_mem(ok).is_ok(), "{ok}");
        }
        for bad in ["4 GB", "4GB", "4.5G", "0", "G", "", "-4G"] {
            assert!(slurm_mem(bad).is_err(), "{bad}");
        }
    }
}

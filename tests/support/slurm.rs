//! The local single-node Slurm of the cluster tests (`scripts/slurm-local.sh`): started if
//! not running (and stopped again on drop), commands against its configuration, job states.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// A running local test cluster, stopped on drop if this test started it.
pub struct Slurm {
    pub conf: PathBuf,
    started: bool,
}

impl Drop for Slurm {
    fn drop(&mut self) {
        if self.started {
            let o = Command::new(format!("{ROOT}/scripts/slurm-local.sh"))
                .arg("stop")
                .output();
            if let Ok(o) = o {
                eprintln!("{}", String::from_utf8_lossy(&o.stdout).trim());
            }
        }
    }
}

/// The local cluster, or why there is none.
pub fn slurm() -> Result<Slurm, String> {
    for b in [
        "sbatch",
        "scontrol",
        "scancel",
        "slurmctld",
        "slurmd",
        "munged",
    ] {
        let found = std::env::var_os("PATH")
            .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(b).exists()));
        if !found {
            return Err(format!(
                "{b} is not installed (apt-get install -y slurm-wlm munge; .ci/run does it)"
            ));
        }
    }
    let script = format!("{ROOT}/scripts/slurm-local.sh");
    let dir = std::env::var("ROCKFIT_SLURM_DIR").unwrap_or_else(|_| "/tmp/rockfit-slurm".into());
    let conf = PathBuf::from(dir).join("slurm.conf");
    let running = Command::new(&script)
        .arg("status")
        .output()
        .map_err(|e| format!("{script}: {e}"))?
        .status
        .success();
    if running {
        return Ok(Slurm {
            conf,
            started: false,
        });
    }
    let o = Command::new(&script)
        .arg("start")
        .output()
        .map_err(|e| format!("{script}: {e}"))?;
    // Stop whatever half-started, also on failure.
    let s = Slurm {
        conf,
        started: true,
    };
    if !o.status.success() {
        return Err(format!(
            "scripts/slurm-local.sh start failed: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        ));
    }
    Ok(s)
}

pub fn sh(cmd: &mut Command, conf: &Path) -> String {
    let o = cmd.env("SLURM_CONF", conf).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{cmd:?}: {out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

pub fn job_id(text: &str, what: &str) -> String {
    text.lines()
        .find_map(|l| l.strip_prefix(what))
        .unwrap_or_else(|| panic!("no `{what}` in {text}"))
        .trim()
        .to_string()
}

/// Wait for a job to end; its final state.
pub fn wait(job: &str, conf: &Path, logs: &Path) -> String {
    let t0 = Instant::now();
    loop {
        let o = sh(
            Command::new("scontrol").args(["show", "job", job, "-o"]),
            conf,
        );
        let state = o
            .split_whitespace()
            .find_map(|w| w.strip_prefix("JobState="))
            .unwrap_or("?")
            .to_string();
        if !["PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "?"].contains(&state.as_str()) {
            return state;
        }
        if t0.elapsed() > Duration::from_secs(300) {
            let q = sh(&mut Command::new("squeue"), conf);
            panic!(
                "job {job} still {state} after 300 s; squeue:\n{q}\nlogs: {:?}",
                std::fs::read_dir(logs)
                    .map(|d| d.flatten().map(|e| e.file_name()).collect::<Vec<_>>())
                    .unwrap_or_default()
            );
        }
        std::thread::sleep(Duration::from_millis(500));
    }
}

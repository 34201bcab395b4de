//! `rockfit posterior --emit-slurm` (issue 44): the posterior as waves of Slurm array tasks
//! (the calibrated point and the design, the refinement, the verification), each driven by a
//! driver job that submits the next wave and itself after it. A tiny GAA posterior runs
//! through a real single-node Slurm (`scripts/slurm-local.sh`; fails in CI without one,
//! skips loudly elsewhere) with one task cancelled: the chain stops, `submit.sh` again runs
//! only that test and goes on, and a local rerun in the folder computes nothing and draws
//! the same samples; without Slurm, a driver step plans the first wave and a task run with other
//! arguments than the driver's is refused.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use support::slurm::{sh, slurm};

const BIN: &str = env!("CARGO_BIN_EXE_rockfit");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// A 5-knob posterior on GAA at its smallest: L/Dmin 5, 1 seed, 7 design points (knobs + 2),
/// 1 refinement point, 1 verified draw: 10 evaluations of UCS, 3 triaxials and a disc.
fn posterior_args(out: &Path) -> Vec<String> {
    let mut a: Vec<String> = vec!["posterior".into()];
    for (k, v) in [
        ("--lab", format!("{ROOT}/lab_data/gaa.csv")),
        (
            "--params",
            format!("{ROOT}/reports/calibration/gaa/params.json"),
        ),
        ("--resolution", "5".into()),
        ("--seeds", "1".into()),
        ("--design", "7".into()),
        ("--refine", "1".into()),
        ("--verify", "1".into()),
        ("--walkers", "12".into()),
        ("--steps", "200".into()),
        ("--burn", "100".into()),
        ("--out", out.display().to_string()),
    ] {
        a.extend([k.to_string(), v]);
    }
    a
}

fn rockfit(dir: &Path, args: &[String], extra: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(dir)
        .args(args)
        .args(extra)
        .env("CI", "true") // no progress bars
        .output()
        .unwrap()
}

fn ok(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "failed: {err}");
    err + &String::from_utf8_lossy(&o.stdout)
}

fn fails(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "should have failed: {err}");
    err
}

/// The log files of `dir` by name, with their text.
fn logs(dir: &Path) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| {
                    (
                        e.file_name().to_string_lossy().into_owned(),
                        std::fs::read_to_string(e.path()).unwrap_or_default(),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn a_driver_step_plans_the_first_wave_and_a_stray_task_is_refused() {
    let dir = support::tmp("post-wave");
    let out: PathBuf = dir.join("out");
    let jobs = dir.join("jobs");
    let args = posterior_args(&out);
    let j = jobs.display().to_string();
    let e = ok(&rockfit(&dir, &args, &["--emit-slurm", &j]));
    assert!(e.contains("submit.sh"), "{e}");
    for f in ["posterior.sbatch", "tests.sbatch", "submit.sh"] {
        assert!(jobs.join(f).exists(), "{f} missing");
    }
    let driver = std::fs::read_to_string(jobs.join("posterior.sbatch")).unwrap();
    let step = driver
        .lines()
        .find(|l| l.starts_with("\"$ROCKFIT\" posterior"))
        .unwrap_or_else(|| panic!("no driver step in {driver}"));
    assert!(
        step.contains(&format!("--wave {j}")) && !step.contains("--emit-slurm"),
        "{step}"
    );
    assert!(!out.join("checkpoint.json").exists(), "emitting computed");
    // the first driver step computes nothing: it lists the calibrated point's and the
    // design's 8 × 5 tests
    let s = ok(&rockfit(&dir, &args, &["--wave", &j]));
    assert!(s.contains("wave 1: 40 test(s)"), "{s}");
    let wave: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(jobs.join("wave.json")).unwrap()).unwrap();
    assert_eq!(wave["tasks"].as_array().unwrap().len(), 40);
    assert_eq!(
        std::fs::read_to_string(jobs.join("wave.count")).unwrap(),
        "40\n"
    );
    assert!(!out.join("posterior.json").exists());
    // a task under other arguments than the driver's would store a record under the wrong key
    let mut other = args.clone();
    let r = other.iter().position(|a| a == "--resolution").unwrap();
    other[r + 1] = "6".into();
    let e = fails(&rockfit(&dir, &other, &["--wave", &j, "--task", "0"]));
    assert!(e.contains("inputs differ from the driver's"), "{e}");
    let e = fails(&rockfit(&dir, &args, &["--wave", &j, "--task", "40"]));
    assert!(e.contains("wave 1 has 40 tasks"), "{e}");
    let e = fails(&rockfit(&dir, &args, &["--task", "0"]));
    assert!(e.contains("--wave"), "{e}");
    let e = fails(&rockfit(
        &dir,
        &args,
        &["--emit-slurm", &j, "--recovery", "2"],
    ));
    assert!(e.contains("--recovery runs on this machine only"), "{e}");
    let e = fails(&rockfit(&dir, &args, &["--slurm-time", "01:00:00"]));
    assert!(e.contains("--emit-slurm"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

/// The posterior jobs in the queue: (id, name, state, reason).
fn queued(conf: &Path) -> Vec<String> {
    sh(
        Command::new("squeue").args(["-h", "-o", "%i %j %T %r"]),
        conf,
    )
    .lines()
    .filter(|l| l.contains("rockfit-posterior"))
    .map(str::to_string)
    .collect()
}

/// Wait until no posterior job is queued (each driver queues the next before it ends), or
/// until one waits on a dependency that failed: then the queued jobs' lines.
fn wait_chain(conf: &Path, log_dir: &Path) -> Option<Vec<String>> {
    let t0 = Instant::now();
    loop {
        std::thread::sleep(Duration::from_secs(1));
        let q = queued(conf);
        if q.is_empty() {
            return None;
        }
        if q.iter().any(|l| l.contains("DependencyNeverSatisfied")) {
            return Some(q);
        }
        if t0.elapsed() > Duration::from_secs(900) {
            panic!(
                "posterior jobs after 900 s: {q:?}\nlogs: {:#?}",
                logs(log_dir)
            );
        }
    }
}

#[test]
#[ignore = "slow: 50 DEM tests through Slurm, about 2 min in release"]
fn the_posterior_through_slurm_equals_the_local_run() {
    let slurm = match slurm() {
        Ok(s) => s,
        Err(why) => {
            support::skip(
                "the_posterior_through_slurm_equals_the_local_run",
                &format!("no Slurm: {why}"),
            );
            return;
        }
    };
    let conf = slurm.conf.clone();
    let dir = support::tmp("post-slurm");
    let out = dir.join("out");
    let jobs = dir.join("jobs");
    let log_dir = out.join("logs");
    let args = posterior_args(&out);
    let j = jobs.display().to_string();
    ok(&rockfit(
        &dir,
        &args,
        &[
            "--emit-slurm",
            &j,
            "--slurm-time",
            "00:30:00",
            "--slurm-throttle",
            "2",
        ],
    ));
    let t0 = Instant::now();
    let sub = sh(&mut Command::new(jobs.join("submit.sh")), &conf);
    assert!(sub.contains("posterior driver: job"), "{sub}");
    // cancel the first wave's last task while it waits behind the throttle: the next driver
    // step then never starts
    let array = loop {
        let text: String = logs(&log_dir).into_iter().map(|(_, t)| t).collect();
        if let Some(id) = text
            .lines()
            .find_map(|l| l.strip_prefix("wave of 40 tests: job "))
        {
            break id.trim().to_string();
        }
        assert!(
            t0.elapsed() < Duration::from_secs(300),
            "no first wave: {:#?}",
            logs(&log_dir)
        );
        std::thread::sleep(Duration::from_millis(200));
    };
    sh(Command::new("scancel").arg(format!("{array}_39")), &conf);
    let stuck = wait_chain(&conf, &log_dir).expect("the chain went on past a cancelled task");
    for id in stuck.iter().filter_map(|l| l.split_whitespace().next()) {
        sh(Command::new("scancel").arg(id), &conf);
    }
    assert!(!out.join("posterior.json").exists());
    // submit again: the first step plans the one test that is missing, then the chain ends
    sh(&mut Command::new(jobs.join("submit.sh")), &conf);
    if let Some(q) = wait_chain(&conf, &log_dir) {
        panic!("stuck again: {q:?}\nlogs: {:#?}", logs(&log_dir));
    }
    let cluster_s = t0.elapsed().as_secs_f64();
    let all = logs(&log_dir);
    assert!(
        out.join("posterior.json").exists(),
        "no report; logs: {all:#?}"
    );
    // 39 + 1 tests of the first stage, 5 of the refinement, 5 of the verification; the
    // second submission's four driver steps beside the first one's
    let drivers: Vec<&(String, String)> = all
        .iter()
        .filter(|(n, _)| n.starts_with("posterior."))
        .collect();
    let tasks = all.iter().filter(|(n, _)| n.starts_with("test-")).count();
    assert_eq!((drivers.len(), tasks), (5, 50), "{all:#?}");
    let text: String = drivers.iter().map(|(_, t)| t.as_str()).collect();
    for w in [
        "wave 1: 40 test(s)",
        "wave 2: 1 test(s)",
        "wave 3: 5 test(s)",
        "wave 4: 5 test(s)",
    ] {
        assert!(text.contains(w), "{w} missing from {text}");
    }
    assert!(!jobs.join("wave.json").exists(), "a wave left pending");
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("in 4 wave(s)"), "{readme}");
    let cluster = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    // the same posterior run here, in the same folder: every test comes from the checkpoint
    // the drivers filled, and the sampler draws the same samples
    let o = ok(&rockfit(&dir, &args, &["--threads", "2"]));
    let local = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    assert_eq!(local, cluster, "{o}");
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("(0 tests computed,"), "{readme}");
    eprintln!(
        "slurm: the tiny posterior, one task cancelled and resubmitted, 4 waves: {cluster_s:.1} s"
    );
    drop(slurm);
    std::fs::remove_dir_all(dir).ok();
}

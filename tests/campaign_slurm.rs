//! Campaigns on a cluster: `--task I` / `--collect` without Slurm (a re-queued duplicate
//! leaves one valid record, a killed task none, stale and failed records are named; a study's
//! tasks collect into the local study's results.csv), and a
//! tiny campaign through a real single-node Slurm (`scripts/slurm-local.sh`) whose
//! strengths.csv equals the same campaign run locally, with a cancelled task resubmitted
//! alone by `submit.sh --missing`. Without Slurm that test fails in CI and skips
//! (loudly) elsewhere.

mod support;

use support::slurm::{job_id, sh, slurm, wait};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_rockfit");

/// 6 states × 2 seeds at L/Dmin 8 (the pipeline test's tiny campaign, as a file).
const SCHEDULE: &str = r#"{"name":"tiny6","seeds":2,"resolution":8,"levels":[
    {"sigma3":0,"sigma2":[0,0.5]},{"sigma3":0.6,"sigma2":[0.6,1.2]},{"sigma3":1.2,"sigma2":[1.2,1.8]}],
    "stereonets":[[0,0]]}"#;

/// A scratch folder holding the tiny schedule.
fn scratch(name: &str) -> PathBuf {
    let d = support::tmp(&format!("slurm-{name}"));
    std::fs::write(d.join("tiny6.json"), SCHEDULE).unwrap();
    d
}

/// `rockfit campaign` with the test's common arguments, run in `dir`.
fn campaign(dir: &Path, out: &str, extra: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(dir)
        .args(["campaign", "--params", "table4", "--schedule", "tiny6.json"])
        .args(["--out", out, "--bootstrap", "5", "--grid", "20"])
        .args(["--cache", &format!("cache-{out}")])
        .args(extra)
        .env("CI", "true") // no progress bars
        .output()
        .unwrap()
}

fn ok(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "failed: {err}");
    err
}

fn fails(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "should have failed: {err}");
    err
}

/// Every regular file of a folder with its bytes (but the manifest, which grows by a line
/// per record).
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_file() && e.file_name() != rockfit::manifest::MANIFEST)
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

#[test]
fn tasks_without_slurm_are_safe_on_a_shared_store() {
    let dir = scratch("tasks");
    let runs = dir.join("o/runs");
    // A re-queued duplicate: two processes compute task 0 at once; one valid record remains.
    let a = Command::new(BIN)
        .current_dir(&dir)
        .args(["campaign", "--params", "table4", "--schedule", "tiny6.json"])
        .args([
            "--out",
            "o",
            "--cache",
            "cache-o",
            "--threads",
            "1",
            "--task",
            "0",
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let b = campaign(&dir, "o", &["--threads", "1", "--task", "0"]);
    ok(&b);
    assert!(a.wait_with_output().unwrap().status.success());
    let f = files(&runs);
    let recs: Vec<&String> = f.keys().filter(|k| k.ends_with(".json")).collect();
    assert_eq!(recs, ["s3_0.000_s2_0.000_seed1.json"], "{:?}", f.keys());
    assert!(
        f.keys().all(|k| !k.contains(".tmp")),
        "temp left: {:?}",
        f.keys()
    );
    let rec: serde_json::Value = serde_json::from_slice(&f[recs[0].as_str()]).unwrap();
    assert!(rec["peak_mpa"].as_f64().unwrap() > 0.0);
    // Stored: a rerun of the task computes nothing.
    let e = ok(&campaign(&dir, "o", &["--task", "0"]));
    assert!(e.contains("nothing computed"), "{e}");
    assert!(fails(&campaign(&dir, "o", &["--task", "12"])).contains("has 12 tasks"));

    // A task killed mid-test leaves no record (a bigger sample, so it is still running).
    let mut k = Command::new(BIN)
        .current_dir(&dir)
        .args(["campaign", "--params", "table4", "--schedule", "tiny6.json"])
        .args([
            "--out",
            "o",
            "--cache",
            "cache-o",
            "--resolution",
            "16",
            "--task",
            "1",
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    assert!(
        k.try_wait().unwrap().is_none(),
        "task finished before the kill"
    );
    k.kill().unwrap();
    k.wait().unwrap();
    assert!(
        !runs.join("s3_0.000_s2_0.000_seed2.json").exists(),
        "a killed task left a record"
    );

    // A failed test is stored as failed, with its log; collect names failed and missing ones.
    std::fs::create_dir_all(dir.join("o/logs")).unwrap();
    let o = campaign(&dir, "o", &["--max-steps", "300", "--task", "3"]);
    let log = fails(&o);
    std::fs::write(dir.join("o/logs/task-3.log"), &log).unwrap();
    assert!(log.contains("stored as failed"), "{log}");
    assert!(runs.join("s3_0.000_s2_0.500_seed2.failed").exists());
    let e = fails(&campaign(&dir, "o", &["--max-steps", "300", "--collect"]));
    assert!(e.contains("task 3 s3_0.000_s2_0.500_seed2: failed"), "{e}");
    assert!(e.contains("o/logs/task-3.log"), "{e}");
    assert!(e.contains("task 1 s3_0.000_s2_0.000_seed2: missing"), "{e}");
    assert!(
        !dir.join("o/strengths.csv").exists(),
        "collect wrote a report"
    );

    // Changed inputs: collect refuses the stored record and says what changed.
    let mut p: serde_json::Value =
        serde_json::to_value(rockfit::params::MicroParams::paper_table4()).unwrap();
    p["friction"] = serde_json::json!(0.5);
    std::fs::write(dir.join("mu.json"), p.to_string()).unwrap();
    let o = Command::new(BIN)
        .current_dir(&dir)
        .args([
            "campaign",
            "--params",
            "mu.json",
            "--schedule",
            "tiny6.json",
        ])
        .args(["--out", "o", "--collect"])
        .output()
        .unwrap();
    let e = fails(&o);
    assert!(e.contains("task 0 s3_0.000_s2_0.000_seed1: refused"), "{e}");
    assert!(e.contains("params.friction: 0.6 → 0.5"), "{e}");
    // A record of another genesis version is refused, naming it; --list-missing lists it.
    let path = runs.join("s3_0.000_s2_0.000_seed1.json");
    let good = std::fs::read(&path).unwrap();
    let mut rec: serde_json::Value = serde_json::from_slice(&good).unwrap();
    let mut key: Vec<serde_json::Value> =
        serde_json::from_str(rec["key"].as_str().unwrap()).unwrap();
    let g = key[1].as_u64().unwrap();
    key[1] = serde_json::json!(g + 100);
    rec["key"] = serde_json::json!(serde_json::to_string(&key).unwrap());
    std::fs::write(&path, rec.to_string()).unwrap();
    let e = fails(&campaign(&dir, "o", &["--collect"]));
    assert!(
        e.contains(&format!("genesis version: {} → {g}", g + 100)),
        "{e}"
    );
    let o = campaign(&dir, "o", &["--list-missing"]);
    ok(&o);
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "0-11");

    // A shell loop over the remaining tasks, one of them a stored failure (its key from
    // tasks.json): collect leaves it out of its state's mean, lists it, and succeeds.
    std::fs::write(&path, &good).unwrap();
    ok(&campaign(&dir, "o", &["--emit-slurm", "o/slurm"]));
    let tasks: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("o/slurm/tasks.json")).unwrap()).unwrap();
    assert_eq!(tasks["n_tasks"], 12);
    let t5 = &tasks["tasks"][5];
    assert_eq!(t5["label"], "s3_0.600_s2_0.600_seed2");
    let failed = serde_json::json!({"key": t5["key"], "label": t5["label"], "error": "servo walls did not settle"});
    std::fs::write(
        runs.join("s3_0.600_s2_0.600_seed2.failed"),
        failed.to_string(),
    )
    .unwrap();
    for i in (1..12).filter(|&i| i != 5) {
        ok(&campaign(
            &dir,
            "o",
            &["--threads", "1", "--task", &i.to_string()],
        ));
    }
    let o = campaign(&dir, "o", &["--list-missing"]);
    ok(&o);
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim(),
        "",
        "a failure is not missing"
    );
    let e = ok(&campaign(&dir, "o", &["--collect"]));
    assert!(
        e.contains("11 stored, 1 failed, 0 without a valid record"),
        "{e}"
    );
    assert!(e.contains("0 tests computed, 11 reused"), "{e}");
    let csv = std::fs::read_to_string(dir.join("o/strengths.csv")).unwrap();
    let row = csv
        .lines()
        .find(|l| l.starts_with("s3_0.600_s2_0.600,"))
        .unwrap();
    assert_eq!(
        row.split(',').nth(7),
        Some("1"),
        "n_seeds of the state with the failure: {row}"
    );
    let md = std::fs::read_to_string(dir.join("o/README.md")).unwrap();
    assert!(
        md.contains("1 of 12 tests failed"),
        "the report does not count the failure"
    );
    let json = std::fs::read_to_string(dir.join("o/campaign.json")).unwrap();
    assert!(json.contains("s3_0.600_s2_0.600_seed2: servo walls did not settle"));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn study_tasks_and_collect_equal_the_local_study() {
    let dir = scratch("study");
    std::fs::write(
        dir.join("fric.json"),
        r#"{"name":"fric","vary":"friction","values":[0.3,0.6],"seeds":1,"resolution":8,
            "tests":[{"kind":"ucs"},{"kind":"triaxial","confining_mpa":1}]}"#,
    )
    .unwrap();
    let study = |out: &str, extra: &[&str]| {
        Command::new(BIN)
            .current_dir(&dir)
            .args(["campaign", "--params", "table4", "--study", "fric.json"])
            .args(["--out", out, "--threads", "1"])
            .args(extra)
            .output()
            .unwrap()
    };
    ok(&study("local", &[]));
    let o = study("t", &["--list-missing"]);
    ok(&o);
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "0-3");
    for i in 0..4 {
        ok(&study("t", &["--task", &i.to_string()]));
    }
    let e = ok(&study("t", &["--collect"]));
    assert!(e.contains("0 tests computed, 4 reused"), "{e}");
    assert_eq!(
        std::fs::read_to_string(dir.join("t/results.csv")).unwrap(),
        std::fs::read_to_string(dir.join("local/results.csv")).unwrap()
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn tiny_campaign_through_slurm_equals_the_local_run() {
    let slurm = match slurm() {
        Ok(s) => s,
        Err(why) => {
            support::skip(
                "tiny_campaign_through_slurm_equals_the_local_run",
                &format!("no Slurm: {why}"),
            );
            return;
        }
    };
    let conf = slurm.conf.clone();
    let dir = scratch("array");
    // The same campaign run locally (its own sample cache).
    ok(&campaign(&dir, "local", &["--threads", "2"]));
    // Emit, submit, and cancel the last task while it waits behind the throttle.
    let e = ok(&campaign(
        &dir,
        "q",
        &["--emit-slurm", "q/slurm", "--slurm-throttle", "2"],
    ));
    assert!(e.contains("12 tasks"), "{e}");
    let t0 = Instant::now();
    let sub = sh(&mut Command::new(dir.join("q/slurm/submit.sh")), &conf);
    let (array, collect) = (job_id(&sub, "array job:"), job_id(&sub, "collect job:"));
    sh(Command::new("scancel").arg(format!("{array}_11")), &conf);
    let logs = dir.join("q/logs");
    assert_eq!(wait(&collect, &conf, &logs), "FAILED");
    let first_s = t0.elapsed().as_secs_f64();
    let clog =
        String::from_utf8_lossy(&files(&logs)[&format!("collect.{collect}.log")]).into_owned();
    assert!(
        clog.contains("11 stored, 0 failed, 1 without a valid record")
            && clog.contains("task 11 s3_1.200_s2_1.800_seed2: missing"),
        "{clog}"
    );
    assert!(!dir.join("q/strengths.csv").exists());
    // Resubmit only the missing task; the stored records stay as they were.
    let before = files(&dir.join("q/runs"));
    assert_eq!(before.keys().filter(|k| k.ends_with(".json")).count(), 11);
    let t1 = Instant::now();
    let sub = sh(
        Command::new(dir.join("q/slurm/submit.sh")).arg("--missing"),
        &conf,
    );
    assert!(sub.contains("resubmitting tasks 11\n"), "{sub}");
    let (array2, collect2) = (job_id(&sub, "array job:"), job_id(&sub, "collect job:"));
    assert_eq!(wait(&collect2, &conf, &logs), "COMPLETED");
    let second_s = t1.elapsed().as_secs_f64();
    let after = files(&dir.join("q/runs"));
    for (k, v) in &before {
        assert_eq!(&after[k], v, "{k} was rewritten");
    }
    assert_eq!(after.keys().filter(|k| k.ends_with(".json")).count(), 12);
    let new_logs: Vec<String> = files(&logs)
        .into_keys()
        .filter(|k| k.ends_with(&format!(".{array2}.log")))
        .collect();
    assert_eq!(new_logs, [format!("task-11.{array2}.log")]);
    // The report of the store equals the local campaign's.
    let local = std::fs::read_to_string(dir.join("local/strengths.csv")).unwrap();
    let cluster = std::fs::read_to_string(dir.join("q/strengths.csv")).unwrap();
    assert_eq!(cluster, local);
    assert!(dir.join("q/README.md").exists() && dir.join("q/criteria/fits.json").exists());
    eprintln!(
        "slurm: 12-task array (1 cancelled) + collect {first_s:.1} s; resubmit of 1 + collect {second_s:.1} s"
    );
    drop(slurm);
    std::fs::remove_dir_all(dir).ok();
}

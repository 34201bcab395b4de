//! Two runs on one output folder at the same time never lose or double work: the second
//! waits on the folder lock (naming the holder), then resumes from everything the first
//! stored. Checked for calibrations (checkpoint entries = tests computed, once) and for
//! campaigns (one record per test, computed once, same strengths).

mod support;

use support::tmp;

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};

fn spawn(args: &[&str], cwd: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_rockfit"))
        .current_dir(cwd)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn finish(c: Child) -> Output {
    let o = c.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// The number after `before` in `text` (e.g. "computed 12 tests").
fn number_after(text: &str, before: &str) -> usize {
    let rest = text
        .split(before)
        .nth(1)
        .unwrap_or_else(|| panic!("no `{before}` in:\n{text}"));
    rest.trim_start()
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn two_calibrations_on_one_folder_compute_each_test_once() {
    let d = tmp("cal");
    std::fs::write(
        d.join("rock.csv"),
        "test_type,id,sigma1_mpa,value\nucs,U1,6.0,\nucs,U2,6.4,\nproperty,youngs_modulus_gpa,,1.5\nproperty,poisson_ratio,,0.18\n",
    )
    .unwrap();
    let args = [
        "calibrate",
        "--lab",
        "rock.csv",
        "--out",
        "out",
        "--resolution",
        "6",
        "--seeds",
        "1",
        "--tolerance",
        "0.05",
        "--polish-iters",
        "0",
        "--threads",
        "1",
        "--sample-cache",
        "cache",
    ];
    let a = spawn(&args, &d);
    // the first holds the lock once it has written the holder; then start the second
    let lock = d.join("out/.rockfit.lock");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&lock).map_or(true, |s| s.is_empty()) {
        assert!(
            t0.elapsed().as_secs() < 60,
            "first calibration never took the lock"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let b = spawn(&args, &d);
    let (oa, ob) = (finish(a), finish(b));
    let (ea, eb) = (
        String::from_utf8_lossy(&oa.stderr).into_owned(),
        String::from_utf8_lossy(&ob.stderr).into_owned(),
    );
    let ca = number_after(&ea, "this run computed");
    let cb = number_after(&eb, "this run computed");
    let ckpt: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/checkpoint.json")).unwrap())
            .unwrap();
    let entries = ckpt["entries"].as_object().unwrap().len();
    assert!(ca > 0, "{ea}");
    assert_eq!(cb, 0, "the second run recomputed stored tests:\n{eb}");
    assert_eq!(ca + cb, entries, "tests lost or doubled");
    assert!(eb.contains("waiting for") && eb.contains("pid"), "{eb}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn two_campaigns_on_one_folder_compute_each_test_once() {
    let d = tmp("camp");
    std::fs::write(
        d.join("s.json"),
        r#"{"name": "c", "seeds": 1, "resolution": 6,
            "levels": [{"sigma3": 0, "sigma2": [0, 0.5]}, {"sigma3": 0.5, "sigma2": [0.5]}]}"#,
    )
    .unwrap();
    let args = [
        "campaign",
        "--params",
        "table4",
        "--schedule",
        "s.json",
        "--out",
        "out",
        "--no-stability",
        "--grid",
        "5",
        "--threads",
        "1",
        "--cache",
        "cache",
    ];
    let a = spawn(&args, &d);
    let lock = d.join("out/.rockfit.lock");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&lock).map_or(true, |s| s.is_empty()) {
        assert!(
            t0.elapsed().as_secs() < 60,
            "first campaign never took the lock"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let b = spawn(&args, &d);
    let oa = finish(a);
    let strengths = std::fs::read_to_string(d.join("out/strengths.csv")).unwrap();
    let ob = finish(b);
    let (ea, eb) = (
        String::from_utf8_lossy(&oa.stderr).into_owned(),
        String::from_utf8_lossy(&ob.stderr).into_owned(),
    );
    let records = std::fs::read_dir(d.join("out/runs"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "json")
        })
        .count();
    assert_eq!(records, 3);
    assert_eq!(number_after(&ea, "campaign c:"), 3, "{ea}");
    let b_counts = eb.split("campaign c:").last().unwrap();
    assert!(
        b_counts
            .trim_start()
            .starts_with("0 tests computed, 3 reused"),
        "{eb}"
    );
    assert!(eb.contains("waiting for"), "{eb}");
    assert_eq!(
        std::fs::read_to_string(d.join("out/strengths.csv")).unwrap(),
        strengths
    );
    std::fs::remove_dir_all(&d).ok();
}

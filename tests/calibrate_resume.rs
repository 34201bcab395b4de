//! Interrupting a calibration and running it again reuses every finished
//! virtual test: the binary is killed mid-run, resumed to the end, and run a
//! third time, which must compute nothing and give the same parameters.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn entries(ckpt: &Path) -> usize {
    let Ok(text) = std::fs::read_to_string(ckpt) else {
        return 0;
    };
    let v: serde_json::Value =
        serde_json::from_str(&text).expect("checkpoint is always valid JSON (atomic writes)");
    v["entries"].as_object().map_or(0, |m| m.len())
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

fn calibrate_cmd(lab: &Path, out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rockfit"));
    c.current_dir(env!("CARGO_MANIFEST_DIR")).args([
        "calibrate",
        "--lab",
        lab.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resolution",
        "6",
        "--seeds",
        "2",
        "--tolerance",
        "0.05",
        "--polish-iters",
        "0",
    ]);
    c
}

#[test]
fn killed_calibration_resumes_without_recomputing() {
    let dir: PathBuf = std::env::temp_dir().join(format!("rockfit-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // UCS, E and ν only: stages 1–4, a few dozen small tests
    let lab = dir.join("rock.csv");
    std::fs::write(
        &lab,
        "test_type,id,sigma1_mpa,value\nucs,U1,6.0,\nucs,U2,6.4,\nproperty,youngs_modulus_gpa,,1.5\nproperty,poisson_ratio,,0.18\n",
    )
    .unwrap();
    let out = dir.join("out");
    let ckpt = out.join("checkpoint.json");

    // 1. start, kill once a few tests are stored
    let mut child = calibrate_cmd(&lab, &out)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while entries(&ckpt) < 3 {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("calibration ended ({status}) before it could be interrupted");
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no progress in the checkpoint"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = entries(&ckpt);
    assert!(
        !out.join("params.json").exists(),
        "no report from an interrupted run"
    );

    // 2. resume to the end: only the missing tests are computed
    let st = calibrate_cmd(&lab, &out).output().unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let after = entries(&ckpt);
    let s = summary(&out);
    let computed = s["run"]["tests_computed"].as_u64().unwrap() as usize;
    assert_eq!(
        computed,
        after - before,
        "resumed run recomputed stored tests"
    );
    assert!(after > before);
    let params = std::fs::read_to_string(out.join("params.json")).unwrap();

    // 3. run again: nothing left to compute, same result, and the results files are left
    // exactly as the computing run wrote them (its timings included)
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    let summary_text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let st = calibrate_cmd(&lab, &out).output().unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let last: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("last_run.json")).unwrap()).unwrap();
    assert_eq!(last["tests_computed"].as_u64().unwrap(), 0);
    assert!(last["tests_reused"].as_u64().unwrap() > 0);
    assert_eq!(
        std::fs::read_to_string(out.join("table.md")).unwrap(),
        table
    );
    assert_eq!(
        std::fs::read_to_string(out.join("summary.json")).unwrap(),
        summary_text
    );
    assert!(table.contains(&format!("{computed} tests run")), "{table}");
    assert_eq!(
        std::fs::read_to_string(out.join("params.json")).unwrap(),
        params
    );
    assert_eq!(entries(&ckpt), after);
    std::fs::remove_dir_all(&dir).ok();
}

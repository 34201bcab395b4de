//! `rockfit calibrate` refuses bad lab files before running any virtual test:
//! non-zero exit, a message naming file, line and field, and no report written.

use std::path::{Path, PathBuf};
use std::process::Command;

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rockfit-calcli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run calibrate on `body`; (success, stderr, whether the output folder got a report).
fn calibrate(tag: &str, body: &str, extra: &[&str]) -> (bool, String, bool) {
    let d = dir(tag);
    let lab = d.join("rock.csv");
    std::fs::write(&lab, body).unwrap();
    let out = d.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_rockfit"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["calibrate", "--lab", lab.to_str().unwrap(), "--out"])
        .arg(&out)
        .args(["--resolution", "6"])
        .args(extra)
        .output()
        .unwrap();
    let wrote = Path::new(&out).join("params.json").exists();
    std::fs::remove_dir_all(&d).ok();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        wrote,
    )
}

const HEADER: &str = "test_type,id,sigma3_mpa,sigma1_mpa,value\n";

#[test]
fn non_number_names_file_line_and_field() {
    let (ok, err, wrote) = calibrate(
        "nan",
        &format!("{HEADER}ucs,U1,0,5.2,\nucs,U2,0,five,\nproperty,youngs_modulus_gpa,,,1.0\nproperty,poisson_ratio,,,0.2\n"),
        &[],
    );
    assert!(!ok && !wrote, "{err}");
    assert!(
        err.contains("rock.csv:3") && err.contains("sigma1_mpa"),
        "{err}"
    );
}

#[test]
fn unknown_test_type_and_bad_row_length() {
    let (ok, err, _) = calibrate("type", &format!("{HEADER}uniaxial,U1,0,5.2,\n"), &[]);
    assert!(
        !ok && err.contains("rock.csv:2") && err.contains("uniaxial"),
        "{err}"
    );
    let (ok, err, _) = calibrate("len", &format!("{HEADER}ucs,U1,0\n"), &[]);
    assert!(
        !ok && err.contains("rock.csv:2") && err.contains("fields"),
        "{err}"
    );
}

#[test]
fn missing_targets_are_named() {
    // UCS tests but neither E nor ν: calibration cannot start
    let (ok, err, wrote) = calibrate("noe", &format!("{HEADER}ucs,U1,0,5.2,\n"), &[]);
    assert!(!ok && !wrote, "{err}");
    assert!(
        err.contains("rock.csv") && err.contains("Young's modulus"),
        "{err}"
    );
}

#[test]
fn bad_options_are_refused() {
    let body = format!(
        "{HEADER}ucs,U1,0,5.2,\nproperty,youngs_modulus_gpa,,,1.0\nproperty,poisson_ratio,,,0.2\n"
    );
    let (ok, err, _) = calibrate("seeds", &body, &["--seeds", "0"]);
    assert!(!ok && err.contains("--seeds"), "{err}");
    let (ok, err, _) = calibrate("tol", &body, &["--tolerance", "0.9"]);
    assert!(!ok && err.contains("--tolerance"), "{err}");
}

/// `--model rolling_resistance` runs the same stages with μr fitting φ (μ held at Table 4's
/// 0.6), and the report and summary name the family.
#[test]
fn a_model_family_is_calibrated_by_the_same_stages_and_named_in_the_report() {
    let d = dir("model");
    let lab = d.join("rock.csv");
    std::fs::write(
        &lab,
        format!(
            "{HEADER}ucs,U1,0,5.0,\nucs,U2,0,5.4,\ntriaxial,T1,1,9.5,\ntriaxial,T2,2,13.0,\nproperty,youngs_modulus_gpa,,,1.2\nproperty,poisson_ratio,,,0.25\n"
        ),
    )
    .unwrap();
    let out = d.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_rockfit"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "--quiet",
            "calibrate",
            "--lab",
            lab.to_str().unwrap(),
            "--out",
        ])
        .arg(&out)
        .args(["--resolution", "5", "--seeds", "1", "--max-iters", "2"])
        .args(["--model", "rolling_resistance", "--sample-cache"])
        .arg(d.join("cache"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(
        table.contains("Model family: **parallel bonds with rolling resistance"),
        "{table}"
    );
    assert!(table.contains("5 μr for φ"), "{table}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["calibration"]["family"], "rolling_resistance");
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("params.json")).unwrap()).unwrap();
    assert_eq!(p["friction"], 0.6, "μ is held: {p}");
    assert!(p["rolling_resistance"].as_f64().unwrap() > 0.0, "{p}");
    let o = Command::new(env!("CARGO_BIN_EXE_rockfit"))
        .args([
            "calibrate",
            "--lab",
            lab.to_str().unwrap(),
            "--model",
            "granite",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--model"));
    std::fs::remove_dir_all(&d).ok();
}

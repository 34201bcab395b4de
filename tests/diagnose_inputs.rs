//! `rockfit diagnose` on incomplete lab files and bad options: what cannot be checked is
//! said, with the reason, never a crash or a silent pass; a killed run resumes with
//! nothing recomputed. CI-sized: UCS-only labs at L/Dmin 5.

mod support;

use support::tmp;

use std::process::Command;

use rockfit::diagnose::command::{run_diagnosis, DiagnoseOptions};
use rockfit::diagnose::select::Select;
use rockfit::diagnose::LabView;
use rockfit::measured::parse_lab;

const HEADER: &str = "test_type,id,sigma3_mpa,sigma2_mpa,sigma1_mpa,diameter_mm,thickness_mm,load_kn,value,curve_file\n";

fn view(text: &str) -> LabView {
    LabView::new(&parse_lab(std::path::Path::new("x.csv"), text).unwrap())
}

#[test]
fn a_lab_file_like_gaa_says_the_toe_and_sigma2_checks_cannot_be_made() {
    let text = std::fs::read_to_string("lab_data/gaa.csv").unwrap();
    let v = LabView::new(&parse_lab(std::path::Path::new("lab_data/gaa.csv"), &text).unwrap());
    let all = v.unchecked.join("\n");
    assert!(all.contains("no stress–strain curves"), "{all}");
    assert!(all.contains("no true-triaxial rows"), "{all}");
    assert!(!all.contains("Brazilian"), "{all}");
    let a = v.assumptions.join("\n");
    assert!(a.contains("one specimen per confinement"), "{a}");
    assert!(a.contains("E: one value"), "{a}");
}

#[test]
fn one_specimen_and_no_brazilian_rows_are_stated() {
    let v = view(&format!(
        "{HEADER}ucs,U1,0,,5.0,,,,,\ntriaxial,T1,1,,8.0,,,,,\nproperty,youngs_modulus_gpa,,,,,,,1.0,\n"
    ));
    let all = v.unchecked.join("\n");
    assert!(all.contains("no Brazilian rows"), "{all}");
    assert!(
        all.contains("strength_ratio cause cannot be tested"),
        "{all}"
    );
    assert!(all.contains("ν: cannot be checked"), "{all}");
    let a = v.assumptions.join("\n");
    assert!(a.contains("fewer than two UCS specimens"), "{a}");
    assert!(a.contains("assumed COV 10 %"), "{a}");
    assert!((v.strength_cov - 0.10).abs() < 1e-12);
    // one confinement only: no envelope
    let v = view(&format!("{HEADER}ucs,U1,0,,5.0,,,,,\nucs,U2,0,,5.5,,,,,\n"));
    assert!(
        v.unchecked.join("\n").contains("c and φ"),
        "{:?}",
        v.unchecked
    );
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rockfit"))
}

#[test]
fn bad_options_and_a_calibration_folder_without_params_fail_clearly_and_write_nothing() {
    let d = tmp("bad");
    let out = d.join("out");
    let o = bin()
        .args([
            "--quiet",
            "diagnose",
            "--lab",
            "lab_data/gaa.csv",
            "--resolution",
            "1",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resolution"));
    assert!(!out.exists());
    for (flag, value, says) in [
        ("--candidates", "flat_joint,bogus", "no candidate `bogus`"),
        ("--max-iters", "0", "--max-iters"),
        ("--calibration-seeds", "0", "--calibration-seeds"),
        ("--select", "some", "--select"),
        // issue 41: each candidate once; seeds past the cap ask for --yes
        (
            "--candidates",
            "flat_joint,flat_joint",
            "`flat_joint` is listed twice",
        ),
        ("--seeds", "50", "pass --yes"),
    ] {
        let o = bin()
            .args([
                "--quiet",
                "diagnose",
                "--lab",
                "lab_data/gaa.csv",
                flag,
                value,
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(!o.status.success(), "{flag} {value}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(says), "{flag} {value}: {e}");
        assert!(!out.exists(), "{flag} {value} wrote {}", out.display());
    }
    let o = bin()
        .args([
            "--quiet",
            "diagnose",
            "--lab",
            "lab_data/gaa.csv",
            "--calibration",
        ])
        .arg(&d)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("no params.json"), "{e}");
    assert!(!out.join("diagnosis.json").exists());
    let o = bin()
        .args(["--quiet", "diagnose", "--lab"])
        .arg(d.join("missing.csv"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.csv"));
}

#[test]
fn a_killed_diagnosis_resumes_with_nothing_recomputed() {
    let d = tmp("resume");
    let lab = d.join("r.csv");
    std::fs::write(
        &lab,
        format!("{HEADER}property,name,,,,,,,r,\nucs,U1,0,,4.6,,,,,\nucs,U2,0,,5.0,,,,,\nproperty,youngs_modulus_gpa,,,,,,,1.0,\nproperty,poisson_ratio,,,,,,,0.3,\n"),
    )
    .unwrap();
    let cal = d.join("cal");
    std::fs::create_dir_all(&cal).unwrap();
    std::fs::write(
        cal.join("params.json"),
        serde_json::to_string(&rockfit::params::MicroParams::paper_table4()).unwrap(),
    )
    .unwrap();
    let mut a = DiagnoseOptions {
        lab,
        calibration: Some(cal),
        resolution: Some(5.0),
        seeds: Some(2),
        calibration_seeds: None,
        seed: 101,
        out: Some(d.join("out")),
        select: Select::None,
        candidates: None,
        max_iters: 10,
        polish_iters: 2,
        threads: Some(1),
        sample_cache: d.join("cache"),
        max_runs: Some(1),
        ..Default::default()
    };
    let e = run_diagnosis(&a).unwrap_err();
    assert!(rockfit::interrupt::Interrupted::is(&e), "{e:#}");
    assert!(
        !d.join("out/diagnosis.json").exists(),
        "a killed run left a report"
    );
    a.max_runs = None;
    let first = run_diagnosis(&a).unwrap();
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/last_run.json")).unwrap())
            .unwrap();
    assert_eq!(run["tests_computed"], 1, "{run}");
    assert_eq!(run["tests_reused"], 1, "{run}");
    let again = run_diagnosis(&a).unwrap();
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/last_run.json")).unwrap())
            .unwrap();
    assert_eq!(run["tests_computed"], 0, "{run}");
    assert_eq!(first, again);
    let readme = std::fs::read_to_string(d.join("out/README.md")).unwrap();
    assert!(readme.starts_with("Regenerate: `"), "{readme}");
    assert!(readme.contains("no stress–strain curves"));
    assert!(readme.contains("no Brazilian rows"));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/diagnosis.json")).unwrap())
            .unwrap();
    for k in [
        "rock",
        "base_params",
        "observations",
        "causes",
        "verdict",
        "accepted_model",
        "observations_after",
        "candidates",
    ] {
        assert!(j.get(k).is_some(), "diagnosis.json lacks {k}");
    }
    let o = &j["observations"][0];
    for k in [
        "id",
        "kind",
        "measured",
        "simulated",
        "noise",
        "score",
        "flagged",
    ] {
        assert!(o.get(k).is_some(), "observation lacks {k}: {o}");
    }
}

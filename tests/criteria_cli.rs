//! `rockfit fit` and `rockfit stability` end to end: report files appear; a bad file
//! stops the run with a message naming the line, a non-zero exit and no output.

mod support;

use support::tmp;

use std::process::Command;

fn rockfit() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rockfit"))
}

/// The paper's four σ3 levels with a Mohr–Coulomb-like rise and a σ2 hump.
fn good_csv() -> String {
    let mut s = String::from("# synthetic\nid,sigma3_mpa,sigma2_mpa,sigma1_mpa\n");
    for (l, s3) in [0.0, 1.128, 2.256, 3.384].iter().enumerate() {
        for j in 0..5 {
            let s2 = s3 + 1.2 * j as f64;
            let s1 = 5.6 + 2.2 * s3 + 0.6 * (s2 - s3) - 0.06 * (s2 - s3).powi(2);
            s.push_str(&format!("T{l}{j},{s3},{s2},{s1:.3}\n"));
        }
    }
    s
}

#[test]
fn fit_writes_a_complete_report() {
    let d = tmp("fit");
    let data = d.join("rock.csv");
    std::fs::write(&data, good_csv()).unwrap();
    let out = d.join("report");
    let o = rockfit()
        .args([
            "fit",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--grid",
            "20",
            "--bootstrap",
            "4",
            "--k-folds",
            "4",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "fits.json",
        "README.md",
        "stability.json",
        "plots/mohr_coulomb.svg",
        "plots/modified_wiebols_cook.svg",
        "maps/modified_lade_rmse_map.csv",
        "maps/modified_lade_rmse_map.svg",
        "maps/modified_mogi_rmse_vs_beta.svg",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fits.json")).unwrap()).unwrap();
    // Every criterion in both modes, with quoted parameters, RMSE and flagged rows.
    let fits = json["fits"]["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 20);
    for kind in rockfit::criteria::CriterionKind::ALL {
        for mode in ["paper", "direct"] {
            let f = fits
                .iter()
                .find(|f| f["criterion"] == kind.slug() && f["mode"] == mode)
                .unwrap_or_else(|| panic!("{kind:?} {mode} missing from fits.json"));
            assert!(
                f["rmse_mpa"].as_f64().unwrap().is_finite(),
                "{kind:?} {mode}"
            );
            assert!(f["flagged_rows"].is_array(), "{kind:?} {mode}");
            let params = f["params"].as_array().unwrap();
            assert!(!params.is_empty());
            for q in params {
                assert!(q["name"].is_string() && q["value"].is_f64() && q["unit"].is_string());
            }
        }
        // The forms people quote.
        let names: Vec<String> = fits.iter().find(|f| f["criterion"] == kind.slug()).unwrap()
            ["params"]
            .as_array()
            .unwrap()
            .iter()
            .map(|q| q["name"].as_str().unwrap().to_string())
            .collect();
        let want: &[&str] = match kind.slug() {
            "mohr_coulomb" => &["c", "phi", "C0", "q"],
            "hoek_brown" => &["sigma_c", "mi"],
            "modified_lade" | "modified_wiebols_cook" => &["c", "phi"],
            "mogi_linear" | "modified_mogi" => &["a", "b"],
            "mogi_power" => &["a", "n"],
            _ => &["alpha", "k"],
        };
        for w in want {
            assert!(
                names.iter().any(|n| n == w),
                "{kind:?}: {names:?} lacks {w}"
            );
        }
    }
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(
        readme.contains("modified Wiebols–Cook")
            && readme.contains("Limited data")
            && readme.contains("Bootstrap")
    );
    let svg = std::fs::read_to_string(out.join("plots/modified_lade.svg")).unwrap();
    assert!(svg.contains("σ2 (MPa)") && svg.contains("σ1 (MPa)") && svg.contains("σ3 = "));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn stability_command_prints_and_writes() {
    let d = tmp("stab");
    let data = d.join("rock.csv");
    std::fs::write(&data, good_csv()).unwrap();
    let out = d.join("stab");
    let o = rockfit()
        .args([
            "stability",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--bootstrap",
            "4",
            "--grid",
            "10",
        ])
        .args(["--criteria", "mohr_coulomb,modified_lade"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("leave-one-out") && stdout.contains("modified Lade"),
        "{stdout}"
    );
    assert!(out.join("stability.json").is_file() && out.join("STABILITY.md").is_file());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_file_fails_cleanly_without_output() {
    let d = tmp("bad");
    let data = d.join("bad.csv");
    std::fs::write(&data, "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n1,2,NaN\n").unwrap();
    let out = d.join("report");
    let o = rockfit()
        .args([
            "fit",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.csv") && err.contains("line 3") && err.contains("sigma1_mpa"),
        "{err}"
    );
    assert!(!out.exists(), "no output may be written for a bad file");
    // σ2 below σ3 under --sigma2-below-sigma3 refuse.
    std::fs::write(
        &data,
        // three rows: a 2-parameter criterion needs more points than parameters
        "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n10,9.5,30\n5,5,18\n",
    )
    .unwrap();
    let o = rockfit()
        .args([
            "fit",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--sigma2-below-sigma3",
            "refuse",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("line 3"));
    assert!(!out.exists());
    // The same file under the default clamp policy: fitted, with a visible warning.
    let o = rockfit()
        .args([
            "fit",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args([
            "--grid",
            "10",
            "--no-stability",
            "--criteria",
            "mohr_coulomb",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("warning") && err.contains("line 3") && err.contains("clamped"),
        "{err}"
    );
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("clamped"), "the report repeats the warning");
    std::fs::remove_dir_all(&out).unwrap();
    let o = rockfit()
        .args([
            "fit",
            data.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--criteria",
            "nonsense",
        ])
        .output()
        .unwrap();
    assert!(
        !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("unknown criterion")
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn polyaxial_folder_gives_one_report_per_file_and_a_comparison() {
    let d = tmp("poly");
    let data = d.join("data");
    std::fs::create_dir_all(&data).unwrap();
    std::fs::write(data.join("rock_a.csv"), good_csv()).unwrap();
    std::fs::write(data.join("rock_b.csv"), good_csv()).unwrap();
    std::fs::write(data.join("README.md"), "not a table").unwrap();
    let out = d.join("out");
    let o = rockfit()
        .args(["fit", "--polyaxial", data.to_str().unwrap()])
        .args([
            "--out",
            out.to_str().unwrap(),
            "--grid",
            "15",
            "--no-stability",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "README.md",
        "rock_a/fits.json",
        "rock_b/README.md",
        "rock_b/plots/hoek_brown.svg",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(
        readme.contains("--polyaxial")
            && readme.contains("Does σ2 matter")
            && readme.contains("rock_b"),
        "{readme}"
    );
    std::fs::remove_dir_all(&d).ok();
}

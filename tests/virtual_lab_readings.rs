//! Readings and outputs of the virtual lab on very coarse samples: the quasi-static check
//! (half rate changes the peak by < 2 %), crack counts by mode against strain, wall and
//! sphere stresses, the true-triaxial stress path, VTK frames, and `rockfit simulate`
//! end to end (files written; bad parameters named with file and field, non-zero exit).

mod support;

use support::tmp;

use std::process::Command;

use rockfit::params::MicroParams;
use rockfit::virtual_lab::{run_test, run_with_rate_check, RunOptions, SampleSpec, TestSpec};

fn opts() -> RunOptions {
    RunOptions {
        cache_dir: None,
        ..RunOptions::default()
    }
}

#[test]
fn halving_the_default_rate_changes_the_ucs_peak_by_less_than_2_percent() {
    use rayon::prelude::*;
    let p = MicroParams::paper_table4();
    let runs: Vec<_> = [1u64, 2, 3]
        .par_iter()
        .map(|&seed| {
            let sample = SampleSpec::cube(0.16, 9.0, seed);
            run_with_rate_check(&p, &sample, &TestSpec::Ucs, &opts()).unwrap()
        })
        .collect();
    for (full, half, check) in &runs {
        eprintln!(
            "rate check at L/Dmin = 9, seed {}: {:.4} MPa vs {:.4} MPa at half rate ({:+.2} %), steps {} vs {}",
            full.sample.seed,
            check.peak_pa * 1e-6,
            check.peak_half_rate_pa * 1e-6,
            100.0 * check.relative_change,
            full.steps,
            half.steps
        );
        assert_eq!(check.peak_pa, full.peak_stress_pa);
        assert_eq!(check.peak_half_rate_pa, half.peak_stress_pa);
        assert_eq!(check.passed_2_percent, check.relative_change.abs() < 0.02);
        // Half the rate really ran: the platens at half the speed on the same time step, and
        // more steps (how many more depends on where each run's fast stage ended and on the
        // failure path after the peak: 2.9× at seed 1). The speed is set on the height the
        // platens seated at, and the seating servo's speed cap follows the loading rate (as
        // a confining servo's does), so the two heights differ by ≈ 1e-8.
        assert_eq!(half.dt_s, full.dt_s);
        let v = half.platen_speed_m_s / full.platen_speed_m_s;
        assert!((v - 0.5).abs() < 1e-6, "speed ratio {v}");
        let r = half.steps as f64 / full.steps as f64;
        assert!((1.5..3.5).contains(&r), "step ratio {r}");
        // One sample's peak also moves with any perturbation of its failure path (a few %
        // at this size), so a single seed gets a wider bound than the mean.
        assert!(check.relative_change.abs() < 0.04, "{check:?}");
    }
    // The systematic rate effect: change of the mean peak over the seeds.
    let mean = |f: &dyn Fn(&rockfit::virtual_lab::RateCheck) -> f64| {
        runs.iter().map(|r| f(&r.2)).sum::<f64>() / runs.len() as f64
    };
    let (m, mh) = (mean(&|c| c.peak_pa), mean(&|c| c.peak_half_rate_pa));
    let change = (mh - m) / m;
    eprintln!(
        "mean over 3 seeds: {:.4} vs {:.4} MPa ({:+.2} %)",
        m * 1e-6,
        mh * 1e-6,
        100.0 * change
    );
    assert!(change.abs() < 0.02, "mean peak change {change}");
}

#[test]
fn ucs_readings_cracks_by_mode_wall_and_sphere_stress_and_vtk_frames() {
    let p = MicroParams::paper_table4();
    let sample = SampleSpec::cube(0.16, 8.0, 2);
    let dir = tmp("vtk");
    let o = RunOptions {
        vtk_dir: Some(dir.clone()),
        vtk_every_strain: 1e-3,
        ..opts()
    };
    let r = run_test(&p, &sample, &TestSpec::Ucs, &o).unwrap();
    assert!(r.moduli_method.starts_with("tangent"));
    // Crack counts by mode never fall along the curve and end at the totals.
    for w in r.curve.windows(2) {
        assert!(w[1].cracks_tension >= w[0].cracks_tension);
        assert!(w[1].cracks_shear >= w[0].cracks_shear);
        assert!(w[1].axial_strain > w[0].axial_strain);
    }
    let last = r.curve.last().unwrap();
    assert_eq!(last.cracks_tension, r.cracks_total.tension);
    assert_eq!(last.cracks_shear, r.cracks_total.shear);
    assert_eq!(r.cracks.len(), r.cracks_total.total());
    assert!(r.cracks_at_peak.total() <= r.cracks_total.total());
    assert!(r.cracks_total.total() > 0, "a failed sample has cracks");
    // Crack normals are unit vectors (stereonet data), one point each on the net.
    for c in &r.cracks {
        let n = (c.normal.iter().map(|v| v * v).sum::<f64>()).sqrt();
        assert!((n - 1.0).abs() < 1e-9);
    }
    let pts = rockfit::virtual_lab::stereonet::stereonet_points(&r.cracks);
    assert_eq!(pts.len(), r.cracks.len());
    // Wall and sphere stresses are both read; the peak is the wall curve's maximum.
    let wall_max = r
        .curve
        .iter()
        .map(|p| p.axial_stress_pa)
        .fold(0.0, f64::max);
    let sphere_max = r
        .curve
        .iter()
        .map(|p| p.sphere_axial_pa)
        .fold(0.0, f64::max);
    assert_eq!(wall_max, r.peak_stress_pa);
    assert_eq!(sphere_max, r.sphere_peak_stress_pa);
    assert!(sphere_max > 0.0);
    // Lateral faces are free in a UCS test: the sample bulges (extension negative).
    assert!(r.poisson_ratio > 0.0 && last.lateral_strain < 0.0);
    // VTK frames: first, every 1e-3 of strain, last; three files each.
    assert_eq!(r.vtk_files.len() % 3, 0);
    let frames = r.vtk_files.len() / 3;
    let expect = (last.axial_strain / 1e-3).floor() as usize + 1;
    assert!(
        frames >= expect && frames <= expect + 1,
        "{frames} frames for strain {}",
        last.axial_strain
    );
    for f in &r.vtk_files {
        let text = std::fs::read_to_string(f).unwrap();
        assert!(text.contains("<VTKFile"), "{}", f.display());
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn true_triaxial_follows_the_paper_path() {
    let p = MicroParams::paper_table4();
    let (s2, s3) = (1.6e6, 0.53e6);
    let r = run_test(
        &p,
        &SampleSpec::cube(0.16, 8.0, 3),
        &TestSpec::TrueTriaxial {
            sigma2_pa: s2,
            sigma3_pa: s3,
        },
        &opts(),
    )
    .unwrap();
    // Axial loading starts from σ1 = σ2 (stage 2 of the path), with σ3 on x and σ2 on y.
    let first = r.curve[0];
    assert!(
        (first.axial_stress_pa / s2 - 1.0).abs() < 0.05,
        "σ1 start {}",
        first.axial_stress_pa
    );
    assert!(
        (first.stress_x_pa / s3 - 1.0).abs() < 0.05,
        "σ3 start {}",
        first.stress_x_pa
    );
    assert!(
        (first.stress_y_pa / s2 - 1.0).abs() < 0.05,
        "σ2 start {}",
        first.stress_y_pa
    );
    assert!(r.peak_stress_pa > s2);
    // E from the stress increment above the start, positive and of the UCS order.
    assert!(
        r.young_modulus_pa > 0.2e9 && r.young_modulus_pa < 5e9,
        "E {}",
        r.young_modulus_pa
    );
}

fn rockfit() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rockfit"))
}

#[test]
fn simulate_cli_writes_outputs_and_rejects_bad_params() {
    let d = tmp("cli");
    let out = d.join("out");
    let o = rockfit()
        .args([
            "simulate",
            "ucs",
            "--resolution",
            "8",
            "--no-cache",
            "--vtk",
            "--vtk-every-strain",
            "0.002",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("peak σ1"), "{stdout}");
    // names carry the params hash (Table 4 here), so parameter sets never collide
    let hash = rockfit::params::MicroParams::paper_table4().hash_hex();
    let stem = format!("ucs_res8_seed1_p{}", &hash[..8]);
    for f in [
        "curve.csv",
        "summary.json",
        "cracks.csv",
        "curve.svg",
        "stereonet.svg",
    ] {
        let p = out.join(format!("{stem}_{f}"));
        assert!(p.exists(), "{} missing", p.display());
    }
    let csv = std::fs::read_to_string(out.join(format!("{stem}_curve.csv"))).unwrap();
    assert!(csv.starts_with("step,axial_strain,"));
    assert!(csv.lines().count() > 10);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join(format!("{stem}_summary.json"))).unwrap(),
    )
    .unwrap();
    assert!(summary["peak_stress_pa"].as_f64().unwrap() > 0.0);
    assert!(summary["sphere_peak_stress_pa"].as_f64().unwrap() > 0.0);
    assert_eq!(summary["params_hash"].as_str().unwrap(), hash);
    assert_eq!(summary["micro_params"]["friction"].as_f64().unwrap(), 0.6);
    let svg = std::fs::read_to_string(out.join(format!("{stem}_curve.svg"))).unwrap();
    assert!(svg.contains("<svg"));
    assert!(out
        .join(format!("{stem}_vtk"))
        .join("ucs_0000_particles.vtp")
        .exists());

    // A parameter file with a bad value: error names the file and the field, exit ≠ 0.
    let bad = d.join("bad.json");
    std::fs::write(&bad, "{\n  \"friction\": -1.0\n}\n").unwrap();
    let o = rockfit()
        .args([
            "simulate",
            "ucs",
            "--resolution",
            "8",
            "--no-cache",
            "--params",
        ])
        .arg(&bad)
        .arg("--out")
        .arg(d.join("out2"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("bad.json") && err.contains("friction"),
        "{err}"
    );
    assert!(!d.join("out2").exists(), "no output on error");
    // A syntax/type error: the message names the file and the line.
    std::fs::write(&bad, "{\n  \"friction\": \"high\"\n}\n").unwrap();
    let o = rockfit()
        .args([
            "simulate",
            "ucs",
            "--resolution",
            "8",
            "--no-cache",
            "--params",
        ])
        .arg(&bad)
        .arg("--out")
        .arg(d.join("out2"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("bad.json") && err.contains("line 2"), "{err}");
    std::fs::remove_dir_all(d).ok();
}

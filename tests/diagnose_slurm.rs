//! `rockfit diagnose --emit-slurm` (issue 38): the candidates' calibrations as a Slurm job
//! array and the diagnosis as a job after them. The scripts run here with bash in place of
//! sbatch (the array task id set by hand): the candidate task calibrates into the folder the
//! diagnosis reads, and the diagnosis job then scores it from its checkpoint, recomputing
//! none of the calibration's tests.

mod support;

use support::tmp;

use std::path::Path;
use std::process::Command;

/// σ = E ε²/(2 ε_t) up to ε_t, then linear at E to the peak: a crack-closure toe.
fn toe_curve(dir: &Path, id: &str, peak_mpa: f64) -> String {
    let e = 1.4e3; // MPa
    let et = 0.5 * peak_mpa / e;
    let pk = peak_mpa / e + et / 2.0;
    let mut s = String::from("axial_strain,axial_stress_mpa,lateral_strain\n");
    for i in 0..=60 {
        let x = pk * i as f64 / 60.0;
        let y = if x < et {
            e * x * x / (2.0 * et)
        } else {
            e * (x - et / 2.0)
        };
        s += &format!("{x},{y},{}\n", -0.25 * x);
    }
    let f = format!("{id}.csv");
    std::fs::write(dir.join(&f), s).unwrap();
    f
}

fn run(cmd: &mut Command) -> String {
    let o = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{cmd:?} failed:\n{err}");
    err
}

#[test]
fn candidates_go_to_slurm_and_the_diagnosis_job_scores_them_from_their_checkpoints() {
    let d = tmp("toe");
    let mut csv = String::from(
        "test_type,id,sigma3_mpa,sigma2_mpa,sigma1_mpa,diameter_mm,thickness_mm,load_kn,value,curve_file\nproperty,name,,,,,,,slurmtoe,\nproperty,sample_size_mm,,,,,,,160,\n",
    );
    for (id, pk) in [("U1", 4.8), ("U2", 5.1), ("U3", 5.0)] {
        let f = toe_curve(&d, id, pk);
        csv += &format!("ucs,{id},0,,{pk},,,,,{f}\n");
    }
    csv += "triaxial,T1,1,,8.0,,,,,\ntriaxial,T2,2,,10.5,,,,,\n";
    let lab = d.join("slurmtoe.csv");
    std::fs::write(&lab, csv).unwrap();
    let cal = d.join("base");
    std::fs::create_dir_all(&cal).unwrap();
    std::fs::write(
        cal.join("params.json"),
        serde_json::to_string(&rockfit::params::MicroParams::paper_table4()).unwrap(),
    )
    .unwrap();
    let (out, jobs, cache) = (d.join("out"), d.join("jobs"), d.join("cache"));
    let exe = env!("CARGO_BIN_EXE_rockfit");
    let mut args: Vec<String> = vec!["diagnose".into(), "--lab".into()];
    args.push(lab.display().to_string());
    for (k, v) in [
        ("--calibration", cal.display().to_string()),
        ("--resolution", "5".into()),
        ("--seeds", "1".into()),
        ("--calibration-seeds", "1".into()),
        ("--max-iters", "3".into()),
        ("--polish-iters", "0".into()),
        ("--select", "all".into()),
        ("--candidates", "crack_closure".into()),
        ("--threads", "1".into()),
        ("--out", out.display().to_string()),
        ("--sample-cache", cache.display().to_string()),
    ] {
        args.extend([k.to_string(), v]);
    }
    let err = run(Command::new(exe).args(&args).args([
        "--emit-slurm",
        &jobs.display().to_string(),
        "--slurm-time",
        "01:00:00",
    ]));
    assert!(err.contains("as a Slurm job array"), "{err}");
    for f in ["candidates.sbatch", "diagnose.sbatch", "submit.sh"] {
        assert!(jobs.join(f).exists(), "{f} missing");
    }
    assert!(
        !out.join("diagnosis.json").exists(),
        "emitting wrote a report"
    );
    let array = std::fs::read_to_string(jobs.join("candidates.sbatch")).unwrap();
    assert!(array.contains("#SBATCH --array=0-0") && array.contains("#SBATCH --time=01:00:00"));
    assert!(array.contains("--model crack_closure"), "{array}");
    let diag = std::fs::read_to_string(jobs.join("diagnose.sbatch")).unwrap();
    let exec = diag.lines().find(|l| l.starts_with("exec")).unwrap();
    assert!(
        !exec.contains("emit-slurm")
            && !exec.contains("--slurm-time")
            && exec.matches("--threads").count() == 1,
        "{exec}"
    );

    // the array task, then the diagnosis job, as Slurm would run them
    let bash = |script: &str| {
        run(Command::new("bash")
            .arg(jobs.join(script))
            .env("ROCKFIT", exe)
            .env("SLURM_ARRAY_TASK_ID", "0")
            .env("SLURM_CPUS_PER_TASK", "1"))
    };
    bash("candidates.sbatch");
    let folder = out.join("candidates/crack_closure");
    assert!(
        folder.join("summary.json").exists(),
        "the task calibrated nothing"
    );
    bash("diagnose.sbatch");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("diagnosis.json")).unwrap())
            .unwrap();
    assert_eq!(v["candidates"][0]["id"], "crack_closure", "{v:#}");
    let last: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("last_run.json")).unwrap())
            .unwrap();
    assert_eq!(
        last["tests_computed"], 0,
        "the diagnosis job recalibrated the candidate: {last:#}"
    );
}

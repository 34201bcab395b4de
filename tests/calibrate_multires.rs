//! A calibration corrected from a coarse resolution reaches the fine resolution's targets.
//! On a closed-form lab whose laws change with L/Dmin (moduli, strengths and ν shift, and
//! the knobs couple), the Yang sequence runs at L/Dmin 10 and its result misses the
//! targets made at L/Dmin 30 from a known truth; the Newton/Broyden correction from the
//! coarse Jacobian must meet them on fresh seeds and land on the truth. The DEM path
//! through the command (report, resume) runs at L/Dmin 5 → 7.

mod support;

use std::process::Command;

use nalgebra::Vector4;
use rockfit::calibrate::multires::correct;
use rockfit::calibrate::plan::Plan;
use rockfit::calibrate::{
    calibrate, driver, DriverConfig, Evaluator, Outcome, Store, Targets, VirtualLab, VirtualTest,
};
use rockfit::params::MicroParams;

const CONFINEMENTS_MPA: [f64; 3] = [0.5, 1.0, 1.5];

/// Smooth laws with ±1 % seed noise, at resolution `l`: E, UCS and the envelope's slope grow
/// with l (as the DEM's do, reports/studies/resolution_series), ν falls with it; E and UCS
/// also depend on kr and μ, so the knobs do not act one to one.
struct ClosedForm {
    l: f64,
}

/// (E GPa, ν, UCS MPa, Mohr–Coulomb slope q) at knobs x = (Ec GPa, kr, σ̄c = τ̄c MPa, μ).
fn laws(x: &Vector4<f64>, l: f64) -> (f64, f64, f64, f64) {
    let (ec, kr, s, mu) = (x[0], x[1], x[2], x[3]);
    let fine = 1.0 - 10.0 / l; // 0 at L/Dmin 10, 2/3 at 30
    (
        0.9 * ec / (0.8 + 0.1 * kr) * (1.0 + 0.4 * fine) * (1.0 + 0.05 * mu),
        0.3 * (kr - 1.0) / (kr + 1.5) + 0.05 * (1.0 - fine) - 0.02 * mu,
        1.1 * s * (1.0 + 0.3 * fine) * (1.0 + 0.1 * kr / (1.0 + kr)),
        1.5 + 1.2 * mu * (1.0 + 0.2 * fine),
    )
}

fn noise(seed: u64) -> f64 {
    [0.01, -0.008, 0.004, -0.006][(seed % 4) as usize]
}

fn knobs_of(p: &MicroParams) -> Vector4<f64> {
    Vector4::new(
        p.contact_modulus_pa / 1e9,
        p.contact_stiffness_ratio,
        p.bond_tensile_mean_pa / 1e6,
        p.friction,
    )
}

impl VirtualLab for ClosedForm {
    fn run(&self, p: &MicroParams, test: &VirtualTest, seed: u64) -> anyhow::Result<Outcome> {
        let x = knobs_of(p);
        let (e, nu, ucs, q) = laws(&x, self.l);
        Ok(support::closed_form_reading(
            test,
            seed,
            noise,
            (e, nu, ucs, q),
            0.3 * x[2],
        ))
    }
    fn fingerprint(&self) -> String {
        format!("closed-form at L/Dmin {}", self.l)
    }
    fn resolution(&self) -> f64 {
        self.l
    }
}

#[test]
fn the_correction_meets_the_fine_targets_and_finds_the_truth() {
    let truth = Vector4::new(2.0, 1.8, 6.0, 0.3);
    let (e, nu, ucs, q) = laws(&truth, 30.0);
    let targets = Targets {
        youngs_modulus_gpa: e,
        poisson_ratio: nu,
        ucs_mpa: ucs,
        friction_angle_deg: Some((2.0 * q.sqrt().atan()).to_degrees() - 90.0),
        tensile_mpa: None,
        confinements_mpa: CONFINEMENTS_MPA.to_vec(),
        toe_ratio: None,
    };
    let cfg = DriverConfig {
        rel_tol: 0.005,
        polish_iters: 0,
        ..DriverConfig::default()
    };
    let (coarse, fine) = (ClosedForm { l: 10.0 }, ClosedForm { l: 30.0 });
    let store = Store::open(None).unwrap();
    let mut eval = Evaluator::new(&coarse, &store, vec![1, 2, 3]);
    let plan: Plan = driver::plan(&targets, &cfg).unwrap();
    let cal = calibrate(&eval, &targets, &cfg).unwrap();
    let at_coarse = knobs_of(&cal.params);
    let cal = correct(&mut eval, 15.0, &fine, &plan, cal, 3, vec![4, 5, 6], false).unwrap();
    let c = cal.correction.as_ref().unwrap();
    eprintln!("coarse {at_coarse:?}\njacobian {:?}", c.jacobian);
    for s in &c.steps {
        eprintln!("{:?} {:?}", s.knobs, s.matched);
    }
    // the coarse result is off at L/Dmin 30: the correction had work to do
    assert!(c.steps[0].matched.iter().any(|m| !m), "{:?}", c.steps[0]);
    assert!(
        (at_coarse[0] / truth[0] - 1.0).abs() > 0.15,
        "coarse Ec {at_coarse:?}"
    );
    assert!(c.verified_all(), "verification: {:?}", c.verified);
    assert!(c.steps.len() <= 3, "{} measurements", c.steps.len());
    let found = knobs_of(&cal.params);
    // the bands (0.5 %, or the 3-seed standard error of the ±1 % noise) carried to the knobs
    for (j, tol) in [0.02, 0.08, 0.02, 0.08].iter().enumerate() {
        assert!(
            (found[j] / truth[j] - 1.0).abs() <= *tol,
            "knob {j}: found {:.4}, truth {:.4}",
            found[j],
            truth[j]
        );
    }
    assert_eq!(
        cal.params.bond_tensile_mean_pa,
        cal.params.bond_shear_mean_pa
    );
    assert!(cal.polished.is_none());
    // the fine tests ran on the fine lab, the verification on the fresh seeds
    assert_eq!(eval.seeds(), &[4, 5, 6]);
    assert_eq!(eval.lab().resolution(), 30.0);
}

/// GAA's calibration at L/Dmin 7 corrected from 5 on 2 seeds, written to `out`.
fn corrected_5_to_7(out: &str) -> Vec<String> {
    let lab = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("lab_data/gaa.csv");
    [
        "calibrate",
        "--lab",
        lab.to_str().unwrap(),
        "--resolution",
        "7",
        "--coarse-resolution",
        "5",
        "--seeds",
        "2",
        "--out",
        out,
    ]
    .map(String::from)
    .to_vec()
}

fn rockfit(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rockfit"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
#[ignore = "slow: a DEM calibration at L/Dmin 5 corrected to 7, twice (≈ 20 s in release); .ci/run's release pass runs it"]
fn the_command_corrects_reports_and_resumes() {
    let dir = support::tmp("calibrate_multires");
    let args = corrected_5_to_7("out");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = rockfit(&args, &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let table = std::fs::read_to_string(dir.join("out/table.md")).unwrap();
    for needle in [
        "**Calibrated through L/Dmin 5:**",
        "## Stages (at L/Dmin 5)",
        "## Correction from L/Dmin 5 to L/Dmin 7",
        "Verification at L/Dmin 7 on fresh seeds [3, 4]",
        "the correction's Jacobian at L/Dmin 5",
    ] {
        assert!(table.contains(needle), "{needle} missing:\n{table}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    let c = &summary["calibration"]["correction"];
    assert_eq!(c["coarse_resolution"], 5.0);
    assert_eq!(c["verification_seeds"], serde_json::json!([3, 4]));
    let params: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/params.json")).unwrap())
            .unwrap();
    assert_eq!(params["provenance"]["resolution"], 7.0);
    assert!(!dir.join("out/params_polished.json").exists());
    // a rerun computes nothing and keeps the report
    let o = rockfit(&args, &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("this run computed 0 tests"), "{err}");
    let again = std::fs::read_to_string(dir.join("out/table.md")).unwrap();
    assert_eq!(again, table);
}

fn ok(o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "failed: {err}");
    err + &String::from_utf8_lossy(&o.stdout)
}

/// The corrected calibration's cluster path without a cluster: the commands the emitted
/// scripts run (a driver step, then each task of its wave), in a loop until the driver
/// writes the report; a local rerun then computes nothing and keeps the same result as a
/// calibration run here from the start.
#[test]
#[ignore = "slow: a DEM calibration at L/Dmin 5 corrected to 7 in waves, and once here (≈ 40 s in release); .ci/run's release pass runs it"]
fn the_waves_reach_the_calibration_run_here() {
    let dir = support::tmp("calibrate_waves");
    let base = corrected_5_to_7;
    let run = |args: &[String], extra: &[&str]| {
        let mut a: Vec<&str> = args.iter().map(String::as_str).collect();
        a.extend(extra);
        rockfit(&a, &dir)
    };
    let cl = base("cluster");
    let e = ok(&run(&cl, &["--emit-slurm", "jobs"]));
    assert!(e.contains("jobs/submit.sh"), "{e}");
    let driver = std::fs::read_to_string(dir.join("jobs/calibrate.sbatch")).unwrap();
    assert!(
        driver.contains("calibrate") && driver.contains("--wave"),
        "{driver}"
    );
    assert!(
        !dir.join("cluster/checkpoint.json").exists(),
        "emitting computed"
    );
    let mut waves = 0;
    loop {
        let s = ok(&run(&cl, &["--wave", "jobs"]));
        let Ok(w) = std::fs::read_to_string(dir.join("jobs/wave.json")) else {
            break;
        };
        waves += 1;
        assert!(s.contains(&format!("wave {waves}: ")), "{s}");
        let n = serde_json::from_str::<serde_json::Value>(&w).unwrap()["tasks"]
            .as_array()
            .unwrap()
            .len();
        for i in 0..n {
            ok(&run(&cl, &["--wave", "jobs", "--task", &i.to_string()]));
        }
        assert!(waves < 10, "the waves do not end");
    }
    // the coarse result, its steps and the verification: at least three waves
    assert!(waves >= 3, "{waves} waves");
    let table = std::fs::read_to_string(dir.join("cluster/table.md")).unwrap();
    assert!(table.contains(&format!("in {waves} wave(s)")), "{table}");
    let e = ok(&run(&cl, &[]));
    assert!(e.contains("this run computed 0 tests"), "{e}");
    let here = base("here");
    ok(&run(&here, &[]));
    let params = |d: &str| {
        let mut v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(d).join("params.json")).unwrap(),
        )
        .unwrap();
        v.as_object_mut().unwrap().remove("provenance");
        v
    };
    assert_eq!(params("cluster"), params("here"));
}

//! `rockfit diagnose` refuses runs past the run-size cap before anything is written: its
//! base calibration, and the candidate calibrations `--candidates` names (issue 41).

mod bad_inputs_support;
use bad_inputs_support::{run_cases, Case};

const GOOD: &str = "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0,5.2,\nproperty,youngs_modulus_gpa,,,1.0\nproperty,poisson_ratio,,,0.2\n";

#[test]
fn diagnose_refuses_bad_inputs() {
    let cases = [
        // no base calibration: the one it would make is held to calibrate's cap
        Case {
            name: "base_calibration_without_yes",
            args: "diagnose --lab rock.csv --out out --resolution 40",
            files: vec![("rock.csv", GOOD)],
            needle: "--max-iters 10, --polish-iters 2, --seeds 3, --resolution 40 through --coarse-resolution 10, --corrections 3: about",
            code: 1,
        },
        // named candidates are priced before the comparison runs
        Case {
            name: "candidates_without_yes",
            args: "diagnose --lab rock.csv --out out --calibration cal --candidates flat_joint,rolling_resistance --max-iters 100",
            files: vec![("rock.csv", GOOD), ("cal/params.json", "{}\n")],
            needle: "2 candidate calibration(s) (flat_joint, rolling_resistance; --candidates narrows them) at --max-iters 100",
            code: 1,
        },
        Case {
            name: "iters_above_100",
            args: "diagnose --lab rock.csv --out out --max-iters 101",
            files: vec![("rock.csv", GOOD)],
            needle: "--max-iters and --polish-iters must be at most 100",
            code: 1,
        },
    ];
    run_cases("diagnose", &cases);
}

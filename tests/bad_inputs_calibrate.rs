//! `rockfit calibrate` refuses every bad input before any virtual test runs or anything is
//! written: lab files (file, line, field), options, starting params files.

mod bad_inputs_support;
use bad_inputs_support::{run_cases, Case};

const GOOD: &str = "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0,5.2,\nproperty,youngs_modulus_gpa,,,1.0\nproperty,poisson_ratio,,,0.2\n";
const GAA: &str = include_str!("../lab_data/gaa.csv");
const CAL: &str = "calibrate --lab rock.csv --out out --resolution 6";

/// A lab file `rock.csv` with `body`.
fn lab(name: &'static str, body: &'static str, needle: &'static str) -> Case {
    Case {
        name,
        args: CAL,
        files: vec![("rock.csv", body)],
        needle,
        code: 1,
    }
}

/// The good lab file and extra options.
fn opt(name: &'static str, args: &'static str, needle: &'static str, code: i32) -> Case {
    Case {
        name,
        args,
        files: vec![("rock.csv", GOOD)],
        needle,
        code,
    }
}

/// The good lab file and a `--start start.json` with `body`.
fn start(name: &'static str, body: &'static str, needle: &'static str) -> Case {
    Case {
        name,
        args: "calibrate --lab rock.csv --out out --start start.json",
        files: vec![("rock.csv", GOOD), ("start.json", body)],
        needle,
        code: 1,
    }
}

#[test]
fn calibrate_refuses_bad_inputs() {
    let cases = [
        // lab files
        lab("empty", "", "test_type"),
        lab("header_only", "test_type,id,sigma3_mpa,sigma1_mpa,value\n", "no test rows"),
        lab("not_a_number", "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0,5.2,\nucs,U2,0,five,\nproperty,youngs_modulus_gpa,,,1.0\nproperty,poisson_ratio,,,0.2\n", "rock.csv:3: field `sigma1_mpa`"),
        lab("unknown_type", "test_type,id,sigma3_mpa,sigma1_mpa,value\nuniaxial,U1,0,5.2,\n", "uniaxial"),
        lab("short_row", "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0\n", "rock.csv:2"),
        lab("no_modulus", "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0,5.2,\n", "Young's modulus"),
        lab("negative_ucs", "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0,-5.2,\nproperty,youngs_modulus_gpa,,,1.0\nproperty,poisson_ratio,,,0.2\n", "field `sigma1_mpa`"),
        lab("poisson", "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0,5.2,\nproperty,youngs_modulus_gpa,,,1.0\nproperty,poisson_ratio,,,0.7\n", "poisson_ratio"),
        lab("modulus_negative", "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0,5.2,\nproperty,youngs_modulus_gpa,,,-1.0\nproperty,poisson_ratio,,,0.2\n", "youngs_modulus_gpa"),
        lab("sigma3_negative", "test_type,id,sigma3_mpa,sigma1_mpa,value\ntriaxial,T1,-1,5.2,\nproperty,youngs_modulus_gpa,,,1.0\nproperty,poisson_ratio,,,0.2\n", "field `sigma3_mpa`"),
        lab("unknown_property", "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0,5.2,\nproperty,density,,,1.0\n", "density"),
        lab("no_header_column", "kind,id,sigma1_mpa\nucs,U1,5.2\n", "test_type"),
        Case { name: "lab_missing", args: "calibrate --lab nope.csv --out out", files: vec![], needle: "nope.csv", code: 1 },
        Case { name: "lab_option_missing", args: "calibrate --out out", files: vec![], needle: "--lab", code: 2 },
        // options
        opt("resolution_zero", "calibrate --lab rock.csv --out out --resolution 0", "--resolution", 1),
        opt("resolution_negative", "calibrate --lab rock.csv --out out --resolution -5", "--resolution", 1),
        opt("resolution_huge", "calibrate --lab rock.csv --out out --resolution 500", "--resolution", 1),
        opt("seeds_zero", "calibrate --lab rock.csv --out out --seeds 0", "--seeds", 1),
        opt("seeds_negative", "calibrate --lab rock.csv --out out --seeds -2", "--seeds", 2),
        opt("seeds_text", "calibrate --lab rock.csv --out out --seeds abc", "--seeds", 2),
        opt("threads_zero", "calibrate --lab rock.csv --out out --threads 0", "--threads", 1),
        opt("tolerance_big", "calibrate --lab rock.csv --out out --tolerance 0.9", "--tolerance", 1),
        opt("tolerance_zero", "calibrate --lab rock.csv --out out --tolerance 0", "--tolerance", 1),
        opt("tolerance_negative", "calibrate --lab rock.csv --out out --tolerance -0.1", "--tolerance", 1),
        opt("max_iters_zero", "calibrate --lab rock.csv --out out --max-iters 0", "--max-iters", 1),
        opt("rate_negative", "calibrate --lab rock.csv --out out --strain-per-step -1e-6", "--strain-per-step", 1),
        opt("seed_overflow", "calibrate --lab rock.csv --out out --seed 18446744073709551615", "--seed", 1),
        opt("start_missing", "calibrate --lab rock.csv --out out --start nope.json", "nope.json", 1),
        // starting params
        start("start_array", "[1,2,3]", "JSON object"),
        start("start_density", "{\"density_kg_m3\": 1e300}", "density_kg_m3"),
        start("start_unknown", "{\"friction_coefficient\": 0.5}", "friction_coefficient"),
        start("start_type", "{\n\"friction\": true\n}", "line 2"),
        // issue 41 leftovers
        opt("seeds_without_yes", "calibrate --lab rock.csv --out out --seeds 50", "pass --yes", 1),
        Case {
            name: "foreign_params_json",
            args: CAL,
            files: vec![("rock.csv", GOOD), ("out/params.json", "{}\n")],
            needle: "out/params.json: a file that rockfit did not write",
            code: 1,
        },
        start("start_provenance_resolution", "{\"provenance\": {\"resolution\": 1000, \"disc_resolution\": 15, \"radius_ratio\": 1.66, \"genesis_version\": 5, \"cube_side_m\": 0.16, \"disc_diameter_m\": 0.05, \"seeds\": [1], \"written_by\": \"x\"}}", "start.json: provenance.resolution 1000"),
        // the calibration's run size: its usual tests, or a tenth of its bound when the
        // limits are far past the usual run (issue 41)
        opt("max_iters_without_yes", "calibrate --lab rock.csv --out out --max-iters 100000", "--max-iters 100000, --polish-iters 2, --seeds 3, --resolution 10: about", 1),
        Case {
            name: "polish_iters_without_yes",
            args: "calibrate --lab gaa.csv --out out --resolution 6 --polish-iters 10000",
            files: vec![("gaa.csv", GAA)],
            needle: "--polish-iters 10000, --seeds 3, --resolution 6: about",
            code: 1,
        },
        // a corrected calibration (coarse stages at 10) prices its fine steps and check;
        // a direct one at 20 is priced as the whole sequence there
        opt("resolution_without_yes", "calibrate --lab rock.csv --out out --resolution 40", "--resolution 40 through --coarse-resolution 10, --corrections 3: about", 1),
        opt("direct_resolution_without_yes", "calibrate --lab rock.csv --out out --resolution 20 --coarse-resolution 20", "--seeds 3, --resolution 20: about", 1),
        opt("coarse_resolution_out_of_range", "calibrate --lab rock.csv --out out --resolution 20 --coarse-resolution 2", "--coarse-resolution (cube side / Dmin) must be in [3, 200], got 2", 1),
        opt("cluster_without_correction", "calibrate --lab rock.csv --out out --resolution 6 --emit-slurm jobs", "--resolution 6 must be above --coarse-resolution 10", 1),
        opt("task_without_wave", "calibrate --lab rock.csv --out out --resolution 20 --task 3", "--wave", 2),
        opt("coarse_resolution_below_working", "calibrate --lab rock.csv --out out --resolution 20 --coarse-resolution 4", "--coarse-resolution 4 is below the working minimum", 1),
        Case {
            name: "edited_params_json",
            args: CAL,
            files: vec![
                ("rock.csv", GOOD),
                ("out/params.json", "{\"friction\": 0.9}\n"),
                ("out/.rockfit-manifest.jsonl", "{\"file\":\"params.json\",\"command\":\"cargo run --release -- calibrate\",\"fnv1a64\":\"0123456789abcdef\"}\n"),
            ],
            needle: "out/params.json: changed since rockfit wrote it",
            code: 1,
        },
    ];
    run_cases("calibrate", &cases);
}

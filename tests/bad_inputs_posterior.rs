//! `rockfit posterior` refuses runs past the run-size cap before anything is written: its
//! DEM design, refinement and verification, and its sampling (issue 41).

mod bad_inputs_support;
use bad_inputs_support::{run_cases, Case};

const GOOD: &str = "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0,5.2,\nproperty,youngs_modulus_gpa,,,1.0\nproperty,poisson_ratio,,,0.2\n";
const P: &str = "posterior --lab rock.csv --params p.json --out out";

fn opt(name: &'static str, args: &'static str, needle: &'static str, code: i32) -> Case {
    Case {
        name,
        args,
        files: vec![("rock.csv", GOOD), ("p.json", "{}\n")],
        needle,
        code,
    }
}

#[test]
fn posterior_refuses_bad_inputs() {
    let cases = [
        opt(
            "design_without_yes",
            "posterior --lab rock.csv --params p.json --out out --design 2000",
            "--design 2000 + --refine 12 + --verify 8 DEM evaluations on --seeds 3 at --resolution 10, --walkers 32 × --steps 3000: 6063 virtual tests",
            1,
        ),
        opt(
            "sampling_without_yes",
            "posterior --lab rock.csv --params p.json --out out --walkers 1000 --steps 1000000",
            "--walkers 1000 × --steps 1000000",
            1,
        ),
        opt("resolution_without_yes", "posterior --lab rock.csv --params p.json --out out --resolution 30", "pass --yes to run it anyway", 1),
        opt("design_small", "posterior --lab rock.csv --params p.json --out out --design 3", "--design must be at least 7", 1),
        Case {
            name: "edited_report",
            args: P,
            files: vec![
                ("rock.csv", GOOD),
                ("p.json", "{}\n"),
                ("out/README.md", "Regenerate: `cargo run --release -- posterior`\n\nmy notes\n"),
                ("out/.rockfit-manifest.jsonl", "{\"file\":\"README.md\",\"command\":\"cargo run --release -- posterior\",\"fnv1a64\":\"0123456789abcdef\"}\n"),
            ],
            needle: "out/README.md: changed since rockfit wrote it",
            code: 1,
        },
    ];
    run_cases("posterior", &cases);
}

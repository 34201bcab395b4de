//! `rockfit bench` refuses bad options before building a sample.

mod bad_inputs_support;
use bad_inputs_support::{run_cases, Case};

fn o(name: &'static str, args: &'static str, needle: &'static str, code: i32) -> Case {
    Case {
        name,
        args,
        files: vec![],
        needle,
        code,
    }
}

#[test]
fn bench_refuses_bad_inputs() {
    let cases = [
        o("threads_zero", "bench --threads 0", "--threads", 1),
        // The projection reads a committed calibration and writes only with --report.
        o(
            "project_without_report",
            concat!(
                "bench --project-calibration ",
                env!("CARGO_MANIFEST_DIR"),
                "/reports/calibration/gaa_ldmin30"
            ),
            "--report",
            1,
        ),
        o(
            "project_below_the_run",
            concat!(
                "bench --project-calibration ",
                env!("CARGO_MANIFEST_DIR"),
                "/reports/calibration/gaa_ldmin30 --to-resolution 20 --report {D}/out"
            ),
            "--to-resolution",
            1,
        ),
        o(
            "project_a_direct_calibration",
            concat!(
                "bench --project-calibration ",
                env!("CARGO_MANIFEST_DIR"),
                "/reports/calibration/gaa --report {D}/out"
            ),
            "no correction",
            1,
        ),
        o(
            "project_no_calibration",
            "bench --project-calibration {D}/nothing --report {D}/out",
            "summary.json",
            1,
        ),
        o("threads_list_zero", "bench --threads 1,0", "--threads", 1),
        o("threads_negative", "bench --threads -1", "--threads", 2),
        o("steps_zero", "bench --steps 0", "--steps", 1),
        o("balls_few", "bench --balls 5", "--balls", 1),
        o("rounds_zero", "bench --rounds 0", "--rounds", 1),
        o(
            "fast_elastic_half",
            "bench --fast-elastic 0.5",
            "--fast-elastic",
            1,
        ),
        o(
            "platen_speed",
            "bench --platen-speed -1",
            "--platen-speed",
            1,
        ),
        o(
            "bond_gap",
            "bench --bond-gap-ratio -0.5",
            "--bond-gap-ratio",
            1,
        ),
        o(
            "genesis_balls_few",
            "bench --genesis --genesis-balls 50",
            "--genesis-balls",
            1,
        ),
        // Refused before the engine bench, not after it (the genesis table runs later).
        o(
            "genesis_balls_few_with_time_to_solution",
            "bench --genesis --genesis-balls 1000,50 --time-to-solution 15",
            "--genesis-balls",
            1,
        ),
        o(
            "yade_rate",
            "bench --yade-particle-steps-per-s -1",
            "--yade-particle-steps-per-s",
            1,
        ),
        // options that need --time-to-solution; memory before allocation (issue 41)
        o(
            "fast_elastic_alone",
            "bench --fast-elastic 4",
            "--fast-elastic applies only with --time-to-solution",
            1,
        ),
        o(
            "yade_ucs_alone",
            "bench --yade-ucs",
            "--yade-ucs applies only with --time-to-solution",
            1,
        ),
        o(
            "mid_rate_alone",
            "bench --mid-rate 2",
            "--mid-rate applies only with --time-to-solution",
            1,
        ),
        o(
            "memory_balls_huge",
            "bench --memory-balls 200000000",
            "--memory-balls 200000000: a world of that many balls needs about",
            1,
        ),
        // issue 41 leftovers: each value of a list once
        o(
            "threads_twice",
            "bench --threads 1,2,1",
            "--threads: `1` is listed twice",
            1,
        ),
        o(
            "time_to_solution_twice",
            "bench --time-to-solution 8,10,8",
            "--time-to-solution: `8` is listed twice",
            1,
        ),
        // no cap to lift: bench sizes are refused or run, never asked about
        o("yes", "bench --yes", "unexpected argument '--yes'", 2),
    ];
    run_cases("bench", &cases);
}

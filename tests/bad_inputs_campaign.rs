//! `rockfit campaign` refuses every bad input before anything is written (not even `runs/`):
//! options, params files, schedules, study specs.

mod bad_inputs_support;
use bad_inputs_support::{run_cases, Case};

const SCHED: &str =
    r#"{"name": "t", "seeds": 1, "resolution": 6, "levels": [{"sigma3": 0, "sigma2": [0, 1]}]}"#;

/// The good schedule `s.json` and options.
fn opt(name: &'static str, args: &'static str, needle: &'static str, code: i32) -> Case {
    Case {
        name,
        args,
        files: vec![("s.json", SCHED)],
        needle,
        code,
    }
}

/// A schedule `s.json` with `body`.
fn sched(name: &'static str, body: &'static str, needle: &'static str) -> Case {
    Case {
        name,
        args: "campaign --params table4 --schedule s.json --out out",
        files: vec![("s.json", body)],
        needle,
        code: 1,
    }
}

/// The good schedule and a params file `p.json` with `body`.
fn params(name: &'static str, body: &'static str, needle: &'static str) -> Case {
    Case {
        name,
        args: "campaign --params p.json --schedule s.json --out out",
        files: vec![("s.json", SCHED), ("p.json", body)],
        needle,
        code: 1,
    }
}

/// A study spec `st.json` with `body`.
fn study(name: &'static str, body: &'static str, needle: &'static str) -> Case {
    Case {
        name,
        args: "campaign --params table4 --study st.json --out out",
        files: vec![("st.json", body)],
        needle,
        code: 1,
    }
}

const C: &str = "campaign --params table4 --schedule s.json --out out";

const C_POST: &str = "campaign --posterior post --schedule s.json --out out";
/// A good posterior folder's files (one knob).
const SAMPLES: &str = "draw,weight,friction,log_posterior\n0,0.5,0.5,-1\n1,0.5,0.6,-2\n";
const POST_JSON: &str = r#"{"axes": [{"knob": "friction"}], "base_params": {}}"#;

/// `rockfit campaign --posterior post` with the good schedule and the posterior's `files`
/// (a later `s.json` replaces the good one).
fn post(
    name: &'static str,
    args: &'static str,
    files: Vec<(&'static str, &'static str)>,
    needle: &'static str,
) -> Case {
    let mut all = vec![("s.json", SCHED)];
    all.extend(files);
    Case {
        name,
        args,
        files: all,
        needle,
        code: 1,
    }
}

#[test]
fn campaign_refuses_bad_inputs() {
    let cases = [
        // options (issue 13 items 3, 4, 6)
        opt("resolution_zero", "campaign --params table4 --schedule s.json --out out --resolution 0", "--resolution", 1),
        opt("resolution_negative", "campaign --params table4 --schedule s.json --out out --resolution -5", "--resolution", 1),
        opt("resolution_huge", "campaign --params table4 --schedule s.json --out out --resolution 900", "--resolution", 1),
        opt("seeds_zero", "campaign --params table4 --schedule s.json --out out --seeds 0", "--seeds", 1),
        opt("seeds_negative", "campaign --params table4 --schedule s.json --out out --seeds -1", "--seeds", 2),
        opt("threads_zero", "campaign --params table4 --schedule s.json --out out --threads 0", "--threads", 1),
        opt("ucs_zero", "campaign --params table4 --schedule s.json --out out --ucs-mpa 0", "--ucs-mpa", 1),
        opt("ucs_negative", "campaign --params table4 --schedule s.json --out out --ucs-mpa -3", "--ucs-mpa", 1),
        opt("grid_one", "campaign --params table4 --schedule s.json --out out --grid 1", "--grid", 1),
        opt("max_steps_zero", "campaign --params table4 --schedule s.json --out out --max-steps 0", "--max-steps", 1),
        opt("fast_elastic_slow", "campaign --params table4 --schedule s.json --out out --fast-elastic 0.5", "--fast-elastic", 1),
        opt("mid_rate_slow", "campaign --params table4 --schedule s.json --out out --mid-rate 0.5", "--mid-rate", 1),
        opt("paper_and_resolution", "campaign --params table4 --schedule s.json --out out --resolution 8 --paper-resolution", "--paper-resolution", 2),
        opt("no_out", "campaign --params table4 --schedule s.json", "--out", 2),
        opt("params_missing", "campaign --params nope.json --schedule s.json --out out", "nope.json", 1),
        opt("schedule_missing", "campaign --params table4 --schedule nope.json --out out", "nope.json", 1),
        opt("study_missing", "campaign --params table4 --study nope.json --out out", "nope.json", 1),
        Case { name: "study_and_seeds", args: "campaign --params table4 --study st.json --out out --seeds 2", files: vec![("st.json", "{}")], needle: "--seeds", code: 1 },
        Case { name: "study_and_ucs", args: "campaign --params table4 --study st.json --out out --ucs-mpa 5", files: vec![("st.json", "{}")], needle: "--ucs-mpa", code: 1 },
        // params files
        params("params_array", "[1,2,3]", "JSON object"),
        params("params_density", "{\"density_kg_m3\": 1e300}", "density_kg_m3"),
        params("params_unknown", "{\"frction\": 1}", "frction"),
        params("params_syntax", "{\n\"friction\": ,\n}", "line 2"),
        // schedules
        sched("schedule_syntax", "{\n\"name\": \"t\",,\n}", "line 2"),
        sched("schedule_array", "[]", "s.json"),
        sched("schedule_unknown_key", r#"{"name": "t", "levls": []}"#, "levls"),
        sched("schedule_no_levels", r#"{"name": "t", "levels": []}"#, "levels"),
        sched("schedule_empty_name", r#"{"name": "", "levels": [{"sigma3": 0, "sigma2": [0]}]}"#, "name"),
        sched("schedule_seeds_zero", r#"{"name": "t", "seeds": 0, "levels": [{"sigma3": 0, "sigma2": [0]}]}"#, "seeds"),
        sched("schedule_resolution_zero", r#"{"name": "t", "resolution": 0, "levels": [{"sigma3": 0, "sigma2": [0]}]}"#, "resolution"),
        sched("schedule_sigma3_negative", r#"{"name": "t", "levels": [{"sigma3": -1, "sigma2": [0]}]}"#, "sigma3"),
        sched("schedule_sigma2_below", r#"{"name": "t", "levels": [{"sigma3": 2, "sigma2": [1]}]}"#, "sigma2"),
        sched("schedule_sigma2_empty", r#"{"name": "t", "levels": [{"sigma3": 0, "sigma2": []}]}"#, "sigma2"),
        sched("schedule_step_zero", r#"{"name": "t", "levels": [{"sigma3": 0, "sigma2_step": 0, "sigma2_count": 2}]}"#, "sigma2_step"),
        sched("schedule_count_zero", r#"{"name": "t", "levels": [{"sigma3": 0, "sigma2_step": 1, "sigma2_count": 0}]}"#, "sigma2_count"),
        sched("schedule_side_zero", r#"{"name": "t", "side_mm": 0, "levels": [{"sigma3": 0, "sigma2": [0]}]}"#, "side"),
        sched("schedule_stereonet_negative", r#"{"name": "t", "levels": [{"sigma3": 0, "sigma2": [0]}], "stereonets": [[-1, 0]]}"#, "stereonets"),
        // study specs
        study("study_syntax", "{\n\"name\": ,\n}", "line 2"),
        study("study_unknown_vary", r#"{"name": "s", "vary": "colour", "values": [1], "tests": [{"kind": "ucs"}]}"#, "colour"),
        study("study_no_values", r#"{"name": "s", "vary": "friction", "values": [], "tests": [{"kind": "ucs"}]}"#, "values"),
        study("study_bad_value", r#"{"name": "s", "vary": "friction", "values": [-1], "tests": [{"kind": "ucs"}]}"#, "friction"),
        // the tests of a study (TestSpec in its MPa form): stray, foreign or missing fields,
        // unknown kinds and bad stresses are refused with the line
        study("study_test_stray_field", "{\"name\": \"s\", \"vary\": \"friction\", \"values\": [1],\n\"tests\": [{\"kind\": \"triaxial\", \"confining_mpa\": 1, \"colour\": 2}]}", "unknown field `colour`"),
        study("study_test_stray_field_line", "{\"name\": \"s\", \"vary\": \"friction\", \"values\": [1],\n\"tests\": [{\"kind\": \"ucs\", \"colour\": 2}]}", "line 2"),
        study("study_test_foreign_field", r#"{"name": "s", "vary": "friction", "values": [1], "tests": [{"kind": "ucs", "sigma3_mpa": 1}]}"#, "unknown field `sigma3_mpa`"),
        study("study_test_unknown_kind", r#"{"name": "s", "vary": "friction", "values": [1], "tests": [{"kind": "shear"}]}"#, "shear"),
        study("study_test_missing_stress", r#"{"name": "s", "vary": "friction", "values": [1], "tests": [{"kind": "true_triaxial", "sigma3_mpa": 1}]}"#, "sigma2_mpa"),
        study("study_test_bad_stresses", r#"{"name": "s", "vary": "friction", "values": [1], "tests": [{"kind": "triaxial", "sigma3_mpa": -1}]}"#, "σ2 ≥ σ3 ≥ 0"),
        // counts, labels, seeds, Slurm formats (issue 41)
        sched("sigma2_count_huge", r#"{"name": "t", "seeds": 1, "resolution": 6, "levels": [{"sigma3": 0, "sigma2_step": 1, "sigma2_count": 1000000}]}"#, "1000000 states, more than 10000"),
        sched("labels_collide", r#"{"name": "t", "seeds": 1, "resolution": 6, "levels": [{"sigma3": 0, "sigma2_step": 0.0001, "sigma2_count": 3}]}"#, "share the label `s3_0.000_s2_0.000`"),
        sched("seed_base_overflow", r#"{"name": "t", "seeds": 2, "seed_base": 18446744073709551615, "resolution": 6, "levels": [{"sigma3": 0, "sigma2": [0]}]}"#, "`seed_base` 18446744073709551615 + `seeds` 2 overflow"),
        sched("resolution_no_core", r#"{"name": "t", "seeds": 1, "resolution": 4, "levels": [{"sigma3": 0, "sigma2": [0]}]}"#, "below the working minimum"),
        sched("bom", "\u{feff}{\"name\": \"t\", \"seeds\": 0, \"levels\": [{\"sigma3\": 0, \"sigma2\": [0]}]}", "field `seeds` must be at least 1"),
        opt("slurm_time_hours", "campaign --params table4 --schedule s.json --out out --emit-slurm sl --slurm-time 2h", "`2h` is no Slurm time", 2),
        opt("slurm_time_minutes_bad", "campaign --params table4 --schedule s.json --out out --emit-slurm sl --slurm-time 1:2:3:4", "is no Slurm time", 2),
        opt("slurm_mem_gb", "campaign --params table4 --schedule s.json --out out --emit-slurm sl --slurm-mem 4GB", "`4GB` is no Slurm memory size", 2),
        opt("slurm_mem_fraction", "campaign --params table4 --schedule s.json --out out --emit-slurm sl --slurm-mem 4.5G", "is no Slurm memory size", 2),
        opt("resolution_option_no_core", "campaign --params table4 --schedule s.json --out out --resolution 4", "--resolution 4 is below the working minimum", 1),
        opt("reach_emit_slurm", "campaign --params table4 --reach r.json --out out --emit-slurm sl", "the cluster options (--emit-slurm, --task, --collect, --list-missing) does not apply to --reach", 1),
        opt("reach_task", "campaign --params table4 --reach r.json --out out --task 0", "does not apply to --reach", 1),
        opt("reach_seeds", "campaign --params table4 --reach r.json --out out --seeds 2", "--seeds does not apply to --reach", 1),
        opt("study_grid", "campaign --params table4 --study st.json --out out --grid 50", "--grid does not apply to --study", 1),
        opt("study_bootstrap", "campaign --params table4 --study st.json --out out --bootstrap 50", "--bootstrap does not apply to --study", 1),
        opt("grid_huge", "campaign --params table4 --schedule s.json --out out --grid 100000", "--grid 100000 is above 500", 1),
        Case {
            name: "foreign_readme",
            args: "campaign --params table4 --schedule s.json --out out",
            files: vec![("s.json", SCHED), ("out/README.md", "# My notes\n")],
            needle: "a README.md that rockfit did not write",
            code: 1,
        },
        // issue 41 leftovers
        Case {
            name: "foreign_strengths",
            args: C,
            files: vec![("s.json", SCHED), ("out/strengths.csv", "my,table\n")],
            needle: "out/strengths.csv: a file that rockfit did not write",
            code: 1,
        },
        params("provenance_resolution", "{\"provenance\": {\"resolution\": 1000, \"disc_resolution\": 15, \"radius_ratio\": 1.66, \"genesis_version\": 5, \"cube_side_m\": 0.16, \"disc_diameter_m\": 0.05, \"seeds\": [1], \"written_by\": \"x\"}}", "p.json: provenance.resolution 1000"),
        sched(
            "hours_without_yes",
            r#"{"name": "t", "seeds": 1, "resolution": 30, "levels": [{"sigma3": 0, "sigma2_step": 0.01, "sigma2_count": 100}]}"#,
            "pass --yes",
        ),
        // a confinement in kPa is warned about (seen here in a run refused for its size)
        sched(
            "confinement_kpa",
            r#"{"name": "t", "seeds": 1, "resolution": 30, "levels": [{"sigma3": 1128, "sigma2_step": 0.01, "sigma2_count": 60}]}"#,
            "t: largest sigma3 1128 MPa is 200× the model's UCS",
        ),
        study(
            "study_value_twice",
            r#"{"name": "f", "vary": "friction", "values": [0.2, 0.4, 0.2], "tests": [{"kind": "ucs"}], "seeds": 1, "resolution": 6}"#,
            "`0.2` is listed twice",
        ),
        Case {
            name: "reach_confining_twice",
            args: "campaign --params table4 --reach r.json --out out",
            files: vec![("r.json", r#"{"name": "r", "settings": [{"name": "a", "extension": "base"}], "resolutions": [10], "seeds": 1, "confining_mpa": [1, 2, 1]}"#)],
            needle: "`confining_mpa`: `1` is listed twice",
            code: 1,
        },
        Case {
            name: "reach_setting_twice",
            args: "campaign --params table4 --reach r.json --out out",
            files: vec![("r.json", r#"{"name": "r", "settings": [{"name": "a", "extension": "base"}, {"name": "a", "extension": "base"}], "resolutions": [10], "seeds": 1, "confining_mpa": [1, 2]}"#)],
            needle: "`settings` names: `a` is listed twice",
            code: 1,
        },
        // campaign --posterior (issue 44, part 3)
        post("posterior_no_samples", C_POST, vec![("post/posterior.json", POST_JSON)], "post: no samples.csv"),
        post("posterior_no_json", C_POST, vec![("post/samples.csv", SAMPLES)], "post: no posterior.json"),
        post("posterior_zero_weights", C_POST, vec![("post/samples.csv", "draw,weight,friction,log_posterior\n0,0,0.5,-1\n1,0,0.6,-2\n"), ("post/posterior.json", POST_JSON)], "every weight is zero"),
        post("posterior_negative_weight", C_POST, vec![("post/samples.csv", "draw,weight,friction,log_posterior\n0,1,0.5,-1\n1,-1,0.6,-2\n"), ("post/posterior.json", POST_JSON)], "post/samples.csv line 3: `weight` is -1"),
        post("posterior_bad_number", C_POST, vec![("post/samples.csv", "draw,weight,friction,log_posterior\n0,1,abc,-1\n"), ("post/posterior.json", POST_JSON)], "post/samples.csv line 2: `friction` is `abc`"),
        post("posterior_unknown_knob", C_POST, vec![("post/samples.csv", "draw,weight,colour,log_posterior\n0,1,0.5,-1\n"), ("post/posterior.json", POST_JSON)], "no micro-parameter `colour`"),
        post("posterior_knobs_differ", C_POST, vec![("post/samples.csv", SAMPLES), ("post/posterior.json", r#"{"axes": [{"knob": "modulus"}], "base_params": {}}"#)], "differ from posterior.json's axes"),
        post("posterior_draw_twice", C_POST, vec![("post/samples.csv", "draw,weight,friction,log_posterior\n0,1,0.5,-1\n0,1,0.6,-2\n"), ("post/posterior.json", POST_JSON)], "draw 0 is listed twice"),
        post("posterior_draw_bad_params", C_POST, vec![("post/samples.csv", "draw,weight,friction,log_posterior\n4,1,-0.5,-1\n"), ("post/posterior.json", POST_JSON)], "post/samples.csv line 2 (draw 4)"),
        post("posterior_fraction_schedule", C_POST, vec![("post/samples.csv", SAMPLES), ("post/posterior.json", POST_JSON), ("s.json", r#"{"name": "t", "seeds": 1, "resolution": 6, "unit": "ucs_fraction", "levels": [{"sigma3": 0, "sigma2": [0]}]}"#)], "--posterior needs a schedule in MPa, or --ucs-mpa"),
        post("posterior_draws_over_cap", "campaign --posterior post --posterior-draws 33 --schedule s.json --out out", vec![("post/samples.csv", SAMPLES), ("post/posterior.json", POST_JSON)], "--posterior-draws must be in [1, 32]"),
        post("posterior_draws_zero", "campaign --posterior post --posterior-draws 0 --schedule s.json --out out", vec![("post/samples.csv", SAMPLES), ("post/posterior.json", POST_JSON)], "--posterior-draws must be in [1, 32]"),
        post("posterior_emit_slurm", "campaign --posterior post --schedule s.json --out out --emit-slurm sl", vec![("post/samples.csv", SAMPLES), ("post/posterior.json", POST_JSON)], "--posterior cannot be used with the cluster options"),
        Case { name: "posterior_with_reach", args: "campaign --posterior post --reach r.json --out out", files: vec![("post/samples.csv", SAMPLES), ("post/posterior.json", POST_JSON)], needle: "'--posterior <POSTERIOR>' cannot be used with '--reach <REACH>'", code: 2 },
        Case { name: "posterior_with_study", args: "campaign --posterior post --study st.json --out out", files: vec![("post/samples.csv", SAMPLES), ("post/posterior.json", POST_JSON)], needle: "cannot be used with", code: 2 },
        Case { name: "posterior_with_params", args: "campaign --posterior post --params table4 --schedule s.json --out out", files: vec![("s.json", SCHED)], needle: "cannot be used with", code: 2 },
        opt("posterior_draws_alone", "campaign --params table4 --schedule s.json --out out --posterior-draws 4", "--posterior-draws needs --posterior", 1),
        // run sizes of studies and reach specs, --yes where no estimate applies, edited
        // outputs (issue 41)
        study(
            "study_hours_without_yes",
            r#"{"name": "f", "vary": "friction", "values": [0.2, 0.4, 0.6, 0.8, 1.0], "tests": [{"kind": "ucs"}], "seeds": 20, "resolution": 30}"#,
            "st.json: 5 values × 1 tests × 20 seeds: 100 virtual tests at L/Dmin 30 would take about 4 h 03 min of CPU time",
        ),
        study(
            "study_resolutions_without_yes",
            r#"{"name": "r", "vary": "resolution", "values": [10, 40, 60], "tests": [{"kind": "ucs"}], "seeds": 3}"#,
            "9 virtual tests at L/Dmin 10–60",
        ),
        study(
            "study_billion_seeds",
            r#"{"name": "f", "vary": "friction", "values": [0.2], "tests": [{"kind": "ucs"}], "seeds": 1000000000, "resolution": 6}"#,
            "1000000000 virtual tests at L/Dmin 6",
        ),
        Case {
            name: "reach_hours_without_yes",
            args: "campaign --params table4 --reach r.json --out out",
            files: vec![("r.json", r#"{"name": "r", "settings": [{"name": "a", "extension": "base"}], "resolutions": [30], "seeds": 20, "confining_mpa": [1, 2]}"#)],
            needle: "r.json: 1 settings × their resolutions × 4 tests × 20 seeds: 80 virtual tests at L/Dmin 30",
            code: 1,
        },
        opt("yes_emit_slurm", "campaign --params table4 --schedule s.json --out out --emit-slurm sl --yes", "--yes does not apply to the cluster options", 1),
        opt("yes_task", "campaign --params table4 --schedule s.json --out out --task 0 --yes", "--yes does not apply to the cluster options", 1),
        Case {
            name: "edited_strengths",
            args: C,
            files: vec![
                ("s.json", SCHED),
                ("out/strengths.csv", "state,peak\nmy edit\n"),
                ("out/.rockfit-manifest.jsonl", "{\"file\":\"strengths.csv\",\"command\":\"cargo run --release -- campaign\",\"fnv1a64\":\"0123456789abcdef\"}\n"),
            ],
            needle: "out/strengths.csv: changed since rockfit wrote it",
            code: 1,
        },
    ];
    let _ = C;
    run_cases("campaign", &cases);
}

//! `rockfit simulate` refuses every bad input before running or writing anything:
//! params files, test-specific options, ranges, counts, negative numbers as values.

mod bad_inputs_support;
use bad_inputs_support::{run_cases, Case};

fn p(name: &'static str, args: &'static str, body: &'static str, needle: &'static str) -> Case {
    // a params file `p.json` with `body`, then `simulate ucs --params p.json ARGS`
    Case {
        name,
        args,
        files: vec![("p.json", body)],
        needle,
        code: 1,
    }
}

fn o(name: &'static str, args: &'static str, needle: &'static str, code: i32) -> Case {
    Case {
        name,
        args,
        files: vec![],
        needle,
        code,
    }
}

const PARAMS: &str = "simulate ucs --resolution 8 --out out --params p.json";

#[test]
fn simulate_refuses_bad_inputs() {
    let cases = [
        // params files (issue 13 items 1, 2)
        p("array", PARAMS, "[1,2,3]", "JSON object"),
        p("number", PARAMS, "5", "JSON object"),
        p("string", PARAMS, "\"x\"", "JSON object"),
        p("null", PARAMS, "null", "JSON object"),
        p("empty_file", PARAMS, "", "p.json"),
        p("syntax", PARAMS, "{\n\"friction\": }", "line 2"),
        p("type", PARAMS, "{\n\"friction\": \"high\"\n}", "line 2"),
        p("unknown_field", PARAMS, "{\"fricton\": 0.5}", "fricton"),
        p("bond_kind", PARAMS, "{\"bond_kind\": \"glue\"}", "glue"),
        p(
            "density_huge",
            PARAMS,
            "{\"density_kg_m3\": 1e300}",
            "density_kg_m3",
        ),
        p(
            "density_zero",
            PARAMS,
            "{\"density_kg_m3\": 0}",
            "density_kg_m3",
        ),
        p(
            "modulus_tiny",
            PARAMS,
            "{\"contact_modulus_pa\": 1}",
            "contact_modulus_pa",
        ),
        p(
            "bond_modulus_huge",
            PARAMS,
            "{\"bond_modulus_pa\": 1e20}",
            "bond_modulus_pa",
        ),
        p(
            "kr_huge",
            PARAMS,
            "{\"contact_stiffness_ratio\": 1e6}",
            "contact_stiffness_ratio",
        ),
        p(
            "friction_negative",
            PARAMS,
            "{\"friction\": -1}",
            "friction",
        ),
        p("friction_huge", PARAMS, "{\"friction\": 100}", "friction"),
        p(
            "damping",
            PARAMS,
            "{\"local_damping\": 1.5}",
            "local_damping",
        ),
        p(
            "strength_zero",
            PARAMS,
            "{\"bond_tensile_mean_pa\": 0}",
            "bond_tensile_mean_pa",
        ),
        p(
            "std_negative",
            PARAMS,
            "{\"bond_shear_std_pa\": -1}",
            "bond_shear_std_pa",
        ),
        p(
            "lambda",
            PARAMS,
            "{\"bond_radius_multiplier\": 50}",
            "bond_radius_multiplier",
        ),
        p(
            "crack_fraction",
            PARAMS,
            "{\"initial_crack_fraction\": 2}",
            "initial_crack_fraction",
        ),
        p(
            "wall_factor",
            PARAMS,
            "{\"wall_stiffness_factor\": 0}",
            "wall_stiffness_factor",
        ),
        o(
            "params_missing",
            "simulate ucs --out out --params nope.json",
            "nope.json",
            1,
        ),
        // options that do not apply (item 5)
        o(
            "ucs_sigma3",
            "simulate ucs --sigma3-mpa 3 --out out",
            "--sigma3-mpa",
            1,
        ),
        o(
            "ucs_sigma2",
            "simulate ucs --sigma2-mpa 3 --out out",
            "--sigma2-mpa",
            1,
        ),
        o(
            "triaxial_sigma2",
            "simulate triaxial --sigma3-mpa 1 --sigma2-mpa 3 --out out",
            "--sigma2-mpa",
            1,
        ),
        o(
            "brazilian_sigma3",
            "simulate brazilian --sigma3-mpa 1 --out out",
            "--sigma3-mpa",
            1,
        ),
        o(
            "vtk_every_without_vtk",
            "simulate ucs --vtk-every-strain 0.01 --out out",
            "--vtk-every-strain",
            1,
        ),
        // negative numbers reach the domain check (item 6)
        o(
            "sigma3_negative",
            "simulate triaxial --sigma3-mpa -1 --out out",
            "--sigma3-mpa",
            1,
        ),
        o(
            "resolution_negative",
            "simulate ucs --resolution -5 --out out",
            "--resolution",
            1,
        ),
        o(
            "rate_negative",
            "simulate ucs --strain-per-step -1e-6 --out out",
            "--strain-per-step",
            1,
        ),
        o(
            "size_negative",
            "simulate ucs --size-mm -10 --out out",
            "--size-mm",
            1,
        ),
        o(
            "seeds_negative",
            "simulate ucs --seeds -1 --out out",
            "--seeds",
            2,
        ),
        // ranges and counts (items 3, 4)
        o(
            "sigma3_nan",
            "simulate triaxial --sigma3-mpa nan --out out",
            "--sigma3-mpa",
            1,
        ),
        o(
            "sigma2_below",
            "simulate true-triaxial --sigma3-mpa 2 --sigma2-mpa 1 --out out",
            "--sigma2-mpa",
            1,
        ),
        o(
            "resolution_zero",
            "simulate ucs --resolution 0 --out out",
            "--resolution",
            1,
        ),
        o(
            "resolution_huge",
            "simulate ucs --resolution 1000 --out out",
            "--resolution",
            1,
        ),
        o(
            "resolution_text",
            "simulate ucs --resolution abc --out out",
            "--resolution",
            2,
        ),
        o(
            "seeds_zero",
            "simulate ucs --seeds 0 --out out",
            "--seeds",
            1,
        ),
        o(
            "threads_zero",
            "simulate ucs --threads 0 --out out",
            "--threads",
            1,
        ),
        o(
            "mid_rate_slow",
            "simulate ucs --mid-rate 0.5 --out out",
            "--mid-rate",
            1,
        ),
        o(
            "seed_overflow",
            "simulate ucs --seed 18446744073709551615 --seeds 2 --out out",
            "--seed",
            1,
        ),
        o(
            "size_zero",
            "simulate ucs --size-mm 0 --out out",
            "--size-mm",
            1,
        ),
        o(
            "radius_ratio",
            "simulate ucs --radius-ratio 0.5 --out out",
            "--radius-ratio",
            1,
        ),
        o(
            "rate_huge",
            "simulate ucs --strain-per-step 1 --out out",
            "--strain-per-step",
            1,
        ),
        o(
            "density_scale",
            "simulate ucs --density-scale 0 --out out",
            "--density-scale",
            1,
        ),
        o(
            "max_strain",
            "simulate ucs --max-strain 0 --out out",
            "--max-strain",
            1,
        ),
        o(
            "stop_fraction",
            "simulate ucs --stop-fraction 2 --out out",
            "--stop-fraction",
            1,
        ),
        o("unknown_test", "simulate shear --out out", "shear", 2),
        o(
            "unknown_option",
            "simulate ucs --frobnicate --out out",
            "--frobnicate",
            2,
        ),
        // options that do not apply, implausible ones (issue 41)
        o(
            "seat_on_triaxial",
            "simulate triaxial --sigma3-mpa 1 --seat-mpa 0.2 --out out",
            "--seat-mpa does not apply to the triaxial test",
            1,
        ),
        o(
            "fast_elastic_on_brazilian",
            "simulate brazilian --fast-elastic 2 --out out",
            "--fast-elastic does not apply to the brazilian test",
            1,
        ),
        o(
            "mid_rate_on_brazilian",
            "simulate brazilian --mid-rate 2 --out out",
            "--mid-rate does not apply to the brazilian test",
            1,
        ),
        o(
            "resolution_no_core",
            "simulate ucs --resolution 3 --out out",
            "--resolution 3 is below the working minimum 5",
            1,
        ),
        o(
            "rate_dynamic",
            "simulate ucs --resolution 8 --strain-per-step 1e-3 --out out",
            "past the quasi-static limit",
            1,
        ),
        o(
            "allow_dynamic_alone",
            "simulate ucs --resolution 8 --allow-dynamic --out out",
            "--allow-dynamic applies only with --strain-per-step",
            1,
        ),
        o(
            "implausible_not_here",
            "simulate ucs --allow-implausible --out out",
            "--allow-implausible",
            2,
        ),
        // issue 41 leftovers
        p("provenance_resolution", PARAMS, "{\"provenance\": {\"resolution\": 1000, \"disc_resolution\": 15, \"radius_ratio\": 1.66, \"genesis_version\": 5, \"cube_side_m\": 0.16, \"disc_diameter_m\": 0.05, \"seeds\": [1], \"written_by\": \"x\"}}", "p.json: provenance.resolution 1000"),
        o("seeds_without_yes", "simulate ucs --seeds 500 --resolution 30 --out out", "pass --yes", 1),
        // a confinement in kPa is warned about (seen here in a run refused for its size)
        o(
            "confinement_kpa",
            "simulate triaxial --sigma3-mpa 1128 --seeds 500 --resolution 30 --out out",
            "--sigma3-mpa 1128 MPa is",
            1,
        ),
    ];
    run_cases("simulate", &cases);
}

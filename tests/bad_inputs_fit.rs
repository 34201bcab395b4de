//! `rockfit fit` and `rockfit stability` refuse every bad input before writing anything:
//! stress tables (line and column named), options, criteria, and tables with too few points
//! for every chosen criterion (issue 13 item 7; fewer-but-enough points are flagged instead).

mod bad_inputs_support;
use bad_inputs_support::{run_cases, Case};

const GOOD: &str = "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n0,2,6\n1,1,8\n1,3,9\n2,2,11\n2,4,12\n3,3,14\n3,5,15\n";
const TWO: &str = "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n1,1,8\n";

/// A table `t.csv` with `body` through `fit` (`stability` when `stab`).
fn table(name: &'static str, stab: bool, body: &'static str, needle: &'static str) -> Case {
    Case {
        name,
        args: if stab {
            "stability t.csv --out out"
        } else {
            "fit t.csv --out out"
        },
        files: vec![("t.csv", body)],
        needle,
        code: 1,
    }
}

/// The good table and options.
fn opt(name: &'static str, args: &'static str, needle: &'static str, code: i32) -> Case {
    Case {
        name,
        args,
        files: vec![("t.csv", GOOD)],
        needle,
        code,
    }
}

#[test]
fn fit_and_stability_refuse_bad_inputs() {
    let cases = [
        // stress tables, through fit
        table("fit_empty", false, "", "no header"),
        table(
            "fit_missing_column",
            false,
            "sigma3_mpa,sigma1_mpa\n0,5\n",
            "sigma2_mpa",
        ),
        table(
            "fit_not_a_number",
            false,
            "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n0,0,x\n",
            "line 3, column `sigma1_mpa`",
        ),
        table(
            "fit_missing_value",
            false,
            "sigma3_mpa,sigma2_mpa,sigma1_mpa\n1,2\n",
            "line 2",
        ),
        table(
            "fit_sigma2_below",
            false,
            "sigma3_mpa,sigma2_mpa,sigma1_mpa\n2,0,5\n0,0,4\n1,1,6\n",
            "column `sigma2_mpa`",
        ),
        table(
            "fit_sigma1_below",
            false,
            "sigma3_mpa,sigma2_mpa,sigma1_mpa\n2,3,1\n0,0,4\n1,1,6\n",
            "column `sigma1_mpa`",
        ),
        table(
            "fit_infinite",
            false,
            "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,inf\n1,1,6\n2,2,8\n",
            "sigma1_mpa",
        ),
        table("fit_two_rows", false, TWO, "too few"),
        table(
            "fit_one_row",
            false,
            "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n",
            "too few",
        ),
        // stress tables, through stability
        table("stab_empty", true, "", "no header"),
        table(
            "stab_not_a_number",
            true,
            "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n0,zero,6\n",
            "line 3, column `sigma2_mpa`",
        ),
        table("stab_two_rows", true, TWO, "too few"),
        table(
            "stab_missing_column",
            true,
            "sigma2_mpa,sigma1_mpa\n0,5\n",
            "sigma3_mpa",
        ),
        // files and folders
        opt("fit_missing_file", "fit nope.csv --out out", "nope.csv", 1),
        opt(
            "stab_missing_file",
            "stability nope.csv --out out",
            "nope.csv",
            1,
        ),
        opt(
            "fit_polyaxial_missing",
            "fit --polyaxial nodir --out out",
            "nodir",
            1,
        ),
        Case {
            name: "fit_polyaxial_empty",
            args: "fit --polyaxial d --out out",
            files: vec![("d/readme.txt", "no tables")],
            needle: "no *.csv",
            code: 1,
        },
        opt("fit_no_out", "fit t.csv", "--out", 2),
        opt("fit_no_data", "fit --out out", "DATA", 2),
        // options
        opt("fit_grid_one", "fit t.csv --out out --grid 1", "--grid", 1),
        opt(
            "fit_grid_negative",
            "fit t.csv --out out --grid -3",
            "--grid",
            2,
        ),
        opt(
            "fit_k_folds_one",
            "fit t.csv --out out --k-folds 1",
            "--k-folds",
            1,
        ),
        opt(
            "fit_unknown_criterion",
            "fit t.csv --out out --criteria mohr_coulomb,griffith",
            "griffith",
            1,
        ),
        opt(
            "fit_policy",
            "fit t.csv --out out --sigma2-below-sigma3 ignore",
            "--sigma2-below-sigma3",
            2,
        ),
        opt(
            "stab_grid_one",
            "stability t.csv --out out --grid 1",
            "--grid",
            1,
        ),
        opt(
            "stab_k_folds_zero",
            "stability t.csv --out out --k-folds 0",
            "--k-folds",
            1,
        ),
        opt(
            "stab_limited_zero",
            "stability t.csv --out out --limited-lowest 0",
            "--limited-lowest",
            1,
        ),
        opt(
            "stab_unknown_criterion",
            "stability t.csv --out out --criteria mogi",
            "mogi",
            1,
        ),
        opt(
            "stab_seed_negative",
            "stability t.csv --out out --seed -1",
            "--seed",
            2,
        ),
        // plausibility of tables and options (issue 41)
        table("fit_decimal_comma", false, "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5,2\n1,1,8\n", "line 2: has 4 fields but the header has 3: a decimal comma?"),
        table("fit_column_twice", false, "sigma3_mpa,sigma2_mpa,sigma1_mpa,sigma1_mpa\n0,0,5,6\n", "column `sigma1_mpa` appears twice"),
        table("fit_sigma1_absurd", false, "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n0,2,6\n1,1,1e300\n1,3,9\n2,2,11\n", "line 4: column `sigma1_mpa`: 1e300 MPa is beyond 10000 MPa"),
        table("fit_kpa", false, "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5000\n0,2000,60000\n", "is the column in kPa?"),
        table("fit_two_points_repeated", false, "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n1,1,8\n0,0,5\n1,1,8\n0,0,5\n1,1,8\n0,0,5\n1,1,8\n", "2 distinct stress states (8 rows) are too few"),
        table("stab_two_points_repeated", true, "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n1,1,8\n0,0,5\n1,1,8\n0,0,5\n1,1,8\n0,0,5\n1,1,8\n", "2 distinct stress states are too few"),
        opt("fit_criteria_twice", "fit t.csv --out out --criteria mohr_coulomb,mohr_coulomb", "`mohr_coulomb` is listed twice", 1),
        opt("fit_grid_huge", "fit t.csv --out out --grid 100000", "--grid 100000 is above 500", 1),
        opt("fit_k_folds_above_rows", "fit t.csv --out out --k-folds 100", "--k-folds 100 is more than the 8 rows", 1),
        opt("fit_bootstrap_huge", "fit t.csv --out out --bootstrap 10000000", "--bootstrap 10000000 is above", 1),
        opt("fit_no_stability_bootstrap", "fit t.csv --out out --no-stability --bootstrap 50", "--bootstrap does not apply with --no-stability", 1),
        opt("fit_no_stability_k_folds", "fit t.csv --out out --no-stability --k-folds 3", "--k-folds does not apply with --no-stability", 1),
        opt("fit_same_file_twice", "fit t.csv t.csv --out out", "would write one report folder `t`", 1),
        opt("stab_grid_huge", "stability t.csv --out out --grid 100000", "--grid 100000 is above 500", 1),
        opt("stab_k_folds_above_rows", "stability t.csv --out out --k-folds 100", "--k-folds 100 is more than the 8 rows", 1),
        opt("stab_limited_above_levels", "stability t.csv --out out --limited-lowest 100", "--limited-lowest 100 is more than the 2 rows", 1),
        opt("stab_criteria_twice", "stability t.csv --out out --criteria hoek_brown,hoek_brown", "listed twice", 1),
        Case {
            name: "fit_foreign_readme",
            args: "fit t.csv --out out",
            files: vec![("t.csv", GOOD), ("out/README.md", "# My notes\n")],
            needle: "out/README.md: a README.md that rockfit did not write",
            code: 1,
        },
        // issue 41 leftovers: no file rockfit did not write is replaced, whatever its name
        Case {
            name: "fit_foreign_fits_json",
            args: "fit t.csv --out out",
            files: vec![("t.csv", GOOD), ("out/fits.json", "{\"mine\": 1}\n")],
            needle: "out/fits.json: a file that rockfit did not write",
            code: 1,
        },
        Case {
            name: "fit_foreign_plot",
            args: "fit t.csv --out out",
            files: vec![("t.csv", GOOD), ("out/plots/hoek_brown.svg", "<svg/>\n")],
            needle: "out/plots/hoek_brown.svg: a file that rockfit did not write",
            code: 1,
        },
        Case {
            name: "stability_foreign_json",
            args: "stability t.csv --out out",
            files: vec![("t.csv", GOOD), ("out/stability.json", "{}\n")],
            needle: "out/stability.json: a file that rockfit did not write",
            code: 1,
        },
        // no cap to lift: fit and stability sizes are refused or run, never asked about
        opt("fit_yes", "fit t.csv --out out --yes", "unexpected argument '--yes'", 2),
        opt("stability_yes", "stability t.csv --out out --yes", "unexpected argument '--yes'", 2),
    ];
    run_cases("fit", &cases);
}

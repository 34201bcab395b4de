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
    ];
    run_cases("fit", &cases);
}

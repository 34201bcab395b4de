//! Well-formed lab files with wrong units or impossible values (issue 41): `calibrate` and
//! `diagnose` refuse them before anything runs or is written, naming the file, line and field
//! and guessing the unit; `--allow-implausible` runs with them, and a derived value that is
//! not finite is refused even then. Each case is one slip made on the committed GAA file.

mod bad_inputs_support;
use bad_inputs_support::{run_cases, Case};

const GAA: &str = include_str!("../lab_data/gaa.csv");

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// GAA with every `(from, to)` replaced (each `from` must occur), as `rock.csv`.
fn slip(edits: &[(&str, &str)]) -> &'static str {
    let mut s = GAA.to_string();
    for (from, to) in edits {
        assert!(s.contains(from), "`{from}` is not in gaa.csv");
        s = s.replace(from, to);
    }
    leak(s)
}

/// `calibrate` on GAA with `edits` (and `files` beside it) must refuse with `needle`.
fn cal(
    name: &'static str,
    edits: &[(&str, &str)],
    files: &[(&'static str, &'static str)],
    needle: &'static str,
) -> Case {
    let mut all = vec![("rock.csv", slip(edits))];
    all.extend_from_slice(files);
    Case {
        name,
        args: "calibrate --lab rock.csv --out out --resolution 6",
        files: all,
        needle,
        code: 1,
    }
}

/// Every UCS and triaxial peak of GAA in kPa.
const IN_KPA: &[(&str, &str)] = &[
    ("0,,5.28,", "0,,5280,"),
    ("0,,6.09,", "0,,6090,"),
    ("0,,5.33,", "0,,5330,"),
    ("0.53,,7.04,", "530,,7040,"),
    ("1.11,,9.09,", "1110,,9090,"),
    ("1.64,,8.77,", "1640,,8770,"),
];

/// Every Brazilian load of GAA in N.
const LOADS_IN_N: &[(&str, &str)] = &[
    (",2.231,", ",2231,"),
    (",2.279,", ",2279,"),
    (",2.012,", ",2012,"),
    (",3.079,", ",3079,"),
    (",2.546,", ",2546,"),
];

/// GAA1 with a curve file `c.csv`, and E (and ν) left to the curves.
const CURVE: &[(&str, &str)] = &[
    ("ucs,GAA1,0,,5.28,,,,,,,", "ucs,GAA1,0,,5.28,,,,,,c.csv,"),
    (
        "property,youngs_modulus_gpa,,,,,,,,1.07,,reported (Table 3); at 50 % of peak\n",
        "",
    ),
];

#[test]
fn implausible_lab_files_are_refused() {
    let percent = "axial_strain,axial_stress_mpa\n0,0\n0.1,1.06\n0.2,2.11\n0.3,3.17\n0.4,4.22\n0.5,5.28\n0.6,4.9\n";
    let flat =
        "axial_strain,axial_stress_mpa\n0,0\n0,1.06\n0,2.11\n0,3.17\n0,4.22\n0,5.28\n0,4.9\n";
    let cases = vec![
        // units
        cal("ucs_in_kpa", IN_KPA, &[], "rock.csv:10: field `sigma1_mpa`: UCS peak σ1 5280 MPa is outside 0.1–1000 MPa, the range of rock: is the column in kPa?"),
        cal("one_ucs_in_kpa", &IN_KPA[1..2], &[], "rock.csv:11: field `sigma1_mpa`"),
        cal("confinement_in_kpa", &[("1.64,,8.77,", "1640,,8770,")], &[], "rock.csv:15: field `sigma3_mpa`: σ3 1640 MPa is outside 0–1000 MPa"),
        cal("modulus_in_mpa", &[(",1.07,", ",1070,")], &[], "rock.csv:8: field `value`: youngs_modulus_gpa 1070 GPa is outside 0.05–200 GPa, the range of rock: is it in MPa?"),
        cal("modulus_in_pa", &[(",1.07,", ",1.07e9,")], &[], "is it in Pa?"),
        cal("poisson_in_percent", &[(",0.20,", ",20,")], &[], "is it in percent?"),
        cal("loads_in_n", LOADS_IN_N, &[], "rock.csv:16: field `load_kn`"),
        cal("loads_in_n_question", LOADS_IN_N, &[], "is load_kn in N?"),
        cal("sample_size_in_m", &[(",160,,cube edge", ",0.16,,cube edge")], &[], "rock.csv:7: field `value`: sample_size_mm 0.16 mm is outside 10–1000 mm, the range of rock: is it in m?"),
        cal("disc_diameter_in_m", &[(",50,24.86,", ",0.05,24.86,")], &[], "disc diameter 0.05 mm"),
        cal("density_in_g_cm3", &[("property,poisson_ratio", "property,density_kg_m3,,,,,,,,2.65,,\nproperty,poisson_ratio")], &[], "is it in g/cm³?"),
        cal("strains_in_percent", &CURVE[..1], &[("c.csv", percent)], "are the strains in percent?"),
        cal("modulus_off_percent_strains", CURVE, &[("c.csv", percent)], "E read off the curve of `GAA1`"),
        // impossible values
        cal("disc_too_thick", &[(",50,24.86,", ",50,500,")], &[], "t/D = 10"),
        cal("disc_too_thin", &[(",50,24.86,", ",50,2,")], &[], "rock.csv:16: field `thickness_mm`"),
        cal("ucs_absurd", &[("0,,5.28,", "0,,1e300,")], &[], "UCS peak σ1 1.000e300 MPa"),
        cal("tension_above_ucs", &[(",2.231,", ",22.31,"), (",2.279,", ",22.79,"), (",2.012,", ",20.12,"), (",3.079,", ",30.79,"), (",2.546,", ",25.46,")], &[], "is not below the UCS"),
        cal("triaxial_below_ucs", &[("0.53,,7.04,", "0.53,,3.04,"), ("1.11,,9.09,", "1.11,,3.09,"), ("1.64,,8.77,", "1.64,,2.77,")], &[], "rock.csv:13: field `sigma1_mpa`: triaxial peak σ1 3.04 MPa at σ3 0.53 MPa is below the UCS's lower scatter"),
        cal("curve_strains_all_zero", CURVE, &[("c.csv", flat)], "E cannot be read off the curve of `GAA1`"),
        // parsing: a property twice, a quote left open
        cal("name_twice", &[("property,specimen", "property,name,,,,,,,,other,,\nproperty,specimen")], &[], "property `name` already given on line 5"),
        cal("sample_size_twice", &[("property,youngs", "property,sample_size_mm,,,,,,,,50,,\nproperty,youngs")], &[], "property `sample_size_mm` already given on line 7"),
        cal("unterminated_quote", &[("triaxial,GAA6,1.64,,8.77,,,,,,,", "triaxial,GAA6,1.64,,8.77,,,,,,,\"left open")], &[], "rock.csv:15: a quoted cell (`note`) runs over 5 more line(s): an unterminated quote?"),
        // --allow-implausible: warned and run on (here up to the missing start file, before
        // anything is written); a derived value that overflows is refused even then
        Case {
            name: "allowed_runs_on",
            args: "calibrate --lab rock.csv --out out --resolution 6 --allow-implausible --start nope.json",
            files: vec![("rock.csv", slip(IN_KPA))],
            needle: "warning (--allow-implausible): rock.csv:10: field `sigma1_mpa`",
            code: 1,
        },
        Case {
            name: "allowed_still_finite",
            args: "calibrate --lab rock.csv --out out --resolution 6 --allow-implausible",
            files: vec![("rock.csv", slip(&[("0,,5.28,", "0,,1e300,")]))],
            needle: "is not a finite number",
            code: 1,
        },
        // diagnose reads lab files the same way, and leaves no --out behind
        Case {
            name: "diagnose_ucs_in_kpa",
            args: "diagnose --lab rock.csv --out out",
            files: vec![("rock.csv", slip(IN_KPA))],
            needle: "is the column in kPa?",
            code: 1,
        },
        Case {
            name: "diagnose_allowed_runs_on",
            args: "diagnose --lab rock.csv --out out --allow-implausible --calibration nowhere",
            files: vec![("rock.csv", slip(IN_KPA))],
            needle: "--calibration nowhere: no params.json",
            code: 1,
        },
        Case {
            name: "diagnose_calibration_missing",
            args: "diagnose --lab rock.csv --out out --calibration nowhere",
            files: vec![("rock.csv", GAA)],
            needle: "no params.json",
            code: 1,
        },
        Case {
            name: "allow_implausible_elsewhere",
            args: "fit t.csv --out out --allow-implausible",
            files: vec![("t.csv", "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n")],
            needle: "--allow-implausible",
            code: 2,
        },
    ];
    run_cases("lab", &cases);
}

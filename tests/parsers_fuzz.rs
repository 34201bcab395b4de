//! Bounded fuzzing of the four input parsers (lab CSV, stress table, schedule, params file)
//! with proptest: random texts and random edits of valid files must never panic, and every
//! error must name the file and a line, column or field. A few hundred cases each: seconds.

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

use rockfit::campaign::Schedule;
use rockfit::criteria::{ReadOptions, StressTable};
use rockfit::measured::parse_lab;
use rockfit::params::MicroParams;

const LAB: &str = "test_type,id,sigma3_mpa,sigma1_mpa,value\nucs,U1,0,5.2,\nucs,U2,0,6.0,\ntriaxial,T1,1.1,9.0,\nbrazilian,B1,,,\nproperty,youngs_modulus_gpa,,,1.0\nproperty,poisson_ratio,,,0.2\n";
const TABLE: &str = "# comment\nsigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,5\n0,2,6\n1,1,8\n1,3,9\n";
const SCHEDULE: &str = r#"{"name": "t", "seeds": 2, "resolution": 8, "unit": "mpa",
 "levels": [{"sigma3": 0, "sigma2": [0, 1.1]}, {"sigma3": 1.1, "sigma2_step": 1.1, "sigma2_count": 3}],
 "stereonets": [[0, 0]]}"#;
const PARAMS: &str =
    r#"{"density_kg_m3": 2000, "friction": 0.5, "bond_kind": "contact", "local_damping": 0.7}"#;

/// Words an error may use to point at where the problem is.
const WHERE: &[&str] = &[
    "line",
    "column",
    "field",
    "header",
    "rows",
    "levels",
    "stereonets",
    "`",
];

fn names_a_place(msg: &str, file: &str) -> bool {
    let names_file = msg.contains(file);
    // "rock.csv:3: ..." names line 3
    let file_line = msg
        .split(&format!("{file}:"))
        .nth(1)
        .is_some_and(|rest| rest.starts_with(|c: char| c.is_ascii_digit()));
    let field = rockfit::params::bounds::all().any(|b| msg.contains(b.0));
    names_file && (file_line || field || WHERE.iter().any(|w| msg.contains(w)))
}

/// Random edits of a valid text: replace, insert or delete a few characters drawn from
/// the ones that matter to the formats.
fn mutated(base: &'static str) -> impl Strategy<Value = String> {
    let chars: Vec<char> = ",.-+e0123456789\n\"{}[]:# abcxyz_".chars().collect();
    let edit = (0..base.len(), 0..3u8, proptest::sample::select(chars));
    proptest::collection::vec(edit, 1..6).prop_map(move |edits| {
        let mut s: Vec<char> = base.chars().collect();
        for (at, kind, c) in edits {
            let at = at.min(s.len().saturating_sub(1));
            match kind {
                0 if !s.is_empty() => s[at] = c,
                1 => s.insert(at, c),
                _ if !s.is_empty() => {
                    s.remove(at);
                }
                _ => {}
            }
        }
        s.into_iter().collect()
    })
}

fn any_text() -> impl Strategy<Value = String> {
    proptest::string::string_regex("[-,.0-9e\n\"{}\\[\\]: a-z_#]{0,120}").unwrap()
}

fn texts(base: &'static str) -> impl Strategy<Value = String> {
    prop_oneof![3 => mutated(base), 1 => any_text()]
}

/// A fixed seed keeps CI's verdict the same on every run. To explore further by hand, set
/// `PROPTEST_RNG_SEED` (a number, or any other word for a random seed) and `PROPTEST_CASES`.
fn config() -> Config {
    let mut c = Config {
        failure_persistence: None,
        ..Config::default()
    };
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = 300;
    }
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        c.rng_seed = RngSeed::Fixed(20261218);
    }
    c
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn lab_csv(text in texts(LAB)) {
        if let Err(e) = parse_lab(Path::new("rock.csv"), &text) {
            let m = e.to_string();
            prop_assert!(names_a_place(&m, "rock.csv"), "{m}");
        }
    }

    #[test]
    fn stress_table(text in texts(TABLE)) {
        if let Err(e) = StressTable::parse_csv("t.csv", &text, &ReadOptions::default()) {
            let m = e.to_string();
            prop_assert!(names_a_place(&m, "t.csv"), "{m}");
        }
    }

    #[test]
    fn schedule(text in texts(SCHEDULE)) {
        if let Err(e) = Schedule::parse("s.json", &text) {
            let m = format!("{e:#}");
            prop_assert!(names_a_place(&m, "s.json"), "{m}");
        }
    }

    #[test]
    fn params_file(text in texts(PARAMS)) {
        if let Err(e) = MicroParams::parse("p.json", &text) {
            let m = format!("{e:#}");
            prop_assert!(names_a_place(&m, "p.json"), "{m}");
        }
    }
}

/// A plausible lab file (gypsum to granite: UCS `ucs` MPa, E `e_gpa`, discs of tensile
/// strength `t_mpa`, cubes of `size_mm`), with one unit slip `slip` (0: none; 1: stresses in
/// kPa; 2: E in MPa; 3: loads in N; 4: sample size in m; 5: curve strains in percent), and
/// the unit question the refusal must ask.
fn lab_with_slip(
    ucs: f64,
    e_gpa: f64,
    t_mpa: f64,
    size_mm: f64,
    slip: u8,
) -> (String, &'static str) {
    let k = |s: u8, f: f64| if slip == s { f } else { 1.0 };
    let (d, th) = (50.0, 25.0);
    let load_kn = t_mpa * std::f64::consts::PI * d * th / 2000.0;
    let mut s = String::from("test_type,id,sigma3_mpa,sigma1_mpa,diameter_mm,thickness_mm,load_kn,value,axial_strain,axial_stress_mpa\n");
    s += &format!("property,sample_size_mm,,,,,,{},,\n", size_mm * k(4, 1e-3));
    s += &format!("property,youngs_modulus_gpa,,,,,,{},,\n", e_gpa * k(2, 1e3));
    s += "property,poisson_ratio,,,,,,0.25,,\n";
    for (i, f) in [0.95, 1.0, 1.05].iter().enumerate() {
        s += &format!("ucs,U{i},0,{},,,,,,\n", ucs * f * k(1, 1e3));
    }
    s += &format!(
        "triaxial,T1,{},{},,,,,,\n",
        0.1 * ucs * k(1, 1e3),
        1.4 * ucs * k(1, 1e3)
    );
    for i in 0..3 {
        s += &format!("brazilian,B{i},,,{d},{th},{},,,\n", load_kn * k(3, 1e3));
    }
    // the UCS curve of U1: linear at E to the peak
    for j in 0..=10 {
        let stress = ucs * j as f64 / 10.0;
        let strain = stress / (e_gpa * 1e3);
        s += &format!(
            "curve_point,U1,,,,,,,{},{}\n",
            strain * k(5, 100.0),
            stress * k(1, 1e3)
        );
    }
    let q = match slip {
        1 => "kPa?",
        2 => "in MPa?",
        3 => "load_kn in N?",
        4 => "in m?",
        5 => "strains in percent?",
        _ => "",
    };
    (s, q)
}

proptest! {
    #![proptest_config(Config { cases: 120, ..config() })]

    /// Wrong units are refused, not merely survived: each slip of a plausible file is found,
    /// and the refusal names the file, the field and the unit that would fix it.
    #[test]
    fn wrong_unit_lab_files_are_refused(
        ucs in 5.0..200.0f64,
        modulus_ratio in 200.0..800.0f64,
        ratio in 5.0..25.0f64,
        size_mm in 20.0..200.0f64,
        slip in 0u8..6,
    ) {
        use rockfit::measured::plausible::check;
        // E/UCS and UCS/T of rock (Deere & Miller's modulus ratio 200–800)
        let e_gpa = ucs * modulus_ratio / 1000.0;
        let (text, question) = lab_with_slip(ucs, e_gpa, ucs / ratio, size_mm, slip);
        let lab = parse_lab(Path::new("rock.csv"), &text).unwrap();
        let found: Vec<String> = check(&lab).iter().map(|f| f.show(Path::new("rock.csv"))).collect();
        if slip == 0 {
            prop_assert!(found.is_empty(), "a plausible file refused: {found:?}\n{text}");
        } else {
            prop_assert!(
                found.iter().any(|m| m.contains(question) && names_a_place(m, "rock.csv")),
                "slip {slip} not refused with `{question}`: {found:?}\n{text}"
            );
        }
    }
}

/// The committed lab files are plausible rocks.
#[test]
fn committed_lab_files_are_plausible() {
    for f in ["lab_data/gaa.csv", "lab_data/ldb_granite.csv"] {
        let lab = rockfit::measured::read_lab_file(Path::new(f)).unwrap();
        let found = rockfit::measured::plausible::check(&lab);
        assert!(found.is_empty(), "{f}: {found:?}");
    }
}

/// CR-only and CRLF line ends read as LF; a UTF-8 byte-order mark is skipped (tables, lab
/// files, JSON).
#[test]
fn line_ends_and_byte_order_marks() {
    let lf = StressTable::parse_csv("t.csv", TABLE, &ReadOptions::default()).unwrap();
    for text in [
        TABLE.replace('\n', "\r"),
        TABLE.replace('\n', "\r\n"),
        format!("\u{feff}{TABLE}"),
    ] {
        let t = StressTable::parse_csv("t.csv", &text, &ReadOptions::default()).unwrap();
        assert_eq!(t.rows, lf.rows);
    }
    let good = lab_with_slip(50.0, 20.0, 5.0, 50.0, 0).0;
    let lab = parse_lab(Path::new("rock.csv"), &good).unwrap();
    for text in [good.replace('\n', "\r"), format!("\u{feff}{good}")] {
        assert_eq!(
            parse_lab(Path::new("rock.csv"), &text).unwrap().compression,
            lab.compression
        );
    }
    assert_eq!(
        Schedule::parse("s.json", &format!("\u{feff}{SCHEDULE}")).unwrap(),
        Schedule::parse("s.json", SCHEDULE).unwrap()
    );
    assert_eq!(
        MicroParams::parse("p.json", &format!("\u{feff}{PARAMS}")).unwrap(),
        MicroParams::parse("p.json", PARAMS).unwrap()
    );
}

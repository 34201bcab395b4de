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
    let field = rockfit::params::bounds::BOUNDS
        .iter()
        .any(|b| msg.contains(b.0));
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

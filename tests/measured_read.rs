//! The lab-file reader: the GAA file gives the paper's numbers, and malformed
//! files fail with messages that name the file, the line and the field.

use std::path::{Path, PathBuf};

use rockfit::measured::{parse_lab, read_lab_file, CompressionKind, MacroProps};

fn gaa_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("lab_data/gaa.csv")
}

const HEADER: &str = "test_type,id,sigma3_mpa,sigma2_mpa,sigma1_mpa,diameter_mm,thickness_mm,load_kn,tensile_mpa,value,curve_file,note\n";

fn err_of(body: &str) -> String {
    let text = format!("# a comment line\n{HEADER}{body}");
    let e = parse_lab(Path::new("rock.csv"), &text).expect_err("should fail");
    e.to_string()
}

#[test]
fn gaa_file_holds_the_papers_tables() {
    let lab = read_lab_file(&gaa_path()).unwrap();
    assert_eq!(lab.name, "gaa");
    assert_eq!(lab.sample_size_mm, Some(160.0));
    assert_eq!(lab.ucs_tests().count(), 3);
    assert_eq!(lab.triaxial_tests().count(), 3);
    assert_eq!(lab.brazilian.len(), 5);
    assert_eq!(lab.triaxial_confinements_mpa(), vec![0.53, 1.11, 1.64]);
    let m = MacroProps::from_lab(&lab);
    let ucs = m.ucs_mpa.as_ref().unwrap();
    assert!((ucs.mean - 5.5667).abs() < 1e-3, "{ucs:?}");
    assert!(ucs.std.unwrap() > 0.3 && ucs.std.unwrap() < 0.6);
    let t = m.tensile_mpa.as_ref().unwrap();
    assert!((t.mean - 1.23).abs() < 0.01, "{t:?}");
    assert!(
        m.tensile_mismatches().is_empty(),
        "reported σt agree with 2P/(πDt): {:?}",
        m.tensile_checks
    );
    let mc = m.mohr_coulomb.as_ref().unwrap();
    // the paper reports c = 1.9 MPa, φ = 24°; a plain σ1-on-σ3 regression gives 1.89 MPa, 22.8°
    assert!((mc.cohesion_mpa - 1.9).abs() < 0.05, "{mc:?}");
    assert!((mc.friction_angle_deg - 22.8).abs() < 0.2, "{mc:?}");
    assert!(mc.friction_angle_se_deg.unwrap() > 1.0);
    assert_eq!(m.youngs_modulus_gpa.as_ref().unwrap().mean, 1.07);
    assert_eq!(m.poisson_ratio.as_ref().unwrap().mean, 0.20);
}

#[test]
fn inconsistent_reported_tensile_strength_is_flagged() {
    let text = format!("{HEADER}brazilian,B1,,,,50,25,2.0,1.5,,,\n");
    let lab = parse_lab(Path::new("r.csv"), &text).unwrap();
    let m = MacroProps::from_lab(&lab);
    assert_eq!(m.tensile_mismatches().len(), 1);
}

#[test]
fn non_number_names_line_and_field() {
    let e = err_of("ucs,A,0,,5.2,,,,,,,\nucs,B,0,,five,,,,,,,\n");
    assert!(
        e.contains("rock.csv:4") && e.contains("sigma1_mpa") && e.contains("five"),
        "{e}"
    );
}

#[test]
fn missing_required_field() {
    let e = err_of("brazilian,B1,,,,50,,2.0,,,,\n");
    assert!(
        e.contains("rock.csv:3") && e.contains("thickness_mm") && e.contains("required"),
        "{e}"
    );
}

#[test]
fn unknown_test_type_and_property() {
    let e = err_of("uniaxial,A,0,,5,,,,,,,\n");
    assert!(e.contains("test_type") && e.contains("uniaxial"), "{e}");
    let e = err_of("property,youngs_modulus,,,,,,,,1.0,,\n");
    assert!(
        e.contains("field `id`") && e.contains("youngs_modulus"),
        "{e}"
    );
}

#[test]
fn unknown_column_names_the_header_line() {
    let text = "test_type,id,sigma1\nucs,A,5\n";
    let e = parse_lab(Path::new("rock.csv"), text)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("rock.csv:1") && e.contains("`sigma1`") && e.contains("unknown column"),
        "{e}"
    );
}

#[test]
fn wrong_field_count_and_duplicates() {
    let e = err_of("ucs,A,0,,5.2\n");
    assert!(e.contains("rock.csv:3") && e.contains("fields"), "{e}");
    let e = err_of("ucs,A,0,,5.2,,,,,,,\nucs,A,0,,5.3,,,,,,,\n");
    assert!(
        e.contains("rock.csv:4") && e.contains("already defined on line 3"),
        "{e}"
    );
}

#[test]
fn physically_impossible_values() {
    let e = err_of("triaxial,A,-1,,5.2,,,,,,,\n");
    assert!(e.contains("sigma3_mpa") && e.contains("negative"), "{e}");
    let e = err_of("ucs,A,0.5,,5.2,,,,,,,\n");
    assert!(
        e.contains("sigma3_mpa") && e.contains("no confinement"),
        "{e}"
    );
    let e = err_of("true_triaxial,A,2,1,5.2,,,,,,,\n");
    assert!(
        e.contains("sigma2_mpa") && e.contains("below sigma3"),
        "{e}"
    );
    let e = err_of("property,poisson_ratio,,,,,,,,0.7,,\n");
    assert!(e.contains("value") && e.contains("poisson_ratio"), "{e}");
    let e = err_of("brazilian,B,,,,50,25,0,,,,\n");
    assert!(e.contains("load_kn") && e.contains("positive"), "{e}");
}

#[test]
fn empty_file_and_missing_file() {
    let e = parse_lab(Path::new("rock.csv"), HEADER)
        .unwrap_err()
        .to_string();
    assert!(e.contains("rock.csv") && e.contains("no test rows"), "{e}");
    let e = read_lab_file(Path::new("/nonexistent/rock.csv"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("/nonexistent/rock.csv") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn curves_inline_and_from_files() {
    let dir = std::env::temp_dir().join(format!("rockfit-lab-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut curve = String::from("axial_strain,axial_stress_mpa,lateral_strain\n");
    for i in 0..=60 {
        let e = i as f64 * 1e-4;
        let s = if e <= 0.005 {
            1070.0 * e
        } else {
            5.35 - 500.0 * (e - 0.005)
        };
        curve += &format!("{e},{s},{}\n", -0.2 * e);
    }
    std::fs::write(dir.join("u1.csv"), &curve).unwrap();
    let header = "test_type,id,sigma3_mpa,sigma1_mpa,axial_strain,axial_stress_mpa,lateral_strain,curve_file\n";
    let mut text = format!("{header}ucs,U1,0,5.35,,,,u1.csv\nucs,U2,0,5.0,,,,\n");
    for i in 0..=10 {
        let e = i as f64 * 5e-4;
        text += &format!("curve_point,U2,,,{e},{},{},\n", 1000.0 * e, -0.2 * e);
    }
    let path = dir.join("rock.csv");
    std::fs::write(&path, &text).unwrap();
    let lab = read_lab_file(&path).unwrap();
    assert_eq!(lab.compression[0].kind, CompressionKind::Ucs);
    assert_eq!(lab.compression[0].curve.as_ref().unwrap().len(), 61);
    assert_eq!(lab.compression[1].curve.as_ref().unwrap().len(), 11);
    let m = MacroProps::from_lab(&lab);
    assert_eq!(m.elastic_source, "curves");
    let e = m.youngs_modulus_gpa.unwrap();
    assert_eq!(e.n, 2);
    assert!((e.mean - 1.035).abs() < 1e-6, "{e:?}");
    assert!((m.poisson_ratio.unwrap().mean - 0.2).abs() < 1e-9);

    // a broken curve file names itself, its line and its field
    std::fs::write(
        dir.join("u1.csv"),
        "axial_strain,axial_stress_mpa\n0.001,1.0\n0.002,x\n",
    )
    .unwrap();
    let e = read_lab_file(&path).unwrap_err().to_string();
    assert!(
        e.contains("u1.csv:3") && e.contains("axial_stress_mpa"),
        "{e}"
    );
    // a missing one is named from the lab file's row
    std::fs::remove_file(dir.join("u1.csv")).unwrap();
    let e = read_lab_file(&path).unwrap_err().to_string();
    assert!(
        e.contains("rock.csv:2") && e.contains("curve_file") && e.contains("u1.csv"),
        "{e}"
    );
    // curve points for an unknown test
    std::fs::write(
        &path,
        format!("{header}ucs,U2,0,5.0,,,,\ncurve_point,U9,,,0.001,1.0,,\n"),
    )
    .unwrap();
    let e = read_lab_file(&path).unwrap_err().to_string();
    assert!(e.contains("rock.csv:3") && e.contains("U9"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

//! Reading stress tables: good files load (extra columns, ids, comments), bad files
//! are refused with errors naming file, line and column, and σ2 slightly below σ3 is
//! clamped with a warning or refused, as asked.

mod support;

use rockfit::criteria::{ReadOptions, Sigma2BelowSigma3, StressTable};

fn parse(text: &str) -> Result<StressTable, String> {
    StressTable::parse_csv("test.csv", text, &ReadOptions::default()).map_err(|e| e.to_string())
}

fn refuse() -> ReadOptions {
    ReadOptions {
        sigma2_below_sigma3: Sigma2BelowSigma3::Refuse,
        ..Default::default()
    }
}

#[test]
fn reads_comments_extra_columns_and_ids() {
    let t = parse("# a comment\n# another\ntest_id,sigma1_mpa,sigma2_mpa,sigma3_mpa,notes\nA1,100,10,5,x\n\nA2, 120 ,20,5,y\n").unwrap();
    assert_eq!(t.len(), 2);
    assert_eq!(t.rows[0].sigma1_mpa, 100.0);
    assert_eq!(t.rows[0].sigma2_mpa, 10.0);
    assert_eq!(t.rows[0].sigma3_mpa, 5.0);
    assert_eq!(t.rows[0].id.as_deref(), Some("A1"));
    assert_eq!(t.rows[0].line, 4);
    assert_eq!(t.rows[1].line, 6);
    assert!(t.warnings.is_empty());
}

#[test]
fn nan_is_refused_with_line_and_column() {
    let e = parse("sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,50\n5,NaN,80\n").unwrap_err();
    assert!(
        e.contains("test.csv") && e.contains("line 3") && e.contains("sigma2_mpa"),
        "{e}"
    );
    let e = parse("sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,inf\n").unwrap_err();
    assert!(e.contains("line 2") && e.contains("sigma1_mpa"), "{e}");
}

#[test]
fn text_and_missing_fields_are_refused() {
    let e = parse("sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,50\n# c\n5,abc,80\n").unwrap_err();
    assert!(
        e.contains("line 4") && e.contains("sigma2_mpa") && e.contains("abc"),
        "{e}"
    );
    let e = parse("sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,50\n5,6\n").unwrap_err();
    assert!(
        e.contains("line 3") && e.contains("sigma1_mpa") && e.contains("missing"),
        "{e}"
    );
    let e = parse("sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,,50\n").unwrap_err();
    assert!(
        e.contains("line 2") && e.contains("sigma2_mpa") && e.contains("missing"),
        "{e}"
    );
}

#[test]
fn missing_column_header_and_empty_files_are_refused() {
    let e = parse("# x\nsigma3_mpa,sigma1_mpa\n0,50\n").unwrap_err();
    assert!(e.contains("line 2") && e.contains("sigma2_mpa"), "{e}");
    let e = parse("# only comments\n").unwrap_err();
    assert!(e.contains("no header"), "{e}");
    let e = parse("sigma3_mpa,sigma2_mpa,sigma1_mpa\n").unwrap_err();
    assert!(e.contains("no data rows"), "{e}");
}

#[test]
fn sigma1_below_sigma2_is_refused() {
    let e = parse("sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,50\n5,90,80\n").unwrap_err();
    assert!(
        e.contains("line 3") && e.contains("sigma1_mpa") && e.contains("below σ2"),
        "{e}"
    );
}

#[test]
fn sigma2_slightly_below_sigma3_clamps_or_refuses() {
    let text = "sigma3_mpa,sigma2_mpa,sigma1_mpa\n0,0,50\n25,23.5,120\n";
    let t = parse(text).unwrap();
    assert_eq!(t.rows[1].sigma2_mpa, 25.0);
    assert_eq!(t.warnings.len(), 1);
    assert!(
        t.warnings[0].contains("line 3") && t.warnings[0].contains("clamped"),
        "{:?}",
        t.warnings
    );
    let e = StressTable::parse_csv("test.csv", text, &refuse())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("line 3") && e.contains("sigma2_mpa") && e.contains("refused"),
        "{e}"
    );
    // Far below σ3 is not a digitizing error: refused even under the clamp policy.
    let e = parse("sigma3_mpa,sigma2_mpa,sigma1_mpa\n25,10,120\n").unwrap_err();
    assert!(e.contains("line 2") && e.contains("tolerance"), "{e}");
}

#[test]
fn all_published_polyaxial_sets_load() {
    let Some(dir) = support::shared_data("all_published_polyaxial_sets_load", "polyaxial") else {
        return;
    };
    let expect = [
        ("ktb_amphibolite", 42, 0),
        ("dunham_dolomite", 52, 6),
        ("solnhofen_limestone", 29, 3),
        ("shirahama_sandstone", 38, 0),
        ("yuubari_shale", 26, 2),
        ("westerly_granite", 45, 2),
    ];
    for (rock, n, clamped) in expect {
        let p = dir.join(format!("{rock}.csv"));
        let t = StressTable::read_csv(&p, &ReadOptions::default()).unwrap();
        assert_eq!(t.len(), n, "{rock}");
        assert_eq!(t.warnings.len(), clamped, "{rock}: {:?}", t.warnings);
        assert!(t
            .rows
            .iter()
            .all(|r| r.sigma1_mpa >= r.sigma2_mpa && r.sigma2_mpa >= r.sigma3_mpa));
        let refused = StressTable::read_csv(&p, &refuse());
        assert_eq!(refused.is_err(), clamped > 0, "{rock}");
    }
}

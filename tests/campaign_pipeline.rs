//! A tiny campaign end to end (tests → strengths.csv → fit → stability → report), the
//! strengths file read by `rockfit stability` as is, and checkpoint resume: an interrupted
//! campaign recomputes only the missing tests and gives the same strengths.

mod support;

use support::tmp;

use std::path::Path;

use rockfit::campaign::runner::RunnerOptions;
use rockfit::campaign::{
    run_campaign, run_pipeline, strengths_csv, CampaignOptions, PipelineOptions, Schedule,
};
use rockfit::criteria::{CriterionKind, FitMode, FitOptions};
use rockfit::params::MicroParams;
use rockfit::stability::StudyOptions;
use rockfit::virtual_lab::RunOptions;

fn opts(dir: &Path, seeds: u64) -> CampaignOptions {
    CampaignOptions {
        resolution: 8.0,
        seeds,
        seed_base: 1,
        side_m: 0.16,
        ucs_mpa: None,
        runner: RunnerOptions {
            checkpoint_dir: Some(dir.join("runs")),
            run: RunOptions {
                cache_dir: None,
                max_steps: 200_000,
                ..Default::default()
            },
            ..Default::default()
        },
    }
}

fn records(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "json")
        })
        .count()
}

/// The tiny campaign of `schedule` on Table 4, `seeds` seeds, through fit and `stability`.
fn pipeline(
    schedule: &Schedule,
    seeds: u64,
    stability: Option<StudyOptions>,
    dir: &Path,
) -> rockfit::campaign::PipelineOutput {
    let popts = PipelineOptions {
        fit: FitOptions {
            grid_n: 30,
            beta_n: 21,
            ..Default::default()
        },
        stability,
        commands: vec!["cargo test --release --test campaign_pipeline".into()],
        params_source: "Table 4".into(),
        threads: 2,
    };
    run_pipeline(
        &MicroParams::paper_table4(),
        schedule,
        &opts(dir, seeds),
        &popts,
        dir,
    )
    .unwrap()
}

#[test]
fn tiny_campaign_end_to_end_through_fit_and_stability() {
    let dir = tmp("e2e");
    let schedule = Schedule::parse(
        "tiny",
        r#"{"name":"tiny","levels":[
            {"sigma3":0,"sigma2":[0,0.5]},
            {"sigma3":0.6,"sigma2":[0.6,1.2]},
            {"sigma3":1.2,"sigma2":[1.2,1.8]}],
            "stereonets":[[0,0],[1.2,0.6]]}"#,
    )
    .unwrap();
    let out = pipeline(
        &schedule,
        2,
        Some(StudyOptions {
            bootstrap: 5,
            limited_lowest: 1,
            ..Default::default()
        }),
        &dir,
    );
    assert!(out.result.failures.is_empty(), "{:?}", out.result.failures);
    assert_eq!(out.result.states.len(), 6);
    assert_eq!(out.result.counts.computed, 12);
    // The table the criteria fitted is the file on disk, row for row.
    assert_eq!(out.table.len(), 6);
    for (row, st) in out.table.rows.iter().zip(&out.result.states) {
        assert_eq!(row.sigma2_mpa, st.state.sigma2_mpa);
        assert!((row.sigma1_mpa - st.sigma1_mpa.mean).abs() < 1e-4);
        assert!(row.sigma1_mpa >= row.sigma2_mpa);
        // The mean and scatter are of the per-seed records.
        let v: Vec<f64> = st.records.iter().map(|r| r.peak_mpa).collect();
        assert!((st.sigma1_mpa.mean - (v[0] + v[1]) / 2.0).abs() < 1e-12);
        assert!((st.sigma1_mpa.std - (v[0] - v[1]).abs() / 2f64.sqrt()).abs() < 1e-12);
    }
    // Confinement strengthens: σ1 at σ3 = 1.2 (σ2 = σ3) beats the UCS.
    assert!(out.table.rows[4].sigma1_mpa > out.table.rows[0].sigma1_mpa);
    // Every criterion fitted in both modes; direct never worse than paper mode.
    for k in CriterionKind::ALL {
        let (p, d) = (
            out.fits.rmse(k, FitMode::Paper),
            out.fits.rmse(k, FitMode::Direct),
        );
        assert!(
            d.is_finite() && d <= p + 1e-9,
            "{k:?}: direct {d} paper {p}"
        );
    }
    let st = out.stability.as_ref().unwrap();
    assert_eq!(st.limited.rows.len(), 3);
    assert!(!st.ranking.is_empty());
    for f in [
        "strengths.csv",
        "strengths.svg",
        "sigma2_effect.svg",
        "campaign.json",
        "README.md",
        "criteria/README.md",
        "criteria/fits.json",
        "criteria/stability.json",
        "criteria/plots/modified_lade.svg",
        "stereonets/s3_0.000_s2_0.000.svg",
        "stereonets/s3_1.200_s2_1.800.svg",
        "runs/.gitignore",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let md = std::fs::read_to_string(dir.join("README.md")).unwrap();
    for h in [
        "## Strengths",
        "## σ2 effect",
        "## Criteria: σ1 RMSE",
        "## Limited against full data",
        "## Crack normals",
        "## The paper's questions",
        "Mogi",
    ] {
        assert!(md.contains(h), "README lacks {h}");
    }
    // The RMSE table carries the fitted numbers, not only the paper's.
    let mc = format!(
        "| {:.3} |",
        out.fits.rmse(CriterionKind::MohrCoulomb, FitMode::Direct)
    );
    assert!(
        md.lines()
            .any(|l| l.contains("[Mohr–Coulomb]") && l.contains(&mc)),
        "the README's Mohr–Coulomb row lacks the fitted RMSE {mc}"
    );
    // `rockfit stability` reads strengths.csv as written.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_rockfit"))
        .args([
            "stability",
            dir.join("strengths.csv").to_str().unwrap(),
            "--bootstrap",
            "0",
            "--no-leave-one-out",
            "--grid",
            "10",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("Limited data"));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn interrupted_campaign_resumes_with_only_the_missing_tests() {
    let dir = tmp("resume");
    let schedule = Schedule::parse(
        "tiny",
        r#"{"name":"tiny","levels":[{"sigma3":0,"sigma2":[0,0.5]},{"sigma3":0.6,"sigma2":[0.6]}]}"#,
    )
    .unwrap();
    let p = MicroParams::paper_table4();
    // Killed after 2 of 6 tests.
    let mut o = opts(&dir, 2);
    o.runner.max_computed = Some(2);
    let e = run_campaign(&p, &schedule, &o).unwrap_err();
    assert!(
        rockfit::interrupt::Interrupted::is(&e),
        "not an interruption: {e:#}"
    );
    assert_eq!(records(&dir), 2);
    // Resume: only the 4 missing tests run.
    let o = opts(&dir, 2);
    let a = run_campaign(&p, &schedule, &o).unwrap();
    assert_eq!((a.counts.computed, a.counts.reused), (4, 2));
    assert_eq!(records(&dir), 6);
    // Delete one result: exactly one test is recomputed.
    std::fs::remove_file(dir.join("runs/s3_0.000_s2_0.500_seed2.json")).unwrap();
    let b = run_campaign(&p, &schedule, &o).unwrap();
    assert_eq!((b.counts.computed, b.counts.reused), (1, 5));
    // Same strengths as a run that was never interrupted (deterministic tests).
    let fresh_dir = tmp("fresh");
    let c = run_campaign(&p, &schedule, &opts(&fresh_dir, 2)).unwrap();
    assert_eq!(c.counts.computed, 6);
    assert_eq!(strengths_csv(&b, &[]), strengths_csv(&c, &[]));
    // Other micro-parameters: nothing is reused.
    let mut q = p.clone();
    q.friction = 0.5;
    let d = run_campaign(&q, &schedule, &o).unwrap();
    assert_eq!((d.counts.computed, d.counts.reused), (6, 0));
    std::fs::remove_dir_all(dir).ok();
    std::fs::remove_dir_all(fresh_dir).ok();
}

/// One seed per state measures no scatter: the report says so instead of printing a zero
/// standard deviation, a NaN noise floor or a gain "well beyond its uncertainty".
#[test]
fn one_seed_campaign_reports_its_scatter_as_not_measured() {
    let dir = tmp("one_seed");
    let schedule = Schedule::parse(
        "tiny",
        r#"{"name":"tiny","levels":[
            {"sigma3":0,"sigma2":[0,0.5]},
            {"sigma3":0.6,"sigma2":[0.6,1.2]}],"stereonets":[]}"#,
    )
    .unwrap();
    let out = pipeline(&schedule, 1, None, &dir);
    assert_eq!(out.result.counts.computed, 4);
    let md = std::fs::read_to_string(dir.join("README.md")).unwrap();
    for bad in ["NaN", "± 0.000", "± 0.0 %", "well beyond its uncertainty"] {
        assert!(!md.contains(bad), "a one-seed report reads {bad:?}:\n{md}");
    }
    assert!(md.contains("one seed per state measures no scatter"));
    // The σ1 column carries the one peak itself.
    let s1 = format!("| {:.3} |", out.result.states[0].sigma1_mpa.mean);
    assert!(md.contains(&s1), "no {s1} in the strengths table");
    std::fs::remove_dir_all(dir).ok();
}

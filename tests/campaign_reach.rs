//! The model-extension reach study: the committed spec parses; a tiny spec (base and flat
//! joint, one seed, L/Dmin 8) runs end to end into its report, its rows follow from its
//! records, and a rerun is served from the checkpoint.

use rockfit::campaign::reach::{run_and_report, ReachSpec};
use rockfit::campaign::runner::RunnerOptions;
use rockfit::params::MicroParams;
use rockfit::virtual_lab::RunOptions;

#[test]
fn committed_spec_parses() {
    let s = ReachSpec::read("experiments/reach_extensions.json".as_ref()).unwrap();
    assert!(s.settings.iter().any(|x| x.extension == "base"));
    assert!(s.settings.iter().any(|x| x.extension == "flat joint"));
    assert!(s.settings.iter().any(|x| x.extension == "gapped contacts"));
}

#[test]
fn tiny_reach_study_runs_into_its_report() {
    let dir = std::env::temp_dir().join(format!("rockfit-reach-{}", std::process::id()));
    let spec: ReachSpec = serde_json::from_str(
        r#"{"name":"tiny","settings":[
            {"name":"base","extension":"base"},
            {"name":"fj","extension":"flat joint","params":{"bond_kind":"flat_joint"}},
            {"name":"gapped","extension":"gapped contacts","params":{"gapped_contact_fraction":0.5,"gapped_contact_max_ratio":0.02}}],
            "resolutions":[8],"seeds":1,"confining_mpa":[1.0,2.0]}"#,
    )
    .unwrap();
    let runner = RunnerOptions {
        checkpoint_dir: Some(dir.join("runs")),
        run: RunOptions {
            cache_dir: None,
            ..Default::default()
        },
        ..Default::default()
    };
    let base = MicroParams::paper_table4();
    let r = run_and_report(&spec, &base, "Table 4", &runner, &dir, "test").unwrap();
    assert_eq!(r.rows.len(), 3);
    assert_eq!(r.counts.computed + r.failed.len(), 3 * 4);
    for row in &r.rows {
        assert!(row.ucs_mpa.mean > 0.0, "{}", row.setting);
        if row.tensile_mpa.n > 0 {
            assert_eq!(row.ucs_over_t, row.ucs_mpa.mean / row.tensile_mpa.mean);
        }
        assert!(!row.ucs_curve.is_empty());
        assert!(row.phi_deg > 0.0 && row.phi_deg < 90.0, "{}", row.phi_deg);
    }
    for f in ["README.md", "reach.json", "ucs_t_vs_phi.svg", "ucs_toe.svg"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let text = std::fs::read_to_string(dir.join("README.md")).unwrap();
    assert!(
        text.starts_with("Regenerate: `test`\n\nWall time: "),
        "{text}"
    );
    assert!(
        text.contains("\n# Reach of the model extensions\n"),
        "{text}"
    );
    let r2 = run_and_report(&spec, &base, "Table 4", &runner, &dir, "test").unwrap();
    // Served from the checkpoint, records with NaN readings (JSON null) included.
    assert_eq!(r2.counts.computed + r2.counts.reused, 12);
    assert_eq!(r2.counts.reused, 12, "{:?}", r2.counts);
    assert_eq!(r2.rows[0].ucs_mpa, r.rows[0].ucs_mpa);
    // Its report keeps the run that computed the tests.
    let text2 = std::fs::read_to_string(dir.join("README.md")).unwrap();
    let measured = format!(
        "Measured: {:.0} s ({} tests computed, 0 from the checkpoint)",
        r.wall_time_s, r.counts.computed
    );
    assert!(text2.contains(&measured), "{text2}");
    let _ = std::fs::remove_dir_all(&dir);
}

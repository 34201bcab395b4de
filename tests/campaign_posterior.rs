//! `campaign --posterior` end to end: a hand-written posterior of two draws far apart (bond
//! strengths ×0.7 and ×1.4 of Table 4's) runs a 3-state schedule; the bands bracket both
//! draws, the stronger draw is stronger everywhere, the ranking shares sum to 100 %, and a
//! rerun computes nothing.

mod support;

use std::path::Path;
use std::process::Command;

use rockfit::calibrate::knob::Knob;
use rockfit::params::MicroParams;
use support::tmp;

const SCHEDULE: &str = r#"{"name": "post3", "seeds": 1, "resolution": 6,
    "levels": [{"sigma3": 0, "sigma2": [0]}, {"sigma3": 0.5, "sigma2": [0.5, 1.0]}]}"#;

const KNOBS: [&str; 5] = [
    "modulus",
    "stiffness_ratio",
    "tensile_strength",
    "shear_strength",
    "friction",
];

/// samples.csv and posterior.json as `rockfit posterior` writes them (equal weights), for
/// Table 4 with both bond strengths scaled by each of `factors`.
fn write_posterior(dir: &Path, factors: &[f64]) {
    let base = MicroParams::paper_table4();
    let knobs: Vec<Knob> = KNOBS.iter().map(|k| Knob::from_id(k).unwrap()).collect();
    let mut csv = format!("draw,weight,{},log_posterior\n", KNOBS.join(","));
    for (i, f) in factors.iter().enumerate() {
        let vals: Vec<String> = knobs
            .iter()
            .map(|k| {
                let v = k.get(&base);
                let v = if k.id.ends_with("_strength") {
                    v * f
                } else {
                    v
                };
                format!("{v}")
            })
            .collect();
        csv += &format!(
            "{i},{:e},{},-1.5\n",
            1.0 / factors.len() as f64,
            vals.join(",")
        );
    }
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("samples.csv"), csv).unwrap();
    let axes: Vec<serde_json::Value> = knobs
        .iter()
        .map(|k| {
            let v = k.get(&base);
            serde_json::json!({"knob": k.id, "point": v, "lo": v / 2.0, "hi": v * 2.0})
        })
        .collect();
    let json = serde_json::json!({"axes": axes, "base_params": base});
    std::fs::write(dir.join("posterior.json"), json.to_string()).unwrap();
}

fn campaign(root: &Path) -> (String, f64) {
    let t = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_rockfit"))
        .current_dir(root)
        .args([
            "campaign",
            "--posterior",
            "post",
            "--posterior-draws",
            "2",
            "--schedule",
            "s.json",
            "--out",
            "out",
            "--threads",
            "2",
            "--no-stability",
            "--grid",
            "20",
            "--cache",
            "cache",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{err}");
    (err, t.elapsed().as_secs_f64())
}

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

#[test]
fn posterior_campaign_bands_ranking_and_resume() {
    let root = tmp("campaign-posterior");
    write_posterior(&root.join("post"), &[0.7, 1.4]);
    std::fs::write(root.join("s.json"), SCHEDULE).unwrap();
    let (err, first_s) = campaign(&root);
    // the base point (3 tests) and two draws (3 each)
    assert!(
        err.contains("with 2 posterior draws: 9 tests computed, 0 reused"),
        "{err}"
    );
    let out = root.join("out");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("posterior/summary.json")).unwrap())
            .unwrap();
    let draws = summary["draws"].as_array().unwrap();
    assert_eq!(draws.len(), 2);
    let s1 = |d: &serde_json::Value| -> Vec<f64> {
        d["sigma1_mpa"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x[1].as_f64().unwrap())
            .collect()
    };
    let (weak, strong) = (s1(&draws[0]), s1(&draws[1]));
    assert_eq!(draws[0]["draw"]["id"], 0);
    assert_eq!((weak.len(), strong.len()), (3, 3));
    let bands = csv_rows(&out.join("posterior_bands.csv"));
    assert_eq!(bands.len(), 3);
    let mut table = Vec::new();
    for (i, b) in bands.iter().enumerate() {
        let v: Vec<f64> = b[3..7].iter().map(|x| x.parse().unwrap()).collect();
        let (point, q05, median, q95) = (v[0], v[1], v[2], v[3]);
        assert!(
            strong[i] > weak[i],
            "{}: the stronger draw gives {} MPa, the weaker {}",
            b[0],
            strong[i],
            weak[i]
        );
        // the CSV rounds to 1e-4 MPa
        for d in [weak[i], strong[i]] {
            assert!(
                q05 <= d + 1e-4 && d <= q95 + 1e-4,
                "{}: draw {d} outside [{q05}, {q95}]",
                b[0]
            );
        }
        assert!(q05 <= median && median <= q95);
        assert_eq!(b[7], "2");
        table.push(format!(
            "{} | point {point:.3} | 5 % {q05:.3} | median {median:.3} | 95 % {q95:.3}",
            b[0]
        ));
    }
    println!("bands (MPa):\n{}", table.join("\n"));
    let shares: Vec<(String, f64)> = summary["criteria"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["criterion"].as_str().unwrap().to_string(),
                c["first_pct"].as_f64().unwrap(),
            )
        })
        .collect();
    let total: f64 = shares.iter().map(|s| s.1).sum();
    assert!(
        (total - 100.0).abs() < 1e-9,
        "shares sum to {total}: {shares:?}"
    );
    println!("first by RMSE: {shares:?}");
    let md = std::fs::read_to_string(out.join("README.md")).unwrap();
    for h in [
        "## Strengths",
        "## Posterior bands",
        "### Criteria over the posterior draws",
        "first in",
        "posterior/plots/mohr_coulomb.svg",
    ] {
        assert!(md.contains(h), "README lacks {h}");
    }
    let svg = std::fs::read_to_string(out.join("posterior/plots/mohr_coulomb.svg")).unwrap();
    assert!(svg.contains("posterior 5–95 % band"));
    for f in ["strengths.csv", "criteria/README.md", "campaign.json"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    // the report counts the draws' tests and time with the base point's
    let cj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("campaign.json")).unwrap()).unwrap();
    assert_eq!(cj["counts"]["computed"], 9, "{}", cj["counts"]);
    assert!(
        md.contains("9 computed, 0 from the checkpoint"),
        "README's measured line lacks the draws' tests"
    );
    // A rerun resumes every test, the draws' included, and rewrites the same bands.
    let before = std::fs::read_to_string(out.join("posterior_bands.csv")).unwrap();
    let (err, rerun_s) = campaign(&root);
    assert!(
        err.contains("with 2 posterior draws: 0 tests computed, 9 reused"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("posterior_bands.csv")).unwrap(),
        before
    );
    println!("first run {first_s:.1} s, rerun {rerun_s:.1} s");
    std::fs::remove_dir_all(root).ok();
}

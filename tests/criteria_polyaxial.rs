//! The published polyaxial data sets: all six load, fit in both modes, and show
//! Colmenares & Zoback's (2002) ordering of the criteria.

mod support;

use rockfit::criteria::{
    colmenares_zoback_finding, fit_all, CriterionKind as K, FitMode, FitOptions, FitSet,
    ReadOptions, Sigma2Comparison, Sigma2Verdict, StressTable,
};

const ROCKS: [&str; 6] = [
    "ktb_amphibolite",
    "dunham_dolomite",
    "solnhofen_limestone",
    "shirahama_sandstone",
    "yuubari_shale",
    "westerly_granite",
];

fn fit(dir: &std::path::Path, rock: &str) -> (StressTable, FitSet) {
    let t =
        StressTable::read_csv(&dir.join(format!("{rock}.csv")), &ReadOptions::default()).unwrap();
    let f = fit_all(&t, &FitOptions::default());
    (t, f)
}

#[test]
fn colmenares_zoback_ordering() {
    let Some(dir) = support::shared_data("colmenares_zoback_ordering", "polyaxial") else {
        return;
    };
    for rock in ROCKS {
        let (t, f) = fit(&dir, rock);
        assert!(f.failures.is_empty(), "{rock}: {:?}", f.failures);
        eprint!("{rock:>22} n={:>2}", t.len());
        for k in K::ALL {
            let (p, d) = (f.rmse(k, FitMode::Paper), f.rmse(k, FitMode::Direct));
            assert!(d <= p + 1e-9, "{rock} {k:?}: direct {d} > paper {p}");
            eprint!(" {}={:.1}/{:.1}", k.slug(), p, d);
        }
        eprintln!();
        // Raw numbers, independently of the report's verdict helper.
        let (mc, hb) = (
            f.rmse(K::MohrCoulomb, FitMode::Direct),
            f.rmse(K::HoekBrown, FitMode::Direct),
        );
        let (lade, wc) = (
            f.rmse(K::ModifiedLade, FitMode::Direct),
            f.rmse(K::ModifiedWiebolsCook, FitMode::Direct),
        );
        let tri = mc.min(hb);
        let verdict = Sigma2Comparison::of(&f).verdict();
        match rock {
            "dunham_dolomite" | "solnhofen_limestone" => {
                // Each polyaxial criterion beats each triaxial one by a clear margin.
                assert!(
                    lade.max(wc) < 0.75 * tri,
                    "{rock}: Lade {lade}, WC {wc} vs MC {mc}, HB {hb}"
                );
                assert_eq!(verdict, Sigma2Verdict::ClearlyBetter, "{rock}");
            }
            "shirahama_sandstone" | "yuubari_shale" => {
                // σ2 hardly matters: neither polyaxial criterion gains more than 10 %.
                assert!(
                    lade.min(wc) > 0.9 * tri,
                    "{rock}: Lade {lade}, WC {wc} vs MC {mc}, HB {hb}"
                );
                assert_eq!(verdict, Sigma2Verdict::NotBetter, "{rock}");
            }
            _ => {}
        }
        assert_eq!(
            colmenares_zoback_finding(rock).map_or(verdict, |v| v),
            verdict,
            "{rock}"
        );
        // The inscribed and circumscribed cones bracket the Mohr–Coulomb C0 (paper mode).
        let c0 = |k: K| {
            f.get(k, FitMode::Paper)
                .unwrap()
                .params
                .iter()
                .find(|p| p.name == "C0")
                .unwrap()
                .value
        };
        let (ins, mcc0, cir) = (
            c0(K::DruckerPragerInscribed),
            c0(K::MohrCoulomb),
            c0(K::DruckerPragerCircumscribed),
        );
        assert!(
            ins < mcc0 && mcc0 <= cir * (1.0 + 1e-9),
            "{rock}: DP C0 {ins} / MC {mcc0} / {cir}"
        );
    }
}

//! The published polyaxial data sets: all six load, fit in both modes, and show
//! Colmenares & Zoback's (2002) ordering of the criteria.

use std::path::PathBuf;

use rockfit::criteria::{
    fit_all, CriterionKind as K, FitMode, FitOptions, FitSet, ReadOptions, StressTable,
};

fn data_dir() -> Option<PathBuf> {
    let d = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/polyaxial"
    ));
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!("skipped: ../shared/data not found");
        None
    }
}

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
    let Some(dir) = data_dir() else { return };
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
        let best_poly = f
            .rmse(K::ModifiedLade, FitMode::Direct)
            .max(f.rmse(K::ModifiedWiebolsCook, FitMode::Direct));
        let best_tri = f
            .rmse(K::MohrCoulomb, FitMode::Direct)
            .min(f.rmse(K::HoekBrown, FitMode::Direct));
        match rock {
            "dunham_dolomite" | "solnhofen_limestone" => {
                assert!(
                    best_poly < 0.75 * best_tri,
                    "{rock}: Lade/WC {best_poly} vs MC/HB {best_tri}"
                )
            }
            "shirahama_sandstone" | "yuubari_shale" => {
                let best_poly = f
                    .rmse(K::ModifiedLade, FitMode::Direct)
                    .min(f.rmse(K::ModifiedWiebolsCook, FitMode::Direct));
                assert!(
                    best_poly > 0.9 * best_tri,
                    "{rock}: Lade/WC {best_poly} vs MC/HB {best_tri}"
                )
            }
            _ => {}
        }
    }
}

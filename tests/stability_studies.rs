//! Stability studies: the limited-data subset, cross-validation on exact data,
//! bootstrap intervals that cover the truth, ranking, and determinism across threads.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rockfit::criteria::{CriterionKind as K, FitMode, FitOptions, StressTable};
use rockfit::stability::{self, limited::lowest_sigma2_rows, StabilityReport, StudyOptions};

/// A polyaxial table from modified Lade (c = 20 MPa, φ = 30°) with optional noise.
fn lade_table(noise_mpa: f64, seed: u64) -> StressTable {
    let m = K::ModifiedLade.model(&[20.0, 30.0]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nd = Normal::new(0.0, noise_mpa.max(1e-300)).unwrap();
    let mut tr = Vec::new();
    for s3 in [0.0, 10.0, 20.0, 30.0] {
        for j in 0..6 {
            let s2 = s3 + 25.0 * j as f64;
            let s1 = m.predict(s2, s3).sigma1_mpa;
            tr.push((
                s3,
                s2,
                s1 + if noise_mpa > 0.0 {
                    nd.sample(&mut rng)
                } else {
                    0.0
                },
            ));
        }
    }
    StressTable::from_triples("lade", &tr)
}

fn small_opts(kinds: Vec<K>) -> StudyOptions {
    StudyOptions {
        fit: FitOptions {
            kinds,
            grid_n: 15,
            beta_n: 11,
            starts: 2,
            max_iters: 200,
            keep_maps: false,
        },
        k_folds: 4,
        bootstrap: 12,
        ..Default::default()
    }
}

#[test]
fn limited_data_takes_the_lowest_sigma2_of_each_level() {
    let t = lade_table(0.0, 1);
    let rows = lowest_sigma2_rows(&t, 3);
    assert_eq!(rows.len(), 12);
    for l in 0..4 {
        assert_eq!(&rows[3 * l..3 * l + 3], &[6 * l, 6 * l + 1, 6 * l + 2]);
    }
}

#[test]
fn exact_data_cross_validate_to_zero_and_rank_the_true_criterion_first() {
    let t = lade_table(0.0, 1);
    let mut o = small_opts(vec![K::MohrCoulomb, K::ModifiedLade]);
    o.bootstrap = 0;
    let r = stability::run(&t, &o);
    for list in [&r.leave_one_out, &r.k_fold, &r.leave_level_out] {
        let lade = StabilityReport::cv_rmse(list, K::ModifiedLade, FitMode::Direct);
        let mc = StabilityReport::cv_rmse(list, K::MohrCoulomb, FitMode::Direct);
        assert!(lade < 0.05, "Lade CV RMSE {lade}");
        assert!(mc > 1.0, "MC CV RMSE {mc}");
    }
    assert_eq!(r.ranking[0].criterion, K::ModifiedLade);
    assert_eq!(r.limited.rows.len(), 12);
    let lim = r
        .limited
        .fits
        .iter()
        .find(|f| f.criterion == K::ModifiedLade && f.mode == FitMode::Direct)
        .unwrap();
    assert!(
        lim.fit_rmse_mpa < 0.05 && lim.predict_rmse_mpa < 0.05,
        "{lim:?}"
    );
}

#[test]
fn bootstrap_intervals_cover_the_truth() {
    let t = lade_table(2.0, 5);
    let mut o = small_opts(vec![K::ModifiedLade]);
    o.bootstrap = 40;
    o.leave_one_out = false;
    o.k_folds = 0;
    let r = stability::run(&t, &o);
    for (name, truth) in [("c", 20.0), ("phi", 30.0)] {
        let p = r
            .bootstrap
            .iter()
            .find(|p| p.criterion == K::ModifiedLade && p.name == name)
            .unwrap();
        assert_eq!(p.n, 40);
        assert!(
            p.lo_2_5 < truth && truth < p.hi_97_5,
            "{name}: [{}, {}]",
            p.lo_2_5,
            p.hi_97_5
        );
        assert!(
            p.hi_97_5 - p.lo_2_5 < 0.5 * truth,
            "{name}: interval too wide"
        );
    }
}

#[test]
fn same_seed_same_result_on_one_thread_or_many() {
    let t = lade_table(1.5, 9);
    let o = small_opts(vec![
        K::MohrCoulomb,
        K::ModifiedWiebolsCook,
        K::ModifiedMogi,
    ]);
    let a = serde_json::to_string(&stability::run(&t, &o)).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = pool.install(|| serde_json::to_string(&stability::run(&t, &o)).unwrap());
    assert_eq!(a, b);
    let mut o2 = o.clone();
    o2.seed += 1;
    let c = serde_json::to_string(&stability::run(&t, &o2)).unwrap();
    assert_ne!(a, c, "the seed must matter for k-fold and bootstrap");
}

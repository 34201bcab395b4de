//! Time to fit every criterion in both modes with the 100×100 (c, φ) grids on a 30-point
//! table (the number quoted in docs/criteria.md); a timing, so an example, not a test.
//!
//!     cargo run --release --example criteria_timing

use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rockfit::criteria::{fit_all, CriterionKind as K, FitMode, FitOptions, StressTable};

fn main() {
    let m = K::ModifiedWiebolsCook.model(&[2.0, 22.0]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let nd = Normal::new(0.0, 0.2).unwrap();
    let mut tr = Vec::new();
    for s3 in [0.0, 1.128, 2.256, 3.384, 4.512] {
        for j in 0..6 {
            let s2 = s3 + 1.5 * j as f64;
            tr.push((s3, s2, m.predict(s2, s3).sigma1_mpa + nd.sample(&mut rng)));
        }
    }
    let t = StressTable::from_triples("timing", &tr);
    assert_eq!(t.len(), 30);
    let opts = FitOptions::default();
    let _ = fit_all(&t, &opts); // warm-up
    let t0 = Instant::now();
    let reps = 3;
    let mut set = None;
    for _ in 0..reps {
        set = Some(fit_all(&t, &opts));
    }
    let dt = t0.elapsed().as_secs_f64() / reps as f64;
    eprintln!(
        "fit_all, 10 criteria × 2 modes, 100×100 grids, 30 points: {dt:.3} s per call ({} threads)",
        rayon::current_num_threads()
    );
    let set = set.unwrap();
    for k in K::ALL {
        assert!(
            set.rmse(k, FitMode::Direct) <= set.rmse(k, FitMode::Paper) + 1e-9,
            "{k:?}"
        );
    }
    assert!(set.rmse(K::ModifiedWiebolsCook, FitMode::Direct) < 0.3);
}

//! The campaign slice of `rockfit bench --measured-true-triaxial`: tests run side by side as
//! `rockfit campaign` runs them give what each gives alone, and the slice's sums and the
//! campaign estimated from it add up.

use rockfit::bench::performance::{estimate_campaign, time_campaign_slice, time_test};
use rockfit::virtual_lab::TestSpec;

#[test]
fn tests_side_by_side_match_each_alone() {
    let scratch = std::env::temp_dir().join(format!("rockfit_slice_{}", std::process::id()));
    let a = TestSpec::TrueTriaxial {
        sigma2_pa: 2.0e6,
        sigma3_pa: 1.0e6,
    };
    let b = TestSpec::triaxial_mpa(1.0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let slice = pool
        .install(|| time_campaign_slice(&[a, b], 6.0, 7, &scratch))
        .unwrap();
    assert_eq!(slice.tests.len(), 2);
    assert_eq!(slice.threads, 2);
    // The genesis is the first test's, the CPU time shared evenly.
    assert!(slice.tests[0].genesis_wall_s > 0.0 && slice.tests[1].genesis_wall_s == 0.0);
    for l in &slice.tests {
        assert!((2.0 * l.test_cpu_s - slice.cpu_s).abs() < 1e-9);
        assert!(l.test_wall_s <= slice.wall_s + 1e-9);
    }
    for (spec, l) in [a, b].iter().zip(&slice.tests) {
        let alone = time_test(spec, 6.0, 7, &scratch).unwrap();
        assert_eq!(l.test, alone.test);
        assert_eq!((l.balls, l.bonds), (alone.balls, alone.bonds));
        assert_eq!(l.steps, alone.steps, "{}", l.test);
        assert_eq!(l.peak_mpa.to_bits(), alone.peak_mpa.to_bits(), "{}", l.test);
    }
    // Steps per spec, and the mix of the two against the first.
    let n = |l: &rockfit::bench::performance::TtsLine| l.steps + l.preparation_steps;
    assert_eq!(slice.steps_of(&a), Some(n(&slice.tests[0])));
    assert_eq!(slice.total_steps(), n(&slice.tests[0]) + n(&slice.tests[1]));
    let mix = slice.mix_factor(&a).unwrap();
    assert!((mix - slice.total_steps() as f64 / 2.0 / n(&slice.tests[0]) as f64).abs() < 1e-12);
    // Estimated from itself (the slice as its own mix), the campaign is the slice.
    let e = estimate_campaign(&slice, &slice).unwrap();
    assert!((e.step_scale - 1.0).abs() < 1e-12);
    let g = slice.tests[0].genesis_cpu_s;
    assert!((e.cpu_s - (g + slice.cpu_s)).abs() < 1e-9 * e.cpu_s);
    std::fs::remove_dir_all(&scratch).ok();
}

//! Fitting recovers known parameters: data generated from each criterion (with and
//! without noise) are fitted back in direct mode.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rockfit::criteria::{fit_all, rmse_of, CriterionKind, FitMode, FitOptions, StressTable};

/// True parameter vector of each criterion, for a rock with C0 ≈ 100 MPa.
fn truth(kind: CriterionKind) -> Vec<f64> {
    match kind {
        CriterionKind::MohrCoulomb => vec![100.0, 4.0],
        CriterionKind::HoekBrown => vec![100.0, 12.0],
        CriterionKind::ModifiedLade => vec![25.0, 35.0],
        CriterionKind::ModifiedWiebolsCook => vec![25.0, 35.0],
        CriterionKind::MogiLinear => vec![0.3, 12.0],
        CriterionKind::MogiPower => vec![1.5, 0.75],
        CriterionKind::ModifiedMogi => vec![0.28, 11.0, 0.3],
        CriterionKind::DruckerPragerFree => vec![30.0, 0.9],
        CriterionKind::DruckerPragerInscribed | CriterionKind::DruckerPragerCircumscribed => {
            vec![25.0, 35.0]
        }
    }
}

/// A polyaxial table from a model: four σ3 levels, σ2 from σ3 upward while σ1 stays ≥ σ2.
fn synth(kind: CriterionKind, noise_mpa: f64, seed: u64) -> StressTable {
    let m = kind.model(&truth(kind)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nd = Normal::new(0.0, 1.0).unwrap();
    let mut tr = Vec::new();
    for s3 in [0.0, 15.0, 30.0, 45.0] {
        let s1_conv = m.predict(s3, s3).sigma1_mpa;
        for j in 0..8 {
            let s2 = s3 + (s1_conv - s3) * 0.12 * j as f64;
            let p = m.predict(s2, s3);
            if p.flagged || p.sigma1_mpa < s2 + 5.0 {
                continue;
            }
            tr.push((s3, s2, p.sigma1_mpa + noise_mpa * nd.sample(&mut rng)));
        }
    }
    StressTable::from_triples(kind.slug(), &tr)
}

#[test]
fn recovers_parameters_without_noise() {
    for kind in CriterionKind::ALL {
        let t = synth(kind, 0.0, 1);
        assert!(t.len() >= 16, "{kind:?}: only {} points", t.len());
        let fits = fit_all(
            &t,
            &FitOptions {
                kinds: vec![kind],
                grid_n: 40,
                ..Default::default()
            },
        );
        let d = fits.get(kind, FitMode::Direct).unwrap();
        let got = kind.vector(&d.model);
        for (g, w) in got.iter().zip(truth(kind)) {
            let tol = if kind == CriterionKind::ModifiedMogi {
                2e-3
            } else {
                1e-3
            };
            assert!(
                (g - w).abs() <= tol * w.abs().max(0.1),
                "{kind:?}: got {got:?}, want {:?} (rmse {})",
                truth(kind),
                d.rmse_mpa
            );
        }
        assert!(d.rmse_mpa < 0.05, "{kind:?}: rmse {}", d.rmse_mpa);
        // Paper mode is exact on exact data wherever its regression is the criterion's own
        // form (not for the Drucker–Prager cones, which it builds from a Mohr–Coulomb fit).
        let p = fits.get(kind, FitMode::Paper).unwrap();
        assert!(
            d.rmse_mpa <= p.rmse_mpa + 1e-9,
            "{kind:?}: direct worse than paper"
        );
        if !matches!(
            kind,
            CriterionKind::DruckerPragerInscribed | CriterionKind::DruckerPragerCircumscribed
        ) {
            let got = kind.vector(&p.model);
            for (g, w) in got.iter().zip(truth(kind)) {
                assert!(
                    (g - w).abs() <= 2e-3 * w.abs().max(0.1),
                    "{kind:?} paper: got {got:?}, want {:?}",
                    truth(kind)
                );
            }
        }
        assert!(
            d.flagged_rows.is_empty(),
            "{kind:?}: flagged {:?}",
            d.flagged_rows
        );
    }
}

#[test]
fn rmse_near_noise_level_with_noise() {
    let sd = 3.0;
    for kind in CriterionKind::ALL {
        let t = synth(kind, sd, 7);
        let fits = fit_all(
            &t,
            &FitOptions {
                kinds: vec![kind],
                grid_n: 40,
                ..Default::default()
            },
        );
        let d = fits.get(kind, FitMode::Direct).unwrap();
        let p = fits.get(kind, FitMode::Paper).unwrap();
        // A least-squares fit of k parameters leaves about sd·√((n−k)/n); allow sampling spread.
        assert!(
            d.rmse_mpa > 0.5 * sd && d.rmse_mpa < 1.3 * sd,
            "{kind:?}: rmse {} vs noise {sd}",
            d.rmse_mpa
        );
        // Sharper: the RMSE of the true parameters on these noisy data is the noise
        // realisation's own size. The optimum can only be below it, and by no more than
        // the few degrees of freedom it absorbs (√((n−k)/n) ≈ 0.95 here, 0.85 allowed).
        let r_true = rmse_of(&kind.model(&truth(kind)).unwrap(), &t);
        assert!(
            d.rmse_mpa <= r_true + 1e-9 && d.rmse_mpa >= 0.85 * r_true,
            "{kind:?}: rmse {} vs true-parameter rmse {r_true}",
            d.rmse_mpa
        );
        assert!(
            d.rmse_mpa <= p.rmse_mpa + 1e-9,
            "{kind:?}: direct {} worse than paper {}",
            d.rmse_mpa,
            p.rmse_mpa
        );
        let got = kind.vector(&d.model);
        for (g, w) in got.iter().zip(truth(kind)) {
            let tol = if kind == CriterionKind::ModifiedMogi {
                0.5
            } else {
                0.2
            };
            assert!(
                (g - w).abs() <= tol * w.abs().max(0.3),
                "{kind:?}: got {got:?}, want {:?}",
                truth(kind)
            );
        }
    }
}

/// Direct mode is never worse than paper mode, also on tables where the paper
/// regressions are poor (heavy noise, few points, two σ3 levels); with one σ3 level
/// the σ1-on-σ3 regressions are degenerate and only the direct fits remain.
#[test]
fn direct_never_worse_than_paper_on_awkward_tables() {
    let m = CriterionKind::ModifiedWiebolsCook
        .model(&[25.0, 35.0])
        .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let nd = Normal::new(0.0, 1.0).unwrap();
    let mut make = |levels: &[f64], per: usize, sd: f64| {
        let mut tr = Vec::new();
        for &s3 in levels {
            for j in 0..per {
                let s2 = s3 + 30.0 * j as f64;
                let s1 = m.predict(s2, s3).sigma1_mpa;
                tr.push((s3, s2, (s1 + sd * s1 * nd.sample(&mut rng)).max(s2)));
            }
        }
        StressTable::from_triples("awkward", &tr)
    };
    let tables = [
        make(&[0.0, 20.0, 40.0], 4, 0.15),
        make(&[5.0, 30.0], 3, 0.1),
        make(&[0.0, 10.0, 20.0, 30.0, 40.0], 2, 0.25),
    ];
    let opts = FitOptions {
        grid_n: 25,
        ..Default::default()
    };
    for t in &tables {
        let fits = fit_all(t, &opts);
        for kind in CriterionKind::ALL {
            let d = fits.get(kind, FitMode::Direct).expect("direct fit");
            if let Some(p) = fits.get(kind, FitMode::Paper) {
                assert!(
                    d.rmse_mpa <= p.rmse_mpa,
                    "{kind:?} on {} points: direct {} > paper {}",
                    t.len(),
                    d.rmse_mpa,
                    p.rmse_mpa
                );
            }
        }
    }
    // One σ3 level: no σ1-on-σ3 regression, yet every criterion gets a direct fit.
    let one = make(&[20.0], 6, 0.02);
    let fits = fit_all(&one, &opts);
    assert!(fits
        .get(CriterionKind::MohrCoulomb, FitMode::Paper)
        .is_none());
    assert!(!fits.failures.is_empty());
    for kind in CriterionKind::ALL {
        let d = fits.get(kind, FitMode::Direct).expect("direct fit");
        assert!(d.rmse_mpa.is_finite(), "{kind:?}");
    }
}

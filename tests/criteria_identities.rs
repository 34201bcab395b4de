//! Closed-form identities of the criteria and the σ1 solve.

use rockfit::criteria::drucker_prager::DruckerPrager;
use rockfit::criteria::invariants::c0_q_from_c_phi;
use rockfit::criteria::{CriterionKind as K, Model};

const C: f64 = 2.0;
const PHI: f64 = 22.0;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn wiebols_cook_passes_through_its_anchor_points() {
    let m = K::ModifiedWiebolsCook.model(&[C, PHI]).unwrap();
    let Model::ModifiedWiebolsCook(wc) = m else {
        unreachable!()
    };
    let (c0, q, c1) = wc.c0_q_c1();
    assert!(close(c1, (1.0 + 0.6 * PHI.to_radians().tan()) * c0, 1e-12));
    // UCS point.
    assert!(close(m.predict(0.0, 0.0).sigma1_mpa, c0, 1e-9));
    for s3 in [0.0, 1.128, 2.256, 3.384, 10.0] {
        // Triaxial compression: σ1 = C0 + q σ3 at σ2 = σ3.
        let p = m.predict(s3, s3);
        assert!(
            !p.flagged && close(p.sigma1_mpa, c0 + q * s3, 1e-9),
            "σ3 = {s3}: {}",
            p.sigma1_mpa
        );
        // Triaxial extension: σ1 = σ2 = C1 + q σ3 lies on the surface.
        let s = c1 + q * s3;
        assert!(m.excess(s, s, s3).abs() < 1e-9 * (1.0 + s), "σ3 = {s3}");
        // Just beyond it no σ1 ≥ σ2 exists: predicted σ2 and flagged.
        let p = m.predict(s * 1.02, s3);
        assert!(p.flagged && p.sigma1_mpa == s * 1.02);
    }
}

#[test]
fn mohr_coulomb_and_hoek_brown_ignore_sigma2_and_match_closed_forms() {
    let (c0, q) = c0_q_from_c_phi(C, PHI);
    let mc = K::MohrCoulomb.model(&[c0, q]).unwrap();
    let hb = K::HoekBrown.model(&[5.5, 9.0]).unwrap();
    for s3 in [0.0, 1.0, 3.0] {
        for s2 in [s3, s3 + 1.0, s3 + 3.0] {
            assert!(close(mc.predict(s2, s3).sigma1_mpa, c0 + q * s3, 1e-10));
            let hb_closed = s3 + 5.5 * (9.0 * s3 / 5.5 + 1.0).sqrt();
            assert!(close(hb.predict(s2, s3).sigma1_mpa, hb_closed, 1e-10));
        }
    }
    // The quoted c, φ round-trip.
    let q_params = mc.quoted();
    assert!(close(q_params[0].value, C, 1e-12) && close(q_params[1].value, PHI, 1e-12));
}

#[test]
fn mogi_beta_zero_ignores_sigma2_in_g() {
    let lin = K::MogiLinear.model(&[0.17, 1.75]).unwrap();
    let modm0 = K::ModifiedMogi.model(&[0.17, 1.75, 0.0]).unwrap();
    let modm = K::ModifiedMogi.model(&[0.17, 1.75, 0.3]).unwrap();
    for (s2, s3) in [(0.0, 0.0), (3.0, 1.128), (6.0, 2.256)] {
        assert_eq!(lin.predict(s2, s3), modm0.predict(s2, s3));
        // τoct = g(σ1 + σ3): at the predicted σ1 the identity holds exactly.
        let s1 = lin.predict(s2, s3).sigma1_mpa;
        let tau = ((s1 - s2).powi(2) + (s2 - s3).powi(2) + (s3 - s1).powi(2)).sqrt() / 3.0;
        assert!(close(tau, 0.17 * (s1 + s3) + 1.75, 1e-9));
        // β > 0 strengthens with σ2 above σ3.
        if s2 > s3 {
            assert!(modm.predict(s2, s3).sigma1_mpa > s1);
        }
    }
}

#[test]
fn drucker_prager_cones_follow_the_c_phi_formulas() {
    let (s, co) = PHI.to_radians().sin_cos();
    let ins = DruckerPrager::inscribed(C, PHI);
    let d = (9.0 + 3.0 * s * s).sqrt();
    assert!(close(ins.alpha, 3.0 * s / d, 1e-14) && close(ins.k_mpa, 3.0 * C * co / d, 1e-14));
    let cir = DruckerPrager::circumscribed(C, PHI);
    let d = 3f64.sqrt() * (3.0 - s);
    assert!(close(cir.alpha, 6.0 * s / d, 1e-14) && close(cir.k_mpa, 6.0 * C * co / d, 1e-14));
    // Circumscribed: through the Mohr–Coulomb compressive meridian (σ2 = σ3); inscribed: inside it.
    let (c0, q) = c0_q_from_c_phi(C, PHI);
    let m_cir = K::DruckerPragerCircumscribed.model(&[C, PHI]).unwrap();
    let m_ins = K::DruckerPragerInscribed.model(&[C, PHI]).unwrap();
    for s3 in [0.0, 1.0, 3.0] {
        assert!(close(m_cir.predict(s3, s3).sigma1_mpa, c0 + q * s3, 1e-9));
        assert!(m_ins.predict(s3, s3).sigma1_mpa < c0 + q * s3);
    }
    assert!(close(cir.c0_mpa(), c0, 1e-12) && ins.c0_mpa() < c0);
}

#[test]
fn modified_lade_matches_mohr_coulomb_uniaxial_strength() {
    let (c0, _) = c0_q_from_c_phi(C, PHI);
    let m = K::ModifiedLade.model(&[C, PHI]).unwrap();
    assert!(close(m.predict(0.0, 0.0).sigma1_mpa, c0, 1e-9));
    // σ2 strengthens, then weakens (the polyaxial hump) at fixed σ3.
    let s3 = 2.0;
    let a = m.predict(s3, s3).sigma1_mpa;
    let b = m.predict(s3 + 4.0, s3).sigma1_mpa;
    assert!(b > a);
}

#[test]
fn predictions_at_failure_satisfy_the_criterion() {
    for k in K::ALL {
        let p: Vec<f64> = match k {
            K::MohrCoulomb => vec![5.5, 2.2],
            K::HoekBrown => vec![5.5, 9.0],
            K::MogiLinear => vec![0.17, 1.75],
            K::MogiPower => vec![0.9, 0.6],
            K::ModifiedMogi => vec![0.17, 1.75, 0.05],
            K::DruckerPragerFree => vec![2.6, 0.37],
            _ => vec![C, PHI],
        };
        let m = k.model(&p).unwrap();
        for (s2, s3) in [(0.0, 0.0), (2.0, 1.128), (5.0, 2.256), (3.384, 3.384)] {
            let pr = m.predict(s2, s3);
            assert!(!pr.flagged, "{k:?} at ({s2}, {s3})");
            assert!(pr.sigma1_mpa >= s2);
            assert!(m.excess(pr.sigma1_mpa, s2, s3).abs() < 1e-8, "{k:?}");
            assert!(
                m.excess(pr.sigma1_mpa - 1e-3, s2, s3) < 0.0,
                "{k:?}: not the first crossing"
            );
        }
    }
}

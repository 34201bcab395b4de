//! Drucker–Prager: √J2 = k + α·J1 (J1 the mean stress), free or from (c, φ) as the
//! cone inscribed in the Mohr–Coulomb pyramid (touching its faces) or circumscribed
//! (through its compressive edges), in the forms of Colmenares & Zoback (2002).

use serde::{Deserialize, Serialize};

use super::invariants::{mean_stress, sqrt_j2};
use super::QuotedParam;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DruckerPrager {
    pub k_mpa: f64,
    pub alpha: f64,
}

impl DruckerPrager {
    /// Inscribed: α = 3 sin φ/√(9 + 3 sin²φ), k = 3c·cos φ/√(9 + 3 sin²φ).
    pub fn inscribed(c_mpa: f64, phi_deg: f64) -> Self {
        let (s, c) = phi_deg.to_radians().sin_cos();
        let d = (9.0 + 3.0 * s * s).sqrt();
        Self {
            k_mpa: 3.0 * c_mpa * c / d,
            alpha: 3.0 * s / d,
        }
    }

    /// Circumscribed: α = 6 sin φ/(√3·(3 − sin φ)), k = 6c·cos φ/(√3·(3 − sin φ)).
    pub fn circumscribed(c_mpa: f64, phi_deg: f64) -> Self {
        let (s, c) = phi_deg.to_radians().sin_cos();
        let d = 3f64.sqrt() * (3.0 - s);
        Self {
            k_mpa: 6.0 * c_mpa * c / d,
            alpha: 6.0 * s / d,
        }
    }

    pub fn from_params(p: &[f64]) -> Option<Self> {
        let m = Self {
            k_mpa: p[0],
            alpha: p[1],
        };
        (m.k_mpa.is_finite() && m.alpha.is_finite()).then_some(m)
    }

    pub fn params(&self) -> Vec<f64> {
        vec![self.k_mpa, self.alpha]
    }

    #[inline]
    pub fn excess(&self, s1: f64, s2: f64, s3: f64) -> f64 {
        sqrt_j2(s1, s2, s3) - self.k_mpa - self.alpha * mean_stress(s1, s2, s3)
    }

    /// Uniaxial strength implied by the cone: C0 = k/(1/√3 − α/3) (NaN if the cone never fails in UCS).
    pub fn c0_mpa(&self) -> f64 {
        let d = 1.0 / 3f64.sqrt() - self.alpha / 3.0;
        if d > 0.0 {
            self.k_mpa / d
        } else {
            f64::NAN
        }
    }

    pub fn quoted(&self) -> Vec<QuotedParam> {
        vec![
            QuotedParam::new("alpha", self.alpha, ""),
            QuotedParam::new("k", self.k_mpa, "MPa"),
            QuotedParam::new("C0", self.c0_mpa(), "MPa"),
        ]
    }

    pub fn equation(&self) -> String {
        format!("√J2 = {:.4} + {:.4}·J1", self.k_mpa, self.alpha)
    }
}

//! Mohr–Coulomb: σ1 = C0 + q·σ3, with C0 = 2c·tan(45°+φ/2) and q = tan²(45°+φ/2).
//! Ignores σ2.

use serde::{Deserialize, Serialize};

use super::invariants::c_phi_from_c0_q;
use super::QuotedParam;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MohrCoulomb {
    pub c0_mpa: f64,
    pub q: f64,
}

impl MohrCoulomb {
    pub fn from_c_phi(c_mpa: f64, phi_deg: f64) -> Self {
        let (c0_mpa, q) = super::invariants::c0_q_from_c_phi(c_mpa, phi_deg);
        Self { c0_mpa, q }
    }

    pub fn from_params(p: &[f64]) -> Option<Self> {
        let m = Self {
            c0_mpa: p[0],
            q: p[1],
        };
        (m.c0_mpa.is_finite() && m.q.is_finite() && m.q > 0.0).then_some(m)
    }

    pub fn params(&self) -> Vec<f64> {
        vec![self.c0_mpa, self.q]
    }

    /// Positive beyond failure.
    #[inline]
    pub fn excess(&self, s1: f64, _s2: f64, s3: f64) -> f64 {
        s1 - self.c0_mpa - self.q * s3
    }

    pub fn c_phi(&self) -> (f64, f64) {
        c_phi_from_c0_q(self.c0_mpa, self.q)
    }

    pub fn quoted(&self) -> Vec<QuotedParam> {
        let (c, phi) = self.c_phi();
        vec![
            QuotedParam::new("c", c, "MPa"),
            QuotedParam::new("phi", phi, "deg"),
            QuotedParam::new("C0", self.c0_mpa, "MPa"),
            QuotedParam::new("q", self.q, ""),
        ]
    }

    pub fn equation(&self) -> String {
        format!("σ1 = {:.4} + {:.4}·σ3", self.c0_mpa, self.q)
    }
}

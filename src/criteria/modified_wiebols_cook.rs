//! Modified Wiebols–Cook (Zhou 1994): √J2 = A + B·J1 + C·J1² (J1 the mean stress), with
//! A, B, C fixed per σ3 so the surface passes through σ1 = C0 + qσ3 at σ2 = σ3 and
//! σ1 = σ2 = C1 + qσ3, C1 = (1 + 0.6 tan φ)·C0.

use serde::{Deserialize, Serialize};

use super::invariants::{c0_q_from_c_phi, mean_stress, sqrt_j2};
use super::QuotedParam;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModifiedWiebolsCook {
    pub c_mpa: f64,
    pub phi_deg: f64,
}

impl ModifiedWiebolsCook {
    pub fn from_params(p: &[f64]) -> Option<Self> {
        let m = Self {
            c_mpa: p[0],
            phi_deg: p[1],
        };
        (m.c_mpa > 0.0 && m.phi_deg > 0.0 && m.phi_deg < 89.0).then_some(m)
    }

    pub fn params(&self) -> Vec<f64> {
        vec![self.c_mpa, self.phi_deg]
    }

    /// (C0, q, C1) in MPa, –, MPa.
    pub fn c0_q_c1(&self) -> (f64, f64, f64) {
        let (c0, q) = c0_q_from_c_phi(self.c_mpa, self.phi_deg);
        (c0, q, (1.0 + 0.6 * self.phi_deg.to_radians().tan()) * c0)
    }

    /// Zhou's (A, B, C) for a given σ3.
    pub fn abc(&self, s3: f64) -> (f64, f64, f64) {
        let (c0, q, c1) = self.c0_q_c1();
        let r27 = 27f64.sqrt();
        let cc = r27 / (2.0 * c1 + (q - 1.0) * s3 - c0)
            * ((c1 + (q - 1.0) * s3 - c0) / (2.0 * c1 + (2.0 * q + 1.0) * s3 - c0)
                - (q - 1.0) / (q + 2.0));
        let b = 3f64.sqrt() * (q - 1.0) / (q + 2.0) - cc / 3.0 * (2.0 * c0 + (q + 2.0) * s3);
        let a = c0 / 3f64.sqrt() - c0 * b / 3.0 - c0 * c0 * cc / 9.0;
        (a, b, cc)
    }

    #[inline]
    pub fn excess(&self, s1: f64, s2: f64, s3: f64) -> f64 {
        let (a, b, c) = self.abc(s3);
        let j1 = mean_stress(s1, s2, s3);
        sqrt_j2(s1, s2, s3) - a - b * j1 - c * j1 * j1
    }

    pub fn quoted(&self) -> Vec<QuotedParam> {
        let (c0, q, c1) = self.c0_q_c1();
        vec![
            QuotedParam::new("c", self.c_mpa, "MPa"),
            QuotedParam::new("phi", self.phi_deg, "deg"),
            QuotedParam::new("C0", c0, "MPa"),
            QuotedParam::new("q", q, ""),
            QuotedParam::new("C1", c1, "MPa"),
        ]
    }

    pub fn equation(&self) -> String {
        let (c0, q, c1) = self.c0_q_c1();
        format!(
            "√J2 = A + B·J1 + C·J1² with C0 = {c0:.4}, q = {q:.4}, C1 = {c1:.4} (A, B, C per σ3)"
        )
    }
}

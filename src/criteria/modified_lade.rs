//! Modified Lade (Ewy 1999): (I1″)³/I3″ = 27 + η with I1″ = Σ(σi + S), I3″ = Π(σi + S),
//! S = c/tan φ and η = 4·tan²φ·(9 − 7 sin φ)/(1 − sin φ). (The paper's Eqs. 24–25 swap
//! the S and η labels; this is Ewy's assignment.)

use serde::{Deserialize, Serialize};

use super::QuotedParam;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModifiedLade {
    pub c_mpa: f64,
    pub phi_deg: f64,
}

impl ModifiedLade {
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

    /// S = c / tan φ (MPa).
    pub fn s_mpa(&self) -> f64 {
        self.c_mpa / self.phi_deg.to_radians().tan()
    }

    /// η = 4·tan²φ·(9 − 7 sin φ)/(1 − sin φ).
    pub fn eta(&self) -> f64 {
        let phi = self.phi_deg.to_radians();
        4.0 * phi.tan().powi(2) * (9.0 - 7.0 * phi.sin()) / (1.0 - phi.sin())
    }

    #[inline]
    pub fn excess(&self, s1: f64, s2: f64, s3: f64) -> f64 {
        let s = self.s_mpa();
        let (a1, a2, a3) = (s1 + s, s2 + s, s3 + s);
        if a1 <= 0.0 || a2 <= 0.0 || a3 <= 0.0 {
            return f64::INFINITY;
        }
        (a1 + a2 + a3).powi(3) / (a1 * a2 * a3) - 27.0 - self.eta()
    }

    pub fn quoted(&self) -> Vec<QuotedParam> {
        vec![
            QuotedParam::new("c", self.c_mpa, "MPa"),
            QuotedParam::new("phi", self.phi_deg, "deg"),
            QuotedParam::new("S", self.s_mpa(), "MPa"),
            QuotedParam::new("eta", self.eta(), ""),
        ]
    }

    pub fn equation(&self) -> String {
        format!(
            "(I1″)³/I3″ = 27 + {:.4}, σi″ = σi + {:.4}",
            self.eta(),
            self.s_mpa()
        )
    }
}

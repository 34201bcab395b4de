//! Hoek–Brown for intact rock (s = 1): σ1 = σ3 + σc·√(mi·σ3/σc + 1). Ignores σ2;
//! below the tensile cut-off σ3 < −σc/mi every σ1 counts as failed.

use serde::{Deserialize, Serialize};

use super::QuotedParam;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HoekBrown {
    pub sigma_c_mpa: f64,
    pub mi: f64,
}

impl HoekBrown {
    pub fn from_params(p: &[f64]) -> Option<Self> {
        let m = Self {
            sigma_c_mpa: p[0],
            mi: p[1],
        };
        (m.sigma_c_mpa > 0.0 && m.mi > 0.0 && m.sigma_c_mpa.is_finite() && m.mi.is_finite())
            .then_some(m)
    }

    pub fn params(&self) -> Vec<f64> {
        vec![self.sigma_c_mpa, self.mi]
    }

    #[inline]
    pub fn excess(&self, s1: f64, _s2: f64, s3: f64) -> f64 {
        let arg = self.mi * s3 / self.sigma_c_mpa + 1.0;
        if arg < 0.0 {
            return f64::INFINITY;
        }
        s1 - s3 - self.sigma_c_mpa * arg.sqrt()
    }

    pub fn quoted(&self) -> Vec<QuotedParam> {
        vec![
            QuotedParam::new("sigma_c", self.sigma_c_mpa, "MPa"),
            QuotedParam::new("mi", self.mi, ""),
        ]
    }

    pub fn equation(&self) -> String {
        format!(
            "σ1 = σ3 + {:.4}·√({:.4}·σ3/{:.4} + 1)",
            self.sigma_c_mpa, self.mi, self.sigma_c_mpa
        )
    }
}

//! Mogi (1971): τoct = g(σ1 + β·σ2 + σ3) with g linear (a·x + b) or power (a·xⁿ);
//! β = 0 is Mogi 1971 (σ2 ignored in the argument), β ∈ (0, 1] the modified form.

use serde::{Deserialize, Serialize};

use super::invariants::tau_oct;
use super::QuotedParam;

/// The function g of Mogi's criterion.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum MogiG {
    /// g(x) = a·x + b (b in MPa).
    Linear { a: f64, b_mpa: f64 },
    /// g(x) = a·xⁿ (a in MPa^(1−n)).
    Power { a: f64, n: f64 },
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mogi {
    pub g: MogiG,
    pub beta: f64,
}

impl Mogi {
    #[inline]
    pub fn g(&self, x: f64) -> f64 {
        match self.g {
            MogiG::Linear { a, b_mpa } => a * x + b_mpa,
            MogiG::Power { a, n } => {
                if x <= 0.0 {
                    0.0
                } else {
                    a * x.powf(n)
                }
            }
        }
    }

    #[inline]
    pub fn excess(&self, s1: f64, s2: f64, s3: f64) -> f64 {
        tau_oct(s1, s2, s3) - self.g(s1 + self.beta * s2 + s3)
    }

    pub fn quoted(&self) -> Vec<QuotedParam> {
        let mut v = match self.g {
            MogiG::Linear { a, b_mpa } => vec![
                QuotedParam::new("a", a, ""),
                QuotedParam::new("b", b_mpa, "MPa"),
            ],
            MogiG::Power { a, n } => vec![
                QuotedParam::new("a", a, "MPa^(1-n)"),
                QuotedParam::new("n", n, ""),
            ],
        };
        v.push(QuotedParam::new("beta", self.beta, ""));
        v
    }

    pub fn equation(&self) -> String {
        let arg = if self.beta == 0.0 {
            "σ1 + σ3".to_string()
        } else {
            format!("σ1 + {:.4}·σ2 + σ3", self.beta)
        };
        match self.g {
            MogiG::Linear { a, b_mpa } => format!("τoct = {a:.4}·({arg}) + {b_mpa:.4}"),
            MogiG::Power { a, n } => format!("τoct = {a:.4}·({arg})^{n:.4}"),
        }
    }
}

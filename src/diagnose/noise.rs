//! The noise a discrepancy is judged against: lab scatter (repeated specimens, else a stated
//! literature coefficient of variation) combined with the model's seed scatter, the z-score
//! built from them and its flagging threshold (see docs/diagnose.md).

use serde::{Deserialize, Serialize};

/// |z| above which a discrepancy is flagged. On the two clean controls of
/// tests/diagnose_hidden.rs (21 and 19 observations) the largest |z| was 2.83, so 2.5 would
/// have raised a false alarm there and 3 raised none (docs/diagnose.md: measured rates).
pub const Z_THRESHOLD: f64 = 3.0;

/// Assumed specimen-to-specimen coefficients of variation where the lab file has one
/// specimen (literature ranges for intact rock: UCS 5–15 %, Brazilian T 10–20 %, E ~10 %).
pub const ASSUMED_COV_STRENGTH: f64 = 0.10;
pub const ASSUMED_COV_TENSILE: f64 = 0.15;
pub const ASSUMED_COV_E: f64 = 0.10;
/// Assumed absolute scatter of ν between specimens.
pub const ASSUMED_SD_NU: f64 = 0.03;
/// Assumed absolute scatter of the toe ratio (initial tangent / E50) between curves.
pub const ASSUMED_SD_TOE: f64 = 0.10;
/// Assumed coefficient of variation of the strain at peak.
pub const ASSUMED_COV_PEAK_STRAIN: f64 = 0.15;

/// Scatter of one specimen's value, and where it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scatter {
    /// Standard deviation of one specimen (same unit as the value).
    pub sd: f64,
    /// Specimens it was estimated from (1: assumed).
    pub n: usize,
    pub source: String,
}

impl Scatter {
    /// From repeated specimens (n ≥ 2: sample std), else the assumed relative (`cov`,
    /// times |mean|) or absolute (`abs_sd`) scatter, said so in `source`.
    pub fn of(values: &[f64], cov: Option<f64>, abs_sd: Option<f64>) -> Scatter {
        let (mean, std) = crate::stats::mean_std(values).unwrap_or((f64::NAN, None));
        match std {
            // a scatter from 2–3 specimens is itself uncertain: never below half the assumed one
            Some(s) if values.len() >= 2 && s > 0.0 => Scatter {
                sd: s.max(0.5 * cov.map_or(abs_sd.unwrap_or(0.0), |c| c * mean.abs())),
                n: values.len(),
                source: format!(
                    "{} specimens (at least half the assumed scatter)",
                    values.len()
                ),
            },
            _ => match (cov, abs_sd) {
                (Some(c), _) => Scatter {
                    sd: c * mean.abs(),
                    n: values.len(),
                    source: format!("assumed COV {:.0} % (one specimen)", c * 100.0),
                },
                (None, Some(a)) => Scatter {
                    sd: a,
                    n: values.len(),
                    source: format!("assumed ± {a} (one specimen)"),
                },
                _ => Scatter {
                    sd: f64::NAN,
                    n: values.len(),
                    source: "unknown".into(),
                },
            },
        }
    }
}

/// The noise of `sim − lab`: sqrt(lab_var + model_sd² / n_seeds), where `lab_var` is the
/// variance of the measured value as an estimate (one specimen: its scatter²; a mean of n:
/// scatter²/n) and `model_sd` the seed-to-seed scatter of the model.
pub fn combined(lab_var: f64, model_sd: f64, n_seeds: usize) -> f64 {
    (lab_var + model_sd * model_sd / n_seeds.max(1) as f64).sqrt()
}

/// z = (simulated − measured) / noise (NaN when the noise is not positive).
pub fn z_score(simulated: f64, measured: f64, noise: f64) -> f64 {
    if noise > 0.0 {
        (simulated - measured) / noise
    } else {
        f64::NAN
    }
}

/// A deterministic standard-normal stream for the lab-side bootstrap of derived measures.
pub fn normals(seed: u64) -> impl FnMut() -> f64 {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    move || StandardNormal.sample(&mut rng)
}

/// Bootstrap draws of the lab side of derived measures.
pub const BOOTSTRAP_DRAWS: usize = 400;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_specimens_give_their_std_and_one_specimen_the_assumed_cov() {
        let s = Scatter::of(&[5.0, 6.0, 7.0], Some(0.1), None);
        assert!((s.sd - 1.0).abs() < 1e-12 && s.n == 3);
        // identical specimens do not make the scatter vanish
        let s = Scatter::of(&[0.3, 0.3 + 1e-12], None, Some(0.1));
        assert!((s.sd - 0.05).abs() < 1e-9, "{}", s.sd);
        let s = Scatter::of(&[8.0], Some(0.1), None);
        assert!((s.sd - 0.8).abs() < 1e-12);
        assert!(s.source.contains("assumed COV 10 %"));
        let s = Scatter::of(&[0.2], None, Some(0.03));
        assert!((s.sd - 0.03).abs() < 1e-12);
    }

    #[test]
    fn noise_combines_lab_and_model_scatter() {
        assert!((combined(9.0, 4.0, 4) - 13f64.sqrt()).abs() < 1e-12);
        assert!((z_score(13.0, 10.0, 1.5) - 2.0).abs() < 1e-12);
        assert!(z_score(1.0, 0.0, 0.0).is_nan());
    }
}

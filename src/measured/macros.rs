//! Macro properties of a rock from its lab file: mean UCS, mean Brazilian
//! tensile strength (recomputed from P, D, t and checked against the reported
//! σt), c and φ from a Mohr–Coulomb regression, E and ν — each with its scatter.

use serde::{Deserialize, Serialize};

use super::curve::modulus_at_half_peak;
use super::data::{CompressionKind, LabData};
use super::mohr_coulomb::{fit_mohr_coulomb, MohrCoulombFit};

/// Mean, sample standard deviation (n − 1; None for n < 2) and count.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    pub mean: f64,
    pub std: Option<f64>,
    pub n: usize,
}

impl Stat {
    /// None for an empty slice.
    pub fn of(v: &[f64]) -> Option<Stat> {
        let (mean, std) = crate::stats::mean_std(v)?;
        Some(Stat {
            mean,
            std,
            n: v.len(),
        })
    }
    /// Standard deviation, 0 when unknown.
    pub fn std_or_zero(&self) -> f64 {
        self.std.unwrap_or(0.0)
    }
    /// "5.57 ± 0.45 (n = 3)" with `digits` decimals.
    pub fn show(&self, digits: usize) -> String {
        match self.std {
            Some(s) => format!("{:.d$} ± {:.d$} (n = {})", self.mean, s, self.n, d = digits),
            None => format!("{:.d$} (n = {})", self.mean, self.n, d = digits),
        }
    }
}

/// Reported vs recomputed tensile strength of one Brazilian test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TensileCheck {
    pub id: String,
    pub recomputed_mpa: f64,
    pub reported_mpa: Option<f64>,
    /// (reported − recomputed) / recomputed.
    pub relative_difference: Option<f64>,
}

/// Macro properties: the calibration targets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MacroProps {
    pub ucs_mpa: Option<Stat>,
    /// From 2P/(πDt).
    pub tensile_mpa: Option<Stat>,
    pub tensile_reported_mpa: Option<Stat>,
    pub tensile_checks: Vec<TensileCheck>,
    /// Over UCS and conventional triaxial tests (true-triaxial ones ignore σ2 and are left out).
    pub mohr_coulomb: Option<MohrCoulombFit>,
    /// Reported values, else read from the curves at 50 % of the peak.
    pub youngs_modulus_gpa: Option<Stat>,
    pub poisson_ratio: Option<Stat>,
    /// Where E and ν came from: "reported" or "curves".
    pub elastic_source: String,
    /// Mean peak σ1 per distinct triaxial confinement σ3 (MPa), ascending.
    pub triaxial_peaks_mpa: Vec<(f64, Stat)>,
}

/// Relative difference above which a reported σt is flagged as inconsistent with P, D, t.
pub const TENSILE_CHECK_TOLERANCE: f64 = 0.02;

impl MacroProps {
    pub fn from_lab(lab: &LabData) -> MacroProps {
        let ucs: Vec<f64> = lab.ucs_tests().map(|t| t.sigma1_peak_mpa).collect();
        let checks: Vec<TensileCheck> = lab
            .brazilian
            .iter()
            .map(|b| {
                let r = b.tensile_mpa();
                TensileCheck {
                    id: b.id.clone(),
                    recomputed_mpa: r,
                    reported_mpa: b.tensile_reported_mpa,
                    relative_difference: b.tensile_reported_mpa.map(|v| (v - r) / r),
                }
            })
            .collect();
        let t: Vec<f64> = checks.iter().map(|c| c.recomputed_mpa).collect();
        let t_rep: Vec<f64> = checks.iter().filter_map(|c| c.reported_mpa).collect();
        let mc_points: Vec<(f64, f64)> = lab
            .compression
            .iter()
            .filter(|t| t.kind != CompressionKind::TrueTriaxial)
            .map(|t| (t.sigma3_mpa, t.sigma1_peak_mpa))
            .collect();
        let (mut e, mut nu) = (lab.youngs_modulus_gpa.clone(), lab.poisson_ratio.clone());
        let mut source = "reported".to_string();
        if e.is_empty() || nu.is_empty() {
            // read them off the UCS curves, the usual lab practice
            let from_curves: Vec<(f64, Option<f64>)> = lab
                .ucs_tests()
                .filter_map(|t| t.curve.as_ref().and_then(modulus_at_half_peak))
                .collect();
            if !from_curves.is_empty() {
                source = "curves".into();
                if e.is_empty() {
                    e = from_curves.iter().map(|c| c.0).collect();
                }
                if nu.is_empty() {
                    nu = from_curves.iter().filter_map(|c| c.1).collect();
                }
            }
        }
        let triaxial_peaks_mpa = lab
            .triaxial_confinements_mpa()
            .into_iter()
            .map(|s3| {
                let v: Vec<f64> = lab
                    .triaxial_tests()
                    .filter(|t| (t.sigma3_mpa - s3).abs() < 1e-9)
                    .map(|t| t.sigma1_peak_mpa)
                    .collect();
                (s3, Stat::of(&v).unwrap())
            })
            .collect();
        MacroProps {
            ucs_mpa: Stat::of(&ucs),
            tensile_mpa: Stat::of(&t),
            tensile_reported_mpa: Stat::of(&t_rep),
            tensile_checks: checks,
            mohr_coulomb: fit_mohr_coulomb(&mc_points),
            youngs_modulus_gpa: Stat::of(&e),
            poisson_ratio: Stat::of(&nu),
            elastic_source: source,
            triaxial_peaks_mpa,
        }
    }

    /// Brazilian tests whose reported σt disagrees with 2P/(πDt) by more than the tolerance.
    pub fn tensile_mismatches(&self) -> Vec<&TensileCheck> {
        self.tensile_checks
            .iter()
            .filter(|c| {
                c.relative_difference
                    .map_or(false, |d| d.abs() > TENSILE_CHECK_TOLERANCE)
            })
            .collect()
    }

    /// The first derived value that is not finite (its name), if any: such a value is
    /// refused, never reported.
    pub fn not_finite(&self) -> Option<String> {
        let stat = |n: &str, s: &Option<Stat>| {
            s.as_ref().and_then(|s| {
                (!(s.mean.is_finite() && s.std.map_or(true, f64::is_finite)))
                    .then(|| format!("{n} ({} ± {:?})", s.mean, s.std))
            })
        };
        stat("UCS", &self.ucs_mpa)
            .or_else(|| stat("T", &self.tensile_mpa))
            .or_else(|| stat("reported T", &self.tensile_reported_mpa))
            .or_else(|| stat("E", &self.youngs_modulus_gpa))
            .or_else(|| stat("ν", &self.poisson_ratio))
            .or_else(|| {
                self.triaxial_peaks_mpa.iter().find_map(|(s3, s)| {
                    stat(&format!("triaxial peak at σ3 {s3}"), &Some(s.clone()))
                })
            })
            .or_else(|| {
                self.mohr_coulomb.as_ref().and_then(|m| {
                    let mut all = [m.c0_mpa, m.q, m.cohesion_mpa, m.friction_angle_deg]
                        .into_iter()
                        .chain(m.cohesion_se_mpa)
                        .chain(m.friction_angle_se_deg)
                        .chain(m.residual_std_mpa);
                    all.any(|v| !v.is_finite())
                        .then(|| "Mohr–Coulomb c, φ".to_string())
                })
            })
    }

    /// Human-readable summary, one property per line.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let opt = |o: &Option<Stat>, d| o.as_ref().map_or("—".to_string(), |v| v.show(d));
        s += &format!("UCS            {} MPa\n", opt(&self.ucs_mpa, 2));
        s += &format!("T (2P/πDt)     {} MPa\n", opt(&self.tensile_mpa, 3));
        if let Some(r) = &self.tensile_reported_mpa {
            s += &format!("T (reported)   {} MPa\n", r.show(3));
        }
        match &self.mohr_coulomb {
            Some(m) => {
                s += &format!(
                    "c              {:.2}{} MPa\nφ              {:.1}{}°\n",
                    m.cohesion_mpa,
                    m.cohesion_se_mpa
                        .map_or(String::new(), |v| format!(" ± {v:.2}")),
                    m.friction_angle_deg,
                    m.friction_angle_se_deg
                        .map_or(String::new(), |v| format!(" ± {v:.1}")),
                );
            }
            None if self.triaxial_peaks_mpa.len() + usize::from(self.ucs_mpa.is_some()) >= 2 => {
                s += "c, φ           — (no envelope with c > 0 and φ > 0 through these peaks)\n"
            }
            None => s += "c, φ           — (needs tests at two or more confinements)\n",
        }
        s += &format!(
            "E              {} GPa ({})\n",
            opt(&self.youngs_modulus_gpa, 2),
            self.elastic_source
        );
        s += &format!("ν              {}\n", opt(&self.poisson_ratio, 2));
        s
    }
}

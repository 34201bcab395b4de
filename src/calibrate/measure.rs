//! Macro properties read off virtual-test statistics: E, ν, peak strengths,
//! and c, φ from a Mohr–Coulomb regression over UCS + triaxial tests, each as a
//! value with its seed-to-seed scatter (per-seed fits give the scatter of φ).

use anyhow::{anyhow, Result};
use serde::{Deserialize, Serialize};

use super::evaluate::TestStats;
use super::virtual_tests::VirtualTest;
use crate::measured::fit_mohr_coulomb;

/// A model property: value (from seed means), seed-to-seed std, and standard error of the value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    pub value: f64,
    pub std: f64,
    pub sem: f64,
}

impl Measured {
    fn from_values(values: &[f64]) -> Measured {
        let s = super::evaluate::SeedStats::of(values.to_vec());
        Measured {
            value: s.mean,
            std: s.std,
            sem: s.sem(),
        }
    }
}

fn find<'a>(stats: &'a [TestStats], pred: impl Fn(&VirtualTest) -> bool) -> Result<&'a TestStats> {
    stats
        .iter()
        .find(|s| pred(&s.test))
        .ok_or_else(|| anyhow!("internal: test missing from the evaluation"))
}

/// E (GPa) of the first test that reports one (elastic or UCS).
pub fn youngs_modulus(stats: &[TestStats]) -> Result<Measured> {
    let s = find(stats, |t| t.is_ucs_like())?;
    let e = s
        .youngs_modulus_gpa
        .as_ref()
        .ok_or_else(|| anyhow!("the {} test gave no E", s.test.label()))?;
    Ok(Measured::from_values(&e.values))
}

/// ν of the first test that reports one (elastic or UCS).
pub fn poisson_ratio(stats: &[TestStats]) -> Result<Measured> {
    let s = find(stats, |t| t.is_ucs_like())?;
    let v = s
        .poisson_ratio
        .as_ref()
        .ok_or_else(|| anyhow!("the {} test gave no ν", s.test.label()))?;
    Ok(Measured::from_values(&v.values))
}

/// Peak of the UCS test, MPa.
pub fn ucs(stats: &[TestStats]) -> Result<Measured> {
    Ok(Measured::from_values(
        &find(stats, |t| *t == VirtualTest::ucs())?.peak_mpa.values,
    ))
}

/// Peak Brazilian tensile strength, MPa.
pub fn tensile(stats: &[TestStats]) -> Result<Measured> {
    Ok(Measured::from_values(
        &find(stats, |t| *t == VirtualTest::brazilian())?
            .peak_mpa
            .values,
    ))
}

/// Crack-closure toe ratio of the UCS test's curves (`measured::curve::toe_ratio`, as the
/// lab's are read), over the seeds whose curve reaches its peak.
pub fn toe_ratio(stats: &[TestStats]) -> Result<Measured> {
    let s = find(stats, |t| *t == VirtualTest::ucs())?;
    let v: Vec<f64> = s
        .outcomes
        .iter()
        .filter_map(|o| crate::measured::curve::toe_ratio(&o.curve))
        .collect();
    if v.is_empty() {
        return Err(anyhow!("no UCS curve long enough to read a toe ratio"));
    }
    Ok(Measured::from_values(&v))
}

/// Friction angle (deg) and cohesion (MPa) of the Mohr–Coulomb regression of
/// σ1 on σ3 over the UCS and triaxial tests in `stats`.
pub fn mohr_coulomb(stats: &[TestStats]) -> Result<(Measured, Measured)> {
    let comp: Vec<&TestStats> = stats.iter().filter(|s| s.test.is_compression()).collect();
    let mean_pts: Vec<(f64, f64)> = comp
        .iter()
        .map(|s| (s.test.sigma3_mpa(), s.peak_mpa.mean))
        .collect();
    let fit = fit_mohr_coulomb(&mean_pts).ok_or_else(|| {
        anyhow!("model peaks give no Mohr–Coulomb envelope (slope ≤ 1): {mean_pts:?}")
    })?;
    let n_seeds = comp.first().map_or(0, |s| s.peak_mpa.values.len());
    let (mut phis, mut cs) = (Vec::new(), Vec::new());
    for i in 0..n_seeds {
        let pts: Vec<(f64, f64)> = comp
            .iter()
            .map(|s| (s.test.sigma3_mpa(), s.peak_mpa.values[i]))
            .collect();
        if let Some(f) = fit_mohr_coulomb(&pts) {
            phis.push(f.friction_angle_deg);
            cs.push(f.cohesion_mpa);
        }
    }
    let spread = |v: &[f64], value: f64| {
        let m = Measured::from_values(v);
        Measured {
            value,
            std: m.std,
            sem: m.sem,
        }
    };
    Ok((
        spread(&phis, fit.friction_angle_deg),
        spread(&cs, fit.cohesion_mpa),
    ))
}

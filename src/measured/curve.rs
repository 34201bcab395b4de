//! Reading a stress–strain curve the way a laboratory does, one function for measured
//! and simulated curves alike (the diagnosis compares them): peak, Young's modulus and
//! Poisson ratio at 50 % of peak (tangent over the 40–60 % window, and secant).

use serde::{Deserialize, Serialize};

use super::data::Curve;

/// Readings of one stress–strain curve (see `curve::analyse`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurveReading {
    /// Index of the peak in the curve.
    pub peak_index: usize,
    /// Peak stress, Pa.
    pub peak_pa: f64,
    /// Axial strain at the peak.
    pub peak_strain: f64,
    /// Tangent Young's modulus: least-squares slope of Δσ vs ε over the pre-peak points
    /// between 40 % and 60 % of the peak stress increment.
    pub e_tangent_pa: f64,
    /// Secant Young's modulus from the start of loading to 50 % of the peak increment.
    pub e_secant_pa: f64,
    /// Tangent Poisson ratio −dε_lat/dε_axial over the same window.
    pub nu_tangent: f64,
    /// Secant Poisson ratio −ε_lat/ε_axial at 50 % of the peak increment.
    pub nu_secant: f64,
}

/// Analyse a curve: `strain` axial strain, `stress` axial stress, `lateral` lateral strain
/// (extension negative), all measured from the start of axial loading (the first point is
/// the reference). Moduli use the stress increment above the first point, so a triaxial
/// curve gives E from σ1 − σ1(start).
///
/// Tangent values: least-squares slopes over the pre-peak points whose increment lies in
/// [40 %, 60 %] of the peak increment (at least the 3 points nearest 50 %). Secant values:
/// at the first crossing of 50 %, linearly interpolated, from the first point.
pub fn analyse(strain: &[f64], stress: &[f64], lateral: &[f64]) -> Option<CurveReading> {
    let n = strain.len();
    if n < 3 || stress.len() != n || lateral.len() != n {
        return None;
    }
    let (e0, s0, l0) = (strain[0], stress[0], lateral[0]);
    let (ipk, &peak) = stress
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    let qpk = peak - s0;
    if !(qpk > 0.0) || ipk == 0 {
        return None;
    }
    let q = |i: usize| stress[i] - s0;
    // First crossing of 50 % on the pre-peak branch.
    let half = 0.5 * qpk;
    let i50 = (1..=ipk).find(|&i| q(i) >= half)?;
    let (qa, qb) = (q(i50 - 1), q(i50));
    let t = if qb > qa {
        ((half - qa) / (qb - qa)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let eps50 = strain[i50 - 1] + t * (strain[i50] - strain[i50 - 1]) - e0;
    let lat50 = lateral[i50 - 1] + t * (lateral[i50] - lateral[i50 - 1]) - l0;
    let e_secant = if eps50 > 0.0 { half / eps50 } else { f64::NAN };
    let nu_secant = if eps50 > 0.0 {
        -lat50 / eps50
    } else {
        f64::NAN
    };

    let mut window: Vec<usize> = (0..=ipk)
        .filter(|&i| (0.4 * qpk..=0.6 * qpk).contains(&q(i)))
        .collect();
    if window.len() < 3 {
        let lo = i50.saturating_sub(1);
        let hi = (lo + 3).min(ipk + 1);
        window = (hi.saturating_sub(3)..hi).collect();
    }
    let xs: Vec<f64> = window.iter().map(|&i| strain[i]).collect();
    let ys: Vec<f64> = window.iter().map(|&i| stress[i]).collect();
    let ls: Vec<f64> = window.iter().map(|&i| -lateral[i]).collect();
    let e_tangent = crate::stats::slope(&xs, &ys).unwrap_or(e_secant);
    let nu_tangent = crate::stats::slope(&xs, &ls).unwrap_or(nu_secant);
    Some(CurveReading {
        peak_index: ipk,
        peak_pa: peak,
        peak_strain: strain[ipk] - e0,
        e_tangent_pa: e_tangent,
        e_secant_pa: e_secant,
        nu_tangent,
        nu_secant,
    })
}

/// Tangent Young's modulus (GPa) and Poisson's ratio at 50 % of the peak of a measured
/// curve (MPa), read by [`analyse`] like every simulated curve; ν is None without a
/// lateral strain.
pub fn modulus_at_half_peak(c: &Curve) -> Option<(f64, Option<f64>)> {
    let stress_pa: Vec<f64> = c.axial_stress_mpa.iter().map(|s| s * 1e6).collect();
    let zeros = vec![0.0; c.len()];
    let lateral = c.lateral_strain.as_deref().unwrap_or(&zeros);
    let r = analyse(&c.axial_strain, &stress_pa, lateral)?;
    // a curve without a rise (all strains equal) has no modulus: None, never NaN
    if !r.e_tangent_pa.is_finite() {
        return None;
    }
    Some((
        r.e_tangent_pa / 1e9,
        c.lateral_strain
            .as_ref()
            .map(|_| r.nu_tangent)
            .filter(|v| v.is_finite()),
    ))
}

/// The crack-closure toe of a loading curve (axial strain, σ1 MPa): the initial tangent
/// modulus (least squares over σ ≤ 10 % of the peak) over E50 (least squares over 40–60 % of
/// the peak), and the closure stress: the first stress at which the tangent over a window of
/// 10 % of the peak reaches 90 % of E50 (0 if it does from the start). Pre-peak branch only;
/// None when a range holds fewer than 3 points.
pub fn toe_measure(curve: &[[f64; 2]]) -> Option<(f64, f64)> {
    let ipk = (0..curve.len()).max_by(|&a, &b| curve[a][1].total_cmp(&curve[b][1]))?;
    let pre = &curve[..=ipk];
    let peak = pre[ipk][1];
    let slope = |lo: f64, hi: f64| -> Option<f64> {
        let pts: Vec<&[f64; 2]> = pre
            .iter()
            .filter(|p| p[1] >= lo * peak && p[1] <= hi * peak)
            .collect();
        if pts.len() < 3 {
            return None;
        }
        let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().map(|p| (p[0], p[1])).unzip();
        crate::stats::slope(&x, &y)
    };
    let e50 = slope(0.4, 0.6)?;
    let e0 = slope(0.0, 0.1)?;
    let mut closure = f64::NAN;
    for k in 0..9 {
        let lo = 0.05 * k as f64;
        if let Some(e) = slope(lo, lo + 0.1) {
            if e >= 0.9 * e50 {
                closure = lo * peak;
                break;
            }
        }
    }
    Some((e0 / e50, closure))
}

/// The crack-closure toe ratio of a curve measured from its first point (initial tangent
/// over 0–10 % of the peak increment / tangent over 40–60 %), by [`toe_measure`]; None
/// where a range has too few points. Lab and simulated curves alike.
pub fn toe_ratio(c: &Curve) -> Option<f64> {
    let (e0, s0) = (*c.axial_strain.first()?, *c.axial_stress_mpa.first()?);
    let pts: Vec<[f64; 2]> = c
        .axial_strain
        .iter()
        .zip(&c.axial_stress_mpa)
        .map(|(e, s)| [e - e0, s - s0])
        .collect();
    toe_measure(&pts).map(|t| t.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A curve with a toe: σ = E·(ε − ε_c·(1 − e^{−ε/ε_c})) stiffens from 0 to E; its initial
    /// tangent over 0–10 % of the peak is far below E50, and a linear curve has ratio 1.
    #[test]
    fn toe_measure_finds_the_toe_and_not_on_a_line() {
        let e = 1000.0;
        let line: Vec<[f64; 2]> = (0..=200)
            .map(|k| [k as f64 * 1e-5, e * k as f64 * 1e-5])
            .collect();
        let (ratio, closure) = toe_measure(&line).unwrap();
        assert!((ratio - 1.0).abs() < 1e-9 && closure == 0.0);
        let ec = 1e-3;
        let toe: Vec<[f64; 2]> = (0..=400)
            .map(|k| {
                let x = k as f64 * 1e-5;
                [x, e * (x - ec * (1.0 - (-x / ec).exp()))]
            })
            .collect();
        let (ratio, closure) = toe_measure(&toe).unwrap();
        assert!(ratio < 0.5, "toe ratio {ratio}");
        let peak = toe.last().unwrap()[1];
        assert!(
            closure > 0.05 * peak && closure < 0.6 * peak,
            "closure {closure} of {peak}"
        );
    }

    #[test]
    fn linear_curve_gives_its_modulus_and_ratio() {
        // σ = 1000 MPa·ε up to ε = 0.005, then softening; lateral = −0.25 ε
        let mut c = Curve {
            lateral_strain: Some(vec![]),
            ..Default::default()
        };
        for i in 0..=70 {
            let e = i as f64 * 1e-4;
            let s = if e <= 0.005 {
                1000.0 * e
            } else {
                5.0 - 800.0 * (e - 0.005)
            };
            c.axial_strain.push(e);
            c.axial_stress_mpa.push(s);
            c.lateral_strain.as_mut().unwrap().push(-0.25 * e);
        }
        let (e_gpa, nu) = modulus_at_half_peak(&c).unwrap();
        assert!((e_gpa - 1.0).abs() < 1e-9, "{e_gpa}");
        assert!((nu.unwrap() - 0.25).abs() < 1e-9);
    }
}

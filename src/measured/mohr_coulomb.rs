//! Mohr–Coulomb envelope from peak strengths: least-squares regression of σ1 on
//! σ3, σ1 = C0 + q·σ3, turned into cohesion c and friction angle φ
//! (q = tan²(45° + φ/2), C0 = 2c·√q), with standard errors by the delta method.

use serde::{Deserialize, Serialize};

/// Fitted envelope; stresses in MPa, angle in degrees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MohrCoulombFit {
    pub c0_mpa: f64,
    pub q: f64,
    pub cohesion_mpa: f64,
    pub friction_angle_deg: f64,
    /// Standard errors (None with only two points: no residual left).
    pub cohesion_se_mpa: Option<f64>,
    pub friction_angle_se_deg: Option<f64>,
    /// Residual standard deviation of σ1, MPa.
    pub residual_std_mpa: Option<f64>,
    pub n: usize,
}

/// Fit (σ3, σ1) pairs in MPa. None when σ3 takes fewer than two distinct
/// values or the slope is not above 1 (no positive friction angle).
pub fn fit_mohr_coulomb(points: &[(f64, f64)]) -> Option<MohrCoulombFit> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx < 1e-12 {
        return None;
    }
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let q = sxy / sxx;
    let c0 = my - q * mx;
    if !(q > 1.0) || !(c0 > 0.0) {
        return None;
    }
    let sq = q.sqrt();
    let phi_deg = (2.0 * sq.atan()).to_degrees() - 90.0;
    let c = c0 / (2.0 * sq);
    let (c_se, phi_se, s) = if n > 2 {
        let ss: f64 = points.iter().map(|p| (p.1 - c0 - q * p.0).powi(2)).sum();
        let s2 = ss / (nf - 2.0);
        let var_q = s2 / sxx;
        let var_c0 = s2 * (1.0 / nf + mx * mx / sxx);
        let cov = -mx * s2 / sxx;
        let dphi_dq = 1.0 / ((1.0 + q) * sq); // rad per unit q
        let dc_dc0 = 1.0 / (2.0 * sq);
        let dc_dq = -c0 / (4.0 * q * sq);
        let var_c = dc_dc0 * dc_dc0 * var_c0 + dc_dq * dc_dq * var_q + 2.0 * dc_dc0 * dc_dq * cov;
        (
            Some(var_c.max(0.0).sqrt()),
            Some((dphi_dq * var_q.sqrt()).to_degrees()),
            Some(s2.sqrt()),
        )
    } else {
        (None, None, None)
    };
    Some(MohrCoulombFit {
        c0_mpa: c0,
        q,
        cohesion_mpa: c,
        friction_angle_deg: phi_deg,
        cohesion_se_mpa: c_se,
        friction_angle_se_deg: phi_se,
        residual_std_mpa: s,
        n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_c_and_phi_of_an_exact_envelope() {
        let (c, phi) = (2.0_f64, 30.0_f64);
        let t = (45.0 + phi / 2.0).to_radians().tan();
        let pts: Vec<_> = [0.0, 1.0, 2.0, 3.0]
            .iter()
            .map(|&s3| (s3, 2.0 * c * t + t * t * s3))
            .collect();
        let f = fit_mohr_coulomb(&pts).unwrap();
        assert!((f.cohesion_mpa - c).abs() < 1e-9);
        assert!((f.friction_angle_deg - phi).abs() < 1e-9);
        assert!(f.friction_angle_se_deg.unwrap() < 1e-6);
    }
}

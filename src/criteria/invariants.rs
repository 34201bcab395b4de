//! Stress invariants shared by the criteria (principal stresses in MPa,
//! compression positive): mean stress, √J2, octahedral shear stress.

/// Mean stress J1 = (σ1 + σ2 + σ3)/3 (the "J1" of Zhou and of Colmenares & Zoback).
#[inline]
pub fn mean_stress(s1: f64, s2: f64, s3: f64) -> f64 {
    (s1 + s2 + s3) / 3.0
}

/// First invariant I1 = σ1 + σ2 + σ3.
#[inline]
pub fn i1(s1: f64, s2: f64, s3: f64) -> f64 {
    s1 + s2 + s3
}

/// Sum of squared principal differences (σ1−σ2)² + (σ2−σ3)² + (σ3−σ1)².
#[inline]
fn sum_sq_diff(s1: f64, s2: f64, s3: f64) -> f64 {
    (s1 - s2).powi(2) + (s2 - s3).powi(2) + (s3 - s1).powi(2)
}

/// √J2 = √(Σ(σi−σj)²/6).
#[inline]
pub fn sqrt_j2(s1: f64, s2: f64, s3: f64) -> f64 {
    (sum_sq_diff(s1, s2, s3) / 6.0).sqrt()
}

/// Octahedral shear stress τoct = ⅓√Σ(σi−σj)² = √(2/3)·√J2.
#[inline]
pub fn tau_oct(s1: f64, s2: f64, s3: f64) -> f64 {
    sum_sq_diff(s1, s2, s3).sqrt() / 3.0
}

/// Mohr–Coulomb C0 = 2c·tan(45°+φ/2) and q = tan²(45°+φ/2) from c (MPa) and φ (degrees).
#[inline]
pub fn c0_q_from_c_phi(c_mpa: f64, phi_deg: f64) -> (f64, f64) {
    let t = (std::f64::consts::FRAC_PI_4 + phi_deg.to_radians() / 2.0).tan();
    (2.0 * c_mpa * t, t * t)
}

/// Inverse of [`c0_q_from_c_phi`]: (c MPa, φ degrees) from C0 and q (q > 0).
#[inline]
pub fn c_phi_from_c0_q(c0_mpa: f64, q: f64) -> (f64, f64) {
    let phi = ((q - 1.0) / (q + 1.0)).clamp(-1.0, 1.0).asin().to_degrees();
    (c0_mpa / (2.0 * q.sqrt()), phi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invariants_agree() {
        let (s1, s2, s3) = (10.0, 4.0, 1.0);
        assert!((tau_oct(s1, s2, s3) - (2.0f64 / 3.0).sqrt() * sqrt_j2(s1, s2, s3)).abs() < 1e-12);
        assert!((mean_stress(s1, s2, s3) - 5.0).abs() < 1e-12);
        let (c0, q) = c0_q_from_c_phi(2.0, 30.0);
        assert!((q - 3.0).abs() < 1e-12);
        let (c, phi) = c_phi_from_c0_q(c0, q);
        assert!((c - 2.0).abs() < 1e-12 && (phi - 30.0).abs() < 1e-10);
    }
}

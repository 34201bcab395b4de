//! Kinematics of a ball pair, computed once per pair and step and shared by the contact
//! and bond laws: normal, overlap, contact point, relative velocities at the contact.

use super::Vec3;

/// Pair kinematics; "2 relative to 1", normal n from ball 1 to ball 2.
#[derive(Clone, Copy, Debug)]
pub struct PairGeom {
    pub n: Vec3,
    /// Centre distance, m.
    pub d: f64,
    /// Overlap U = R1 + R2 − d (negative = gap), m.
    pub overlap: f64,
    /// Contact point, halfway through the overlap (or the gap).
    pub point: Vec3,
    /// Branch vectors contact point − centre.
    pub arm1: Vec3,
    pub arm2: Vec3,
    /// Tangential relative velocity of ball 2's surface w.r.t. ball 1's at the contact point.
    pub vs: Vec3,
    /// Relative rotation increment (ω2 − ω1)·Δt.
    pub dtheta: Vec3,
    /// Rotation of the pair about n during the step (mean spin × Δt), rad.
    pub spin: f64,
    pub r1: f64,
    pub r2: f64,
}

impl PairGeom {
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn new(
        x1: &Vec3,
        x2: &Vec3,
        v1: &Vec3,
        v2: &Vec3,
        w1: &Vec3,
        w2: &Vec3,
        r1: f64,
        r2: f64,
        dt: f64,
    ) -> PairGeom {
        let dx = x2 - x1;
        let d = dx.norm();
        let n = if d > 0.0 { dx / d } else { Vec3::x() };
        let overlap = r1 + r2 - d;
        let arm1 = n * (r1 - 0.5 * overlap);
        let point = x1 + arm1;
        let arm2 = point - x2;
        let vrel = (v2 + w2.cross(&arm2)) - (v1 + w1.cross(&arm1));
        let vs = vrel - n * n.dot(&vrel);
        let dw = w2 - w1;
        PairGeom {
            n,
            d,
            overlap,
            point,
            arm1,
            arm2,
            vs,
            dtheta: dw * dt,
            spin: 0.5 * (w1 + w2).dot(&n) * dt,
            r1,
            r2,
        }
    }

    /// Mean radius R̃ of the pair.
    #[inline]
    pub fn mean_radius(&self) -> f64 {
        0.5 * (self.r1 + self.r2)
    }
}

/// Carry a tangential vector of the last step into the current tangent plane: turn it with
/// the pair's spin about n, drop its normal part, and keep its magnitude.
#[inline]
pub fn to_tangent_plane(v: &Vec3, n: &Vec3, spin: f64) -> Vec3 {
    let m2 = v.norm_squared();
    if m2 == 0.0 {
        return *v;
    }
    let mut p = v - n * n.dot(v);
    p += n.cross(&p) * spin;
    let p2 = p.norm_squared();
    if p2 == 0.0 {
        return p;
    }
    p * (m2 / p2).sqrt()
}

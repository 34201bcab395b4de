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
    /// Arm lengths |arm1|, |arm2| (arm1 = l1·n, arm2 = −l2·n).
    pub l1: f64,
    pub l2: f64,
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
    #[inline(always)]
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
        let n = if d > 0.0 { dx * (1.0 / d) } else { Vec3::x() };
        let overlap = r1 + r2 - d;
        let l1 = r1 - 0.5 * overlap;
        let l2 = r2 - 0.5 * overlap;
        // v2 + ω2×arm2 − v1 − ω1×arm1 with both arms along n: one cross product.
        let vrel = (v2 - v1) - (w1 * l1 + w2 * l2).cross(&n);
        let vs = vrel - n * n.dot(&vrel);
        let dw = w2 - w1;
        PairGeom {
            n,
            d,
            overlap,
            l1,
            l2,
            vs,
            dtheta: dw * dt,
            spin: 0.5 * (w1 + w2).dot(&n) * dt,
            r1,
            r2,
        }
    }

    /// All zeros (scratch buffers).
    #[inline]
    pub fn zero() -> PairGeom {
        let z = Vec3::zeros();
        PairGeom {
            n: z,
            d: 0.0,
            overlap: 0.0,
            l1: 0.0,
            l2: 0.0,
            vs: z,
            dtheta: z,
            spin: 0.0,
            r1: 0.0,
            r2: 0.0,
        }
    }

    /// Branch vector contact point − centre of ball 1 (the contact point lies halfway
    /// through the overlap or the gap).
    #[inline]
    pub fn arm1(&self) -> Vec3 {
        self.n * self.l1
    }

    /// Branch vector contact point − centre of ball 2.
    #[inline]
    pub fn arm2(&self) -> Vec3 {
        self.n * (-self.l2)
    }

    /// Mean radius R̃ of the pair.
    #[inline(always)]
    pub fn mean_radius(&self) -> f64 {
        0.5 * (self.r1 + self.r2)
    }
}

/// Carry a tangential vector of the last step into the current tangent plane: turn it with
/// the pair's spin about n (second-order rotation) and drop the part along the new normal.
/// The projection shortens it by O(θ²) for a normal that turned by θ in one step, which is
/// negligible at DEM step sizes and saves a square root and a division per vector.
#[inline(always)]
pub fn to_tangent_plane(v: &Vec3, n: &Vec3, spin: f64) -> Vec3 {
    let p = v - n * n.dot(v);
    if spin == 0.0 {
        return p;
    }
    p * (1.0 - 0.5 * spin * spin) + n.cross(&p) * spin
}

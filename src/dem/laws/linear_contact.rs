//! Linear contact law: Fn = kn·U with kn = 4·Ec·R̃, incremental shear ΔFs = −ks·Vs·Δt with
//! ks = kn/kr and slip |Fs| ≤ μ·Fn, optional rolling resistance |Mr| ≤ μr·R̃·Fn.
//! Acts only while the balls overlap.

pub use crate::dem::record_state::ContactState;

use crate::dem::geometry::{to_tangent_plane, PairGeom};
use crate::dem::Vec3;
use crate::params::MicroParams;

/// Parameters of the linear contact law.
#[derive(Clone, Copy, Debug)]
pub struct LinearContact {
    pub modulus_pa: f64,
    pub stiffness_ratio: f64,
    pub friction: f64,
    pub rolling: f64,
}

impl LinearContact {
    pub fn from_params(p: &MicroParams) -> Self {
        Self {
            modulus_pa: p.contact_modulus_pa,
            stiffness_ratio: p.contact_stiffness_ratio,
            friction: p.friction,
            rolling: p.rolling_resistance,
        }
    }

    /// Normal stiffness kn = 4·Ec·R̃, N/m.
    #[inline]
    pub fn kn(&self, mean_radius: f64) -> f64 {
        4.0 * self.modulus_pa * mean_radius
    }

    /// Shear stiffness ks = kn/kr, N/m.
    #[inline]
    pub fn ks(&self, mean_radius: f64) -> f64 {
        self.kn(mean_radius) / self.stiffness_ratio
    }

    /// Normal and shear stiffness of a contact with mean radius R̃ (time step), N/m.
    #[inline]
    pub fn stiffness(&self, mean_radius: f64) -> (f64, f64) {
        (self.kn(mean_radius), self.ks(mean_radius))
    }

    /// No friction and no rolling resistance: the shear force and the rolling moment stay
    /// zero, so only the normal force needs computing (the genesis packing).
    #[inline(always)]
    pub fn frictionless(&self) -> bool {
        self.friction == 0.0 && self.rolling == 0.0
    }

    /// Does the contact act in this geometry (the balls overlap)?
    #[inline(always)]
    pub fn acts(&self, g: &PairGeom) -> bool {
        g.overlap > 0.0
    }

    /// The same test before the kinematics, from the squared centre distance and the sum of
    /// the radii (the cheap reject of the pair kernel).
    #[inline(always)]
    pub fn touching(d2: f64, radius_sum: f64) -> bool {
        d2 < radius_sum * radius_sum
    }

    /// Force and moment on ball 2 (ball 1 gets the opposite); updates the history.
    #[inline(always)]
    pub fn force(&self, g: &PairGeom, st: &mut ContactState, dt: f64) -> (Vec3, Vec3) {
        if g.overlap <= 0.0 {
            st.fs = Vec3::zeros();
            st.mr = Vec3::zeros();
            return (Vec3::zeros(), Vec3::zeros());
        }
        let rt = g.mean_radius();
        let kn = self.kn(rt);
        let ks = kn / self.stiffness_ratio;
        let fn_ = kn * g.overlap;
        let mut fs = to_tangent_plane(&st.fs, &g.n, g.spin) - g.vs * (ks * dt);
        let limit = self.friction * fn_;
        let fs2 = fs.norm_squared();
        if fs2 > limit * limit {
            fs *= limit / fs2.sqrt();
        }
        st.fs = fs;
        let mut moment = Vec3::zeros();
        if self.rolling > 0.0 {
            let kr = ks * rt * rt;
            let droll = g.dtheta - g.n * g.n.dot(&g.dtheta);
            let mut mr = to_tangent_plane(&st.mr, &g.n, g.spin) - droll * kr;
            let mlim = self.rolling * rt * fn_;
            let m2 = mr.norm_squared();
            if m2 > mlim * mlim {
                mr *= mlim / m2.sqrt();
            }
            st.mr = mr;
            moment = mr;
        }
        (g.n * fn_ + fs, moment)
    }

    /// Strain energy stored in the contact, J.
    pub fn energy(&self, g: &PairGeom, st: &ContactState) -> f64 {
        if g.overlap <= 0.0 {
            return 0.0;
        }
        let rt = g.mean_radius();
        let kn = self.kn(rt);
        let ks = kn / self.stiffness_ratio;
        let mut e = 0.5 * kn * g.overlap * g.overlap + 0.5 * st.fs.norm_squared() / ks;
        if self.rolling > 0.0 {
            e += 0.5 * st.mr.norm_squared() / (ks * rt * rt);
        }
        e
    }
}

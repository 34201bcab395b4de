//! Contact bond law: a point bond at the contact with the contact's own stiffness (kn, ks),
//! carrying tension and shear but no moment and no slip; breaks when the tensile normal force
//! reaches σ̄c·A or the shear force reaches τ̄c·A (A = π·min(R1,R2)²).

use super::linear_contact::LinearContact;
use super::RecordLaw;
use crate::dem::crack::CrackMode;
use crate::dem::geometry::{to_tangent_plane, PairGeom};
use crate::dem::pair_record::PairRecord;
use crate::dem::Vec3;
use crate::params::MicroParams;

/// Contact bond law; stiffness from the linear contact law's parameters.
#[derive(Clone, Copy, Debug)]
pub struct ContactBondLaw {
    pub contact: LinearContact,
}

impl RecordLaw for ContactBondLaw {
    fn new(p: &MicroParams) -> Self {
        ContactBondLaw {
            contact: LinearContact::from_params(p),
        }
    }

    /// A point bond: the strengths act on π·min(R1, R2)², whatever λ̄.
    fn genesis_radius(&self, _p: &MicroParams, r1: f64, r2: f64) -> f64 {
        r1.min(r2)
    }

    #[inline(always)]
    fn update(&self, b: &mut PairRecord, g: &PairGeom, dt: f64) -> (Vec3, Vec3, Option<CrackMode>) {
        let rt = g.mean_radius();
        let kn = self.contact.kn(rt);
        let ks = kn / self.contact.stiffness_ratio;
        // Pairs bonded in contact keep kn·U; a pair bonded across a gap starts unloaded.
        b.fn_n = kn * (b.d0_m - g.d).max(g.overlap);
        b.fs_n = to_tangent_plane(&b.fs_n, &g.n, g.spin) - g.vs * (ks * dt);
        let a = b.area_m2();
        let mode = if -b.fn_n >= b.tensile_strength_pa * a {
            Some(CrackMode::Tension)
        } else if b.fs_n.norm() >= b.shear_strength_pa * a {
            Some(CrackMode::Shear)
        } else {
            None
        };
        if mode.is_some() {
            // The pair goes on as a frictional contact with the shear force it carried.
            b.contact.fs = if g.overlap > 0.0 {
                b.fs_n
            } else {
                Vec3::zeros()
            };
            b.clear_forces();
            b.intact = false;
            return (Vec3::zeros(), Vec3::zeros(), mode);
        }
        (g.n * b.fn_n + b.fs_n, Vec3::zeros(), None)
    }

    fn energy(&self, b: &PairRecord, g: &PairGeom) -> f64 {
        let kn = self.contact.kn(g.mean_radius());
        let ks = kn / self.contact.stiffness_ratio;
        0.5 * (b.fn_n * b.fn_n / kn + b.fs_n.norm_squared() / ks)
    }

    fn stiffness(&self, _b: &PairRecord, r1: f64, r2: f64) -> [f64; 4] {
        let (kn, ks) = self.contact.stiffness(0.5 * (r1 + r2));
        [kn, ks, 0.0, 0.0]
    }

    /// An intact bond acts in tension and compression.
    fn acts(&self, _b: &PairRecord, _g: &PairGeom) -> bool {
        true
    }
}

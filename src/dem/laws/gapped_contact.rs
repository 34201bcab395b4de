//! Gapped contact: an unbonded contact that starts open by a gap g and behaves as the linear
//! contact once the gap has closed: Fn = kn·(U − g) for U > g (U = R1 + R2 − d), shear and
//! rolling as in `linear_contact`, nothing while open. It makes a sample's first loading
//! compliant (a crack-closure toe) until the gaps close. The record stores the closure
//! distance d0 = R1 + R2 − g in `d0_m`; it never breaks.

use super::linear_contact::LinearContact;
use super::RecordLaw;
use crate::dem::crack::CrackMode;
use crate::dem::geometry::PairGeom;
use crate::dem::pair_record::PairRecord;
use crate::dem::Vec3;
use crate::params::MicroParams;

/// Gapped contact law; stiffness and friction from the linear contact law.
#[derive(Clone, Copy, Debug)]
pub struct GappedContactLaw {
    pub contact: LinearContact,
}

/// The pair's geometry as the contact law sees it: overlap U − g.
#[inline(always)]
fn closed(b: &PairRecord, g: &PairGeom) -> PairGeom {
    let mut c = *g;
    c.overlap = b.d0_m - g.d;
    c
}

impl RecordLaw for GappedContactLaw {
    fn new(p: &MicroParams) -> Self {
        GappedContactLaw {
            contact: LinearContact::from_params(p),
        }
    }

    #[inline(always)]
    fn update(&self, b: &mut PairRecord, g: &PairGeom, dt: f64) -> (Vec3, Vec3, Option<CrackMode>) {
        let (f, m) = self.contact.force(&closed(b, g), &mut b.contact, dt);
        (f, m, None)
    }

    fn energy(&self, b: &PairRecord, g: &PairGeom) -> f64 {
        self.contact.energy(&closed(b, g), &b.contact)
    }

    fn stiffness(&self, _b: &PairRecord, r1: f64, r2: f64) -> [f64; 4] {
        let (kn, ks) = self.contact.stiffness(0.5 * (r1 + r2));
        [kn, ks, 0.0, 0.0]
    }

    /// Acts once the gap has closed (d < d0).
    fn acts(&self, b: &PairRecord, g: &PairGeom) -> bool {
        g.d < b.d0_m
    }

    /// Not a bond: no tension, no cement.
    fn bonded(&self, _b: &PairRecord) -> bool {
        false
    }
}

//! The interaction laws in use, built from the micro-parameters. A new contact or bond law
//! is a new file with its parameters plus one variant here; the kernels dispatch on it.

use super::bond::Bond;
use super::contact_bond::ContactBondLaw;
use super::crack::CrackMode;
use super::geometry::PairGeom;
use super::linear_contact::{ContactState, LinearContact};
use super::parallel_bond::ParallelBondLaw;
use super::Vec3;
use crate::params::{BondKind, MicroParams};

/// Contact law between touching balls.
#[derive(Clone, Copy, Debug)]
pub enum ContactLaw {
    Linear(LinearContact),
}

impl ContactLaw {
    #[inline(always)]
    pub fn force(&self, g: &PairGeom, st: &mut ContactState, dt: f64) -> (Vec3, Vec3) {
        match self {
            ContactLaw::Linear(l) => l.force(g, st, dt),
        }
    }

    pub fn energy(&self, g: &PairGeom, st: &ContactState) -> f64 {
        match self {
            ContactLaw::Linear(l) => l.energy(g, st),
        }
    }

    /// Normal and shear stiffness of a contact with mean radius R̃ (time step), N/m.
    pub fn stiffness(&self, mean_radius: f64) -> (f64, f64) {
        match self {
            ContactLaw::Linear(l) => (l.kn(mean_radius), l.ks(mean_radius)),
        }
    }
}

/// All laws of a world.
#[derive(Clone, Copy, Debug)]
pub struct Laws {
    pub contact: ContactLaw,
    pub parallel: ParallelBondLaw,
    pub contact_bond: ContactBondLaw,
}

impl Laws {
    pub fn from_params(p: &MicroParams) -> Laws {
        let linear = LinearContact::from_params(p);
        Laws {
            contact: ContactLaw::Linear(linear),
            parallel: ParallelBondLaw::from_params(p),
            contact_bond: ContactBondLaw { contact: linear },
        }
    }

    /// Advance an intact bond of either kind.
    #[inline(always)]
    pub fn bond_update(
        &self,
        b: &mut Bond,
        g: &PairGeom,
        dt: f64,
    ) -> (Vec3, Vec3, Option<CrackMode>) {
        match b.kind {
            BondKind::Parallel => self.parallel.update(b, g, dt),
            BondKind::Contact => self.contact_bond.update(b, g, dt),
        }
    }

    /// Does the frictional contact act beside an intact bond of this kind?
    #[inline(always)]
    pub fn contact_beside_bond(kind: BondKind) -> bool {
        matches!(kind, BondKind::Parallel)
    }

    pub fn bond_energy(&self, b: &Bond, r1: f64, r2: f64) -> f64 {
        match b.kind {
            BondKind::Parallel => self.parallel.energy(b, r1, r2),
            BondKind::Contact => self.contact_bond.energy(b, 0.5 * (r1 + r2)),
        }
    }

    /// Translational and rotational stiffness a bond adds (time step):
    /// (normal, shear, bending, twisting) in N/m and N·m/rad.
    pub fn bond_stiffness(&self, b: &Bond, r1: f64, r2: f64) -> (f64, f64, f64, f64) {
        match b.kind {
            BondKind::Parallel => {
                let (kn, ks) = self.parallel.stiffness(r1, r2);
                let a = b.area_m2();
                let i = b.inertia_m4();
                (kn * a, ks * a, kn * i, ks * 2.0 * i)
            }
            BondKind::Contact => {
                let (kn, ks) = self.contact.stiffness(0.5 * (r1 + r2));
                (kn, ks, 0.0, 0.0)
            }
        }
    }
}

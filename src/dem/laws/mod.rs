//! The interaction laws, one file each, and the single place they are registered. The
//! unbonded contact law (`linear_contact`) runs on the Verlet pairs; every other law lives
//! on a pair record (`Bond`) whose `kind` names it, and implements `RecordLaw`.
//!
//! Each contact is split as in YADE: geometry (`PairGeom`, shared by all laws) → the law's
//! parameters (built once per step from `MicroParams`) → the force law (`RecordLaw::update`
//! on the record's state). A new law is its file, a `LawKind` variant (and any state it
//! keeps, in `record_state.rs`), a field in `Laws` and one line in `with_law!`; the
//! kernels, time step, energy and export follow.

pub mod closing_bond;
pub mod contact_bond;
pub mod flat_joint;
pub mod gapped_contact;
pub mod linear_contact;
pub mod parallel_bond;

use super::bond::Bond;
use super::crack::CrackMode;
use super::geometry::PairGeom;
use super::Vec3;
use crate::params::MicroParams;
use closing_bond::ClosingBondLaw;
use contact_bond::ContactBondLaw;
use flat_joint::FlatJointLaw;
use gapped_contact::GappedContactLaw;
use linear_contact::LinearContact;
use parallel_bond::ParallelBondLaw;

pub use super::record_state::{LawKind, LawState};

/// A law that lives on a pair record. Forces and moments act on ball j (ball i gets the
/// opposite force; the torques are placed by `interaction::output`).
pub trait RecordLaw {
    /// Advance the record one step for the kinematics `g`: force and moment on ball j, and
    /// the mode of a bond (or bond element) that broke in this step, to be logged as a
    /// crack. A law whose record dissolves into an ordinary contact sets `b.intact = false`.
    fn update(&self, b: &mut Bond, g: &PairGeom, dt: f64) -> (Vec3, Vec3, Option<CrackMode>);
    /// Elastic energy stored in the record's own springs, J.
    fn energy(&self, b: &Bond, g: &PairGeom) -> f64;
    /// Stiffness the record adds (time step): normal, shear (N/m), bending, twisting
    /// (N·m/rad).
    fn stiffness(&self, b: &Bond, r1: f64, r2: f64) -> [f64; 4];
    /// Does the record exert force in this geometry (touching, bonded, or closed)?
    fn acts(&self, b: &Bond, g: &PairGeom) -> bool;
    /// Does the frictional contact of the pair act beside the intact record?
    fn contact_beside(&self) -> bool {
        false
    }
    /// Does the record still bond the pair (counted by `World::num_bonds`, drawn bonded)?
    fn bonded(&self, b: &Bond) -> bool {
        b.intact
    }
    /// Can this record run in the vectorised block kernel (`soa_kernel`)? Only laws that
    /// have a vector kernel declare it.
    fn vectorised(&self, _b: &Bond) -> bool {
        false
    }
}

/// All laws of a world, built from the micro-parameters.
#[derive(Clone, Copy, Debug)]
pub struct Laws {
    pub contact: LinearContact,
    pub parallel: ParallelBondLaw,
    pub contact_bond: ContactBondLaw,
    pub flat_joint: FlatJointLaw,
    pub gapped: GappedContactLaw,
    pub closing: ClosingBondLaw,
}

/// The registration: run `$body` with `$law` bound to the law of `$kind`.
macro_rules! with_law {
    ($laws:expr, $kind:expr, $law:ident => $body:expr) => {
        match $kind {
            LawKind::Parallel => {
                let $law = &$laws.parallel;
                $body
            }
            LawKind::Contact => {
                let $law = &$laws.contact_bond;
                $body
            }
            LawKind::FlatJoint => {
                let $law = &$laws.flat_joint;
                $body
            }
            LawKind::Gapped => {
                let $law = &$laws.gapped;
                $body
            }
            LawKind::ClosingBond => {
                let $law = &$laws.closing;
                $body
            }
        }
    };
}

impl Laws {
    pub fn from_params(p: &MicroParams) -> Laws {
        let linear = LinearContact::from_params(p);
        Laws {
            contact: linear,
            parallel: ParallelBondLaw::from_params(p),
            contact_bond: ContactBondLaw { contact: linear },
            flat_joint: FlatJointLaw::from_params(p),
            gapped: GappedContactLaw { contact: linear },
            closing: ClosingBondLaw {
                bond: ParallelBondLaw::from_params(p),
                contact: linear,
            },
        }
    }

    /// Advance a live record.
    #[inline(always)]
    pub fn update(&self, b: &mut Bond, g: &PairGeom, dt: f64) -> (Vec3, Vec3, Option<CrackMode>) {
        with_law!(self, b.kind, l => l.update(b, g, dt))
    }

    pub fn energy(&self, b: &Bond, g: &PairGeom) -> f64 {
        with_law!(self, b.kind, l => l.energy(b, g))
    }

    pub fn stiffness(&self, b: &Bond, r1: f64, r2: f64) -> [f64; 4] {
        with_law!(self, b.kind, l => l.stiffness(b, r1, r2))
    }

    /// Does the pair of record `b` exert force in geometry `g` (the record's law while it
    /// is live, else the frictional contact)?
    pub fn acts(&self, b: &Bond, g: &PairGeom) -> bool {
        if b.intact {
            with_law!(self, b.kind, l => l.acts(b, g))
                || (self.contact_beside(b) && self.contact.acts(g))
        } else {
            self.contact.acts(g)
        }
    }

    /// Does the frictional contact act on this record's pair (beside the live law, or
    /// alone once the record dissolved)?
    #[inline(always)]
    pub fn contact_beside(&self, b: &Bond) -> bool {
        !b.intact || with_law!(self, b.kind, l => l.contact_beside())
    }

    pub fn bonded(&self, b: &Bond) -> bool {
        b.intact && with_law!(self, b.kind, l => l.bonded(b))
    }

    #[inline(always)]
    pub fn vectorised(&self, b: &Bond) -> bool {
        b.intact && with_law!(self, b.kind, l => l.vectorised(b))
    }
}

/// Checks of the law parameters beyond `MicroParams::validate` (run on every full
/// rebuild); the message names the field.
pub fn validate_params(p: &MicroParams) -> Result<(), String> {
    crate::params::law_fields::validate(p)
}

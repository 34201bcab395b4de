//! The interaction laws, one file each, and the single place they are registered. The
//! unbonded contact law (`linear_contact`) runs on the Verlet pairs; every other law lives
//! on a pair record (`PairRecord`) whose `kind` names it, and implements `RecordLaw`; its
//! parameters are registered in `params::laws`.
//!
//! Each contact is split as in YADE: geometry (`PairGeom`, shared by all laws) → the law's
//! parameters (built once per step from `MicroParams`) → the force law (`RecordLaw::update`
//! on the record's state). A new law is its file and its line in `registered_laws!`, plus
//! its kind and row in `params::laws` (docs/dem.md, "Adding a law"); the kernels, time
//! step, energy, genesis and export follow.

pub mod closing_bond;
pub mod contact_bond;
pub mod flat_joint;
pub mod gapped_contact;
pub mod linear_contact;
pub mod parallel_bond;

use super::crack::CrackMode;
use super::geometry::PairGeom;
use super::pair_record::PairRecord;
use super::Vec3;
use crate::params::MicroParams;
use closing_bond::ClosingBondLaw;
use contact_bond::ContactBondLaw;
use flat_joint::FlatJointLaw;
use gapped_contact::GappedContactLaw;
use linear_contact::LinearContact;
use parallel_bond::ParallelBondLaw;
use rand_chacha::ChaCha8Rng;

pub use super::record_state::{LawKind, LawState};

/// A law that lives on a pair record. Forces and moments act on ball j (ball i gets the
/// opposite force; the torques are placed by `interaction::output`).
pub trait RecordLaw {
    /// The law's parameters, from the micro-parameters (`Laws::from_params`, once per step).
    fn new(p: &MicroParams) -> Self
    where
        Self: Sized;
    /// Advance the record one step for the kinematics `g`: force and moment on ball j, and
    /// the mode of a bond (or bond element) that broke in this step, to be logged as a
    /// crack. A law whose record dissolves into an ordinary contact sets `b.intact = false`.
    fn update(&self, b: &mut PairRecord, g: &PairGeom, dt: f64) -> (Vec3, Vec3, Option<CrackMode>);
    /// Elastic energy stored in the record's own springs, J.
    fn energy(&self, b: &PairRecord, g: &PairGeom) -> f64;
    /// Stiffness the record adds (time step): normal, shear (N/m), bending, twisting
    /// (N·m/rad).
    fn stiffness(&self, b: &PairRecord, r1: f64, r2: f64) -> [f64; 4];
    /// Does the record exert force in this geometry (touching, bonded, or closed)?
    fn acts(&self, b: &PairRecord, g: &PairGeom) -> bool;
    /// Does the frictional contact of the pair act beside the intact record?
    fn contact_beside(&self) -> bool {
        false
    }
    /// Does the record still bond the pair (counted by `World::num_bonds`, drawn bonded)?
    fn bonded(&self, b: &PairRecord) -> bool {
        b.intact
    }
    /// Can this record run in the vectorised block kernel (`soa_kernel`)? Only laws that
    /// have a vector kernel declare it.
    fn vectorised(&self, _b: &PairRecord) -> bool {
        false
    }
    /// Genesis: the radius R̄ of a new record between balls of radii r1, r2, m.
    fn genesis_radius(&self, p: &MicroParams, r1: f64, r2: f64) -> f64 {
        p.bond_radius_multiplier * r1.min(r2)
    }
    /// Genesis: the law-owned state of a new record of normal `n` (unit, i to j). `rng` is
    /// the strength stream, drawn after the record's strengths; `gaps` a stream of its own.
    fn genesis_state(
        &self,
        _p: &MicroParams,
        _n: &Vec3,
        _r: (f64, f64),
        _rng: &mut ChaCha8Rng,
        _gaps: &mut ChaCha8Rng,
    ) -> Option<LawState> {
        None
    }
}

/// The registration of the force laws, one line each: the `LawKind`, its field in `Laws`
/// and its type. `Laws` and every dispatch on a record's kind are built from this list, so a
/// kind without its line does not compile. Calls `$then!((args) list)`.
macro_rules! registered_laws {
    ($then:ident!($($args:tt)*)) => {
        $then! { ($($args)*)
            Parallel => parallel: ParallelBondLaw,
            Contact => contact_bond: ContactBondLaw,
            FlatJoint => flat_joint: FlatJointLaw,
            Gapped => gapped: GappedContactLaw,
            ClosingBond => closing: ClosingBondLaw,
        }
    };
}

macro_rules! laws_struct {
    (() $($kind:ident => $field:ident: $law:ty,)*) => {
        /// All laws of a world, built from the micro-parameters.
        #[derive(Clone, Copy, Debug)]
        pub struct Laws {
            /// The frictional contact: of the Verlet pairs, and of a record's pair beside or
            /// after its law.
            pub contact: LinearContact,
            $(pub $field: $law,)*
        }

        impl Laws {
            pub fn from_params(p: &MicroParams) -> Laws {
                Laws {
                    contact: LinearContact::from_params(p),
                    $($field: <$law as RecordLaw>::new(p),)*
                }
            }
        }
    };
}

registered_laws!(laws_struct!());

macro_rules! dispatch {
    (($laws:expr, $kind:expr, $law:ident => $body:expr) $($k:ident => $field:ident: $t:ty,)*) => {
        match $kind {
            $(LawKind::$k => {
                let $law = &$laws.$field;
                $body
            })*
        }
    };
}

/// Run `$body` with `$law` bound to the law of `$kind`.
macro_rules! with_law {
    ($laws:expr, $kind:expr, $law:ident => $body:expr) => {
        registered_laws!(dispatch!($laws, $kind, $law => $body))
    };
}

impl Laws {
    /// Advance a live record.
    #[inline(always)]
    pub fn update(
        &self,
        b: &mut PairRecord,
        g: &PairGeom,
        dt: f64,
    ) -> (Vec3, Vec3, Option<CrackMode>) {
        with_law!(self, b.kind, l => l.update(b, g, dt))
    }

    pub fn energy(&self, b: &PairRecord, g: &PairGeom) -> f64 {
        with_law!(self, b.kind, l => l.energy(b, g))
    }

    pub fn stiffness(&self, b: &PairRecord, r1: f64, r2: f64) -> [f64; 4] {
        with_law!(self, b.kind, l => l.stiffness(b, r1, r2))
    }

    /// Does the pair of record `b` exert force in geometry `g` (the record's law while it
    /// is live, else the frictional contact)?
    pub fn acts(&self, b: &PairRecord, g: &PairGeom) -> bool {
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
    pub fn contact_beside(&self, b: &PairRecord) -> bool {
        !b.intact || with_law!(self, b.kind, l => l.contact_beside())
    }

    pub fn bonded(&self, b: &PairRecord) -> bool {
        b.intact && with_law!(self, b.kind, l => l.bonded(b))
    }

    #[inline(always)]
    pub fn vectorised(&self, b: &PairRecord) -> bool {
        b.intact && with_law!(self, b.kind, l => l.vectorised(b))
    }

    /// Genesis: a new record of its law (`b.kind`, built with the pair's strengths and
    /// contact history) gets its radius and law-owned state, for balls of radii `r` along
    /// the unit normal `n`.
    pub fn genesis(
        &self,
        p: &MicroParams,
        b: &mut PairRecord,
        r: (f64, f64),
        n: &Vec3,
        rng: &mut ChaCha8Rng,
        gaps: &mut ChaCha8Rng,
    ) {
        with_law!(self, b.kind, l => {
            b.radius_m = l.genesis_radius(p, r.0, r.1);
            b.state = l.genesis_state(p, n, r, rng, gaps).map(Box::new);
        })
    }
}

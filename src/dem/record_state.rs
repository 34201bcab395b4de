//! What a pair record holds besides its forces: the kind of its law, the history of the
//! pair's frictional contact, and the state a law owns (flat-joint elements, a closing
//! bond's crack). Plain data, so that `bond.rs` and the laws both build on it.

use serde::{Deserialize, Serialize};

use super::Vec3;
use crate::params::{BondKind, MicroParams};

/// The law of a pair record. The variant order is the snapshot encoding (bincode writes
/// the index): append new laws at the end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LawKind {
    Parallel,
    Contact,
    FlatJoint,
    Gapped,
    /// A parallel bond across a crack whose compression starts past a gap (closing_bond.rs).
    ClosingBond,
}

impl LawKind {
    /// The record law that genesis installs for these parameters: the `bond_kind`'s, a
    /// parallel bond with a closure gap as a closing bond.
    pub fn of_params(p: &MicroParams) -> LawKind {
        match p.bond_kind {
            BondKind::Parallel if p.closure_gap_ratio > 0.0 => LawKind::ClosingBond,
            BondKind::Parallel => LawKind::Parallel,
            BondKind::Contact => LawKind::Contact,
            BondKind::FlatJoint => LawKind::FlatJoint,
        }
    }

    /// Does a record of this law carry a `LawState` after the shared fields (snapshot
    /// encoding)?
    pub(crate) fn has_state(self) -> bool {
        matches!(self, LawKind::FlatJoint | LawKind::ClosingBond)
    }
}

/// Law-owned state beyond the shared record fields, for the laws that need it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum LawState {
    FlatJoint(FlatJointState),
    Closure(ClosureState),
}

/// History of one contact: shear force and rolling moment on ball 2. `repr(C)`: the vector
/// bond kernel reads a bond record's fields as runs of f64 (soa_kernel.rs checks offsets).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactState {
    pub fs: Vec3,
    pub mr: Vec3,
}

/// One element of an interface.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FjElement {
    /// Centroid in the interface frame, in units of R̄: cᵉ = R̄·(x·t1 + y·t2).
    pub x: f64,
    pub y: f64,
    /// Aᵉ / (πR̄²).
    pub area_fraction: f64,
    pub bonded: bool,
    /// Opening from relative rotation plus the initial gap, m (uᵉ = d − d0 + this).
    pub open_m: f64,
    /// Normal force, compression positive, N.
    pub fn_n: f64,
    /// Shear force on ball j, N.
    pub fs_n: Vec3,
}

/// State of one flat joint: the interface frame and its elements.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlatJointState {
    /// First in-plane axis of the interface (unit, turns with the pair's spin).
    pub t1: Vec3,
    /// t2 = hand·(n × t1): ±1, flipped with the record so elements keep their place.
    pub hand: f64,
    pub elements: Vec<FjElement>,
}

impl FlatJointState {
    /// The balls swapped roles: n and the forces on "ball j" change sign; the elements stay
    /// where they are.
    pub(crate) fn flip(&mut self) {
        self.hand = -self.hand;
        for e in self.elements.iter_mut() {
            e.fs_n = -e.fs_n;
        }
    }
}

/// A closing bond's own state: its crack's aperture and whether the cement holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClosureState {
    /// The crack's aperture g, m.
    pub gap_m: f64,
    pub cemented: bool,
}

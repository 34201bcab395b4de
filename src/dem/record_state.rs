//! What a pair record holds besides its forces: the kind of its law (registered in
//! `params::laws`), the history of the pair's frictional contact, and the state a law owns
//! (flat-joint elements, a closing bond's crack). Plain data, so that `pair_record.rs` and
//! the laws both build on it.

use serde::{Deserialize, Serialize};

use super::Vec3;
pub use crate::params::LawKind;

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

//! Bond record shared by the bond laws: the pair, the bond's geometry, its accumulated
//! forces and moments, its strengths, and the contact history of the same pair (a bond
//! acts in parallel with the contact, and after breaking the pair is an ordinary contact).

use serde::{Deserialize, Serialize};

use super::crack::CrackMode;
use super::linear_contact::ContactState;
use super::Vec3;
use crate::params::BondKind;

/// One bond between balls `i < j` (current indices). Forces and moments act on ball j;
/// ball i gets the opposite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bond {
    pub i: u32,
    pub j: u32,
    pub kind: BondKind,
    pub intact: bool,
    /// Bond radius R̄ (parallel: λ̄·min(R1,R2); contact bond: min(R1,R2)), m.
    pub radius_m: f64,
    /// Centre distance when bonded, m (zero-force length of the bond).
    pub d0_m: f64,
    /// Normal force, compression positive, N.
    pub fn_n: f64,
    /// Shear force on ball j, N.
    pub fs_n: Vec3,
    /// Twisting moment about n on ball j, N·m.
    pub mt_nm: f64,
    /// Bending moment on ball j, N·m.
    pub mb_nm: Vec3,
    pub tensile_strength_pa: f64,
    pub shear_strength_pa: f64,
    /// History of the frictional contact of the same pair.
    pub contact: ContactState,
    /// Set in the step it broke, cleared when the crack is logged.
    pub(crate) just_broke: Option<CrackMode>,
}

impl Bond {
    pub(crate) fn new(
        i: u32,
        j: u32,
        kind: BondKind,
        radius_m: f64,
        d0_m: f64,
        tensile_strength_pa: f64,
        shear_strength_pa: f64,
        contact: ContactState,
    ) -> Bond {
        Bond {
            i,
            j,
            kind,
            intact: true,
            radius_m,
            d0_m,
            fn_n: 0.0,
            fs_n: Vec3::zeros(),
            mt_nm: 0.0,
            mb_nm: Vec3::zeros(),
            tensile_strength_pa,
            shear_strength_pa,
            contact,
            just_broke: None,
        }
    }

    /// Cross-section area A = πR̄², m².
    pub fn area_m2(&self) -> f64 {
        std::f64::consts::PI * self.radius_m * self.radius_m
    }

    /// Second moment of area I = πR̄⁴/4, m⁴.
    pub fn inertia_m4(&self) -> f64 {
        0.25 * std::f64::consts::PI * self.radius_m.powi(4)
    }

    /// Polar moment J = πR̄⁴/2, m⁴.
    pub fn polar_m4(&self) -> f64 {
        0.5 * std::f64::consts::PI * self.radius_m.powi(4)
    }

    /// Swap the roles of the two balls (after reindexing made i > j).
    pub(crate) fn flip(&mut self) {
        std::mem::swap(&mut self.i, &mut self.j);
        self.fs_n = -self.fs_n;
        self.mb_nm = -self.mb_nm;
        self.contact.fs = -self.contact.fs;
        self.contact.mr = -self.contact.mr;
    }

    /// Forget the bond's own forces (it broke).
    pub(crate) fn clear_forces(&mut self) {
        self.fn_n = 0.0;
        self.fs_n = Vec3::zeros();
        self.mt_nm = 0.0;
        self.mb_nm = Vec3::zeros();
    }
}

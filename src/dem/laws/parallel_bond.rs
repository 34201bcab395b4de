//! Parallel bond law (Potyondy & Cundall 2004): a cemented disc of radius R̄ carrying normal
//! and shear force, twisting and bending moment, k̄n = Ēc/L, k̄s = k̄n/k̄r; breaks when the rim
//! stress σmax = −F̄n/A + |M̄b|R̄/I reaches σ̄c (tension) or τmax = |F̄s|/A + |M̄t|R̄/J reaches τ̄c.

use super::RecordLaw;
use crate::dem::crack::CrackMode;
use crate::dem::geometry::{to_tangent_plane, PairGeom};
use crate::dem::pair_record::PairRecord;
use crate::dem::Vec3;
use crate::params::MicroParams;

/// Parameters of the parallel bond law.
#[derive(Clone, Copy, Debug)]
pub struct ParallelBondLaw {
    pub modulus_pa: f64,
    pub stiffness_ratio: f64,
    pub inv_stiffness_ratio: f64,
}

impl ParallelBondLaw {
    pub fn from_params(p: &MicroParams) -> Self {
        Self {
            modulus_pa: p.bond_modulus_pa,
            stiffness_ratio: p.bond_stiffness_ratio,
            inv_stiffness_ratio: 1.0 / p.bond_stiffness_ratio,
        }
    }

    /// Normal and shear stiffness per area (k̄n = Ēc/L, k̄s), Pa/m, with L = R1 + R2.
    #[inline]
    pub fn unit_stiffness(&self, r1: f64, r2: f64) -> (f64, f64) {
        let kn = self.modulus_pa / (r1 + r2);
        (kn, kn / self.stiffness_ratio)
    }

    /// Advance the bond one step; returns force and moment on ball j and the failure mode
    /// if it broke this step (then its forces are already zero).
    #[inline(always)]
    pub fn advance(
        &self,
        b: &mut PairRecord,
        g: &PairGeom,
        dt: f64,
    ) -> (Vec3, Vec3, Option<CrackMode>) {
        self.advance_open(b, g, dt, 0.0)
    }

    /// `advance` for a bond whose compression starts only past `open_m` of shortening (a
    /// closing bond's gap, closing_bond.rs); tension, shear and moments as in `advance`.
    #[inline(always)]
    pub fn advance_open(
        &self,
        b: &mut PairRecord,
        g: &PairGeom,
        dt: f64,
        open_m: f64,
    ) -> (Vec3, Vec3, Option<CrackMode>) {
        let kn = self.modulus_pa / (g.r1 + g.r2);
        let ks = kn * self.inv_stiffness_ratio;
        let r2 = b.radius_m * b.radius_m;
        let a = std::f64::consts::PI * r2;
        let i = 0.25 * a * r2;
        let j = 2.0 * i;
        let n = &g.n;
        // Normal force from the total stretch: exact and drift-free.
        let mut stretch = b.d0_m - g.d;
        if open_m > 0.0 && stretch > 0.0 {
            stretch = (stretch - open_m).max(0.0);
        }
        b.fn_n = kn * a * stretch;
        b.fs_n = to_tangent_plane(&b.fs_n, n, g.spin) - g.vs * (ks * a * dt);
        let dtn = n.dot(&g.dtheta);
        b.mt_nm -= ks * j * dtn;
        let dts = g.dtheta - n * dtn;
        b.mb_nm = to_tangent_plane(&b.mb_nm, n, g.spin) - dts * (kn * i);
        let mode = failure_mode(b);
        if mode.is_some() {
            b.clear_forces();
            return (Vec3::zeros(), Vec3::zeros(), mode);
        }
        (n * b.fn_n + b.fs_n, n * b.mt_nm + b.mb_nm, None)
    }
}

impl RecordLaw for ParallelBondLaw {
    fn new(p: &MicroParams) -> Self {
        Self::from_params(p)
    }

    #[inline(always)]
    fn update(&self, b: &mut PairRecord, g: &PairGeom, dt: f64) -> (Vec3, Vec3, Option<CrackMode>) {
        let r = self.advance(b, g, dt);
        if r.2.is_some() {
            b.intact = false;
        }
        r
    }

    fn energy(&self, b: &PairRecord, g: &PairGeom) -> f64 {
        let (kn, ks) = self.unit_stiffness(g.r1, g.r2);
        let a = b.area_m2();
        let i = b.inertia_m4();
        let j = 2.0 * i;
        0.5 * (b.fn_n * b.fn_n / (kn * a)
            + b.fs_n.norm_squared() / (ks * a)
            + b.mt_nm * b.mt_nm / (ks * j)
            + b.mb_nm.norm_squared() / (kn * i))
    }

    fn stiffness(&self, b: &PairRecord, r1: f64, r2: f64) -> [f64; 4] {
        let (kn, ks) = self.unit_stiffness(r1, r2);
        let a = b.area_m2();
        let i = b.inertia_m4();
        [kn * a, ks * a, kn * i, ks * 2.0 * i]
    }

    /// An intact bond always acts.
    fn acts(&self, _b: &PairRecord, _g: &PairGeom) -> bool {
        true
    }

    /// The frictional contact acts beside the cement (Potyondy & Cundall 2004).
    fn contact_beside(&self) -> bool {
        true
    }

    /// `soa_kernel` holds the vector build of `advance` (with the contact beside it).
    fn vectorised(&self, _b: &PairRecord) -> bool {
        true
    }
}

/// The rim-stress test without square roots or divisions: σmax ≥ σ̄c multiplied by I,
/// |M̄b|·R̄ ≥ σ̄c·I + F̄n·R̄²/4 (I/A = R̄²/4), and τmax ≥ τ̄c multiplied by J,
/// |F̄s|·R̄²/2 ≥ τ̄c·J − |M̄t|·R̄ (J/A = R̄²/2); both sides compared squared when positive.
#[inline(always)]
pub fn failure_mode(b: &PairRecord) -> Option<CrackMode> {
    let r = b.radius_m;
    let r2 = r * r;
    let i = 0.25 * std::f64::consts::PI * r2 * r2;
    let rhs = b.tensile_strength_pa * i + b.fn_n * 0.25 * r2;
    if rhs <= 0.0 || b.mb_nm.norm_squared() * r2 >= rhs * rhs {
        return Some(CrackMode::Tension);
    }
    let rhs = b.shear_strength_pa * 2.0 * i - b.mt_nm.abs() * r;
    if rhs <= 0.0 || b.fs_n.norm_squared() * (0.25 * r2 * r2) >= rhs * rhs {
        return Some(CrackMode::Shear);
    }
    None
}

/// Largest tensile and shear stress on the bond's rim (tension positive), Pa.
#[inline]
pub fn rim_stresses(b: &PairRecord) -> (f64, f64) {
    let a = b.area_m2();
    let i = b.inertia_m4();
    let j = 2.0 * i;
    let r = b.radius_m;
    let sigma = -b.fn_n / a + b.mb_nm.norm() * r / i;
    let tau = b.fs_n.norm() / a + b.mt_nm.abs() * r / j;
    (sigma, tau)
}

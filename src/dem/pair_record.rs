//! Pair record of the laws that keep state beyond an ordinary contact (bonds, flat joints,
//! gapped contacts): the pair, the law, its geometry, accumulated forces and moments,
//! strengths, the contact history of the same pair (a parallel bond acts beside the contact,
//! and a broken bond becomes an ordinary contact), and any law-owned state.

use serde::de::{self, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::crack::CrackMode;
use super::record_state::{ContactState, LawKind, LawState};
use super::Vec3;

/// One record between balls `i < j` (current indices). Forces and moments act on ball j;
/// ball i gets the opposite. `repr(C)`: the vector bond kernel stores `fn_n` … `mb_nm` as
/// one run of eight f64 (soa_kernel.rs checks the offsets); the small fields come first so
/// the record stays 168 bytes.
#[repr(C)]
#[derive(Clone, Debug, PartialEq)]
pub struct PairRecord {
    pub i: u32,
    pub j: u32,
    pub kind: LawKind,
    /// The record's law is live. Bonds clear it when they break (the pair goes on as an
    /// ordinary contact); flat joints and gapped contacts keep it for the life of the pair.
    pub intact: bool,
    /// Set in the step it broke, cleared when the crack is logged.
    pub(crate) just_broke: Option<CrackMode>,
    /// Bond radius R̄ (parallel bond, flat-joint interface: λ̄·min(R1,R2); contact bond,
    /// gapped contact: min(R1,R2)), m.
    pub radius_m: f64,
    /// Centre distance when bonded, m (zero-force length; gapped contact: closure distance
    /// R1 + R2 − g).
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
    /// Law-owned state (flat-joint elements); None for the other laws.
    pub state: Option<Box<LawState>>,
}

/// Fields before `state`, in snapshot order.
const SHARED_FIELDS: usize = 14;

/// Snapshot encoding: the shared fields in declaration order, then the law state only for
/// laws that have one, so records of the other laws encode exactly as before it existed.
impl Serialize for PairRecord {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(SHARED_FIELDS + self.state.is_some() as usize)?;
        t.serialize_element(&self.i)?;
        t.serialize_element(&self.j)?;
        t.serialize_element(&self.kind)?;
        t.serialize_element(&self.intact)?;
        t.serialize_element(&self.radius_m)?;
        t.serialize_element(&self.d0_m)?;
        t.serialize_element(&self.fn_n)?;
        t.serialize_element(&self.fs_n)?;
        t.serialize_element(&self.mt_nm)?;
        t.serialize_element(&self.mb_nm)?;
        t.serialize_element(&self.tensile_strength_pa)?;
        t.serialize_element(&self.shear_strength_pa)?;
        t.serialize_element(&self.contact)?;
        t.serialize_element(&self.just_broke)?;
        if let Some(st) = &self.state {
            t.serialize_element(st.as_ref())?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for PairRecord {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<PairRecord, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PairRecord;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a bond record")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<PairRecord, A::Error> {
                let mut k = 0;
                macro_rules! next {
                    () => {{
                        k += 1;
                        a.next_element()?
                            .ok_or_else(|| de::Error::invalid_length(k - 1, &self))?
                    }};
                }
                let mut b = PairRecord {
                    i: next!(),
                    j: next!(),
                    kind: next!(),
                    intact: next!(),
                    radius_m: next!(),
                    d0_m: next!(),
                    fn_n: next!(),
                    fs_n: next!(),
                    mt_nm: next!(),
                    mb_nm: next!(),
                    tensile_strength_pa: next!(),
                    shear_strength_pa: next!(),
                    contact: next!(),
                    just_broke: next!(),
                    state: None,
                };
                if b.kind.law().has_state {
                    let st: LawState = next!();
                    b.state = Some(Box::new(st));
                }
                Ok(b)
            }
        }
        d.deserialize_tuple(SHARED_FIELDS + 1, V)
    }
}

impl PairRecord {
    pub(crate) fn new(
        i: u32,
        j: u32,
        kind: LawKind,
        radius_m: f64,
        d0_m: f64,
        tensile_strength_pa: f64,
        shear_strength_pa: f64,
        contact: ContactState,
    ) -> PairRecord {
        PairRecord {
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
            state: None,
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
        if let Some(st) = self.state.as_deref_mut() {
            match st {
                LawState::FlatJoint(fj) => fj.flip(),
                LawState::Closure(_) => {}
            }
        }
    }

    /// Forget the bond's own forces (it broke).
    pub(crate) fn clear_forces(&mut self) {
        self.fn_n = 0.0;
        self.fs_n = Vec3::zeros();
        self.mt_nm = 0.0;
        self.mb_nm = Vec3::zeros();
    }
}

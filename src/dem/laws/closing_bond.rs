//! Closing bond: a parallel bond across a microcrack of aperture g. The cement carries
//! tension, shear and moment from the start as `parallel_bond` does, but the pair pushes
//! back in compression only once the shortening has closed the crack: the bond's
//! F̄n = k̄n·A·(d0 − d − g) for d0 − d > g, and the contact's Fn = kn·(d_c − d) for d < d_c,
//! d_c = min(d0, R1 + R2) − g. The first loading is compliant (a crack-closure toe) while
//! the bonded network stays whole, so the strength is kept; the crack outlives the bond.

pub use crate::dem::record_state::ClosureState;

use super::linear_contact::LinearContact;
use super::parallel_bond::ParallelBondLaw;
use super::{LawState, RecordLaw};
use crate::dem::crack::CrackMode;
use crate::dem::geometry::PairGeom;
use crate::dem::pair_record::PairRecord;
use crate::dem::Vec3;
use crate::params::MicroParams;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Closing-bond law: the parallel bond's parameters and the linear contact's.
#[derive(Clone, Copy, Debug)]
pub struct ClosingBondLaw {
    pub bond: ParallelBondLaw,
    pub contact: LinearContact,
}

fn state(b: &PairRecord) -> &ClosureState {
    match b.state.as_deref() {
        Some(LawState::Closure(s)) => s,
        _ => panic!(
            "closing-bond record {}–{} without its closure state",
            b.i, b.j
        ),
    }
}

/// Centre distance d_c = min(d0, R1 + R2) − g below which the contact acts, m.
#[inline(always)]
fn closure_m(b: &PairRecord, g: &PairGeom) -> f64 {
    b.d0_m.min(g.r1 + g.r2) - state(b).gap_m
}

/// The pair's geometry as the contact sees it: overlap d_c − d.
#[inline(always)]
fn closed(b: &PairRecord, g: &PairGeom) -> PairGeom {
    let mut c = *g;
    c.overlap = closure_m(b, g) - g.d;
    c
}

impl RecordLaw for ClosingBondLaw {
    fn new(p: &MicroParams) -> Self {
        ClosingBondLaw {
            bond: ParallelBondLaw::from_params(p),
            contact: LinearContact::from_params(p),
        }
    }

    /// The crack's aperture uniform in [0, closure_gap_ratio·R̃], from its own stream so
    /// the strengths stay those of the same sample without it.
    fn genesis_state(
        &self,
        p: &MicroParams,
        _n: &Vec3,
        (r1, r2): (f64, f64),
        _rng: &mut ChaCha8Rng,
        gaps: &mut ChaCha8Rng,
    ) -> Option<LawState> {
        Some(LawState::Closure(ClosureState {
            gap_m: gaps.gen::<f64>() * p.closure_gap_ratio * 0.5 * (r1 + r2),
            cemented: true,
        }))
    }

    fn update(&self, b: &mut PairRecord, g: &PairGeom, dt: f64) -> (Vec3, Vec3, Option<CrackMode>) {
        let (mut f, mut m, mut mode) = (Vec3::zeros(), Vec3::zeros(), None);
        let st = state(b);
        if st.cemented {
            let gap = st.gap_m;
            (f, m, mode) = self.bond.advance_open(b, g, dt, gap);
            if mode.is_some() {
                if let Some(LawState::Closure(st)) = b.state.as_deref_mut() {
                    st.cemented = false;
                }
            }
        }
        let c = closed(b, g);
        let (fc, mc) = self.contact.force(&c, &mut b.contact, dt);
        f += fc;
        m += mc;
        (f, m, mode)
    }

    fn energy(&self, b: &PairRecord, g: &PairGeom) -> f64 {
        let bond = if state(b).cemented {
            self.bond.energy(b, g)
        } else {
            0.0
        };
        bond + self.contact.energy(&closed(b, g), &b.contact)
    }

    /// The bond's springs while cemented (the contact's are counted for every record).
    fn stiffness(&self, b: &PairRecord, r1: f64, r2: f64) -> [f64; 4] {
        if state(b).cemented {
            self.bond.stiffness(b, r1, r2)
        } else {
            [0.0; 4]
        }
    }

    fn acts(&self, b: &PairRecord, g: &PairGeom) -> bool {
        state(b).cemented || g.d < closure_m(b, g)
    }

    fn bonded(&self, b: &PairRecord) -> bool {
        state(b).cemented
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::laws::linear_contact::ContactState;
    use crate::dem::laws::{LawKind, Laws};
    use crate::params::MicroParams;

    fn pair(d: f64, r: f64) -> PairGeom {
        let mut g = PairGeom::zero();
        g.n = Vec3::new(1.0, 0.0, 0.0);
        g.d = d;
        g.overlap = 2.0 * r - d;
        g.r1 = r;
        g.r2 = r;
        g
    }

    /// Two balls of radius r bonded at touch across a crack of aperture `gap`, strengths in Pa.
    fn closing(r: f64, gap: f64, strength_pa: f64) -> PairRecord {
        let c = ContactState::default();
        let mut b = PairRecord::new(
            0,
            1,
            LawKind::ClosingBond,
            r,
            2.0 * r,
            strength_pa,
            strength_pa,
            c,
        );
        b.state = Some(Box::new(LawState::Closure(ClosureState {
            gap_m: gap,
            cemented: true,
        })));
        b
    }

    /// Closed form: tension is the bond's k̄n·A from the start; in compression nothing pushes
    /// back until the gap has closed, then the bond's k̄n·A and the contact's kn = 4·Ec·R.
    #[test]
    fn the_contact_joins_the_bond_once_its_gap_has_closed() {
        let p = MicroParams::paper_table4();
        let laws = Laws::from_params(&p);
        let r = 1e-3;
        let gap = 2e-6;
        let mut b = closing(r, gap, 1e12);
        let kb = p.bond_modulus_pa / (2.0 * r) * std::f64::consts::PI * r * r;
        let kc = 4.0 * p.contact_modulus_pa * r;
        let fn_at = |b: &mut PairRecord, u: f64| laws.update(b, &pair(2.0 * r - u, r), 1e-9).0.x;
        // force on ball j along +n is compression
        for (u, want) in [
            (-1e-6, -kb * 1e-6),
            (1e-6, 0.0),
            (gap, 0.0),
            (3e-6, (kb + kc) * (3e-6 - gap)),
        ] {
            let f = fn_at(&mut b, u);
            assert!((f - want).abs() <= 1e-9 * kb * 1e-6, "u {u}: {f} vs {want}");
        }
        assert!(laws.bonded(&b));
    }

    #[test]
    fn a_broken_closing_bond_keeps_its_gap() {
        let p = MicroParams::paper_table4();
        let laws = Laws::from_params(&p);
        let r = 1e-3;
        let gap = 2e-6;
        let mut b = closing(r, gap, 1.0);
        // a small stretch breaks the weak bond
        let (_, _, mode) = laws.update(&mut b, &pair(2.0 * r + 1e-6, r), 1e-9);
        assert!(mode.is_some());
        assert!(!laws.bonded(&b) && b.intact);
        // inside the gap: no force; past it: the contact alone
        let f = laws.update(&mut b, &pair(2.0 * r - 1e-6, r), 1e-9).0;
        assert_eq!(f, Vec3::zeros());
        assert!(!laws.acts(&b, &pair(2.0 * r - 1e-6, r)));
        let kc = 4.0 * p.contact_modulus_pa * r;
        let f = laws.update(&mut b, &pair(2.0 * r - 3e-6, r), 1e-9).0.x;
        assert!((f - kc * 1e-6).abs() <= 1e-9 * kc * 1e-6, "{f}");
    }
}

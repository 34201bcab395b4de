//! Ball–ball interactions as flat arrays: unbonded candidate pairs (Verlet list) and bonds,
//! the per-interaction force kernels run in parallel, and the per-interaction output slots
//! that each ball later sums in a fixed order (no atomics, thread-count independent).

use serde::{Deserialize, Serialize};

use super::balls::Balls;
use super::bond::Bond;
use super::geometry::PairGeom;
use super::laws::Laws;
use super::linear_contact::ContactState;
use super::Vec3;

/// An unbonded candidate pair i < j within the Verlet cut-off.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pair {
    pub i: u32,
    pub j: u32,
    pub contact: ContactState,
}

/// What one interaction exerts in a step: force on ball j (ball i gets −f2) and the
/// torques on both balls.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PairOut {
    pub f2: Vec3,
    pub t1: Vec3,
    pub t2: Vec3,
}

/// Read-only view of one ball–ball interaction for export (VTK) and inspection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactInfo {
    /// Current ball indices.
    pub i: usize,
    pub j: usize,
    pub point: Vec3,
    /// Unit normal i → j.
    pub normal: Vec3,
    /// Overlap, m (negative: gap, possible for bonds).
    pub overlap_m: f64,
    /// Force on ball j in the last step, N.
    pub force_n: Vec3,
    /// Some(index into `World::bonds()`) if bonded (intact or just broken).
    pub bond: Option<usize>,
}

#[inline]
pub(crate) fn geom(balls: &Balls, i: usize, j: usize, dt: f64) -> PairGeom {
    PairGeom::new(
        &balls.pos[i],
        &balls.pos[j],
        &balls.vel[i],
        &balls.vel[j],
        &balls.angvel[i],
        &balls.angvel[j],
        balls.radius[i],
        balls.radius[j],
        dt,
    )
}

#[inline]
fn output(g: &PairGeom, f2: Vec3, m2: Vec3) -> PairOut {
    PairOut {
        f2,
        t1: g.arm1.cross(&(-f2)) - m2,
        t2: g.arm2.cross(&f2) + m2,
    }
}

/// Contact kernel of an unbonded pair.
#[inline]
pub(crate) fn pair_kernel(laws: &Laws, balls: &Balls, p: &mut Pair, dt: f64) -> PairOut {
    let (i, j) = (p.i as usize, p.j as usize);
    // Cheap reject before the full kinematics: most far candidates never touch.
    let dx = balls.pos[j] - balls.pos[i];
    let rs = balls.radius[i] + balls.radius[j];
    if dx.norm_squared() >= rs * rs {
        p.contact = ContactState::default();
        return PairOut::default();
    }
    let g = geom(balls, i, j, dt);
    let (f, m) = laws.contact.force(&g, &mut p.contact, dt);
    output(&g, f, m)
}

/// Bond kernel: bond law (if intact) in parallel with the contact law.
/// Returns true if the bond broke in this step.
#[inline]
pub(crate) fn bond_kernel(
    laws: &Laws,
    balls: &Balls,
    b: &mut Bond,
    dt: f64,
    out: &mut PairOut,
) -> bool {
    let g = geom(balls, b.i as usize, b.j as usize, dt);
    let mut f = Vec3::zeros();
    let mut m = Vec3::zeros();
    let mut broke = false;
    let contact_acts = !b.intact || Laws::contact_beside_bond(b.kind);
    if b.intact {
        let (fb, mb, mode) = laws.bond_update(b, &g, dt);
        if let Some(mode) = mode {
            b.intact = false;
            b.just_broke = Some(mode);
            broke = true;
        }
        f += fb;
        m += mb;
    }
    if contact_acts {
        let (fc, mc) = laws.contact.force(&g, &mut b.contact, dt);
        f += fc;
        m += mc;
    }
    *out = output(&g, f, m);
    broke
}

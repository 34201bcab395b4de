//! Ball–ball interactions as flat arrays: unbonded candidate pairs (Verlet list) and bonds,
//! the per-interaction force kernels run in parallel, and the per-interaction output slots
//! that each ball later sums in a fixed order (no atomics, thread-count independent).

use serde::{Deserialize, Serialize};

use super::balls::Balls;
use super::geometry::PairGeom;
use super::laws::linear_contact::{ContactState, LinearContact};
use super::laws::Laws;
pub use super::pair_out::PairOut;
use super::pair_out::BLOCK;
use super::pair_record::PairRecord;
use super::soa_kernel::{eligible, soa_bond_block, soa_bond_subset, Lanes};
use super::Vec3;

/// An unbonded candidate pair i < j within the Verlet cut-off.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pair {
    pub i: u32,
    pub j: u32,
    pub contact: ContactState,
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
    /// Some(index into `World::bonds()`) if the pair has a record (bond, flat joint, gapped
    /// contact; live or just broken).
    pub bond: Option<usize>,
    /// The record still bonds the pair (an intact bond, a flat joint with a bonded element).
    pub bonded: bool,
}

#[inline(always)]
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

#[inline(always)]
fn output(g: &PairGeom, f2: Vec3, m2: Vec3) -> PairOut {
    // Both arms lie along n: arm1 × (−f2) = −l1·(n × f2), arm2 × f2 = −l2·(n × f2).
    let c = g.n.cross(&f2);
    PairOut {
        f2,
        t: [c * (-g.l1) - m2, c * (-g.l2) + m2],
    }
}

/// Contact kernels over a run of unbonded pairs (AVX2 build when the CPU has it, as in
/// `bond_block`).
pub(crate) fn pair_block(
    laws: &Laws,
    balls: &Balls,
    pairs: &mut [Pair],
    out: &mut [PairOut],
    dt: f64,
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { pair_block_avx2(laws, balls, pairs, out, dt) };
    }
    pair_block_any(laws, balls, pairs, out, dt)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn pair_block_avx2(
    laws: &Laws,
    balls: &Balls,
    pairs: &mut [Pair],
    out: &mut [PairOut],
    dt: f64,
) {
    pair_block_any(laws, balls, pairs, out, dt)
}

#[inline(always)]
fn pair_block_any(laws: &Laws, balls: &Balls, pairs: &mut [Pair], out: &mut [PairOut], dt: f64) {
    for (p, o) in pairs.iter_mut().zip(out.iter_mut()) {
        *o = pair_kernel(laws, balls, p, dt);
    }
}

/// Contact kernel of an unbonded pair.
#[inline(always)]
pub(crate) fn pair_kernel(laws: &Laws, balls: &Balls, p: &mut Pair, dt: f64) -> PairOut {
    let (i, j) = (p.i as usize, p.j as usize);
    // Cheap reject before the full kinematics: most far candidates never touch.
    let dx = balls.pos[j] - balls.pos[i];
    let rs = balls.radius[i] + balls.radius[j];
    if !LinearContact::touching(dx.norm_squared(), rs) {
        p.contact = ContactState::default();
        return PairOut::default();
    }
    if laws.contact.frictionless() {
        return frictionless_pair(laws, balls, p, i, j, &dx);
    }
    let g = geom(balls, i, j, dt);
    let (f, m) = laws.contact.force(&g, &mut p.contact, dt);
    output(&g, f, m)
}

/// The pair kernel without friction and rolling resistance (genesis packs frictionless):
/// the normal force alone, with the same operations on the same inputs as
/// `LinearContact::force`, skipping the shear kinematics and the slip limit whose result is
/// a zero shear force there (limit μ·Fn = 0). Velocities are not even read. The outputs
/// can differ from the full kernel's only in the sign of a zero (the skipped shear force
/// is ±0, and n·Fn + (±0) = n·Fn but for an exact −0 component; a rounding-touching pair
/// with overlap ≤ 0 gives PairOut::default()), and the per-ball sums that read them start
/// at +0, so they never hold −0 and add ±0 alike: the same bits. (A branch-free version
/// that masks far candidates instead was measured 12 % slower.)
#[inline(always)]
fn frictionless_pair(
    laws: &Laws,
    balls: &Balls,
    p: &mut Pair,
    i: usize,
    j: usize,
    dx: &Vec3,
) -> PairOut {
    // As PairGeom::new, without the velocity terms.
    let (r1, r2) = (balls.radius[i], balls.radius[j]);
    let d = dx.norm();
    let n = if d > 0.0 { dx * (1.0 / d) } else { Vec3::x() };
    let overlap = r1 + r2 - d;
    p.contact = ContactState::default();
    if overlap <= 0.0 {
        return PairOut::default();
    }
    let z = Vec3::zeros();
    let g = PairGeom {
        n,
        d,
        overlap,
        l1: r1 - 0.5 * overlap,
        l2: r2 - 0.5 * overlap,
        vs: z,
        dtheta: z,
        spin: 0.0,
        r1,
        r2,
    };
    let fn_ = laws.contact.kn(g.mean_radius()) * overlap;
    output(&g, n * fn_, z)
}

/// Bond kernels over a run of bonds, block by block: first the geometry of the whole block
/// (short independent iterations that the CPU overlaps, hiding the latency of the square
/// root and division that head every bond's dependency chain), then the laws. Each bond's
/// result depends on nothing but its own inputs, so any split gives the same bits.
/// Returns true if some bond broke.
pub(crate) fn bond_block(
    laws: &Laws,
    balls: &Balls,
    bonds: &mut [PairRecord],
    out: &mut [PairOut],
    dt: f64,
) -> bool {
    // The lanes (20 kB) are kept per thread: zeroing fresh ones for every chunk cost as
    // much as a fifth of the chunk's gather.
    LANES.with(|l| {
        let lanes = &mut *l.borrow_mut();
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F (checked just above).
            return unsafe { bond_block_avx512(laws, balls, bonds, out, dt, lanes) };
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { bond_block_avx2(laws, balls, bonds, out, dt, lanes) };
        }
        bond_block_any::<0>(laws, balls, bonds, out, dt, lanes)
    })
}

thread_local! {
    static LANES: std::cell::RefCell<Box<Lanes>> = std::cell::RefCell::new(Box::new(Lanes::new()));
}

/// `bond_block` compiled for AVX-512F: eight lanes per instruction, still no fused
/// multiply-add (Rust never contracts), so the bits are those of the AVX2 and scalar builds.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn bond_block_avx512(
    laws: &Laws,
    balls: &Balls,
    bonds: &mut [PairRecord],
    out: &mut [PairOut],
    dt: f64,
    lanes: &mut Lanes,
) -> bool {
    bond_block_any::<8>(laws, balls, bonds, out, dt, lanes)
}

/// `bond_block` compiled for AVX2. The same IEEE operations in wider registers (Rust never
/// fuses a multiply and an add on its own), so the results are bit-identical to the
/// baseline build and between machines with and without AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn bond_block_avx2(
    laws: &Laws,
    balls: &Balls,
    bonds: &mut [PairRecord],
    out: &mut [PairOut],
    dt: f64,
    lanes: &mut Lanes,
) -> bool {
    bond_block_any::<4>(laws, balls, bonds, out, dt, lanes)
}

/// `GROUP`: lanes the vector kernel moves through register transposes at a time (8 where
/// compiled for AVX-512F, 4 for AVX2, 0 for none).
#[inline(always)]
fn bond_block_any<const GROUP: usize>(
    laws: &Laws,
    balls: &Balls,
    bonds: &mut [PairRecord],
    out: &mut [PairOut],
    dt: f64,
    lanes: &mut Lanes,
) -> bool {
    let mut broke = false;
    let mut idx = [0u8; BLOCK];
    for (bs, os) in bonds.chunks_mut(BLOCK).zip(out.chunks_mut(BLOCK)) {
        if eligible(laws, bs) {
            broke |= soa_bond_block::<GROUP>(laws, balls, bs, os, dt, lanes);
            continue;
        }
        // A block that mixes parallel bonds with live records of laws without a vector
        // kernel: the bonds in the vector kernel, the rest scalar. Blocks holding a broken
        // bond stay all scalar, as before there were such laws (the two builds agree to
        // rounding, not bit for bit, so moving bonds between them would change results).
        if laws.contact.rolling == 0.0 && bs.iter().all(|b| b.intact) {
            let mut n = 0;
            let mut vector = [false; BLOCK];
            for (k, b) in bs.iter().enumerate() {
                if laws.vectorised(b) {
                    idx[n] = k as u8;
                    vector[k] = true;
                    n += 1;
                }
            }
            if n > 0 {
                broke |= soa_bond_subset(laws, balls, bs, os, &idx[..n], dt, lanes);
                for ((b, o), v) in bs.iter_mut().zip(os.iter_mut()).zip(vector) {
                    if !v {
                        let g = geom(balls, b.i as usize, b.j as usize, dt);
                        broke |= bond_law(laws, b, &g, dt, o);
                    }
                }
                continue;
            }
        }
        let mut gs = [PairGeom::zero(); BLOCK];
        for (g, b) in gs.iter_mut().zip(bs.iter()) {
            *g = geom(balls, b.i as usize, b.j as usize, dt);
        }
        for ((b, o), g) in bs.iter_mut().zip(os.iter_mut()).zip(gs.iter()) {
            broke |= bond_law(laws, b, g, dt, o);
        }
    }
    broke
}

/// Record kernel for given kinematics: the record's law (if live) and the frictional contact
/// where it acts beside it; writes the output, returns true if a bond broke in this step.
#[inline(always)]
pub(crate) fn bond_law(
    laws: &Laws,
    b: &mut PairRecord,
    g: &PairGeom,
    dt: f64,
    out: &mut PairOut,
) -> bool {
    let g = *g;
    let mut f = Vec3::zeros();
    let mut m = Vec3::zeros();
    let mut broke = false;
    let contact_acts = laws.contact_beside(b);
    if b.intact {
        let (fb, mb, mode) = laws.update(b, &g, dt);
        if let Some(mode) = mode {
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The frictionless kernel against the full law (geometry, LinearContact::force, output)
    /// on random touching and far pairs with random velocities and a random shear history:
    /// equal outputs, bit for bit wherever a component is not zero (a zero may differ only
    /// in its sign, which the per-ball sums cannot see).
    #[test]
    fn frictionless_kernel_matches_the_full_law() {
        let mut p = crate::params::MicroParams::paper_table4();
        p.friction = 0.0;
        let laws = Laws::from_params(&p);
        assert!(laws.contact.frictionless());
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut balls = Balls::default();
        let v = |rng: &mut ChaCha8Rng, s: f64| {
            Vec3::new(
                rng.gen_range(-s..s),
                rng.gen_range(-s..s),
                rng.gen_range(-s..s),
            )
        };
        for k in 0..400 {
            let r = 1e-3 * rng.gen_range(1.0..1.66);
            let x = if k % 2 == 0 {
                v(&mut rng, 0.05)
            } else {
                // Partner of the previous ball: touching or just apart.
                let d = (r + balls.radius[k - 1]) * rng.gen_range(0.97..1.02);
                balls.pos[k - 1] + v(&mut rng, 1.0).normalize() * d
            };
            balls.push(x, r, 1e-5, 1e-11, k as u32);
            balls.vel[k] = v(&mut rng, 0.1);
            balls.angvel[k] = v(&mut rng, 50.0);
        }
        let dt = 1e-7;
        let mut touching = 0;
        for k in (0..400).step_by(2) {
            let history = ContactState {
                fs: v(&mut rng, 1.0),
                mr: Vec3::zeros(),
            };
            let mut full = Pair {
                i: k as u32,
                j: k as u32 + 1,
                contact: history,
            };
            let mut fast = full;
            let (i, j) = (k, k + 1);
            let dx = balls.pos[j] - balls.pos[i];
            let want =
                if LinearContact::touching(dx.norm_squared(), balls.radius[i] + balls.radius[j]) {
                    touching += 1;
                    let g = geom(&balls, i, j, dt);
                    let (f, m) = laws.contact.force(&g, &mut full.contact, dt);
                    output(&g, f, m)
                } else {
                    PairOut::default()
                };
            let got = pair_kernel(&laws, &balls, &mut fast, dt);
            let comps = |o: &PairOut| [o.f2, o.t[0], o.t[1]].map(|v| [v.x, v.y, v.z]);
            for (a, b) in comps(&want)
                .iter()
                .flatten()
                .zip(comps(&got).iter().flatten())
            {
                assert!(
                    a == b && (*a == 0.0 || a.to_bits() == b.to_bits()),
                    "{a} vs {b}"
                );
            }
            assert_eq!(fast.contact, ContactState::default());
        }
        assert!(touching > 50 && touching < 200, "{touching} touching pairs");
    }
}

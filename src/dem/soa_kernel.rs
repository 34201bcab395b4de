//! Vectorisable kernel for a block of intact parallel bonds: the bonds' state and kinematics
//! are copied into structure-of-arrays scratch, the laws run as one branch-free loop over
//! the block (the compiler turns it into SIMD), and the results are copied back.
//! Same formulas as parallel_bond.rs and linear_contact.rs; used when no rolling resistance.

use super::balls::Balls;
use super::crack::CrackMode;
use super::laws::linear_contact::ContactState;
use super::laws::Laws;
use super::pair_out::{PairOut, BLOCK};
use super::pair_record::PairRecord;
#[cfg(target_arch = "x86_64")]
use super::transpose::{load_transposed, load_transposed4, store_transposed, store_transposed4};
use super::Vec3;

/// Can `soa_bond_block` handle these bonds? (records whose law declares this kernel, i.e.
/// intact parallel bonds; no rolling resistance)
#[inline]
pub(crate) fn eligible(laws: &Laws, bonds: &[PairRecord]) -> bool {
    laws.contact.rolling == 0.0 && bonds.iter().all(|b| laws.vectorised(b))
}

/// Scratch of `soa_bond_block`: one array per scalar, `BLOCK` lanes.
pub(crate) struct Lanes([[f64; BLOCK]; NF]);

impl Lanes {
    pub(crate) fn new() -> Lanes {
        Lanes([[0.0; BLOCK]; NF])
    }
}

// Inputs: centre offset x2 − x1, velocity difference v2 − v1, both spins, both radii; bond
// d0, R̄, strengths, shear force, twist, bending, contact shear force. Outputs: normal
// force, overlap, failure mode, force on j and torques (shear and moments updated in place).
const DXX: usize = 0;
const DXY: usize = 1;
const DXZ: usize = 2;
const DVX: usize = 3;
const DVY: usize = 4;
const DVZ: usize = 5;
const W1X: usize = 6;
const W1Y: usize = 7;
const W1Z: usize = 8;
const W2X: usize = 9;
const W2Y: usize = 10;
const W2Z: usize = 11;
const R1: usize = 12;
const R2: usize = 13;
const OV: usize = 14;
const D0: usize = 15;
const RB: usize = 16;
const SIG: usize = 17;
const TAU: usize = 18;
const FSX: usize = 19;
const FSY: usize = 20;
const FSZ: usize = 21;
const MT: usize = 22;
const MBX: usize = 23;
const MBY: usize = 24;
const MBZ: usize = 25;
const CFX: usize = 26;
const CFY: usize = 27;
const CFZ: usize = 28;
const FN: usize = 29;
const F2X: usize = 30;
const F2Y: usize = 31;
const F2Z: usize = 32;
const T1X: usize = 33;
const T1Y: usize = 34;
const T1Z: usize = 35;
const T2X: usize = 36;
const T2Y: usize = 37;
const T2Z: usize = 38;
/// Failure flag: 0 intact, 1 tension, 2 shear.
const MODE: usize = 39;
/// Sink of the record fields that `load_transposed` reads past or between the inputs.
const JUNK: usize = 40;
const NF: usize = 41;

/// Rotate (x, y, z) into the current tangent plane as `to_tangent_plane` does.
#[inline(always)]
fn tangent(n: [f64; 3], v: [f64; 3], spin: f64) -> [f64; 3] {
    let d = n[0] * v[0] + n[1] * v[1] + n[2] * v[2];
    let p = [v[0] - n[0] * d, v[1] - n[1] * d, v[2] - n[2] * d];
    let c = 1.0 - 0.5 * spin * spin;
    let q = [
        n[1] * p[2] - n[2] * p[1],
        n[2] * p[0] - n[0] * p[2],
        n[0] * p[1] - n[1] * p[0],
    ];
    [
        p[0] * c + q[0] * spin,
        p[1] * c + q[1] * spin,
        p[2] * c + q[2] * spin,
    ]
}

/// Bond and contact laws over a block of at most `BLOCK` intact parallel bonds; writes the
/// outputs, updates the bonds, returns true if one broke.
#[inline(always)]
pub(crate) fn soa_bond_block<const GROUP: usize>(
    laws: &Laws,
    balls: &Balls,
    bonds: &mut [PairRecord],
    out: &mut [PairOut],
    dt: f64,
    s: &mut Lanes,
) -> bool {
    debug_assert!(bonds.len() <= BLOCK && out.len() == bonds.len());
    let n = bonds.len();
    soa_lanes::<GROUP>(laws, balls, bonds, out, n, |k| k, dt, s)
}

/// The same for the intact parallel bonds `idx` of a block that also holds records of laws
/// without a vector kernel (gapped contacts, flat joints); the caller runs those.
#[inline(always)]
pub(crate) fn soa_bond_subset(
    laws: &Laws,
    balls: &Balls,
    bonds: &mut [PairRecord],
    out: &mut [PairOut],
    idx: &[u8],
    dt: f64,
    s: &mut Lanes,
) -> bool {
    debug_assert!(idx.len() <= BLOCK && out.len() == bonds.len());
    soa_lanes::<0>(
        laws,
        balls,
        bonds,
        out,
        idx.len(),
        |k| idx[k] as usize,
        dt,
        s,
    )
}

/// The first and the last four of eight lanes (the runs of the four-wide transposes).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
const fn halves(r: [usize; 8]) -> [[usize; 4]; 2] {
    [[r[0], r[1], r[2], r[3]], [r[4], r[5], r[6], r[7]]]
}

/// Lanes `rows` of the GROUP records from `k0` on receive each record's run of eight f64 at
/// `src`: one 8×8 transpose (GROUP 8) or two 4×4 ones over its halves (GROUP 4).
///
/// # Safety
/// GROUP 8 needs AVX-512F, 4 needs AVX2; `src + q·stride` is valid for eight f64 reads for
/// q < GROUP.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn load_run<const GROUP: usize>(
    a: &mut [[f64; BLOCK]; NF],
    rows: [usize; 8],
    k0: usize,
    src: *const f64,
    stride: usize,
) {
    if GROUP == 8 {
        load_transposed(a, rows, k0, src, stride);
    } else {
        for (q, half) in halves(rows).into_iter().enumerate() {
            load_transposed4(a, half, k0, src.add(4 * q), stride);
        }
    }
}

/// The inverse of `load_run`: each record's run of eight f64 at `dst` receives lanes `rows`.
///
/// # Safety
/// As `load_run`, for writes.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn store_run<const GROUP: usize>(
    a: &[[f64; BLOCK]; NF],
    rows: [usize; 8],
    k0: usize,
    dst: *mut f64,
    stride: usize,
) {
    if GROUP == 8 {
        store_transposed(a, rows, k0, dst, stride);
    } else {
        for (q, half) in halves(rows).into_iter().enumerate() {
            store_transposed4(a, half, k0, dst.add(4 * q), stride);
        }
    }
}

/// Lanes that `store_transposed` moves into a bond record: `fn_n`, `fs_n`, `mt_nm`, `mb_nm`.
const BOND_FORCES: [usize; 8] = [FN, FSX, FSY, FSZ, MT, MBX, MBY, MBZ];
/// Lanes of the first eight components of a `PairOut` (`f2`, `t[0]`, `t[1].x`, `t[1].y`).
const OUT_FIRST8: [usize; 8] = [F2X, F2Y, F2Z, T1X, T1Y, T1Z, T2X, T2Y];

/// Lanes that `load_transposed` fills from the eight f64 of a record that start at
/// `radius_m` (`radius_m`, `d0_m`, `fn_n`, `fs_n`, `mt_nm`, `mb_nm.x`) and at `mb_nm.y`
/// (`mb_nm.y`, `mb_nm.z`, the strengths, `contact.fs`, `contact.mr.x`); inputs the laws do
/// not read go to JUNK.
const BOND_IN_LO: [usize; 8] = [RB, D0, JUNK, FSX, FSY, FSZ, MT, MBX];
const BOND_IN_HI: [usize; 8] = [MBY, MBZ, SIG, TAU, CFX, CFY, CFZ, JUNK];

// The transposed loads and stores move runs of eight f64 from `radius_m`, `mb_nm.y`, `fn_n`
// and `f2.x`: the fields must be contiguous and in this order.
const _: () = {
    use std::mem::offset_of;
    let f = offset_of!(PairRecord, fn_n);
    assert!(offset_of!(PairRecord, radius_m) == f - 16 && offset_of!(PairRecord, d0_m) == f - 8);
    assert!(offset_of!(PairRecord, fs_n) == f + 8 && offset_of!(PairRecord, mt_nm) == f + 32);
    assert!(offset_of!(PairRecord, mb_nm) == f + 40 && std::mem::size_of::<Vec3>() == 24);
    assert!(offset_of!(PairRecord, tensile_strength_pa) == f + 64);
    assert!(offset_of!(PairRecord, shear_strength_pa) == f + 72);
    assert!(offset_of!(PairRecord, contact) == f + 80 && offset_of!(ContactState, fs) == 0);
    assert!(offset_of!(ContactState, mr) == 24);
    assert!(offset_of!(PairOut, f2) == 0 && offset_of!(PairOut, t) == 24);
    // repr(C) kept the record at its size before the layout was fixed (memory per ball).
    assert!(std::mem::size_of::<PairRecord>() <= 168);
};

/// The next block's record `k` brought towards the cache while this block is gathered:
/// the records are read in order, but the hardware prefetcher follows their 168-byte
/// stride too late (measured: a fifth of the bond pass waited on the first touch).
#[inline(always)]
fn prefetch_next_block(bonds: &[PairRecord], k: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let p = bonds.as_ptr().wrapping_add(BLOCK + k) as *const i8;
        let last = std::mem::size_of::<PairRecord>() - 1;
        // SAFETY: a prefetch never faults, whatever the address (past the end is harmless).
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(p);
            _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64));
            _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(128));
            _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(last));
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (bonds, k);
}

/// Lane k holds bond `at(k)`, for k < n. `GROUP` lanes at a time move through register
/// transposes: 8 where the caller is compiled for AVX-512F, 4 for AVX2, 0 for none (scalar
/// copies only); with GROUP > 0 `at` must be the identity.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn soa_lanes<const GROUP: usize>(
    laws: &Laws,
    balls: &Balls,
    bonds: &mut [PairRecord],
    out: &mut [PairOut],
    n: usize,
    at: impl Fn(usize) -> usize,
    dt: f64,
    s: &mut Lanes,
) -> bool {
    let lc = laws.contact;
    let pb = laws.parallel;
    // Lanes past bonds.len() hold stale values of an earlier block: computed, never stored.
    let a = &mut s.0;
    // The ball arrays cut to one length, so that the one check of i and j below lets the
    // compiler drop the eight bounds checks of the loads (a sixth of the gather's work).
    let nb = balls.len();
    let (pos, vel, angvel, radius) = (
        &balls.pos[..nb],
        &balls.vel[..nb],
        &balls.angvel[..nb],
        &balls.radius[..nb],
    );
    // Gather: the balls' state and the bond's, copied in; the kinematics are computed in
    // the vector loop below.
    let wide = if GROUP > 0 { n - n % GROUP } else { 0 };
    #[cfg(target_arch = "x86_64")]
    for k0 in (0..wide).step_by(GROUP.max(1)) {
        // The pointers come from the slice of the group's records, so they may reach all of
        // them; the field offsets are added to it.
        let r = bonds[k0..k0 + GROUP].as_ptr() as *const u8;
        let lo = std::mem::offset_of!(PairRecord, radius_m);
        let hi = std::mem::offset_of!(PairRecord, mb_nm) + 8;
        let s = std::mem::size_of::<PairRecord>();
        // SAFETY: GROUP 8 is only set by callers compiled for AVX-512F, 4 by those compiled
        // for AVX2; each source is eight contiguous f64 of one of the records k0..k0 + GROUP
        // (repr(C), offsets checked above).
        unsafe {
            load_run::<GROUP>(a, BOND_IN_LO, k0, r.add(lo) as *const f64, s);
            load_run::<GROUP>(a, BOND_IN_HI, k0, r.add(hi) as *const f64, s);
        }
    }
    for k in 0..n {
        prefetch_next_block(bonds, k);
        let b = &bonds[at(k)];
        let (i, j) = (b.i as usize, b.j as usize);
        assert!(i < nb && j < nb, "bond ({i}, {j}) past the {nb} balls");
        let dx = pos[j] - pos[i];
        let dv = vel[j] - vel[i];
        let (w1, w2) = (angvel[i], angvel[j]);
        a[DXX][k] = dx.x;
        a[DXY][k] = dx.y;
        a[DXZ][k] = dx.z;
        a[DVX][k] = dv.x;
        a[DVY][k] = dv.y;
        a[DVZ][k] = dv.z;
        a[W1X][k] = w1.x;
        a[W1Y][k] = w1.y;
        a[W1Z][k] = w1.z;
        a[W2X][k] = w2.x;
        a[W2Y][k] = w2.y;
        a[W2Z][k] = w2.z;
        a[R1][k] = radius[i];
        a[R2][k] = radius[j];
        if k < wide {
            continue;
        }
        a[D0][k] = b.d0_m;
        a[RB][k] = b.radius_m;
        a[SIG][k] = b.tensile_strength_pa;
        a[TAU][k] = b.shear_strength_pa;
        a[FSX][k] = b.fs_n.x;
        a[FSY][k] = b.fs_n.y;
        a[FSZ][k] = b.fs_n.z;
        a[MT][k] = b.mt_nm;
        a[MBX][k] = b.mb_nm.x;
        a[MBY][k] = b.mb_nm.y;
        a[MBZ][k] = b.mb_nm.z;
        a[CFX][k] = b.contact.fs.x;
        a[CFY][k] = b.contact.fs.y;
        a[CFZ][k] = b.contact.fs.z;
    }
    // Laws: one branch-free pass over all lanes (unused lanes compute harmless garbage).
    let pi = std::f64::consts::PI;
    for k in 0..BLOCK {
        // Kinematics (PairGeom::new).
        let dx = [a[DXX][k], a[DXY][k], a[DXZ][k]];
        let (r1, r2) = (a[R1][k], a[R2][k]);
        let w1 = [a[W1X][k], a[W1Y][k], a[W1Z][k]];
        let w2 = [a[W2X][k], a[W2Y][k], a[W2Z][k]];
        let d = (dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]).sqrt();
        let inv = 1.0 / d;
        let n = if d > 0.0 {
            [dx[0] * inv, dx[1] * inv, dx[2] * inv]
        } else {
            [1.0, 0.0, 0.0]
        };
        let overlap = r1 + r2 - d;
        let l1 = r1 - 0.5 * overlap;
        let l2 = r2 - 0.5 * overlap;
        let arm = [
            w1[0] * l1 + w2[0] * l2,
            w1[1] * l1 + w2[1] * l2,
            w1[2] * l1 + w2[2] * l2,
        ];
        let vrel = [
            a[DVX][k] - (arm[1] * n[2] - arm[2] * n[1]),
            a[DVY][k] - (arm[2] * n[0] - arm[0] * n[2]),
            a[DVZ][k] - (arm[0] * n[1] - arm[1] * n[0]),
        ];
        let vn = n[0] * vrel[0] + n[1] * vrel[1] + n[2] * vrel[2];
        let vs = [
            vrel[0] - n[0] * vn,
            vrel[1] - n[1] * vn,
            vrel[2] - n[2] * vn,
        ];
        let dth = [
            (w2[0] - w1[0]) * dt,
            (w2[1] - w1[1]) * dt,
            (w2[2] - w1[2]) * dt,
        ];
        let spin =
            0.5 * ((w1[0] + w2[0]) * n[0] + (w1[1] + w2[1]) * n[1] + (w1[2] + w2[2]) * n[2]) * dt;
        let rsum = r1 + r2;
        a[OV][k] = overlap;
        // Parallel bond (ParallelBondLaw::update).
        let kn = pb.modulus_pa / rsum;
        let ks = kn * pb.inv_stiffness_ratio;
        let rb = a[RB][k];
        let r2 = rb * rb;
        let area = pi * r2;
        let inertia = 0.25 * area * r2;
        let polar = 2.0 * inertia;
        let fnb = kn * area * (a[D0][k] - d);
        let t = tangent(n, [a[FSX][k], a[FSY][k], a[FSZ][k]], spin);
        let ksa = ks * area * dt;
        let fs = [t[0] - vs[0] * ksa, t[1] - vs[1] * ksa, t[2] - vs[2] * ksa];
        let dtn = n[0] * dth[0] + n[1] * dth[1] + n[2] * dth[2];
        let mt = a[MT][k] - ks * polar * dtn;
        let dts = [
            dth[0] - n[0] * dtn,
            dth[1] - n[1] * dtn,
            dth[2] - n[2] * dtn,
        ];
        let t = tangent(n, [a[MBX][k], a[MBY][k], a[MBZ][k]], spin);
        let kni = kn * inertia;
        let mb = [
            t[0] - dts[0] * kni,
            t[1] - dts[1] * kni,
            t[2] - dts[2] * kni,
        ];
        // Failure (parallel_bond::failure_mode, same expressions).
        let fi = 0.25 * pi * r2 * r2;
        let rhs = a[SIG][k] * fi + fnb * 0.25 * r2;
        let mb2 = mb[0] * mb[0] + mb[1] * mb[1] + mb[2] * mb[2];
        let tension = (rhs <= 0.0) | (mb2 * r2 >= rhs * rhs);
        let rhs = a[TAU][k] * 2.0 * fi - mt.abs() * rb;
        let fs2 = fs[0] * fs[0] + fs[1] * fs[1] + fs[2] * fs[2];
        let shear = (rhs <= 0.0) | (fs2 * (0.25 * r2 * r2) >= rhs * rhs);
        let broke = tension | shear;
        let keep = if broke { 0.0 } else { 1.0 };
        let fnb = fnb * keep;
        let fs = [fs[0] * keep, fs[1] * keep, fs[2] * keep];
        let mt = mt * keep;
        let mb = [mb[0] * keep, mb[1] * keep, mb[2] * keep];
        a[MODE][k] = if tension {
            1.0
        } else if shear {
            2.0
        } else {
            0.0
        };
        a[FN][k] = fnb;
        a[FSX][k] = fs[0];
        a[FSY][k] = fs[1];
        a[FSZ][k] = fs[2];
        a[MT][k] = mt;
        a[MBX][k] = mb[0];
        a[MBY][k] = mb[1];
        a[MBZ][k] = mb[2];
        // Frictional contact beside the bond (LinearContact::force), only while touching.
        let ov = overlap;
        let touch = ov > 0.0;
        let rt = 0.5 * rsum;
        let knc = 4.0 * lc.modulus_pa * rt;
        let ksc = knc / lc.stiffness_ratio;
        let fnc = knc * ov;
        let t = tangent(n, [a[CFX][k], a[CFY][k], a[CFZ][k]], spin);
        let ksdt = ksc * dt;
        let cf = [
            t[0] - vs[0] * ksdt,
            t[1] - vs[1] * ksdt,
            t[2] - vs[2] * ksdt,
        ];
        let limit = lc.friction * fnc;
        let c2 = cf[0] * cf[0] + cf[1] * cf[1] + cf[2] * cf[2];
        let scale = if c2 > limit * limit {
            limit / c2.sqrt()
        } else {
            1.0
        };
        let on = if touch { 1.0 } else { 0.0 };
        let cf = [cf[0] * scale * on, cf[1] * scale * on, cf[2] * scale * on];
        let fnc = fnc * on;
        a[CFX][k] = cf[0];
        a[CFY][k] = cf[1];
        a[CFZ][k] = cf[2];
        // Output (interaction::output): force on j, torques on i and j.
        let f = [
            n[0] * fnb + fs[0] + (n[0] * fnc + cf[0]),
            n[1] * fnb + fs[1] + (n[1] * fnc + cf[1]),
            n[2] * fnb + fs[2] + (n[2] * fnc + cf[2]),
        ];
        let m = [n[0] * mt + mb[0], n[1] * mt + mb[1], n[2] * mt + mb[2]];
        let c = [
            n[1] * f[2] - n[2] * f[1],
            n[2] * f[0] - n[0] * f[2],
            n[0] * f[1] - n[1] * f[0],
        ];
        a[F2X][k] = f[0];
        a[F2Y][k] = f[1];
        a[F2Z][k] = f[2];
        a[T1X][k] = c[0] * -l1 - m[0];
        a[T1Y][k] = c[1] * -l1 - m[1];
        a[T1Z][k] = c[2] * -l1 - m[2];
        a[T2X][k] = c[0] * -l2 + m[0];
        a[T2Y][k] = c[1] * -l2 + m[1];
        a[T2Z][k] = c[2] * -l2 + m[2];
    }
    // Scatter back. GROUP lanes at a time, the bond's eight contiguous forces and moments
    // and the output's first eight components leave through register transposes; the
    // compiler's own version of this loop used gathers, which cost more than the laws, and
    // the scalar copies were a sixth of the AVX2 bond pass (the same values land in the
    // same places either way).
    #[cfg(target_arch = "x86_64")]
    for k0 in (0..wide).step_by(GROUP.max(1)) {
        let bs = bonds[k0..k0 + GROUP].as_mut_ptr() as *mut u8;
        let os = out[k0..k0 + GROUP].as_mut_ptr() as *mut f64;
        let (sb, so) = (
            std::mem::size_of::<PairRecord>(),
            std::mem::size_of::<PairOut>(),
        );
        // SAFETY: GROUP 8 is only set by callers compiled for AVX-512F, 4 by those compiled
        // for AVX2; each destination is eight contiguous f64 of one of these records,
        // reached from the slice of all of them (the repr(C) layouts of PairRecord and PairOut,
        // checked at compile time; f2.x is PairOut's first field).
        unsafe {
            let b0 = bs.add(std::mem::offset_of!(PairRecord, fn_n)) as *mut f64;
            store_run::<GROUP>(a, BOND_FORCES, k0, b0, sb);
            store_run::<GROUP>(a, OUT_FIRST8, k0, os, so);
        }
    }
    let mut broke = false;
    for k in 0..n {
        let m = at(k);
        let (b, o) = (&mut bonds[m], &mut out[m]);
        if k >= wide {
            b.fn_n = a[FN][k];
            b.fs_n = Vec3::new(a[FSX][k], a[FSY][k], a[FSZ][k]);
            b.mt_nm = a[MT][k];
            b.mb_nm = Vec3::new(a[MBX][k], a[MBY][k], a[MBZ][k]);
            o.f2 = Vec3::new(a[F2X][k], a[F2Y][k], a[F2Z][k]);
            o.t[0] = Vec3::new(a[T1X][k], a[T1Y][k], a[T1Z][k]);
            o.t[1].x = a[T2X][k];
            o.t[1].y = a[T2Y][k];
        }
        o.t[1].z = a[T2Z][k];
        b.contact.fs = Vec3::new(a[CFX][k], a[CFY][k], a[CFZ][k]);
        // Rolling moment cleared once apart. Without rolling resistance (this kernel's
        // condition) it is all-zero bits already, so the branch on that is all but never
        // taken; a branch on apart mispredicts (touching and apart bonds interleave), and the
        // compiler turned a bit mask into a masked store, slow on AMD (measured: 8 % of the
        // bond pass). Same bits either way (all-zero bits are +0.0, as Vec3::zeros()).
        let mr = &mut b.contact.mr;
        if (mr.x.to_bits() | mr.y.to_bits() | mr.z.to_bits()) != 0 && a[OV][k] <= 0.0 {
            *mr = Vec3::zeros();
        }
        let mode = a[MODE][k];
        if mode != 0.0 {
            b.intact = false;
            b.just_broke = Some(if mode == 1.0 {
                CrackMode::Tension
            } else {
                CrackMode::Shear
            });
            broke = true;
        }
    }
    broke
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::interaction::{bond_law, geom};
    use crate::dem::laws::linear_contact::ContactState;
    use crate::dem::laws::LawKind;
    use crate::params::MicroParams;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (a.abs() + b.abs()) + 1e-300
    }

    fn close3(a: &Vec3, b: &Vec3) -> bool {
        let s = a.norm() + b.norm();
        (a - b).norm() <= 1e-12 * s + 1e-300
    }

    /// The vector kernel and the scalar laws agree on random bonds: overlapping and gapped,
    /// slipping, intact and breaking in either mode.
    #[test]
    fn vector_kernel_matches_scalar_laws() {
        let p = MicroParams::default();
        let laws = Laws::from_params(&p);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut balls = Balls::default();
        // Whole blocks and a partial one (the scalar tail), as many bonds as with 64-bond blocks.
        let n = 8 * BLOCK + 10;
        let mut bonds = Vec::new();
        for k in 0..n {
            let r1 = 1e-3 * rng.gen_range(0.8..1.2);
            let r2 = 1e-3 * rng.gen_range(0.8..1.2);
            let dir = Vec3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            )
            .normalize();
            let d = (r1 + r2) * rng.gen_range(0.97..1.05);
            let x1 = Vec3::new(k as f64 * 0.01, 0.0, 0.0);
            let rv = |rng: &mut ChaCha8Rng, s: f64| {
                Vec3::new(
                    rng.gen_range(-s..s),
                    rng.gen_range(-s..s),
                    rng.gen_range(-s..s),
                )
            };
            for (x, r) in [(x1, r1), (x1 + dir * d, r2)] {
                let m = 1e-5;
                balls.push(x, r, m, 0.4 * m * r * r, balls.len() as u32);
                let last = balls.len() - 1;
                balls.vel[last] = rv(&mut rng, 0.1);
                balls.angvel[last] = rv(&mut rng, 50.0);
            }
            let (i, j) = (2 * k as u32, 2 * k as u32 + 1);
            // Strengths from very weak (breaks now) to strong.
            let s = 10f64.powf(rng.gen_range(2.0..8.0));
            let contact = ContactState {
                fs: rv(&mut rng, 50.0),
                mr: Vec3::zeros(),
            };
            let mut b = PairRecord::new(
                i,
                j,
                LawKind::Parallel,
                0.5 * r1.min(r2),
                (r1 + r2) * rng.gen_range(0.98..1.02),
                s,
                s * rng.gen_range(0.5..2.0),
                contact,
            );
            b.fs_n = rv(&mut rng, 20.0);
            b.mt_nm = rng.gen_range(-1e-3..1e-3);
            b.mb_nm = rv(&mut rng, 1e-3);
            bonds.push(b);
        }
        let dt = 1e-6;
        let mut a = bonds.clone();
        let mut b = bonds.clone();
        let mut oa = vec![PairOut::default(); n];
        let mut ob = vec![PairOut::default(); n];
        let mut lanes = Lanes::new();
        for (bs, os) in a.chunks_mut(BLOCK).zip(oa.chunks_mut(BLOCK)) {
            assert!(eligible(&laws, bs));
            soa_bond_block::<0>(&laws, &balls, bs, os, dt, &mut lanes);
        }
        // The dispatching entry (on an AVX-512F or AVX2 CPU: the transposed loads and stores,
        // for full groups of eight or four and the scalar tail of the last block) gives the
        // same bits.
        let mut w = bonds.clone();
        let mut ow = vec![PairOut::default(); n];
        crate::dem::interaction::bond_block(&laws, &balls, &mut w, &mut ow, dt);
        assert_eq!(format!("{w:?}"), format!("{a:?}"), "bits of the records");
        let bits = |o: &[PairOut]| {
            o.iter()
                .flat_map(|o| [o.f2, o.t[0], o.t[1]])
                .flat_map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&ow), bits(&oa));
        for (bd, o) in b.iter_mut().zip(ob.iter_mut()) {
            let g = geom(&balls, bd.i as usize, bd.j as usize, dt);
            bond_law(&laws, bd, &g, dt, o);
        }
        let broken = a.iter().filter(|x| !x.intact).count();
        assert!(
            broken > 5 && broken < n - 5,
            "{broken} of {n} broke: need both kinds"
        );
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.intact, y.intact);
            assert_eq!(x.just_broke, y.just_broke);
            assert!(close(x.fn_n, y.fn_n) && close(x.mt_nm, y.mt_nm));
            assert!(close3(&x.fs_n, &y.fs_n) && close3(&x.mb_nm, &y.mb_nm));
            assert!(close3(&x.contact.fs, &y.contact.fs) && x.contact.mr == y.contact.mr);
        }
        for (x, y) in oa.iter().zip(&ob) {
            assert!(close3(&x.f2, &y.f2) && close3(&x.t[0], &y.t[0]) && close3(&x.t[1], &y.t[1]));
        }
        // Blocks that mix in records of a law without a vector kernel (every third one a
        // gapped contact): the parallel bonds through `soa_bond_subset`, the same results.
        let mut mixed = bonds.clone();
        for b in mixed.iter_mut().step_by(3) {
            b.kind = LawKind::Gapped;
        }
        let mut a = mixed.clone();
        let mut b = mixed;
        crate::dem::interaction::bond_block(&laws, &balls, &mut a, &mut oa, dt);
        for (bd, o) in b.iter_mut().zip(ob.iter_mut()) {
            let g = geom(&balls, bd.i as usize, bd.j as usize, dt);
            bond_law(&laws, bd, &g, dt, o);
        }
        assert!(a.iter().filter(|x| !x.intact).count() > 5);
        assert_eq!(
            a.iter().filter(|x| x.kind == LawKind::Gapped).count(),
            n.div_ceil(3)
        );
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.intact, y.intact);
            assert!(close(x.fn_n, y.fn_n) && close3(&x.fs_n, &y.fs_n));
            assert!(close3(&x.contact.fs, &y.contact.fs));
        }
        for (x, y) in oa.iter().zip(&ob) {
            assert!(close3(&x.f2, &y.f2) && close3(&x.t[0], &y.t[0]) && close3(&x.t[1], &y.t[1]));
        }
    }
}

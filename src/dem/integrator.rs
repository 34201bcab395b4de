//! Central-difference integrator with local non-viscous damping: per ball, sum the
//! interaction outputs in the ball's fixed adjacency order, add wall forces, reduce each
//! component by α·|F| against the velocity, and advance velocity and position.

use rayon::prelude::*;

use super::adjacency::Adjacency;
use super::balls::Balls;
use super::pair_out::PairOut;
use super::spin_free::{I_SLOTS, J_SLOTS, LIST, NOT_SPLIT};
use super::Vec3;

/// f − α·|f|·sign(v) per component, sign(0) = 0. The sign is built from comparisons, not
/// branches: velocity signs are random across balls and would defeat branch prediction.
#[inline(always)]
fn damp(f: &Vec3, v: &Vec3, alpha: f64) -> Vec3 {
    if alpha == 0.0 {
        return *f;
    }
    let c = |f: f64, v: f64| {
        let s = (v > 0.0) as u8 as f64 - (v < 0.0) as u8 as f64;
        f - alpha * f.abs() * s
    };
    Vec3::new(c(f.x, v.x), c(f.y, v.y), c(f.z, v.z))
}

/// Balls per parallel work item of the gather.
const CHUNK: usize = 256;

/// The last step's interaction outputs, as the integrator reads them.
#[derive(Clone, Copy)]
pub enum Forces<'a> {
    /// Every interaction's force and torques (`World::out`).
    Spinning(&'a [PairOut]),
    /// Forces alone, of a world where nothing spins (`spin_free::SpinFreePairs`): torques
    /// and angular velocities stay as they are (`World` zeroes the torques when it starts
    /// to step spin-free; one store stream less per ball).
    SpinFree {
        force: &'a [[f64; 4]],
        /// `spin_free::SpinFreePairs::lists`: each ball's records' offsets, split by side.
        lists: &'a [u32],
    },
}

/// Gather forces, damp, integrate; returns the largest squared displacement since
/// `pos_at_build` (for the Verlet rebuild test).
pub fn gather_and_integrate(
    balls: &mut Balls,
    adj: &Adjacency,
    forces: Forces,
    fwall: &[Vec3],
    pos_at_build: &[Vec3],
    alpha: f64,
    dt: f64,
) -> f64 {
    let Balls {
        pos,
        vel,
        angvel,
        force,
        torque,
        mass,
        inertia,
        ..
    } = balls;
    (
        pos.par_chunks_mut(CHUNK),
        vel.par_chunks_mut(CHUNK),
        angvel.par_chunks_mut(CHUNK),
        force.par_chunks_mut(CHUNK),
        torque.par_chunks_mut(CHUNK),
    )
        .into_par_iter()
        .enumerate()
        .map(|(c, (x, v, w, f, t))| {
            let s = Slab {
                b0: c * CHUNK,
                x,
                v,
                w,
                f,
                t,
            };
            let k = Kin {
                fwall,
                pos_at_build,
                mass,
                inertia,
                alpha,
                dt,
            };
            integrate_slab(s, adj, forces, &k)
        })
        .reduce(|| 0.0, f64::max)
}

/// The per-ball arrays of one chunk of balls, starting at ball `b0`.
struct Slab<'a> {
    b0: usize,
    x: &'a mut [Vec3],
    v: &'a mut [Vec3],
    w: &'a mut [Vec3],
    f: &'a mut [Vec3],
    t: &'a mut [Vec3],
}

/// What the integration reads besides the slab and the interaction outputs.
struct Kin<'a> {
    fwall: &'a [Vec3],
    pos_at_build: &'a [Vec3],
    mass: &'a [f64],
    inertia: &'a [f64],
    alpha: f64,
    dt: f64,
}

fn integrate_slab(s: Slab, adj: &Adjacency, forces: Forces, k: &Kin) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above). Same IEEE operations, no fusing:
        // bit-identical to the baseline build.
        return unsafe { integrate_slab_avx2(s, adj, forces, k) };
    }
    match forces {
        Forces::Spinning(out) => integrate_slab_any(s, k, true, |b, f0| gather(adj.of(b), out, f0)),
        Forces::SpinFree { force, .. } => integrate_slab_any(s, k, false, |b, f0| {
            (gather_forces(adj.of(b), force, f0), Vec3::zeros())
        }),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_slab_avx2(s: Slab, adj: &Adjacency, forces: Forces, k: &Kin) -> f64 {
    // SAFETY (all gathers): this function runs only on CPUs with AVX2, and the adjacency
    // and the split lists index the outputs they were built with.
    match forces {
        Forces::Spinning(out) => integrate_slab_any(s, k, true, |b, f0| unsafe {
            gather_avx2(adj.of(b), out, f0)
        }),
        Forces::SpinFree { force, lists } => integrate_slab_any(s, k, false, |b, f0| {
            // A fixed-size array: once inlined, straight-line code (no loop end per ball).
            let split: &[u32; LIST] = lists[LIST * b..LIST * (b + 1)].try_into().unwrap();
            let f = if split[0] != NOT_SPLIT {
                unsafe { gather_split_avx2(split, force, f0) }
            } else {
                unsafe { gather_forces_avx2(adj.of(b), force, f0) }
            };
            (f, Vec3::zeros())
        }),
    }
}

/// A ball's force and torque: its wall force plus ±f2 and t[side] over its entries, in
/// their order. Branch-free: the side bit picks the torque slot and the force sign (±1 is
/// exact, so fs + (−1)·f2 equals fs − f2 bit for bit).
#[inline(always)]
fn gather(entries: &[u32], out: &[PairOut], f0: Vec3) -> (Vec3, Vec3) {
    let (mut fs, mut ts) = (f0, Vec3::zeros());
    for &e in entries {
        let o = &out[(e >> 1) as usize];
        let side = (e & 1) as usize;
        fs += o.f2 * (2.0 * side as f64 - 1.0);
        ts += o.t[side];
    }
    (fs, ts)
}

/// The force part of `gather` over spin-free forces.
#[inline(always)]
fn gather_forces(entries: &[u32], force: &[[f64; 4]], f0: Vec3) -> Vec3 {
    let mut fs = f0;
    for &e in entries {
        let f = &force[(e >> 1) as usize];
        fs += Vec3::new(f[0], f[1], f[2]) * (2.0 * (e & 1) as f64 - 1.0);
    }
    fs
}

/// `gather` with x, y, z in one AVX2 register (the fourth lane reads the next f64 of the
/// record and is dropped): one load, multiply and add per entry where the scalar loop has
/// three, the same operations lane by lane. A torque slot is read from the record's f64 3
/// (side 0) or 5 (side 1) and shifted into place, so no read leaves the record.
///
/// # Safety
/// The CPU has AVX2; every entry's interaction index is within `out`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn gather_avx2(entries: &[u32], out: &[PairOut], f0: Vec3) -> (Vec3, Vec3) {
    use std::arch::x86_64::*;
    const _: () = assert!(std::mem::size_of::<PairOut>() == 9 * 8);
    let base = out.as_ptr() as *const f64;
    let sign = [_mm256_set1_pd(-1.0), _mm256_set1_pd(1.0)];
    // As 32-bit lanes: side 0 keeps f64 lanes 0, 1, 2; side 1 moves 1, 2, 3 down to them.
    let shift = [
        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
        _mm256_setr_epi32(2, 3, 4, 5, 6, 7, 0, 1),
    ];
    let mut f = _mm256_setr_pd(f0.x, f0.y, f0.z, 0.0);
    let mut t = _mm256_setzero_pd();
    for &e in entries {
        debug_assert!(((e >> 1) as usize) < out.len());
        let rec = base.add(9 * (e >> 1) as usize);
        let side = (e & 1) as usize;
        f = _mm256_add_pd(f, _mm256_mul_pd(_mm256_loadu_pd(rec), sign[side]));
        let raw = _mm256_castpd_ps(_mm256_loadu_pd(rec.add(3 + 2 * side)));
        t = _mm256_add_pd(
            t,
            _mm256_castps_pd(_mm256_permutevar8x32_ps(raw, shift[side])),
        );
    }
    (lanes3(f), lanes3(t))
}

/// `gather_forces` four lanes wide.
///
/// # Safety
/// The CPU has AVX2; every entry's interaction index is within `force`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn gather_forces_avx2(entries: &[u32], force: &[[f64; 4]], f0: Vec3) -> Vec3 {
    use std::arch::x86_64::*;
    let base = force.as_ptr() as *const f64;
    let sign = [_mm256_set1_pd(-1.0), _mm256_set1_pd(1.0)];
    let mut f = _mm256_setr_pd(f0.x, f0.y, f0.z, 0.0);
    for &e in entries {
        debug_assert!(((e >> 1) as usize) < force.len());
        let rec = _mm256_loadu_pd(base.add(4 * (e >> 1) as usize));
        f = _mm256_add_pd(f, _mm256_mul_pd(rec, sign[(e & 1) as usize]));
    }
    lanes3(f)
}

/// `gather_forces` over a split list (`spin_free::SpinFreePairs::lists`): the j part's
/// records added, then the i part's subtracted (f − r is f + (−1)·r bit for bit), one load
/// and one addition per slot.
///
/// # Safety
/// The CPU has AVX2; every slot is the byte offset of a record within `force`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn gather_split_avx2(split: &[u32; LIST], force: &[[f64; 4]], f0: Vec3) -> Vec3 {
    use std::arch::x86_64::*;
    let base = force.as_ptr() as *const u8;
    let rec = |slot: u32| {
        debug_assert!((slot as usize) < std::mem::size_of_val(force));
        _mm256_loadu_pd(base.add(slot as usize) as *const f64)
    };
    let mut f = _mm256_setr_pd(f0.x, f0.y, f0.z, 0.0);
    for &slot in &split[..J_SLOTS] {
        f = _mm256_add_pd(f, rec(slot));
    }
    for &slot in &split[J_SLOTS..J_SLOTS + I_SLOTS] {
        f = _mm256_sub_pd(f, rec(slot));
    }
    lanes3(f)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn lanes3(v: std::arch::x86_64::__m256d) -> Vec3 {
    let mut a = [0.0f64; 4];
    // SAFETY: `a` holds four f64.
    unsafe { std::arch::x86_64::_mm256_storeu_pd(a.as_mut_ptr(), v) };
    Vec3::new(a[0], a[1], a[2])
}

#[inline(always)]
fn integrate_slab_any(
    s: Slab,
    k: &Kin,
    spin: bool,
    gather: impl Fn(usize, Vec3) -> (Vec3, Vec3),
) -> f64 {
    let mut max_d2 = 0.0f64;
    for q in 0..s.x.len() {
        let b = s.b0 + q;
        let (fs, ts) = gather(b, k.fwall[b]);
        s.f[q] = fs;
        let v = &mut s.v[q];
        *v += damp(&fs, v, k.alpha) * (k.dt / k.mass[b]);
        if spin {
            s.t[q] = ts;
            let w = &mut s.w[q];
            *w += damp(&ts, w, k.alpha) * (k.dt / k.inertia[b]);
        }
        let x = &mut s.x[q];
        *x += *v * k.dt;
        max_d2 = max_d2.max((*x - k.pos_at_build[b]).norm_squared());
    }
    max_d2
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::spin_free::split;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The AVX2 gathers against the scalar ones, bit for bit, with and without torques, on
    /// random records (the last record's torque slot of side 1 included: no read past it).
    #[test]
    fn vector_gather_matches_the_scalar_sums() {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            let mut v = || {
                Vec3::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1e3..1e3),
                    rng.gen_range(-1e-3..1e-3),
                )
            };
            let out: Vec<PairOut> = (0..50)
                .map(|_| PairOut {
                    f2: v(),
                    t: [v(), v()],
                })
                .collect();
            let f0 = v();
            let entries: Vec<u32> = (0..40u32)
                .map(|k| ((k * 37) % 50) << 1 | (k % 3 == 0) as u32)
                .chain([49 << 1 | 1, 49 << 1])
                .collect();
            // SAFETY: AVX2 checked above; every entry indexes `out`.
            let (a, b) = unsafe { gather_avx2(&entries, &out, f0) };
            let (c, d) = gather(&entries, &out, f0);
            let lean: Vec<[f64; 4]> = out.iter().map(|o| [o.f2.x, o.f2.y, o.f2.z, 0.0]).collect();
            let e = unsafe { gather_forces_avx2(&entries, &lean, f0) };
            let g = gather_forces(&entries, &lean, f0);
            let bits = |x: &Vec3| x.map(f64::to_bits);
            assert_eq!((bits(&a), bits(&b)), (bits(&c), bits(&d)));
            assert_eq!((bits(&e), bits(&g)), (bits(&c), bits(&c)));
            // Split lists (spin-free worlds), built as `SpinFreePairs::view` builds them: a
            // ball's j entries then its i entries, each part short of full, against the
            // plain sum over the same entries with their side bits.
            let mut zeroed = lean.clone();
            zeroed.push([0.0; 4]);
            let record = std::mem::size_of::<[f64; 4]>() as u32;
            for (nj, ni) in [(3, 7), (J_SLOTS, I_SLOTS), (0, 2), (5, 0)] {
                let ball: Vec<u32> = (0..nj as u32)
                    .map(|k| (7 * k % 50) << 1 | 1)
                    .chain((0..ni as u32).map(|k| (11 * k + 3) % 50 << 1))
                    .collect();
                let mut list = [lean.len() as u32 * record; LIST];
                split(&ball, record, &mut list);
                assert_ne!(list[0], NOT_SPLIT);
                let h = unsafe { gather_split_avx2(&list, &zeroed, f0) };
                assert_eq!(
                    bits(&h),
                    bits(&gather_forces(&ball, &lean, f0)),
                    "{nj} + {ni}"
                );
            }
            // Too many on one side, or an i entry before a j entry: the plain list.
            for ball in [vec![1; J_SLOTS + 1], vec![0; I_SLOTS + 1], vec![2, 3]] {
                let mut list = [0; LIST];
                split(&ball, record, &mut list);
                assert_eq!(list[0], NOT_SPLIT, "{ball:?}");
            }
        }
    }
}

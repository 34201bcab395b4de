//! Central-difference integrator with local non-viscous damping: per ball, sum the
//! interaction outputs in the ball's fixed adjacency order, add wall forces, reduce each
//! component by α·|F| against the velocity, and advance velocity and position.

use rayon::prelude::*;

use super::adjacency::Adjacency;
use super::balls::Balls;
use super::pair_out::PairOut;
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

/// Gather forces, damp, integrate; returns the largest squared displacement since
/// `pos_at_build` (for the Verlet rebuild test).
pub fn gather_and_integrate(
    balls: &mut Balls,
    adj: &Adjacency,
    out: &[PairOut],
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
            integrate_slab(s, adj, out, fwall, pos_at_build, mass, inertia, alpha, dt)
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

#[allow(clippy::too_many_arguments)]
fn integrate_slab(
    s: Slab,
    adj: &Adjacency,
    out: &[PairOut],
    fwall: &[Vec3],
    pos_at_build: &[Vec3],
    mass: &[f64],
    inertia: &[f64],
    alpha: f64,
    dt: f64,
) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above). Same IEEE operations, no fusing:
        // bit-identical to the baseline build.
        return unsafe {
            integrate_slab_avx2(s, adj, out, fwall, pos_at_build, mass, inertia, alpha, dt)
        };
    }
    integrate_slab_any(s, adj, out, fwall, pos_at_build, mass, inertia, alpha, dt)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn integrate_slab_avx2(
    s: Slab,
    adj: &Adjacency,
    out: &[PairOut],
    fwall: &[Vec3],
    pos_at_build: &[Vec3],
    mass: &[f64],
    inertia: &[f64],
    alpha: f64,
    dt: f64,
) -> f64 {
    integrate_slab_any(s, adj, out, fwall, pos_at_build, mass, inertia, alpha, dt)
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn integrate_slab_any(
    s: Slab,
    adj: &Adjacency,
    out: &[PairOut],
    fwall: &[Vec3],
    pos_at_build: &[Vec3],
    mass: &[f64],
    inertia: &[f64],
    alpha: f64,
    dt: f64,
) -> f64 {
    let mut max_d2 = 0.0f64;
    for k in 0..s.x.len() {
        let b = s.b0 + k;
        let mut fs = fwall[b];
        let mut ts = Vec3::zeros();
        // Branch-free: the side bit picks the torque slot and the force sign (±1 is exact,
        // so fs + (−1)·f2 equals fs − f2 bit for bit).
        for &e in adj.of(b) {
            let o = &out[(e >> 1) as usize];
            let side = (e & 1) as usize;
            fs += o.f2 * (2.0 * side as f64 - 1.0);
            ts += o.t[side];
        }
        s.f[k] = fs;
        s.t[k] = ts;
        let v = &mut s.v[k];
        let w = &mut s.w[k];
        *v += damp(&fs, v, alpha) * (dt / mass[b]);
        *w += damp(&ts, w, alpha) * (dt / inertia[b]);
        let x = &mut s.x[k];
        *x += *v * dt;
        max_d2 = max_d2.max((*x - pos_at_build[b]).norm_squared());
    }
    max_d2
}

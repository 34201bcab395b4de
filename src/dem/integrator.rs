//! Central-difference integrator with local non-viscous damping: per ball, sum the
//! interaction outputs in the ball's fixed adjacency order, add wall forces, reduce each
//! component by α·|F| against the velocity, and advance velocity and position.

use rayon::prelude::*;

use super::adjacency::Adjacency;
use super::balls::Balls;
use super::interaction::PairOut;
use super::Vec3;

#[inline]
fn damp(f: &Vec3, v: &Vec3, alpha: f64) -> Vec3 {
    if alpha == 0.0 {
        return *f;
    }
    let mut out = *f;
    for c in 0..3 {
        let s = if v[c] > 0.0 {
            1.0
        } else if v[c] < 0.0 {
            -1.0
        } else {
            0.0
        };
        out[c] -= alpha * f[c].abs() * s;
    }
    out
}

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
        pos.par_iter_mut(),
        vel.par_iter_mut(),
        angvel.par_iter_mut(),
        force.par_iter_mut(),
        torque.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(512)
        .map(|(b, (x, v, w, f, t))| {
            let mut fs = fwall[b];
            let mut ts = Vec3::zeros();
            for &e in adj.of(b) {
                let o = &out[(e >> 1) as usize];
                if e & 1 == 1 {
                    fs += o.f2;
                    ts += o.t2;
                } else {
                    fs -= o.f2;
                    ts += o.t1;
                }
            }
            *f = fs;
            *t = ts;
            *v += damp(&fs, v, alpha) * (dt / mass[b]);
            *w += damp(&ts, w, alpha) * (dt / inertia[b]);
            *x += *v * dt;
            (*x - pos_at_build[b]).norm_squared()
        })
        .reduce(|| 0.0, f64::max)
}

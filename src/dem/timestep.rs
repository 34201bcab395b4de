//! Automatic critical time step. For every spring (contact normal and shear, bond normal,
//! shear, bending, twist, wall) its eigenfrequency bound λ = k·Σ(inverse effective masses)
//! is added to both balls; Δt_crit = 2/√(max per-ball sum), exact for a single spring.

use rayon::prelude::*;

use super::adjacency::Adjacency;
use super::balls::Balls;
use super::interaction::Pair;
use super::laws::Laws;
use super::pair_record::PairRecord;
use super::wall::WallState;

/// Largest stable central-difference step for the current interactions (before the safety
/// factor). Candidate pairs count as if touching, so the step holds until the next rebuild.
/// `shear_free`: unbonded contacts that are frictionless and without rolling resistance
/// carry no shear force (the Coulomb limit is zero), so their shear springs are left out
/// of the bound; without it they count as the general law needs.
pub fn critical_dt(
    balls: &Balls,
    pairs: &[Pair],
    bonds: &[PairRecord],
    adj: &Adjacency,
    laws: &Laws,
    walls: &[WallState],
    shear_free: bool,
) -> f64 {
    let n = balls.len();
    if n == 0 {
        return f64::INFINITY;
    }
    // Per ball, once (each spring reads them from both its balls' sums): 1/m, the inverse
    // "mass" seen by a shear spring at the contact point (1/m + R²/I) and 1/I.
    let inverse: Vec<[f64; 3]> = (0..n)
        .into_par_iter()
        .with_min_len(1024)
        .map(|b| {
            let (m, r, i) = (balls.mass[b], balls.radius[b], balls.inertia[b]);
            [1.0 / m, 1.0 / m + r * r / i, 1.0 / i]
        })
        .collect();
    let inv = |b: usize| inverse[b];
    let spring = |i: u32, j: u32, kn: f64, ks: f64, kb: f64, kt: f64| {
        let (a, b) = (inv(i as usize), inv(j as usize));
        kn * (a[0] + b[0]) + ks * (a[1] + b[1]) + (kb + kt) * (a[2] + b[2])
    };
    let idle_shear = shear_free && laws.contact.frictionless();
    let pair_stiffness = |r: f64| {
        let (kn, ks) = laws.contact.stiffness(r);
        (kn, if idle_shear { 0.0 } else { ks })
    };
    // Each ball sums its springs from its adjacency list, in the order of a serial pass
    // over the pairs and then the bonds (entries are in interaction order, bonds first),
    // so the sums do not depend on the thread count.
    let nb = bonds.len();
    let mut lam: Vec<f64> = (0..n)
        .into_par_iter()
        .with_min_len(1024)
        .map(|b| {
            let entries = adj.of(b);
            let mut sum = 0.0;
            for k in entries.iter().map(|&e| (e >> 1) as usize) {
                if k >= nb {
                    let p = &pairs[k - nb];
                    let r = 0.5 * (balls.radius[p.i as usize] + balls.radius[p.j as usize]);
                    let (kn, ks) = pair_stiffness(r);
                    sum += spring(p.i, p.j, kn, ks, 0.0, 0.0);
                }
            }
            for k in entries.iter().map(|&e| (e >> 1) as usize) {
                if k < nb {
                    let bond = &bonds[k];
                    let (r1, r2) = (balls.radius[bond.i as usize], balls.radius[bond.j as usize]);
                    let (kn, ks) = laws.contact.stiffness(0.5 * (r1 + r2));
                    sum += spring(bond.i, bond.j, kn, ks, 0.0, 0.0);
                    if bond.intact {
                        let [bn, bs, bb, bt] = laws.stiffness(bond, r1, r2);
                        sum += spring(bond.i, bond.j, bn, bs, bb, bt);
                    }
                }
            }
            sum
        })
        .collect();
    for w in walls.iter().filter(|w| w.enabled) {
        for &b in &w.candidates {
            lam[b as usize] += w.k_n_per_m * inv(b as usize)[0];
        }
    }
    // A ball without neighbours yet still needs a step that resolves its first contact.
    let max_lam = lam
        .par_iter()
        .enumerate()
        .with_min_len(1024)
        .map(|(b, &l)| {
            let (kn, ks) = pair_stiffness(balls.radius[b]);
            let m = inv(b);
            l.max(2.0 * (kn * 2.0 * m[0] + ks * 2.0 * m[1]))
        })
        .reduce(|| 0.0, f64::max);
    2.0 / max_lam.sqrt()
}

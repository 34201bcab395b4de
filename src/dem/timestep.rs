//! Automatic critical time step. For every spring (contact normal and shear, bond normal,
//! shear, bending, twist, wall) its eigenfrequency bound λ = k·Σ(inverse effective masses)
//! is added to both balls; Δt_crit = 2/√(max per-ball sum), exact for a single spring.

use super::balls::Balls;
use super::bond::Bond;
use super::interaction::Pair;
use super::laws::Laws;
use super::wall::WallState;

/// Largest stable central-difference step for the current interactions (before the safety
/// factor). Candidate pairs count as if touching, so the step holds until the next rebuild.
/// `shear_free`: unbonded contacts that are frictionless and without rolling resistance
/// carry no shear force (the Coulomb limit is zero), so their shear springs are left out
/// of the bound; without it they count as the general law needs.
pub fn critical_dt(
    balls: &Balls,
    pairs: &[Pair],
    bonds: &[Bond],
    laws: &Laws,
    walls: &[WallState],
    shear_free: bool,
) -> f64 {
    let n = balls.len();
    if n == 0 {
        return f64::INFINITY;
    }
    let mut lam = vec![0.0f64; n];
    // Per ball, once (the same values the per-spring terms would divide out again): 1/m,
    // 1/I and the inverse "mass" seen by a shear spring at the contact point, 1/m + R²/I.
    let inv: Vec<[f64; 3]> = (0..n)
        .map(|b| {
            let (m, r, i) = (balls.mass[b], balls.radius[b], balls.inertia[b]);
            [1.0 / m, 1.0 / m + r * r / i, 1.0 / i]
        })
        .collect();
    let minv = |b: usize| inv[b][0];
    let tinv = |b: usize| inv[b][1];
    let iinv = |b: usize| inv[b][2];
    let mut add = |i: usize, j: usize, kn: f64, ks: f64, kb: f64, kt: f64| {
        let l =
            kn * (minv(i) + minv(j)) + ks * (tinv(i) + tinv(j)) + (kb + kt) * (iinv(i) + iinv(j));
        lam[i] += l;
        lam[j] += l;
    };
    let idle_shear = shear_free && laws.contact.frictionless();
    let pair_stiffness = |r: f64| {
        let (kn, ks) = laws.contact.stiffness(r);
        (kn, if idle_shear { 0.0 } else { ks })
    };
    for p in pairs {
        let (i, j) = (p.i as usize, p.j as usize);
        let (kn, ks) = pair_stiffness(0.5 * (balls.radius[i] + balls.radius[j]));
        add(i, j, kn, ks, 0.0, 0.0);
    }
    for b in bonds {
        let (i, j) = (b.i as usize, b.j as usize);
        let (r1, r2) = (balls.radius[i], balls.radius[j]);
        let (kn, ks) = laws.contact.stiffness(0.5 * (r1 + r2));
        add(i, j, kn, ks, 0.0, 0.0);
        if b.intact {
            let [bn, bs, bb, bt] = laws.stiffness(b, r1, r2);
            add(i, j, bn, bs, bb, bt);
        }
    }
    for w in walls.iter().filter(|w| w.enabled) {
        for &b in &w.candidates {
            lam[b as usize] += w.k_n_per_m * minv(b as usize);
        }
    }
    // A ball without neighbours yet still needs a step that resolves its first contact.
    let mut max_lam = 0.0f64;
    for b in 0..n {
        let (kn, ks) = pair_stiffness(balls.radius[b]);
        let single = 2.0 * (kn * 2.0 * minv(b) + ks * 2.0 * tinv(b));
        max_lam = max_lam.max(lam[b].max(single));
    }
    2.0 / max_lam.sqrt()
}

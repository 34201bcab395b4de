//! Where the DEM is run: the prior box of the knobs (log space around the calibrated point,
//! inside the calibration's search ranges), its unit-cube coordinates, and space-filling
//! Latin-hypercube designs on it.

use anyhow::{bail, Result};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::calibrate::knob::Knob;
use crate::params::MicroParams;

/// One knob's prior: log-uniform on [lo, hi] (the knob's unit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub knob: Knob,
    /// The calibrated value.
    pub point: f64,
    pub lo: f64,
    pub hi: f64,
}

impl Axis {
    /// Unit coordinate → knob value (log-linear).
    pub fn value(&self, u: f64) -> f64 {
        (self.lo.ln() + u * (self.hi.ln() - self.lo.ln())).exp()
    }
    pub fn unit(&self, v: f64) -> f64 {
        (v.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
    }
}

/// The prior box: each knob within ×/÷ `span` of its calibrated value, cut to `range`.
pub fn prior_box(base: &MicroParams, knobs: &[(Knob, (f64, f64))], span: f64) -> Result<Vec<Axis>> {
    if !(span > 1.0 && span.is_finite()) {
        bail!("--span must be a factor above 1, got {span}");
    }
    knobs
        .iter()
        .map(|(k, range)| {
            let v = k.get(base);
            if !(v > 0.0 && v.is_finite()) {
                bail!(
                    "{}: calibrated value {v} is not positive; a log-uniform prior needs one",
                    k.label()
                );
            }
            let lo = (v / span).max(range.0);
            let hi = (v * span).min(range.1);
            if !(hi > lo) {
                bail!("{}: empty prior range [{lo}, {hi}]", k.label());
            }
            Ok(Axis {
                knob: k.clone(),
                point: v,
                lo,
                hi,
            })
        })
        .collect()
}

/// Micro-parameters at unit point u: `base` with each knob moved.
pub fn params_at(base: &MicroParams, axes: &[Axis], u: &[f64]) -> MicroParams {
    let mut p = base.clone();
    for (a, &x) in axes.iter().zip(u) {
        a.knob.apply(&mut p, a.value(x));
    }
    p
}

fn min_distance(pts: &[Vec<f64>]) -> f64 {
    let mut m = f64::INFINITY;
    for (i, a) in pts.iter().enumerate() {
        for b in &pts[i + 1..] {
            let d: f64 = a.iter().zip(b).map(|(p, q)| (p - q).powi(2)).sum();
            m = m.min(d);
        }
    }
    m
}

/// n points in [0, 1]^d, one per stratum of every axis, the best of 50 random
/// permutations by the smallest pairwise distance (maximin); deterministic in `seed`.
pub fn latin_hypercube(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut best: Option<(f64, Vec<Vec<f64>>)> = None;
    for _ in 0..50 {
        let mut pts = vec![vec![0.0; d]; n];
        for j in 0..d {
            let mut perm: Vec<usize> = (0..n).collect();
            for i in (1..n).rev() {
                perm.swap(i, rng.gen_range(0..=i));
            }
            for (i, p) in pts.iter_mut().enumerate() {
                p[j] = (perm[i] as f64 + rng.gen::<f64>()) / n as f64;
            }
        }
        let m = min_distance(&pts);
        if best.as_ref().is_none_or(|b| m > b.0) {
            best = Some((m, pts));
        }
    }
    best.map(|b| b.1).unwrap_or_default()
}

/// `k` of `candidates` chosen one by one as the farthest from `taken` and each other: the
/// refinement points, spread over where the posterior lies.
pub fn farthest(candidates: &[Vec<f64>], taken: &[Vec<f64>], k: usize) -> Vec<Vec<f64>> {
    let d2 = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| (p - q).powi(2)).sum::<f64>();
    let mut near: Vec<f64> = candidates
        .iter()
        .map(|c| taken.iter().map(|t| d2(c, t)).fold(f64::INFINITY, f64::min))
        .collect();
    let mut out = Vec::new();
    for _ in 0..k.min(candidates.len()) {
        let (i, _) = near
            .iter()
            .enumerate()
            .fold((0, f64::MIN), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
        out.push(candidates[i].clone());
        for (j, c) in candidates.iter().enumerate() {
            near[j] = near[j].min(d2(c, &candidates[i]));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hypercube_fills_every_stratum_and_the_box_maps_back() {
        let pts = latin_hypercube(12, 3, 1);
        for j in 0..3 {
            let mut s: Vec<usize> = pts.iter().map(|p| (p[j] * 12.0) as usize).collect();
            s.sort();
            assert_eq!(s, (0..12).collect::<Vec<_>>());
        }
        let p = MicroParams::paper_table4();
        let axes = prior_box(&p, &[(Knob::friction(), (0.05, 3.0))], 2.0).unwrap();
        let a = &axes[0];
        assert!((a.value(a.unit(a.point)) - a.point).abs() < 1e-12);
        assert!((a.value(0.0) - (a.point / 2.0).max(0.05)).abs() < 1e-12);
        let q = params_at(&p, &axes, &[1.0]);
        assert!((q.friction - a.hi).abs() < 1e-12);
    }
}

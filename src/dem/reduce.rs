//! Thread-count independent reductions: sums over fixed chunks, combined in chunk order,
//! so a total is bit-identical on 1 thread or many.

use rayon::prelude::*;

use super::Vec3;

/// Fixed chunk length of deterministic sums.
pub const CHUNK: usize = 1024;

/// Σ f(k) for k in 0..n, summed in fixed chunks (independent of the thread count).
pub fn det_sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let chunks = n.div_ceil(CHUNK);
    let parts: Vec<f64> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut s = 0.0;
            for k in c * CHUNK..((c + 1) * CHUNK).min(n) {
                s += f(k);
            }
            s
        })
        .collect();
    parts.iter().sum()
}

/// (Σ |v(k)|, number of k with v(k) ≠ 0) for k in 0..n, in one pass over `det_sum`'s
/// chunks and in its order: each total has the bits of its own `det_sum`.
pub fn det_norm_sum_count(n: usize, v: impl Fn(usize) -> Vec3 + Sync) -> (f64, f64) {
    let chunks = n.div_ceil(CHUNK);
    let parts: Vec<(f64, f64)> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let (mut s, mut m) = (0.0, 0.0);
            for k in c * CHUNK..((c + 1) * CHUNK).min(n) {
                let x = v(k);
                s += x.norm();
                // Branch-free: touching and apart pairs alternate at random.
                m += (x != Vec3::zeros()) as u8 as f64;
            }
            (s, m)
        })
        .collect();
    let mut total = (0.0, 0.0);
    for p in &parts {
        total.0 += p.0;
        total.1 += p.1;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fused pass against the two sums it replaces, bit for bit, across several chunks.
    #[test]
    fn norm_sum_and_count_match_their_own_sums() {
        let n = 3 * CHUNK + 17;
        let v = |k: usize| {
            if k % 3 == 0 {
                Vec3::zeros()
            } else {
                let x = k as f64;
                Vec3::new((0.37 * x).sin(), 1e-3 * x, -(x.sqrt()))
            }
        };
        let (s, m) = det_norm_sum_count(n, v);
        let s0 = det_sum(n, |k| v(k).norm());
        let m0 = det_sum(n, |k| if v(k) != Vec3::zeros() { 1.0 } else { 0.0 });
        assert_eq!((s.to_bits(), m.to_bits()), (s0.to_bits(), m0.to_bits()));
        assert_eq!(m, (n - n.div_ceil(3)) as f64);
    }
}

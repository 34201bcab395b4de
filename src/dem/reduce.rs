//! Thread-count independent reductions: sums over fixed chunks, combined in chunk order,
//! so a total is bit-identical on 1 thread or many.

use rayon::prelude::*;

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

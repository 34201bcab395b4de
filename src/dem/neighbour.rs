//! Neighbour search: a uniform cell grid finds every pair closer than R1 + R2 + margin
//! (the Verlet list; rebuilt only when some ball or wall moved more than half the skin),
//! and a brute-force reference of the same for tests.

use rayon::prelude::*;

use super::Vec3;

/// All pairs (i, j), i < j, with |xi − xj| < Ri + Rj + margin, sorted by (i, j).
/// Positions must be finite.
pub fn candidate_pairs(pos: &[Vec3], radius: &[f64], margin: f64) -> Vec<(u32, u32)> {
    pairs_by_cells(pos, radius, margin, use_avx2())
}

/// `candidate_pairs`, its distance tests four at a time where `vector` (the CPU has AVX2).
fn pairs_by_cells(pos: &[Vec3], radius: &[f64], margin: f64, vector: bool) -> Vec<(u32, u32)> {
    let n = pos.len();
    if n < 2 {
        return Vec::new();
    }
    let rmax = radius.iter().cloned().fold(0.0, f64::max);
    let mut lo = pos[0];
    let mut hi = pos[0];
    for x in pos {
        lo = lo.inf(x);
        hi = hi.sup(x);
    }
    let ext = hi - lo;
    // Cell edge ≥ the largest cut-off; grow it if the grid would be much larger than n.
    let mut h = (2.0 * rmax + margin).max(1e-300);
    let cells_for =
        |h: f64| -> [usize; 3] { [0, 1, 2].map(|a| ((ext[a] / h).floor() as usize + 1).max(1)) };
    let mut dims = cells_for(h);
    while (dims[0] as f64) * (dims[1] as f64) * (dims[2] as f64) > 8.0 * n as f64 + 64.0 {
        h *= 1.5;
        dims = cells_for(h);
    }
    let inv = 1.0 / h;
    let cell_of = |x: &Vec3| -> [usize; 3] {
        [0, 1, 2].map(|a| (((x[a] - lo[a]) * inv) as usize).min(dims[a] - 1))
    };
    let ncell = dims[0] * dims[1] * dims[2];
    let flat = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    // Counting sort of balls into cells; within a cell balls stay in index order.
    let ball_cell: Vec<u32> = pos.iter().map(|x| flat(cell_of(x)) as u32).collect();
    let mut start = vec![0u32; ncell + 1];
    for &c in &ball_cell {
        start[c as usize + 1] += 1;
    }
    for c in 0..ncell {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut members = vec![0u32; n];
    for (b, &c) in ball_cell.iter().enumerate() {
        members[fill[c as usize] as usize] = b as u32;
        fill[c as usize] += 1;
    }
    // Centres and radii in cell order, one array each (a cell's members are one run of
    // memory), with PAD entries past the end so that four-wide reads of a run's tail stay
    // inside (their lanes are masked off).
    let soa = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let mut v: Vec<f64> = members.iter().map(|&b| f(b as usize)).collect();
        v.resize(n + PAD, f64::INFINITY);
        v
    };
    let cells = CellOrder {
        x: soa(&|b| pos[b].x),
        y: soa(&|b| pos[b].y),
        z: soa(&|b| pos[b].z),
        r: soa(&|b| radius[b]),
        members: &members,
        margin,
    };
    // Each pair of cells is visited once: a cell against itself (later members only) and
    // its 13 forward neighbours, as five runs of cells adjacent in memory: the cell and the
    // next one along x, and the three cells x − 1 ..= x + 1 of four forward rows. The pair
    // test is symmetric in its two balls bit for bit (a + b = b + a, and (a − b)² =
    // (b − a)²), so either ball may come first; the pairs are sorted below, so the order
    // in which they are found does not matter.
    const ROWS: [[i64; 2]; 4] = [[1, 0], [-1, 1], [0, 1], [1, 1]];
    const CELLS_PER_TASK: usize = 64;
    let found: Vec<Vec<(u32, u32)>> = (0..ncell.div_ceil(CELLS_PER_TASK))
        .into_par_iter()
        .map(|task| {
            let mut out = Vec::new();
            let mut runs = [(0usize, 0usize); 4];
            for c in task * CELLS_PER_TASK..((task + 1) * CELLS_PER_TASK).min(ncell) {
                let (s0, s1) = (start[c] as usize, start[c + 1] as usize);
                if s0 == s1 {
                    continue;
                }
                let cx = [
                    c % dims[0],
                    (c / dims[0]) % dims[1],
                    c / (dims[0] * dims[1]),
                ];
                // This cell's later members and the next cell along x.
                let own_end = if cx[0] + 1 < dims[0] {
                    start[c + 2] as usize
                } else {
                    s1
                };
                let mut nruns = 0;
                for [dy, dz] in ROWS {
                    let (y, z) = (cx[1] as i64 + dy, cx[2] as i64 + dz);
                    if y < 0 || y >= dims[1] as i64 || z >= dims[2] as i64 {
                        continue;
                    }
                    let (x0, x1) = (cx[0].saturating_sub(1), (cx[0] + 1).min(dims[0] - 1));
                    let (y, z) = (y as usize, z as usize);
                    let (c0, c1) = (flat([x0, y, z]), flat([x1, y, z]));
                    runs[nruns] = (start[c0] as usize, start[c1 + 1] as usize);
                    nruns += 1;
                }
                for a in s0..s1 {
                    cells.scan(a, a + 1, own_end, vector, &mut out);
                    for &(t0, t1) in &runs[..nruns] {
                        cells.scan(a, t0, t1, vector, &mut out);
                    }
                }
            }
            out
        })
        .collect();
    // Two stable counting sorts, by j and then by i: sorted by (i, j) without comparing.
    let m = found.iter().map(Vec::len).sum();
    let by_j = counting_sort(found.iter().flatten().copied(), m, n, |p| p.1);
    counting_sort(by_j.iter().copied(), m, n, |p| p.0)
}

/// The `m` pairs of `items` ordered by `key` (a ball index below `n`), stable.
fn counting_sort<I>(
    items: I,
    m: usize,
    n: usize,
    key: impl Fn(&(u32, u32)) -> u32,
) -> Vec<(u32, u32)>
where
    I: Iterator<Item = (u32, u32)> + Clone,
{
    let mut next = vec![0u32; n + 1];
    for p in items.clone() {
        next[key(&p) as usize + 1] += 1;
    }
    for b in 0..n {
        next[b + 1] += next[b];
    }
    let mut out = vec![(0, 0); m];
    for p in items {
        let slot = &mut next[key(&p) as usize];
        out[*slot as usize] = p;
        *slot += 1;
    }
    out
}

/// Entries past the end of the cell-ordered arrays (a four-wide read's overhang).
const PAD: usize = 4;

#[inline]
fn use_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Centres and radii of the balls in cell order (structure of arrays), and the ball each
/// slot holds.
struct CellOrder<'a> {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    r: Vec<f64>,
    members: &'a [u32],
    margin: f64,
}

impl CellOrder<'_> {
    /// Push every pair (slot a, slot b) with b in lo..hi closer than R1 + R2 + margin.
    #[inline]
    fn scan(&self, a: usize, lo: usize, hi: usize, vector: bool, out: &mut Vec<(u32, u32)>) {
        #[cfg(target_arch = "x86_64")]
        if vector {
            // SAFETY: `vector` is true only where the CPU has AVX2 (`use_avx2`).
            return unsafe { self.scan_avx2(a, lo, hi, out) };
        }
        let _ = vector;
        for b in lo..hi {
            if self.close(a, b) {
                self.push(a, b, out);
            }
        }
    }

    #[inline(always)]
    fn close(&self, a: usize, b: usize) -> bool {
        let cut = self.r[a] + self.r[b] + self.margin;
        let d = [
            self.x[b] - self.x[a],
            self.y[b] - self.y[a],
            self.z[b] - self.z[a],
        ];
        d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut
    }

    #[inline(always)]
    fn push(&self, a: usize, b: usize, out: &mut Vec<(u32, u32)>) {
        let (i, j) = (self.members[a], self.members[b]);
        out.push((i.min(j), i.max(j)));
    }

    /// `scan` four slots at a time, the scalar test's operations lane by lane (the same
    /// verdicts); lanes past `hi` are masked off.
    ///
    /// # Safety
    /// The CPU has AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn scan_avx2(&self, a: usize, lo: usize, hi: usize, out: &mut Vec<(u32, u32)>) {
        use std::arch::x86_64::*;
        let n = self.x.len() - PAD;
        debug_assert!(a < n && hi <= n);
        let (px, py, pz) = (
            _mm256_set1_pd(self.x[a]),
            _mm256_set1_pd(self.y[a]),
            _mm256_set1_pd(self.z[a]),
        );
        let (pr, m) = (_mm256_set1_pd(self.r[a]), _mm256_set1_pd(self.margin));
        let lanes = _mm256_setr_epi64x(0, 1, 2, 3);
        let mut b = lo;
        while b < hi {
            // SAFETY: b < hi <= n, so the four reads end before n + PAD.
            let ld = |v: &Vec<f64>| unsafe { _mm256_loadu_pd(v.as_ptr().add(b)) };
            let cut = _mm256_add_pd(_mm256_add_pd(pr, ld(&self.r)), m);
            let dx = _mm256_sub_pd(ld(&self.x), px);
            let dy = _mm256_sub_pd(ld(&self.y), py);
            let dz = _mm256_sub_pd(ld(&self.z), pz);
            let d2 = _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                _mm256_mul_pd(dz, dz),
            );
            let live = _mm256_cmpgt_epi64(_mm256_set1_epi64x((hi - b) as i64), lanes);
            let hit = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_LT_OQ>(d2, _mm256_mul_pd(cut, cut)),
                _mm256_castsi256_pd(live),
            );
            let mut bits = _mm256_movemask_pd(hit);
            while bits != 0 {
                self.push(a, b + bits.trailing_zeros() as usize, out);
                bits &= bits - 1;
            }
            b += 4;
        }
    }
}

/// Reference: the same pairs by testing every pair.
pub fn brute_force_pairs(pos: &[Vec3], radius: &[f64], margin: f64) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let cut = radius[i] + radius[j] + margin;
            if (pos[j] - pos[i]).norm_squared() < cut * cut {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The scalar and the four-wide scans find the brute-force pairs, in a block elongated
    /// along each axis in turn (runs clipped at every face of the grid).
    #[test]
    fn both_scans_find_the_brute_force_pairs() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for axis in 0..3 {
            let n = 700;
            let mut ext = [1.0; 3];
            ext[axis] = 4.0;
            let pos: Vec<Vec3> = (0..n)
                .map(|_| Vec3::new(ext[0], ext[1], ext[2]).map(|e| rng.gen_range(0.0..e)))
                .collect();
            let radius: Vec<f64> = (0..n).map(|_| rng.gen_range(0.04..0.1)).collect();
            let brute = brute_force_pairs(&pos, &radius, 0.01);
            assert!(brute.len() > n, "too few pairs to test: {}", brute.len());
            assert_eq!(pairs_by_cells(&pos, &radius, 0.01, false), brute);
            if use_avx2() {
                assert_eq!(pairs_by_cells(&pos, &radius, 0.01, true), brute);
            }
        }
    }
}

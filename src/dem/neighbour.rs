//! Neighbour search: a uniform cell grid finds every pair closer than R1 + R2 + margin
//! (the Verlet list; rebuilt only when some ball or wall moved more than half the skin),
//! and a brute-force reference of the same for tests.

use rayon::prelude::*;

use super::Vec3;

/// All pairs (i, j), i < j, with |xi − xj| < Ri + Rj + margin, sorted by (i, j).
/// Positions must be finite.
pub fn candidate_pairs(pos: &[Vec3], radius: &[f64], margin: f64) -> Vec<(u32, u32)> {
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
    // Centres and radii in cell order: a cell's members are read from one run of memory.
    let sorted: Vec<[f64; 4]> = members
        .iter()
        .map(|&b| {
            let x = &pos[b as usize];
            [x.x, x.y, x.z, radius[b as usize]]
        })
        .collect();
    // Each pair of cells is visited once: a cell against itself (later members only) and
    // its 13 forward neighbours. The pair test is symmetric in its two balls bit for bit
    // (a + b = b + a, and (a − b)² = (b − a)²), so either ball may come first.
    const FORWARD: [[i64; 3]; 13] = [
        [1, 0, 0],
        [-1, 1, 0],
        [0, 1, 0],
        [1, 1, 0],
        [-1, -1, 1],
        [0, -1, 1],
        [1, -1, 1],
        [-1, 0, 1],
        [0, 0, 1],
        [1, 0, 1],
        [-1, 1, 1],
        [0, 1, 1],
        [1, 1, 1],
    ];
    const CELLS_PER_TASK: usize = 64;
    let found: Vec<Vec<(u32, u32)>> = (0..ncell.div_ceil(CELLS_PER_TASK))
        .into_par_iter()
        .map(|task| {
            let mut out = Vec::new();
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
                let test = |a: usize, b: usize, out: &mut Vec<(u32, u32)>| {
                    let (p, q) = (&sorted[a], &sorted[b]);
                    let cut = p[3] + q[3] + margin;
                    let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
                    if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut {
                        let (i, j) = (members[a], members[b]);
                        out.push((i.min(j), i.max(j)));
                    }
                };
                for a in s0..s1 {
                    for b in a + 1..s1 {
                        test(a, b, &mut out);
                    }
                }
                for off in FORWARD {
                    let nb = [0, 1, 2].map(|k| cx[k] as i64 + off[k]);
                    if (0..3).any(|k| nb[k] < 0 || nb[k] >= dims[k] as i64) {
                        continue;
                    }
                    let cf = flat(nb.map(|v| v as usize));
                    let (t0, t1) = (start[cf] as usize, start[cf + 1] as usize);
                    for a in s0..s1 {
                        for b in t0..t1 {
                            test(a, b, &mut out);
                        }
                    }
                }
            }
            out
        })
        .collect();
    // Counting sort by i, then each ball's few j in order: sorted by (i, j).
    let mut first = vec![0u32; n + 1];
    for &(i, _) in found.iter().flatten() {
        first[i as usize + 1] += 1;
    }
    for b in 0..n {
        first[b + 1] += first[b];
    }
    let mut next = first.clone();
    let mut js = vec![0u32; first[n] as usize];
    for &(i, j) in found.iter().flatten() {
        js[next[i as usize] as usize] = j;
        next[i as usize] += 1;
    }
    let mut pairs = Vec::with_capacity(js.len());
    for i in 0..n {
        let run = &mut js[first[i] as usize..first[i + 1] as usize];
        run.sort_unstable();
        pairs.extend(run.iter().map(|&j| (i as u32, j)));
    }
    pairs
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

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
    const BLOCK: usize = 256;
    let blocks: Vec<Vec<(u32, u32)>> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|blk| {
            let mut out = Vec::new();
            let mut js: Vec<u32> = Vec::new();
            for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                let c = cell_of(&pos[i]);
                js.clear();
                for dz in -1i64..=1 {
                    let z = c[2] as i64 + dz;
                    if z < 0 || z >= dims[2] as i64 {
                        continue;
                    }
                    for dy in -1i64..=1 {
                        let y = c[1] as i64 + dy;
                        if y < 0 || y >= dims[1] as i64 {
                            continue;
                        }
                        for dx in -1i64..=1 {
                            let x = c[0] as i64 + dx;
                            if x < 0 || x >= dims[0] as i64 {
                                continue;
                            }
                            let cf = flat([x as usize, y as usize, z as usize]);
                            for &j in &members[start[cf] as usize..start[cf + 1] as usize] {
                                if (j as usize) > i {
                                    let cut = radius[i] + radius[j as usize] + margin;
                                    if (pos[j as usize] - pos[i]).norm_squared() < cut * cut {
                                        js.push(j);
                                    }
                                }
                            }
                        }
                    }
                }
                js.sort_unstable();
                out.extend(js.iter().map(|&j| (i as u32, j)));
            }
            out
        })
        .collect();
    blocks.concat()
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

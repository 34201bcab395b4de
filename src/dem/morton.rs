//! Morton (Z-order) ordering of balls, so that neighbours in space sit near each other in
//! memory and the interaction arrays are walked with good cache locality.

use super::Vec3;

fn spread(mut x: u64) -> u64 {
    x &= 0x1f_ffff;
    x = (x | x << 32) & 0x1f00000000ffff;
    x = (x | x << 16) & 0x1f0000ff0000ff;
    x = (x | x << 8) & 0x100f00f00f00f00f;
    x = (x | x << 4) & 0x10c30c30c30c30c3;
    x = (x | x << 2) & 0x1249249249249249;
    x
}

/// Order of the balls along the Z curve (21 bits per axis); ties keep index order.
pub fn morton_order(pos: &[Vec3]) -> Vec<u32> {
    if pos.is_empty() {
        return Vec::new();
    }
    let mut lo = pos[0];
    let mut hi = pos[0];
    for x in pos {
        lo = lo.inf(x);
        hi = hi.sup(x);
    }
    let ext = (hi - lo).max().max(1e-300);
    let scale = ((1u64 << 21) - 1) as f64 / ext;
    let mut keys: Vec<(u64, u32)> = pos
        .iter()
        .enumerate()
        .map(|(k, x)| {
            let q = |a: usize| (((x[a] - lo[a]) * scale) as u64).min((1 << 21) - 1);
            (
                spread(q(0)) | spread(q(1)) << 1 | spread(q(2)) << 2,
                k as u32,
            )
        })
        .collect();
    keys.sort_unstable();
    keys.into_iter().map(|(_, k)| k).collect()
}

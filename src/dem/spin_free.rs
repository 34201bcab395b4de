//! The contact pass of a world where nothing can turn a ball (no bonds, frictionless
//! contacts without rolling resistance: how genesis packs): the normal force of every
//! candidate pair, four pairs per AVX2 vector, with the scalar kernel's operations in its
//! order (`interaction::frictionless_pair`), so the same bits. It works on a compact view
//! of the pairs (their balls and last forces, 40 bytes a pair where the general records
//! and output slots take 128): the pass is bound by memory traffic at 10⁵ balls.

use super::adjacency::Adjacency;
use super::balls::Balls;
use super::interaction::Pair;
use super::laws::linear_contact::LinearContact;
use super::laws::Laws;
use super::Vec3;

/// The pairs of a spin-free world as the pass reads and writes them, built at the
/// neighbour rebuild (`World::rebuild`) and not serialized (rebuilt from the pairs).
#[derive(Clone, Debug, Default)]
pub struct SpinFreePairs {
    /// (i, j) of each pair, in pair order.
    pub ij: Vec<[u32; 2]>,
    /// Force on ball j in the last step, N (x, y, z and an unused zero), one per pair and
    /// then a zero record that the pass never writes (`lists`' padding points at it).
    pub force: Vec<[f64; 4]>,
    /// Each ball's entries as byte offsets of their records in `force`, LIST slots a ball:
    /// the pairs where the ball is j (force added) in the first J_SLOTS, those where it is i
    /// (subtracted) in the rest, each part padded with the zero record at the end of
    /// `force`. A ball's entries are in pair order, and pairs are sorted by (i, j), so all
    /// its j entries come first: the padded sum takes them in the same order, and adding
    /// or subtracting +0 leaves a sum that starts from the wall force as it is, bit for bit
    /// (it is never −0). The gather then needs no side bits and no loop end per ball. A
    /// ball with more entries on either side than its part holds gets NOT_SPLIT in its
    /// first slot and keeps its plain adjacency list.
    pub lists: Vec<u32>,
    /// The world steps spin-free: these forces are its last ones (its `out` is empty).
    pub live: bool,
}

impl SpinFreePairs {
    /// Views `pairs`, forces zero, if they are not viewed already.
    pub fn view(&mut self, pairs: &[Pair], adj: &Adjacency) {
        if self.live && self.ij.len() == pairs.len() {
            return;
        }
        self.ij.clear();
        self.ij.extend(pairs.iter().map(|p| [p.i, p.j]));
        self.force.clear();
        self.force.resize(pairs.len() + 1, [0.0; 4]);
        let n = adj.start.len().saturating_sub(1);
        self.lists.clear();
        // Byte offsets must fit a u32 (below 134 million pairs); past that, plain lists.
        let record = std::mem::size_of::<[f64; 4]>();
        match u32::try_from(pairs.len() * record) {
            Ok(zero) if zero < NOT_SPLIT => {
                self.lists.resize(n * LIST, zero);
                for (b, list) in self.lists.chunks_exact_mut(LIST).enumerate() {
                    split(adj.of(b), record as u32, list);
                }
            }
            _ => self.lists.resize(n * LIST, NOT_SPLIT),
        }
        self.live = true;
    }

    /// The pairs' forces (without the zero record).
    pub fn pair_forces_mut(&mut self) -> (&[[u32; 2]], &mut [[f64; 4]]) {
        let n = self.ij.len();
        (&self.ij, &mut self.force[..n])
    }

    /// Drop the view (the world spins again).
    pub fn clear(&mut self) {
        self.ij.clear();
        self.force.clear();
        self.lists.clear();
        self.live = false;
    }

    pub fn force_on_j(&self, k: usize) -> Vec3 {
        self.force
            .get(k)
            .map_or(Vec3::zeros(), |f| Vec3::new(f[0], f[1], f[2]))
    }
}

/// Slots of a ball's split list (`SpinFreePairs::lists`) for the pairs where it is j; the
/// next I_SLOTS for those where it is i. At 10 + 10 about 98 % of a genesis' balls fit.
pub const J_SLOTS: usize = 10;
pub const I_SLOTS: usize = 10;
pub const LIST: usize = J_SLOTS + I_SLOTS;
/// First slot of a ball that keeps its plain adjacency list.
pub const NOT_SPLIT: u32 = u32::MAX;

/// Fill `list` (LIST slots, preset to the zero record's offset) from a ball's adjacency
/// entries, or mark it NOT_SPLIT where they do not fit or are not all j before all i.
pub(crate) fn split(entries: &[u32], record: u32, list: &mut [u32]) {
    let nj = entries.iter().take_while(|&&e| e & 1 == 1).count();
    let (js, is) = entries.split_at(nj);
    if js.len() > J_SLOTS || is.len() > I_SLOTS || is.iter().any(|&e| e & 1 == 1) {
        list[0] = NOT_SPLIT;
        return;
    }
    let offset = |e: &u32| (e >> 1) * record;
    for (slot, e) in list[..J_SLOTS].iter_mut().zip(js) {
        *slot = offset(e);
    }
    for (slot, e) in list[J_SLOTS..].iter_mut().zip(is) {
        *slot = offset(e);
    }
}

/// Normal forces of a run of pairs (ball indices `ij`) into `force`. The contact states
/// stay zero: `World::rebuild` clears them in a frictionless world.
pub(crate) fn spin_free_block(laws: &Laws, balls: &Balls, ij: &[[u32; 2]], force: &mut [[f64; 4]]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { block_avx2(laws, balls, ij, force) };
    }
    block_any(laws, balls, ij, force)
}

/// `spin_free_block` one pair at a time (and the vector pass's fallback).
fn block_any(laws: &Laws, balls: &Balls, ij: &[[u32; 2]], force: &mut [[f64; 4]]) {
    for (p, f) in ij.iter().zip(force.iter_mut()) {
        let v = normal_force(laws, balls, p[0] as usize, p[1] as usize);
        *f = [v.x, v.y, v.z, 0.0];
    }
}

/// The frictionless contact force on ball j, as `interaction::frictionless_pair`.
#[inline(always)]
pub(crate) fn normal_force(laws: &Laws, balls: &Balls, i: usize, j: usize) -> Vec3 {
    let dx = balls.pos[j] - balls.pos[i];
    let rs = balls.radius[i] + balls.radius[j];
    if !LinearContact::touching(dx.norm_squared(), rs) {
        return Vec3::zeros();
    }
    let d = dx.norm();
    let n = if d > 0.0 { dx * (1.0 / d) } else { Vec3::x() };
    let overlap = rs - d;
    if overlap <= 0.0 {
        return Vec3::zeros();
    }
    n * (laws.contact.kn(0.5 * rs) * overlap)
}

/// Four pairs at a time: centres in as four f64 each (x, y, z and the next ball's x,
/// unused) and turned into x, y, z lanes by one 4×4 transpose; far and apart pairs masked
/// to +0 as the scalar kernel returns them; forces out by the inverse transpose.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn block_avx2(laws: &Laws, balls: &Balls, ij: &[[u32; 2]], force: &mut [[f64; 4]]) {
    use super::transpose::transpose4;
    use std::arch::x86_64::*;
    let n_balls = balls.pos.len();
    let centres = balls.pos.as_ptr() as *const f64;
    let r = &balls.radius;
    // kn = 4·Ec·R̃ evaluated as LinearContact::kn: (4·Ec)·(0.5·(r1 + r2)).
    let k4 = _mm256_set1_pd(4.0 * laws.contact.modulus_pa);
    let (half, one, zero) = (
        _mm256_set1_pd(0.5),
        _mm256_set1_pd(1.0),
        _mm256_setzero_pd(),
    );
    let groups = ij.len() / 4;
    for g in 0..groups {
        let q = &ij[4 * g..4 * g + 4];
        let f = &mut force[4 * g..4 * g + 4];
        // A four-f64 read of the last ball's centre would run past the array.
        let top = q.iter().fold(0, |m, p| m.max(p[0]).max(p[1]));
        if top as usize + 1 >= n_balls {
            block_any(laws, balls, q, f);
            continue;
        }
        let centre = |b: u32| _mm256_loadu_pd(centres.add(3 * b as usize));
        let [x, y, z, _] =
            transpose4([0, 1, 2, 3].map(|l| _mm256_sub_pd(centre(q[l][1]), centre(q[l][0]))));
        // SAFETY: every index is below n_balls − 1 (`top`, above), so within `r`.
        let rsum = |l: usize| unsafe {
            r.get_unchecked(q[l][0] as usize) + r.get_unchecked(q[l][1] as usize)
        };
        let rs = _mm256_set_pd(rsum(3), rsum(2), rsum(1), rsum(0));
        // (x² + y²) + z², as Vector3::norm_squared.
        let d2 = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y)),
            _mm256_mul_pd(z, z),
        );
        let touch = _mm256_cmp_pd::<_CMP_LT_OQ>(d2, _mm256_mul_pd(rs, rs));
        let d = _mm256_sqrt_pd(d2);
        if _mm256_movemask_pd(_mm256_and_pd(touch, _mm256_cmp_pd::<_CMP_EQ_OQ>(d, zero))) != 0 {
            // Coincident centres: the scalar kernel's normal is x̂.
            block_any(laws, balls, q, f);
            continue;
        }
        let inv = _mm256_div_pd(one, d);
        let overlap = _mm256_sub_pd(rs, d);
        let live = _mm256_and_pd(touch, _mm256_cmp_pd::<_CMP_GT_OQ>(overlap, zero));
        let s = _mm256_mul_pd(_mm256_mul_pd(k4, _mm256_mul_pd(half, rs)), overlap);
        let lane = |c: __m256d| _mm256_and_pd(live, _mm256_mul_pd(_mm256_mul_pd(c, inv), s));
        let rows = transpose4([lane(x), lane(y), lane(z), zero]);
        for (f, v) in f.iter_mut().zip(rows) {
            _mm256_storeu_pd(f.as_mut_ptr(), v);
        }
    }
    block_any(laws, balls, &ij[4 * groups..], &mut force[4 * groups..]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::interaction::pair_kernel;
    use crate::dem::ContactState;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The spin-free pass (four-wide where the CPU has AVX2) against the scalar pair kernel
    /// on touching, just-apart, far and coincident pairs, including pairs with the last ball
    /// and a tail of fewer than four: the same force bits (a zero's sign included).
    #[test]
    fn spin_free_pass_matches_the_pair_kernel() {
        let mut p = crate::params::MicroParams::paper_table4();
        p.friction = 0.0;
        let laws = Laws::from_params(&p);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut balls = Balls::default();
        let n = 301;
        for k in 0..n {
            let r = 1e-3 * rng.gen_range(1.0..1.66);
            let x = Vec3::new(
                rng.gen_range(0.0..0.02),
                rng.gen_range(0.0..0.02),
                rng.gen_range(0.0..0.02),
            );
            balls.push(x, r, 1e-5, 1e-11, k as u32);
        }
        balls.pos[7] = balls.pos[3]; // coincident centres
        let mut pairs = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let cut = balls.radius[i] + balls.radius[j] + 3e-4;
                if (balls.pos[j] - balls.pos[i]).norm() < cut || (i, j) == (3, 7) {
                    let contact = ContactState::default();
                    pairs.push(Pair {
                        i: i as u32,
                        j: j as u32,
                        contact,
                    });
                }
            }
        }
        pairs.push(Pair {
            i: 0,
            j: n as u32 - 1,
            contact: ContactState::default(),
        });
        let (far, touching) = pairs.iter().fold((0, 0), |(f, t), q| {
            let d = (balls.pos[q.j as usize] - balls.pos[q.i as usize]).norm();
            let rs = balls.radius[q.i as usize] + balls.radius[q.j as usize];
            (f + (d >= rs) as usize, t + (d < rs) as usize)
        });
        assert!(far > 20 && touching > 20, "{far} far, {touching} touching");
        assert!(pairs.len() % 4 != 0, "a tail of fewer than four");
        let mut view = SpinFreePairs::default();
        let adj = Adjacency::build(n, pairs.iter().map(|p| (p.i, p.j)));
        view.view(&pairs, &adj);
        let (ij, force) = view.pair_forces_mut();
        spin_free_block(&laws, &balls, ij, force);
        for (k, q) in pairs.iter().enumerate() {
            let mut q2 = *q;
            let want = pair_kernel(&laws, &balls, &mut q2, 1e-7).f2;
            assert_eq!(view.force[k][3], 0.0);
            for (a, b) in want.iter().zip(view.force_on_j(k).iter()) {
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "pair ({}, {}): {a} vs {b}",
                    q.i,
                    q.j
                );
            }
        }
    }
}

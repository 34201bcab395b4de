//! Strain inside the sample: the least-squares affine fit of the displacements of the
//! core balls (CORE_DEPTH_DMIN in from the faces), so E and ν can be read free of the
//! wall contacts and the loose face layer, beside the platen/face values a lab measures.

use crate::dem::{Matrix3, Vec3, World};

/// The core balls at the start of axial loading and their reference positions.
pub struct CoreStrain {
    ids: Vec<u32>,
    x0: Vec<Vec3>,
    mean0: Vec3,
    /// (Σ X'·X'ᵀ)⁻¹ of the reference positions about their mean.
    inv_xx: Matrix3<f64>,
}

impl CoreStrain {
    /// Track the balls whose centre lies more than `depth_m` inside the current ball extent
    /// along every axis. None when fewer than 8 balls are there or they span no volume.
    pub fn new(world: &World, depth_m: f64) -> Option<Self> {
        let b = world.balls();
        let ext: Vec<(f64, f64)> = (0..3)
            .map(|k| super::specimen::ball_extent(world, k))
            .collect();
        let (mut ids, mut x0) = (vec![], vec![]);
        for i in 0..b.len() {
            let p = b.pos[i];
            if (0..3).all(|k| p[k] > ext[k].0 + depth_m && p[k] < ext[k].1 - depth_m) {
                ids.push(b.id[i]);
                x0.push(p);
            }
        }
        if ids.len() < 8 {
            return None;
        }
        let mean0 = x0.iter().sum::<Vec3>() / x0.len() as f64;
        let xx: Matrix3<f64> = x0
            .iter()
            .map(|x| (x - mean0) * (x - mean0).transpose())
            .sum();
        let inv_xx = xx.try_inverse()?;
        Some(Self {
            ids,
            x0,
            mean0,
            inv_xx,
        })
    }

    /// Balls tracked.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Displacement gradient A of the least-squares fit u = A·(X − X̄) + b over the core balls
    /// still present (a ball removed from the world is skipped).
    pub fn gradient(&self, world: &World) -> Matrix3<f64> {
        let b = world.balls();
        let max = b.id.iter().copied().max().unwrap_or(0) as usize;
        let mut idx = vec![usize::MAX; max + 1];
        for (i, &id) in b.id.iter().enumerate() {
            idx[id as usize] = i;
        }
        let pairs: Vec<(Vec3, Vec3)> = self
            .ids
            .iter()
            .zip(&self.x0)
            .filter_map(|(&id, x0)| {
                let i = *idx.get(id as usize)?;
                (i != usize::MAX).then(|| (b.pos[i] - x0, x0 - self.mean0))
            })
            .collect();
        let n = pairs.len().max(1) as f64;
        let u_mean = pairs.iter().map(|(u, _)| u).sum::<Vec3>() / n;
        let ux: Matrix3<f64> = pairs
            .iter()
            .map(|(u, x)| (u - u_mean) * x.transpose())
            .sum();
        ux * self.inv_xx
    }

    /// Normal strains (x, y, z), compression positive, of the core fit.
    pub fn strains(&self, world: &World) -> [f64; 3] {
        let a = self.gradient(world);
        [-a[(0, 0)], -a[(1, 1)], -a[(2, 2)]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::SimSettings;
    use crate::params::MicroParams;

    /// A known affine deformation of a ball lattice (plus a rigid translation and noise-free
    /// rotation-free stretch) is recovered exactly; the face layer is not tracked.
    #[test]
    fn recovers_a_known_affine_field() {
        let mut w = World::new(MicroParams::paper_table4(), SimSettings::default());
        let h = 0.01;
        for i in 0..8 {
            for j in 0..8 {
                for k in 0..8 {
                    w.add_ball(Vec3::new(i as f64 * h, j as f64 * h, k as f64 * h), 0.4 * h);
                }
            }
        }
        let core = CoreStrain::new(&w, 1.5 * h).expect("a core");
        // Extent is [−0.4h, 7.4h]; centres more than 1.5h inside: 2..=5 on each axis.
        assert_eq!(core.len(), 64);
        let f = Matrix3::new(
            -2e-3, 1e-4, 0.0, //
            1e-4, 5e-4, 0.0, //
            0.0, 0.0, 7e-4,
        );
        let t = Vec3::new(3e-4, -1e-4, 2e-4);
        for p in w.balls_mut().pos.iter_mut() {
            *p += f * *p + t;
        }
        let a = core.gradient(&w);
        assert!((a - f).abs().max() < 1e-12, "{a} vs {f}");
        let e = core.strains(&w);
        assert!((e[0] - 2e-3).abs() < 1e-12 && (e[2] + 7e-4).abs() < 1e-12);
    }
}

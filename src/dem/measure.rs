//! Measurements on a world: energies, unbalanced force, coordination, and the
//! measurement-sphere stress (Potyondy & Cundall 2004: σ = −(1−n)/ΣVp · Σ x_c ⊗ F_c,
//! porosity n of the sphere, compression positive). Sums run in fixed chunks.

use super::geometry::PairGeom;
use super::interaction::geom;
use super::laws::Laws;
use super::reduce::{det_norm_sum_count, det_sum};
use super::world::World;
use super::{Matrix3, Vec3};

/// Volume of the intersection of two spheres (radii a, b, centre distance d), m³.
fn lens_volume(a: f64, b: f64, d: f64) -> f64 {
    use std::f64::consts::PI;
    if d >= a + b {
        return 0.0;
    }
    if d <= (a - b).abs() {
        let r = a.min(b);
        return 4.0 / 3.0 * PI * r * r * r;
    }
    PI * (a + b - d).powi(2) * (d * d + 2.0 * d * (a + b) - 3.0 * (a - b).powi(2)) / (12.0 * d)
}

impl World {
    /// Translational + rotational kinetic energy (masses include density scaling), J.
    pub fn kinetic_energy_j(&self) -> f64 {
        let b = &self.balls;
        det_sum(b.len(), |k| {
            0.5 * b.mass[k] * b.vel[k].norm_squared()
                + 0.5 * b.inertia[k] * b.angvel[k].norm_squared()
        })
    }

    /// Elastic energy in contacts, bonds and wall contacts at the current positions, J.
    /// Incremental (shear, moment) histories are first advanced to the current positions,
    /// on copies, exactly as the next step will advance them, so the value is consistent
    /// with the forces the next step applies.
    pub fn strain_energy_j(&self) -> f64 {
        let laws = Laws::from_params(&self.params);
        let b = &self.balls;
        let dt = self.dt;
        let bonds = det_sum(self.records.len(), |k| {
            let mut bd = self.records[k].clone();
            let g = geom(b, bd.i as usize, bd.j as usize, dt);
            let contact_acts = laws.contact_beside(&bd);
            let mut e = 0.0;
            if bd.intact {
                laws.update(&mut bd, &g, dt);
                // A bond that broke in that update has no forces left, hence no energy.
                e += laws.energy(&bd, &g);
            }
            if contact_acts {
                let mut c = bd.contact;
                laws.contact.force(&g, &mut c, dt);
                e += laws.contact.energy(&g, &c);
            }
            e
        });
        let pairs = det_sum(self.pairs.len(), |k| {
            let p = &self.pairs[k];
            let g = geom(b, p.i as usize, p.j as usize, dt);
            let mut c = p.contact;
            laws.contact.force(&g, &mut c, dt);
            laws.contact.energy(&g, &c)
        });
        let mut walls = 0.0;
        for (w, st) in self.walls.iter().zip(&self.wall_state) {
            if !st.enabled {
                continue;
            }
            for k in 0..b.len() {
                let ov = b.radius[k] - w.distance(&b.pos[k]);
                if ov > 0.0 {
                    walls += 0.5 * st.k_n_per_m * ov * ov;
                }
            }
        }
        bonds + pairs + walls
    }

    /// Mean |net force| on the balls over mean |contact force| of the last step (0 when
    /// nothing touches).
    pub fn unbalanced_force_ratio(&self) -> f64 {
        let b = &self.balls;
        if b.is_empty() {
            return 0.0;
        }
        let net = det_sum(b.len(), |k| b.force[k].norm()) / b.len() as f64;
        let n_out = self.records.len() + self.pairs.len();
        let (sum_c, cnt_c) = det_norm_sum_count(n_out, |k| self.force_on_j(k));
        let wall_sum: f64 = self.wall_state.iter().map(|w| w.force_n).sum();
        let wall_cnt: usize = self.wall_state.iter().map(|w| w.contacts).sum();
        let count = cnt_c + wall_cnt as f64;
        if count == 0.0 {
            return 0.0;
        }
        let mean_contact = (sum_c + wall_sum) / count;
        if mean_contact == 0.0 {
            0.0
        } else {
            net / mean_contact
        }
    }

    /// Per ball: touching or bonded ball neighbours plus wall contacts.
    pub fn ball_coordination(&self) -> Vec<u32> {
        let b = &self.balls;
        let mut c = vec![0u32; b.len()];
        let touching = |i: u32, j: u32| {
            let (i, j) = (i as usize, j as usize);
            let r = b.radius[i] + b.radius[j];
            (b.pos[j] - b.pos[i]).norm_squared() < r * r
        };
        let laws = Laws::from_params(&self.params);
        for bd in &self.records {
            if laws.acts(bd, &geom(b, bd.i as usize, bd.j as usize, 0.0)) {
                c[bd.i as usize] += 1;
                c[bd.j as usize] += 1;
            }
        }
        for p in &self.pairs {
            if touching(p.i, p.j) {
                c[p.i as usize] += 1;
                c[p.j as usize] += 1;
            }
        }
        for (w, st) in self.walls.iter().zip(&self.wall_state) {
            if st.enabled {
                for k in 0..b.len() {
                    if w.distance(&b.pos[k]) < b.radius[k] {
                        c[k] += 1;
                    }
                }
            }
        }
        c
    }

    /// Average stress in a measurement sphere, compression positive, Pa. Uses the forces of
    /// the last step with the branch vectors of the balls whose centres lie inside, scaled by
    /// (1 − n)/ΣVp with n the porosity of the sphere.
    pub fn sphere_stress_pa(&self, center: Vec3, radius_m: f64) -> Matrix3<f64> {
        use std::f64::consts::PI;
        let b = &self.balls;
        let inside = |k: usize| (b.pos[k] - center).norm_squared() < radius_m * radius_m;
        let mut sum = Matrix3::zeros();
        let mut vol_inside = 0.0;
        let mut solid = 0.0;
        for k in 0..b.len() {
            let d = (b.pos[k] - center).norm();
            solid += lens_volume(b.radius[k], radius_m, d);
            if inside(k) {
                vol_inside += 4.0 / 3.0 * PI * b.radius[k].powi(3);
            }
        }
        let ij = self
            .records
            .iter()
            .map(|x| (x.i, x.j))
            .chain(self.pairs.iter().map(|p| (p.i, p.j)));
        for (k, (i, j)) in ij.enumerate() {
            let (i, j) = (i as usize, j as usize);
            let (in_i, in_j) = (inside(i), inside(j));
            if !(in_i || in_j) {
                continue;
            }
            let f2 = self.force_on_j(k);
            if f2 == Vec3::zeros() {
                continue;
            }
            let g: PairGeom = geom(b, i, j, 0.0);
            if in_i {
                sum += g.arm1() * (-f2).transpose();
            }
            if in_j {
                sum += g.arm2() * f2.transpose();
            }
        }
        for (w, st) in self.walls.iter().zip(&self.wall_state) {
            if !st.enabled {
                continue;
            }
            for k in 0..b.len() {
                if !inside(k) {
                    continue;
                }
                let dist = w.distance(&b.pos[k]);
                let ov = b.radius[k] - dist;
                if ov > 0.0 {
                    let f = w.normal * (st.k_n_per_m * ov);
                    let arm = -w.normal * dist;
                    sum += arm * f.transpose();
                }
            }
        }
        if vol_inside == 0.0 {
            return Matrix3::zeros();
        }
        let v_sphere = 4.0 / 3.0 * PI * radius_m.powi(3);
        let porosity = 1.0 - (solid / v_sphere).min(1.0);
        let s = -(1.0 - porosity) / vol_inside * sum;
        0.5 * (s + s.transpose())
    }
}

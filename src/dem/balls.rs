//! Particle store: one flat array per quantity over ball index 0..n (structure of arrays),
//! plus a stable id per ball that survives spatial reordering and removal.

use serde::{Deserialize, Serialize};

use super::Vec3;

/// All balls of a world, structure of arrays. Index = current position in the arrays.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Balls {
    pub pos: Vec<Vec3>,
    pub vel: Vec<Vec3>,
    pub angvel: Vec<Vec3>,
    /// Net force of the last step (contacts, bonds, walls; before damping), N.
    pub force: Vec<Vec3>,
    /// Net torque of the last step, N·m.
    pub torque: Vec<Vec3>,
    pub radius: Vec<f64>,
    /// Mass including density scaling, kg.
    pub mass: Vec<f64>,
    /// Moment of inertia 2/5·m·R² including density scaling, kg·m².
    pub inertia: Vec<f64>,
    /// Stable id, survives reordering and removal.
    pub id: Vec<u32>,
}

impl Balls {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    pub(crate) fn push(&mut self, pos: Vec3, radius: f64, mass: f64, inertia: f64, id: u32) {
        self.pos.push(pos);
        self.vel.push(Vec3::zeros());
        self.angvel.push(Vec3::zeros());
        self.force.push(Vec3::zeros());
        self.torque.push(Vec3::zeros());
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(inertia);
        self.id.push(id);
    }

    /// New order: ball k of the result is old ball `order[k]`.
    pub(crate) fn permute(&mut self, order: &[u32]) {
        fn p<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let old = std::mem::take(v);
            *v = order.iter().map(|&o| old[o as usize]).collect();
        }
        p(&mut self.pos, order);
        p(&mut self.vel, order);
        p(&mut self.angvel, order);
        p(&mut self.force, order);
        p(&mut self.torque, order);
        p(&mut self.radius, order);
        p(&mut self.mass, order);
        p(&mut self.inertia, order);
        p(&mut self.id, order);
    }

    /// Keep ball k where `keep[k]`; order of the kept balls is preserved.
    pub(crate) fn retain(&mut self, keep: &[bool]) {
        let order: Vec<u32> = (0..self.len() as u32)
            .filter(|&k| keep[k as usize])
            .collect();
        self.permute(&order);
    }

    pub fn max_radius(&self) -> f64 {
        self.radius.iter().cloned().fold(0.0, f64::max)
    }

    pub fn min_radius(&self) -> f64 {
        self.radius.iter().cloned().fold(f64::INFINITY, f64::min)
    }

    pub fn mean_radius(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            self.radius.iter().sum::<f64>() / self.len() as f64
        }
    }
}

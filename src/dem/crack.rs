//! Crack log entries: one per broken bond, with where, how and when it broke.

use serde::{Deserialize, Serialize};

use super::Vec3;

/// How a bond failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrackMode {
    Tension,
    Shear,
}

/// One broken bond.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Crack {
    /// Bond centre (contact point) when it broke, m.
    pub position: Vec3,
    /// Unit normal of the bond (ball 1 → ball 2) = crack plane normal.
    pub normal: Vec3,
    pub mode: CrackMode,
    /// Bond radius, m (crack disc radius).
    pub radius_m: f64,
    pub step: u64,
    /// The strain tag set by `World::set_strain_tag` when it broke.
    pub strain: f64,
    /// Stable ids of the two balls.
    pub balls: [u32; 2],
}

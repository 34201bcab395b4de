//! The record one interaction writes per step and the block size the force passes work in:
//! shared by the scalar pass (interaction.rs), the vectorised bond kernel (soa_kernel.rs)
//! and the per-ball gather (integrator.rs), so none of them depends on another for it.

use serde::{Deserialize, Serialize};

use super::Vec3;

/// What one interaction exerts in a step: force on ball j (ball i gets −f2) and the
/// torques on ball i (`t[0]`) and ball j (`t[1]`), indexed by side so the gather needs no
/// branch. `repr(C)`: the vector bond kernel stores the first eight components as one run.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PairOut {
    pub f2: Vec3,
    pub t: [Vec3; 2],
}

/// Interactions per block of the force passes.
pub(crate) const BLOCK: usize = 64;

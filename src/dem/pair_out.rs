//! The record one interaction writes per step and the block size the bond pass works in:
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

/// Bonds per block of the bond pass (the vector kernel's lanes). 16: the kernel's scratch
/// (41 rows × 16 lanes, 5 KB), the block's records and the next block's, prefetched, stay
/// in the 32 KB L1 cache; at 64 the scratch alone was 21 KB (measured: 64 → 16 is 1.07× the
/// bench's one-thread rate, with the same curves and crack logs bit for bit).
pub(crate) const BLOCK: usize = 16;

//! The paper's published figures that the reports compare against: the macro-properties of
//! its PFC3D model with Table 4 and that model's size (Mehranpour & Kulatilake 2016). One place, so
//! the calibration and campaign reports quote the same numbers.

/// UCS of the paper's model, MPa.
pub const MODEL_UCS_MPA: f64 = 5.63;
/// Brazilian tensile strength of the paper's model, MPa.
pub const MODEL_TENSILE_MPA: f64 = 1.35;
/// Mohr–Coulomb cohesion (MPa) and friction angle (°) of the paper's model.
pub const MODEL_COHESION_MPA: f64 = 2.0;
pub const MODEL_FRICTION_ANGLE_DEG: f64 = 22.0;
/// Young's modulus (GPa) and Poisson's ratio of the paper's model.
pub const MODEL_E_GPA: f64 = 1.03;
pub const MODEL_POISSON: f64 = 0.22;
/// Balls of the paper's 160 mm cube.
pub const MODEL_BALLS: usize = 103_663;

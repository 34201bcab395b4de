//! Planar frictionless walls: geometry, how each is driven (fixed, velocity, servo to a
//! target stress), and the servo gain rule G = χ·A/(k_wall·N_contacts·Δt).

use serde::{Deserialize, Serialize};

use super::Vec3;

/// How a wall moves along its inward normal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum WallControl {
    Fixed,
    /// Moves along its inward normal at this speed (positive = into the sample).
    Velocity {
        speed_m_s: f64,
    },
    /// Servo: v = G (σ_target − σ_measured) inward, G = χ·A/(k_wall·N_contacts·Δt), |v| ≤ max.
    Servo {
        target_stress_pa: f64,
        chi: f64,
        max_speed_m_s: f64,
    },
}

/// A frictionless plane; balls on the side its normal points to are inside.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// A point on the plane, m.
    pub point: Vec3,
    /// Unit normal pointing INTO the sample.
    pub normal: Vec3,
    pub control: WallControl,
    /// None: params.wall_stiffness_factor × the kn of two mean-radius balls.
    pub stiffness_n_per_m: Option<f64>,
}

impl Wall {
    /// A fixed wall through `point` with the given inward normal (normalised here).
    pub fn new(point: Vec3, inward_normal: Vec3) -> Wall {
        Wall {
            point,
            normal: inward_normal.normalize(),
            control: WallControl::Fixed,
            stiffness_n_per_m: None,
        }
    }

    /// Builder-style control setter.
    pub fn with_control(mut self, control: WallControl) -> Wall {
        self.control = control;
        self
    }

    /// Signed distance of `x` from the plane, positive inside.
    #[inline]
    pub fn distance(&self, x: &Vec3) -> f64 {
        (x - self.point).dot(&self.normal)
    }
}

/// Inward servo speed for a wall: the gain rule of DESIGN.md, capped at ±max_speed.
/// Without contacts the gain is unbounded, so the wall moves at the cap toward its target.
pub fn servo_speed(
    stress_pa: f64,
    target_pa: f64,
    chi: f64,
    max_speed: f64,
    area_m2: f64,
    k_wall: f64,
    n_contacts: usize,
    dt: f64,
) -> f64 {
    let err = target_pa - stress_pa;
    if n_contacts == 0 {
        return if err > 0.0 {
            max_speed
        } else if err < 0.0 {
            -max_speed
        } else {
            0.0
        };
    }
    let g = chi * area_m2 / (k_wall * n_contacts as f64 * dt);
    (g * err).clamp(-max_speed, max_speed)
}

/// Per-wall state the engine keeps beside the user-visible `Wall`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct WallState {
    pub enabled: bool,
    /// Inward speed used in the last step, m/s.
    pub speed_m_s: f64,
    /// Stiffness in use, N/m.
    pub k_n_per_m: f64,
    /// Area set by the user for walls outside a box, m².
    pub area_override_m2: Option<f64>,
    /// Balls within radius + skin of the plane at the last neighbour build.
    pub candidates: Vec<u32>,
    /// Compressive normal force of the balls on the wall in the last step, N.
    pub force_n: f64,
    pub contacts: usize,
    pub point_at_build: Vec3,
    /// Work done by the wall on the balls so far, J.
    pub work_j: f64,
}

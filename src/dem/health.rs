//! Health checks run every `check_every` steps: non-finite state, runaway motion (a ball
//! moving more than half its radius per step) and balls escaping through box walls. Each
//! error names the likely cause: a time step too large for the stiffness, or walls too fast.

use super::error::DemError;
use super::world::World;

impl World {
    /// The likeliest reason for an instability, judged from wall speeds and the time step.
    pub(crate) fn likely_cause(&self) -> String {
        let rmin = self.balls.min_radius();
        let mut worst: Option<(usize, f64)> = None;
        for (w, st) in self.wall_state.iter().enumerate() {
            if !st.enabled {
                continue;
            }
            let per_step = st.speed_m_s.abs() * self.dt;
            if worst.is_none_or(|(_, s)| per_step > s) {
                worst = Some((w, per_step));
            }
        }
        if let Some((w, per_step)) = worst {
            if per_step > 0.01 * rmin {
                return format!(
                    "wall velocity too high: wall {w} moves {per_step:.3e} m per step, more than 1 % of the smallest radius {rmin:.3e} m; lower the platen speed or the servo max_speed_m_s"
                );
            }
        }
        format!(
            "time step too large for stiffness (dt = {:.3e} s, dt_safety = {}, density_scale = {}); lower dt_safety or fixed_dt_s, or check the stiffness parameters",
            self.dt, self.settings.dt_safety, self.settings.density_scale
        )
    }

    pub(crate) fn health_check(&self) -> Result<(), DemError> {
        let b = &self.balls;
        for k in 0..b.len() {
            let what = if !b.pos[k].iter().all(|v| v.is_finite()) {
                Some("position")
            } else if !b.vel[k].iter().all(|v| v.is_finite())
                || !b.angvel[k].iter().all(|v| v.is_finite())
            {
                Some("velocity")
            } else if !b.force[k].iter().all(|v| v.is_finite()) {
                Some("force")
            } else {
                None
            };
            if let Some(what) = what {
                return Err(DemError::NonFinite {
                    step: self.steps,
                    ball: b.id[k],
                    what,
                    cause: self.likely_cause(),
                });
            }
            let per_step = b.vel[k].norm() * self.dt;
            if per_step > 0.5 * b.radius[k] {
                return Err(DemError::EnergyRunaway {
                    step: self.steps,
                    ball: b.id[k],
                    per_step_m: per_step,
                    radius_m: b.radius[k],
                    cause: self.likely_cause(),
                });
            }
        }
        if let Some(ids) = self.box_walls {
            let rmax = b.max_radius();
            for &w in &ids {
                if !self.wall_state[w].enabled {
                    continue;
                }
                let wall = &self.walls[w];
                for k in 0..b.len() {
                    if wall.distance(&b.pos[k]) < -2.0 * rmax {
                        return Err(DemError::Escaped {
                            step: self.steps,
                            ball: b.id[k],
                            wall: w,
                            cause: self.likely_cause(),
                        });
                    }
                }
            }
        }
        Ok(())
    }
}

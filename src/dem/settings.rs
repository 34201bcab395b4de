//! Run settings that are not material parameters: time-step safety, density scaling,
//! Verlet skin, health-check period.

use serde::{Deserialize, Serialize};

/// Run settings that are not material parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SimSettings {
    /// Fraction of the critical time step 2/ω_max (Gershgorin bound over all springs).
    pub dt_safety: f64,
    /// Multiplies all masses and inertias (quasi-static speed-up); 1.0 = off. Report it.
    pub density_scale: f64,
    /// Verlet skin; None: 0.25 × the mean radius.
    pub verlet_skin_m: Option<f64>,
    /// Health check period in steps.
    pub check_every: u64,
    /// Use this time step instead of the automatic one (tests, convergence studies).
    pub fixed_dt_s: Option<f64>,
    /// Leave the shear springs of frictionless, rolling-free unbonded contacts out of the
    /// automatic time step: they carry no force (frictionless genesis: a 1.5× longer step).
    pub shear_free_dt: bool,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt_safety: 0.8,
            density_scale: 1.0,
            verlet_skin_m: None,
            check_every: 100,
            fixed_dt_s: None,
            shear_free_dt: false,
        }
    }
}

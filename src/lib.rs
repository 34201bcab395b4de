//! rockfit: calibrate a bonded-particle (DEM) model of intact rock to
//! laboratory tests, run virtual true-triaxial tests with it, and fit the
//! major intact-rock failure criteria to the strengths.
//!
//! Data flow (see `../shared/DESIGN.md`): `lab` → `calibrate` → `labtest` →
//! `dem`; `campaign` → strengths → `criteria` → `study`. `dem` knows nothing of
//! calibration; `criteria` knows nothing of DEM.

pub mod calibrate;
pub mod campaign;
pub mod criteria;
pub mod dem;
pub mod io;
pub mod lab;
pub mod labtest;
pub mod params;
pub mod progress;
pub mod study;

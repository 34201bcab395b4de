//! rockfit: calibrate a bonded-particle (DEM) model of intact rock to
//! laboratory tests, run virtual true-triaxial tests with it, and fit the
//! major intact-rock failure criteria to the strengths.
//!
//! Data flow (see `../shared/DESIGN.md`): `measured` → `calibrate` → `virtual_lab` →
//! `dem`; `campaign` → strengths → `criteria` → `stability`. `dem` knows nothing of
//! calibration; `criteria` knows nothing of DEM.

pub mod bench;
pub mod calibrate;
pub mod campaign;
pub mod criteria;
pub mod dem;
pub mod diagnose;
pub mod interrupt;
pub mod io;
pub mod lock;
pub mod manifest;
pub mod measured;
pub mod paper;
pub mod params;
pub mod posterior;
pub mod progress;
pub mod stability;
pub mod stats;
pub mod svg;
pub mod virtual_lab;

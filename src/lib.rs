//! rockfit: calibrate a bonded-particle (DEM) model of intact rock to
//! laboratory tests, run virtual true-triaxial tests with it, and fit the
//! major intact-rock failure criteria to the strengths.
//!
//! Data flow: `measured` → `calibrate` → `virtual_lab` → `dem`; `campaign` → strengths →
//! `criteria` → `stability`. `dem` knows nothing of calibration; `criteria` knows nothing of
//! DEM. README.md ("What happens, in order", "Layout") walks through it; docs/ has a page
//! per layer with its equations.
//!
//! Each command is a library function over a plain options struct that checks its own
//! options (`calibrate::command`, `virtual_lab::command`, `campaign::command`,
//! `stability::fit_command`, `stability::command`, `bench::command`, `diagnose::command`);
//! the library has no command-line parser. The `rockfit` binary (src/main.rs, src/cli/) and
//! the Python package (python/) fill those structs.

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

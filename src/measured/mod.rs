//! Measured laboratory data (UCS, triaxial, true-triaxial, Brazilian tests,
//! optional stress–strain curves) read from one CSV file per rock, and the
//! macro properties derived from it (UCS, T, E, ν, c, φ, each with scatter).

pub mod curve;
pub mod data;
pub mod macros;
pub mod mohr_coulomb;
pub mod plausible;
pub mod read;

pub use data::{BrazilianTest, CompressionKind, CompressionTest, Curve, LabData};
pub use macros::{MacroProps, Stat, TensileCheck};
pub use mohr_coulomb::{fit_mohr_coulomb, MohrCoulombFit};
pub use plausible::{read_checked, LabChecks};
pub use read::{parse_lab, read_curve_file, read_lab_file, LabError};

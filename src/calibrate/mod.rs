//! Calibration of micro-parameters to laboratory targets: the Yang et al. sequence as argmin problems over virtual tests.

pub mod cli;

//! Stability studies of fitted criteria: limited data, cross-validation, bootstrap.

pub mod cli;

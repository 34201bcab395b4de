//! Calibration of micro-parameters to laboratory targets: the Yang et al.
//! sequence as argmin problems whose cost function is a set of virtual tests,
//! averaged over sample seeds, checkpointed, observed and reported.

pub mod command;
pub mod config;
pub mod dem_backend;
pub mod driver;
pub mod evaluate;
pub mod family;
pub mod identify;
pub mod knob;
pub mod limits;
pub mod measure;
pub mod model;
pub mod multires;
pub mod observer;
pub mod plan;
pub mod plots;
pub mod problems;
pub mod report;
pub mod store;
pub mod virtual_tests;
pub mod waves;

pub use command::CalibrateOptions;
pub use driver::{calibrate, Calibration, DriverConfig, ModelProps, Targets};
pub use evaluate::{Evaluator, SeedStats, TestStats};
pub use limits::Limit;
pub use model::Model;
pub use store::Store;
pub use virtual_tests::{Outcome, VirtualLab, VirtualTest};

//! `rockfit diagnose`: re-simulate every measured observation with the calibrated model,
//! flag what is beyond noise, name the cause from a catalogue of signatures, then repair:
//! calibrate every candidate model that can answer it in full and accept the best beyond noise.

pub mod causes;
pub mod command;
pub mod compare;
pub mod noise;
pub mod report;
pub mod select;
pub mod slurm;

pub use causes::{name_causes, NamedCause, CAUSE_IDS};
pub use compare::{observe, tests_for, LabView, Observation};
pub use noise::Z_THRESHOLD;

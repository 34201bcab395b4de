//! `rockfit diagnose`: re-simulate every measured observation with the calibrated model,
//! flag what is beyond noise, name the cause from a catalogue of signatures, switch on the
//! extension that answers it, refit and score the gain on held-out observations.

pub mod causes;
pub mod cli;
pub mod compare;
pub mod extend;
pub mod noise;
pub mod report;

pub use causes::{name_causes, NamedCause, CAUSE_IDS};
pub use compare::{observe, tests_for, LabView, Observation};
pub use noise::Z_THRESHOLD;

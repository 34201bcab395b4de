//! True-triaxial campaigns: schedules of (σ3, σ2) states run as virtual tests, written as strengths tables.

pub mod cli;

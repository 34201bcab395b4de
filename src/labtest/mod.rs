//! Virtual laboratory tests (UCS, triaxial, true-triaxial, Brazilian) driving a `dem` world, and curve analysis.

pub mod cli;

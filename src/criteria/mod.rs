//! Intact-rock failure criteria, stress-state tables and fitting. Knows nothing of DEM: it fits any σ1, σ2, σ3 table.

pub mod cli;

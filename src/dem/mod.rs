//! The DEM engine: particles, neighbour search, contact and bond laws, walls and servos, integrator. Knows nothing of calibration or lab tests.

pub mod cli;

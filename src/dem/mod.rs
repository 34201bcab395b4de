//! The DEM engine: particles, neighbour search, contact and bond laws, walls and servos,
//! integrator, health checks and measurement. Knows nothing of calibration or lab tests;
//! `World` (world.rs) ties the parts together and is the public entry point.

pub mod adjacency;
pub mod balls;
pub mod crack;
pub mod error;
pub mod geometry;
pub mod grains;
pub mod health;
pub mod integrator;
pub mod interaction;
pub mod laws;
pub mod measure;
pub mod morton;
pub mod neighbour;
pub mod pair_out;
pub mod pair_record;
pub mod record_state;
pub mod reduce;
pub mod settings;
pub mod snapshot;
pub mod soa_kernel;
pub(crate) mod spin_free;
pub mod timestep;
#[cfg(target_arch = "x86_64")]
pub(crate) mod transpose;
pub mod vtk;
pub mod wall;
pub mod world;

pub use nalgebra::{Matrix3, Vector3};
/// Three-vector of f64, SI units.
pub type Vec3 = Vector3<f64>;

pub use balls::Balls;
pub use crack::{Crack, CrackMode};
pub use error::DemError;
pub use interaction::{ContactInfo, Pair};
pub use laws::linear_contact::ContactState;
pub use laws::LawKind;
pub use pair_out::PairOut;
pub use pair_record::PairRecord;
pub use settings::SimSettings;
pub use wall::{Wall, WallControl};
pub use world::World;

//! Virtual laboratory tests (UCS, triaxial, true-triaxial, Brazilian) driving a
//! `dem` world: PFC-style sample genesis with a geometry cache, loading paths with
//! servo walls, curve analysis (peak, E and ν at 50 % of peak), crack logs and
//! stereonets, and the outputs (CSV, JSON, SVG).
//!
//! # Library API (for `calibrate` and `campaign`)
//!
//! ```no_run
//! use rockfit::virtual_lab::{run_test, RunOptions, SampleSpec, TestSpec};
//! use rockfit::params::MicroParams;
//! let params = MicroParams::paper_table4();
//! let sample = SampleSpec::cube(0.16, 15.0, 1);          // 160 mm cube, L/Dmin = 15, seed 1
//! let r = run_test(&params, &sample, &TestSpec::Ucs, &RunOptions::default()).unwrap();
//! println!("UCS {:.2} MPa (sphere {:.2}), E {:.2} GPa, ν {:.3}",
//!     r.peak_stress_pa * 1e-6, r.sphere_peak_stress_pa * 1e-6, r.young_modulus_pa * 1e-9, r.poisson_ratio);
//! ```
//!
//! - [`SampleSpec`] `{ shape: Cube{side_m} | Disc{diameter_m, thickness_m}, resolution
//!   (size/Dmin), radius_ratio, seed }`. Same spec → same packed geometry: it is generated
//!   once and cached in memory and under `RunOptions::cache_dir` (default `cache/samples`,
//!   bincode), independent of the micro-parameters. Each call then only installs the
//!   parameters, bonds every contact and relaxes (cheap).
//! - [`TestSpec`] `::{Ucs, Triaxial{confining_pa}, TrueTriaxial{sigma2_pa, sigma3_pa},
//!   Brazilian}`; σ1 along z, σ2 along y, σ3 along x; compression positive. The one test
//!   kind of the crate (calibration and studies too); `spec::mpa` gives its MPa JSON form.
//! - [`run_test`]`(&MicroParams, &SampleSpec, &TestSpec, &RunOptions) -> Result<TestResult>`:
//!   callable from many rayon tasks at once (each call owns its world).
//!   [`run_with_rate_check`] runs it again at half the loading rate.
//! - [`TestResult`]: `peak_stress_pa` (wall method), `sphere_peak_stress_pa`,
//!   `young_modulus_pa` / `poisson_ratio` (TANGENT at 50 % of peak; secants also given;
//!   `moduli_method` says so), `tensile_strength_pa` (Brazilian, = 2·`peak_platen_force_n`/(πDt)),
//!   `curve` (wall and sphere stresses, strains, platen force, cumulative cracks by mode),
//!   `cracks` (position, unit normal for the stereonet, mode, axial strain when they
//!   formed), crack counts at peak and at the end, `steps`, `wall_time_s`, `vtk_files`.
//! - Samples: the cube is packed in six servo walls; the Brazilian disc (axis y, loaded
//!   along z) is packed directly in a 36-face prism mould (a carved disc offers the platens
//!   a single protruding ball at coarse resolution).
//! - Defaults ([`RunOptions::default`]): axial strain per step 3e-6 / resolution (2e-7 at the
//!   quick L/Dmin = 15; quasi-static check < 2 %), no density scaling (it only relabels time),
//!   stop at 80 % of peak after the peak or at 3 % strain; `vtk_dir` = Some(folder) writes
//!   VTK frames of the axial stage every `vtk_every_strain`.

pub mod cache;
pub mod command;
pub mod core_strain;
pub mod cost;
pub mod curve;
pub mod genesis;
pub mod output;
pub mod plot;
pub mod result;
pub mod run;
pub mod spec;
pub mod specimen;
pub mod stereonet;

pub use result::{
    CrackCounts, CrackRecord, CurvePoint, CurveReading, RateCheck, SampleInfo, StopReason,
    TestResult,
};
pub use run::{run_test, run_with_rate_check};
pub use spec::{
    RunOptions, SampleShape, SampleSpec, TestSpec, DEFAULT_RESOLUTION, PAPER_RADIUS_RATIO,
    PAPER_RESOLUTION,
};

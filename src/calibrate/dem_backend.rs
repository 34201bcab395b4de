//! The virtual laboratory the calibration runs: `virtual_lab` tests on DEM samples
//! (a cube of the lab's size at L/Dmin = resolution, a Brazilian disc of the
//! lab's diameter at D/Dmin = max(resolution, 15)), translated into calibration outcomes.

use std::path::PathBuf;

use anyhow::Result;

use super::virtual_tests::{thin_curve, Outcome, VirtualLab, VirtualTest};
use crate::params::MicroParams;
use crate::virtual_lab::{run_test, RunOptions, SampleSpec, TestSpec};

/// Curve points kept per outcome in the checkpoint.
const CURVE_POINTS: usize = 150;

pub use crate::virtual_lab::spec::MIN_DISC_RESOLUTION;

/// DEM-backed virtual lab.
#[derive(Clone, Debug)]
pub struct DemLab {
    /// Cube side of the compression tests, m.
    pub cube_side_m: f64,
    /// Brazilian disc diameter, m (thickness D/2).
    pub disc_diameter_m: f64,
    /// Cube side / Dmin.
    pub resolution: f64,
    /// Disc diameter / Dmin: max(resolution, MIN_DISC_RESOLUTION).
    pub disc_resolution: f64,
    /// Loading and stop options of the tests to failure.
    pub options: RunOptions,
    /// Axial strain at which an elastic test stops.
    pub elastic_strain: f64,
}

impl DemLab {
    pub fn new(
        cube_side_m: f64,
        disc_diameter_m: f64,
        resolution: f64,
        sample_cache: Option<PathBuf>,
    ) -> Self {
        let options = RunOptions {
            cache_dir: sample_cache,
            ..RunOptions::default()
        };
        DemLab {
            cube_side_m,
            disc_diameter_m,
            resolution,
            disc_resolution: resolution.max(MIN_DISC_RESOLUTION),
            options,
            elastic_strain: 0.003,
        }
    }
}

impl VirtualLab for DemLab {
    fn run(&self, params: &MicroParams, test: &VirtualTest, seed: u64) -> Result<Outcome> {
        let mut opts = self.options.clone();
        let spec = match *test {
            VirtualTest::Elastic => {
                opts.max_axial_strain = self.elastic_strain;
                // Unbreakable bonds never end the schedule's fast stage, so E and ν would be
                // read at its rate: the elastic test keeps the quasi-static one.
                opts.fast_elastic_factor = 1.0;
                TestSpec::Ucs
            }
            VirtualTest::Test(t) => t,
        };
        let sample = if spec.needs_disc() {
            SampleSpec::disc(self.disc_diameter_m, self.disc_resolution, seed)
        } else {
            SampleSpec::cube(self.cube_side_m, self.resolution, seed)
        };
        let r = run_test(params, &sample, &spec, &opts)?;
        let brazilian = spec.needs_disc();
        let curve = r.measured_curve();
        let peak_pa = if brazilian {
            r.tensile_strength_pa.unwrap_or(r.peak_stress_pa)
        } else {
            r.peak_stress_pa
        };
        Ok(Outcome {
            peak_mpa: peak_pa / 1e6,
            youngs_modulus_gpa: (!brazilian && r.young_modulus_pa > 0.0)
                .then(|| r.young_modulus_pa / 1e9),
            poisson_ratio: (!brazilian && r.young_modulus_pa > 0.0).then_some(r.poisson_ratio),
            cracks_tension: r.cracks_total.tension,
            cracks_shear: r.cracks_total.shear,
            steps: r.steps,
            wall_s: r.wall_time_s,
            stop: serde_json::to_value(r.stop_reason)?
                .as_str()
                .unwrap_or("")
                .to_string(),
            curve: thin_curve(&curve, CURVE_POINTS),
        })
    }

    fn fingerprint(&self) -> String {
        let o = &self.options;
        format!(
            "dem-lab v6: genesis v{}, cube {} m, disc {} m, L/Dmin {}, disc D/Dmin {}, rr 1.66, elastic strain {}, rate {}, fast elastic {}, mid rate {}, seat {} MPa, density scale {}, stop {}, max strain {}, chi {}",
            crate::virtual_lab::genesis::GENESIS_VERSION,
            self.cube_side_m,
            self.disc_diameter_m,
            self.resolution,
            self.disc_resolution,
            self.elastic_strain,
            o.strain_per_step.map_or("auto".to_string(), |r| r.to_string()),
            o.fast_elastic_factor,
            o.mid_rate_factor,
            o.seat_stress_pa * 1e-6,
            o.density_scale,
            o.stop_fraction,
            o.max_axial_strain,
            o.servo_chi
        )
    }

    fn resolution(&self) -> f64 {
        self.resolution
    }
}

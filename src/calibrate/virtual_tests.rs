//! The calibration's view of the virtual laboratory: which test to run, what
//! it returns, and the trait the driver calls. The DEM-backed implementation
//! (`DemLab`, in `dem_backend.rs`) runs `virtual_lab`; the driver knows only this trait.

use serde::{Deserialize, Serialize};

use crate::measured::Curve;
use crate::params::MicroParams;
use crate::virtual_lab::spec::{TestSpec, TestSpecMpa};

/// A virtual test as the calibration asks for it: a [`TestSpec`], or the elastic probe.
/// Stored in the MPa form of `TestSpec` (`{"kind": "triaxial", "sigma3_mpa": 1.11}`) plus
/// `{"kind": "elastic"}`: the checkpoint keys and histories of earlier runs read unchanged.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(into = "TestSpecMpa", try_from = "TestSpecMpa")]
pub enum VirtualTest {
    /// UCS loaded only to a small axial strain (bonds made unbreakable by the
    /// caller): E and ν without paying for a failure.
    Elastic,
    /// A test to failure (UCS, triaxial, Brazilian).
    Test(TestSpec),
}

const ELASTIC: &str = "elastic";

impl VirtualTest {
    pub fn ucs() -> Self {
        VirtualTest::Test(TestSpec::Ucs)
    }
    /// Conventional triaxial, σ2 = σ3 = `sigma3_mpa`.
    pub fn triaxial_mpa(sigma3_mpa: f64) -> Self {
        VirtualTest::Test(TestSpec::triaxial_mpa(sigma3_mpa))
    }
    /// True triaxial at σ2 > σ3 (MPa).
    pub fn true_triaxial_mpa(sigma2_mpa: f64, sigma3_mpa: f64) -> Self {
        VirtualTest::Test(TestSpec::true_triaxial_mpa(sigma2_mpa, sigma3_mpa))
    }
    pub fn brazilian() -> Self {
        VirtualTest::Test(TestSpec::Brazilian)
    }
    /// Its kind, as the run-size cap prices it.
    pub fn cost_kind(&self) -> crate::virtual_lab::cost::TestKind {
        match self {
            VirtualTest::Elastic => crate::virtual_lab::cost::TestKind::Elastic,
            VirtualTest::Test(t) => crate::virtual_lab::cost::TestKind::of(t),
        }
    }
    /// Short label for tables and histories.
    pub fn label(&self) -> String {
        match self {
            VirtualTest::Elastic => ELASTIC.into(),
            VirtualTest::Test(t) => t.caption(),
        }
    }
    /// σ2, MPa (0 for UCS-like tests).
    pub fn sigma2_mpa(&self) -> f64 {
        match self {
            VirtualTest::Elastic => 0.0,
            VirtualTest::Test(t) => t.sigma2_mpa(),
        }
    }
    /// Confinement σ3, MPa (0 for UCS-like tests).
    pub fn sigma3_mpa(&self) -> f64 {
        match self {
            VirtualTest::Elastic => 0.0,
            VirtualTest::Test(t) => t.sigma3_mpa(),
        }
    }
    /// Whether this is a UCS or conventional triaxial test to failure (a point of σ1(σ3)).
    pub fn is_compression(&self) -> bool {
        matches!(self, VirtualTest::Test(t) if t.conventional_sigma3_mpa().is_some())
    }
    /// The UCS-loaded probe or the UCS itself: both give E and ν.
    pub fn is_ucs_like(&self) -> bool {
        matches!(
            self,
            VirtualTest::Elastic | VirtualTest::Test(TestSpec::Ucs)
        )
    }
}

impl From<VirtualTest> for TestSpecMpa {
    fn from(t: VirtualTest) -> Self {
        match t {
            VirtualTest::Elastic => TestSpecMpa {
                kind: ELASTIC.into(),
                ..Default::default()
            },
            VirtualTest::Test(t) => t.into(),
        }
    }
}

impl TryFrom<TestSpecMpa> for VirtualTest {
    type Error = String;
    fn try_from(w: TestSpecMpa) -> Result<Self, String> {
        if w.kind == ELASTIC {
            let empty = TestSpecMpa {
                kind: ELASTIC.into(),
                ..Default::default()
            };
            return if w == empty {
                Ok(VirtualTest::Elastic)
            } else {
                Err("test `elastic` takes no stresses".into())
            };
        }
        TestSpec::try_from(w).map(VirtualTest::Test)
    }
}

/// What one virtual test on one sample seed gave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Peak axial stress (Brazilian: peak 2P/(πDt)), MPa.
    pub peak_mpa: f64,
    /// Tangent E at 50 % of the peak, GPa (None where the test gives none, e.g. Brazilian).
    pub youngs_modulus_gpa: Option<f64>,
    /// Tangent ν at 50 % of the peak.
    pub poisson_ratio: Option<f64>,
    pub cracks_tension: usize,
    pub cracks_shear: usize,
    /// DEM steps the test took.
    pub steps: u64,
    /// Wall time of the run, s (0 when it came from the checkpoint).
    pub wall_s: f64,
    /// Why the loading stopped (e.g. post_peak_drop, strain_limit).
    pub stop: String,
    /// The stress–strain curve, thinned to a few hundred points.
    pub curve: Curve,
}

/// Runs virtual tests. Implementations must be deterministic: same params,
/// test and seed → same outcome.
pub trait VirtualLab: Sync {
    /// Run `test` on the sample of `seed` with `params`.
    fn run(&self, params: &MicroParams, test: &VirtualTest, seed: u64) -> anyhow::Result<Outcome>;
    /// Everything besides params, test and seed that changes an outcome
    /// (resolution, sample size, loading rate...): part of the checkpoint key.
    fn fingerprint(&self) -> String;
    /// Sample resolution L/Dmin.
    fn resolution(&self) -> f64;
}

/// Keep at most `max` points of a curve, evenly by index, always keeping the peak and the ends.
pub fn thin_curve(c: &Curve, max: usize) -> Curve {
    let n = c.len();
    if n <= max || max < 3 {
        return c.clone();
    }
    let ipk = c
        .axial_stress_mpa
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |a, (i, &s)| if s > a.1 { (i, s) } else { a })
        .0;
    let mut idx: Vec<usize> = (0..max).map(|k| k * (n - 1) / (max - 1)).collect();
    idx.push(ipk);
    idx.sort_unstable();
    idx.dedup();
    Curve {
        axial_strain: idx.iter().map(|&i| c.axial_strain[i]).collect(),
        axial_stress_mpa: idx.iter().map(|&i| c.axial_stress_mpa[i]).collect(),
        lateral_strain: c
            .lateral_strain
            .as_ref()
            .map(|l| idx.iter().map(|&i| l[i]).collect()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The checkpoint keys (`store::key`) and the histories hold these exact texts, written
    /// when `VirtualTest` was its own enum: they must read and write unchanged.
    #[test]
    fn stored_forms_are_those_of_earlier_runs() {
        let forms = [
            (VirtualTest::Elastic, r#"{"kind":"elastic"}"#),
            (VirtualTest::ucs(), r#"{"kind":"ucs"}"#),
            (
                VirtualTest::triaxial_mpa(0.53),
                r#"{"kind":"triaxial","sigma3_mpa":0.53}"#,
            ),
            (
                VirtualTest::triaxial_mpa(1.11),
                r#"{"kind":"triaxial","sigma3_mpa":1.11}"#,
            ),
            (
                VirtualTest::triaxial_mpa(1.64),
                r#"{"kind":"triaxial","sigma3_mpa":1.64}"#,
            ),
            (VirtualTest::brazilian(), r#"{"kind":"brazilian"}"#),
        ];
        for (t, text) in forms {
            assert_eq!(serde_json::to_string(&t).unwrap(), text);
            assert_eq!(serde_json::from_str::<VirtualTest>(text).unwrap(), t);
        }
        let key = crate::calibrate::store::key(
            &MicroParams::paper_table4(),
            &VirtualTest::triaxial_mpa(1.11),
            2,
            "fp",
        );
        assert!(
            key.ends_with(r#",{"kind":"triaxial","sigma3_mpa":1.11},2,"fp"]"#),
            "{key}"
        );
        // the triaxial runs at the stress the lab file gives, in Pa
        assert_eq!(
            VirtualTest::triaxial_mpa(1.11),
            VirtualTest::Test(TestSpec::Triaxial {
                confining_pa: 1.11 * 1e6
            })
        );
        assert_eq!(VirtualTest::triaxial_mpa(1.11).label(), "triaxial σ3=1.11");
        assert_eq!(VirtualTest::Elastic.label(), "elastic");
        for bad in [
            r#"{"kind":"elastic","sigma3_mpa":1}"#,
            r#"{"kind":"ucs","colour":1}"#,
            r#"{"kind":"shear"}"#,
        ] {
            assert!(serde_json::from_str::<VirtualTest>(bad).is_err(), "{bad}");
        }
    }
}

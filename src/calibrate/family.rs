//! The model family a calibration fits (`calibrate --model`): what it switches on in the start
//! and how it changes the Yang plan. The same stages and report serve every family, so the
//! diagnosis's model selection calibrates each candidate exactly as a user would.

use serde::{Deserialize, Serialize};

use super::knob::Knob;
use super::plan::Plan;
use crate::params::{BondKind, MicroParams};

/// Rolling resistance a `rolling_resistance` calibration starts from when the start has none.
pub const ROLLING_RESISTANCE_START: f64 = 0.2;
/// Search range of μr where it stands in for μ (reports/extensions reaches φ 51° at 0.5).
pub const ROLLING_RESISTANCE_RANGE: (f64, f64) = (0.0, 1.0);

/// A family of the bonded-particle model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
#[value(rename_all = "snake_case")]
pub enum Model {
    /// Parallel bonds (Potyondy & Cundall 2004), the paper's model.
    #[default]
    ParallelBond,
    /// Flat joints (Potyondy 2012): bonded interfaces that keep resisting rotation while
    /// partly broken; lower ν at physical kr and higher T against UCS.
    FlatJoint,
    /// Parallel bonds with rolling resistance μr fitting φ in stage 5, μ held at the start's:
    /// interlocking for steep envelopes, μ kept physical.
    RollingResistance,
}

impl Model {
    pub fn id(self) -> &'static str {
        match self {
            Model::ParallelBond => "parallel_bond",
            Model::FlatJoint => "flat_joint",
            Model::RollingResistance => "rolling_resistance",
        }
    }

    pub fn words(self) -> &'static str {
        match self {
            Model::ParallelBond => "parallel bonds",
            Model::FlatJoint => "flat joints",
            Model::RollingResistance => {
                "parallel bonds with rolling resistance (μr fits φ, μ held)"
            }
        }
    }

    /// The family a start file already is (`bond_kind`); rolling resistance only by name.
    pub fn of(p: &MicroParams) -> Model {
        match p.bond_kind {
            BondKind::FlatJoint => Model::FlatJoint,
            _ => Model::ParallelBond,
        }
    }

    /// `start` switched to this family (its other fields kept).
    pub fn start(self, start: &MicroParams) -> MicroParams {
        let mut p = start.clone();
        match self {
            Model::ParallelBond => p.bond_kind = BondKind::Parallel,
            Model::FlatJoint => p.bond_kind = BondKind::FlatJoint,
            Model::RollingResistance => {
                p.bond_kind = BondKind::Parallel;
                if p.rolling_resistance <= 0.0 {
                    p.rolling_resistance = ROLLING_RESISTANCE_START;
                }
            }
        }
        p
    }

    /// The plan changed for this family: rolling resistance takes μ's place in stage 5 and
    /// in the polish.
    pub fn adapt(self, plan: &mut Plan) {
        if self != Model::RollingResistance {
            return;
        }
        let rr = Knob::field("rolling_resistance").expect("rolling_resistance is a field");
        if let Some(f) = plan.friction.as_mut() {
            f.name = "5 μr for φ".into();
            f.knob = rr.clone();
            f.range = ROLLING_RESISTANCE_RANGE;
        }
        if let Some(p) = plan.polish.as_mut() {
            let s = &mut p.simplex;
            for (k, b) in s.knobs.iter_mut().zip(s.bounds.iter_mut()) {
                if *k == Knob::friction() {
                    *k = rr.clone();
                    *b = ROLLING_RESISTANCE_RANGE;
                }
            }
        }
    }

    /// Parameters the plan fits: Ec, kr, the strength and the φ knob; the polish frees
    /// σ̄c ≠ τ̄c, one more.
    pub fn fitted_parameters(self, polished: bool) -> usize {
        4 + usize::from(polished)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::{DriverConfig, Targets};

    #[test]
    fn rolling_resistance_takes_the_place_of_friction_in_stage_5_and_the_polish() {
        let t = Targets {
            youngs_modulus_gpa: 1.0,
            poisson_ratio: 0.2,
            ucs_mpa: 5.0,
            friction_angle_deg: Some(40.0),
            tensile_mpa: Some(1.0),
            confinements_mpa: vec![1.0, 2.0],
        };
        let mut plan = Plan::yang(&t, &DriverConfig::default());
        Model::RollingResistance.adapt(&mut plan);
        let rr = Knob::field("rolling_resistance").unwrap();
        assert_eq!(plan.friction.as_ref().unwrap().knob, rr);
        let s = &plan.polish.as_ref().unwrap().simplex;
        assert!(s.knobs.contains(&rr) && !s.knobs.contains(&Knob::friction()));
        let p = Model::RollingResistance.start(&MicroParams::paper_table4());
        assert_eq!(p.rolling_resistance, ROLLING_RESISTANCE_START);
        assert_eq!(p.friction, 0.6);
        let fj = Model::FlatJoint.start(&MicroParams::paper_table4());
        assert_eq!(Model::of(&fj), Model::FlatJoint);
        let mut other = Plan::yang(&t, &DriverConfig::default());
        Model::FlatJoint.adapt(&mut other);
        assert_eq!(other.friction.unwrap().knob, Knob::friction());
    }
}

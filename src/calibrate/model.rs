//! The model families a calibration fits (`calibrate --model`): their ids, what each switches
//! on in the start, and the constants of those switches. How each changes the Yang plan is
//! `family.rs`.

use serde::{Deserialize, Serialize};

use crate::params::{LawKind, MicroParams};

/// Rolling resistance a `rolling_resistance` calibration starts from when the start has none.
pub const ROLLING_RESISTANCE_START: f64 = 0.2;
/// Search range of μr where it stands in for μ (reports/extensions reaches φ 51° at 0.5).
pub const ROLLING_RESISTANCE_RANGE: (f64, f64) = (0.0, 1.0);
/// Closure gap (over R̃) a `crack_closure` calibration starts from when the start has none.
pub const CLOSURE_GAP_START: f64 = 0.004;
/// Search range of the closure gap: 0 is the parallel bond; at 0.02 R̃ the gaps of a GAA-like
/// sample close only near its peak.
pub const CLOSURE_GAP_RANGE: (f64, f64) = (0.0, 0.02);
/// Bonding range of an `interlocking` calibration (`bond_gap_ratio`, over R̃) when the start
/// has a contact-sized one: in reports/hard_rock contact bonds over 0.5 R̃ with τ̄c = 10σ̄c
/// give φ 56.6° with μ 0.6 at L/Dmin 10 (UCS/T 7.4: no route there reaches a granite's 21).
pub const INTERLOCKING_RANGE: f64 = 0.5;
/// τ̄c / σ̄c an `interlocking` calibration starts from (stage 4 fits τ̄c, stage 4b σ̄c).
pub const INTERLOCKING_STRENGTH_RATIO: f64 = 10.0;
/// Slit fraction of a `slit_flat_joint` calibration when the start has none: in
/// reports/hard_rock flat joints with 50 % slits over a 0.3 R̃ installation gap and c̄ = 10σ̄c
/// give the highest UCS/T of the routes with φ ≥ 45°.
pub const SLIT_FRACTION: f64 = 0.5;
/// Installation gap (`bond_gap_ratio`, over R̃) of a `slit_flat_joint` calibration.
pub const SLIT_INSTALLATION_GAP: f64 = 0.3;
/// c̄ / σ̄c a `slit_flat_joint` calibration starts from (stage 4 fits c̄, stage 4b σ̄c).
pub const SLIT_STRENGTH_RATIO: f64 = 10.0;

/// A family of the bonded-particle model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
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
    /// Closing bonds: parallel bonds whose compression starts past a closure gap fitted to
    /// the lab curves' toe (after stage 4 in every pass): a crack-closure toe, bonds whole.
    CrackClosure,
    /// Contact bonds over a wide bonding range (Scholtès & Donzé 2013): neighbours within the
    /// range are bonded too, which raises the coordination and the interlocking; τ̄c fits
    /// UCS and σ̄c the Brazilian T in every pass: a steep envelope with μ physical.
    Interlocking,
    /// Flat joints with slits (unbonded, closed elements) over an installation gap, as
    /// Potyondy (2012) built them for Lac du Bonnet granite: the slits carry friction and no
    /// tension, the gap raises the coordination; c̄ fits UCS and σ̄c the Brazilian T in every
    /// pass (hard rock's UCS/T and steep envelope).
    SlitFlatJoint,
}

impl Model {
    /// Every family, in the order `--model` lists them.
    pub const ALL: [Model; 6] = [
        Model::ParallelBond,
        Model::FlatJoint,
        Model::RollingResistance,
        Model::CrackClosure,
        Model::Interlocking,
        Model::SlitFlatJoint,
    ];

    /// The family of an id (`parallel_bond`, ...), or a message naming `--model` and the ids.
    pub fn from_id(id: &str) -> Result<Model, String> {
        Model::ALL
            .into_iter()
            .find(|m| m.id() == id)
            .ok_or_else(|| {
                let ids: Vec<&str> = Model::ALL.iter().map(|m| m.id()).collect();
                format!("--model: unknown model `{id}` (one of: {})", ids.join(", "))
            })
    }

    pub fn id(self) -> &'static str {
        match self {
            Model::ParallelBond => "parallel_bond",
            Model::FlatJoint => "flat_joint",
            Model::RollingResistance => "rolling_resistance",
            Model::CrackClosure => "crack_closure",
            Model::Interlocking => "interlocking",
            Model::SlitFlatJoint => "slit_flat_joint",
        }
    }

    pub fn words(self) -> &'static str {
        match self {
            Model::ParallelBond => "parallel bonds",
            Model::FlatJoint => "flat joints",
            Model::RollingResistance => {
                "parallel bonds with rolling resistance (μr fits φ, μ held)"
            }
            Model::CrackClosure => "parallel bonds with closure gaps (the gap fits the toe)",
            Model::Interlocking => {
                "contact bonds over a wide bonding range (τ̄c fits UCS, σ̄c fits T)"
            }
            Model::SlitFlatJoint => {
                "flat joints with slits over an installation gap (c̄ fits UCS, σ̄c fits T)"
            }
        }
    }

    /// The family a start file already is (`bond_kind`, slits, closure gaps); rolling
    /// resistance only by name.
    pub fn of(p: &MicroParams) -> Model {
        match p.bond_kind {
            LawKind::FlatJoint if p.fj_slit_fraction > 0.0 => Model::SlitFlatJoint,
            LawKind::FlatJoint => Model::FlatJoint,
            LawKind::Contact => Model::Interlocking,
            LawKind::Parallel if p.closure_gap_ratio > 0.0 => Model::CrackClosure,
            _ => Model::ParallelBond,
        }
    }

    /// Does the family fit the lab curves' toe (`Targets::toe_ratio` needed)?
    pub fn fits_toe(self) -> bool {
        self == Model::CrackClosure
    }

    /// `start` switched to this family (its other fields kept).
    pub fn start(self, start: &MicroParams) -> MicroParams {
        let mut p = start.clone();
        if self != Model::CrackClosure {
            p.closure_gap_ratio = 0.0;
        }
        if self != Model::SlitFlatJoint {
            p.fj_slit_fraction = 0.0;
        }
        match self {
            Model::ParallelBond => p.bond_kind = LawKind::Parallel,
            Model::FlatJoint => p.bond_kind = LawKind::FlatJoint,
            Model::CrackClosure => {
                p.bond_kind = LawKind::Parallel;
                if p.closure_gap_ratio <= 0.0 {
                    p.closure_gap_ratio = CLOSURE_GAP_START;
                }
            }
            Model::RollingResistance => {
                p.bond_kind = LawKind::Parallel;
                if p.rolling_resistance <= 0.0 {
                    p.rolling_resistance = ROLLING_RESISTANCE_START;
                }
            }
            Model::Interlocking => {
                if p.bond_kind != LawKind::Contact {
                    // From another family: its strengths tied, σ̄c set below τ̄c.
                    p.bond_kind = LawKind::Contact;
                    p.bond_tensile_mean_pa = p.bond_shear_mean_pa / INTERLOCKING_STRENGTH_RATIO;
                    p.bond_tensile_std_pa = p.bond_shear_std_pa / INTERLOCKING_STRENGTH_RATIO;
                }
                if p.bond_gap_ratio < INTERLOCKING_RANGE {
                    p.bond_gap_ratio = INTERLOCKING_RANGE;
                }
            }
            Model::SlitFlatJoint => {
                if Model::of(start) != Model::SlitFlatJoint {
                    // From another family: its strengths tied, σ̄c set below c̄.
                    p.bond_kind = LawKind::FlatJoint;
                    p.fj_slit_fraction = SLIT_FRACTION;
                    p.bond_gap_ratio = p.bond_gap_ratio.max(SLIT_INSTALLATION_GAP);
                    p.bond_tensile_mean_pa = p.bond_shear_mean_pa / SLIT_STRENGTH_RATIO;
                    p.bond_tensile_std_pa = p.bond_shear_std_pa / SLIT_STRENGTH_RATIO;
                }
            }
        }
        p
    }

    /// Parameters the plan fits: Ec, kr, the strength and the φ knob (and the closure gap);
    /// the polish frees σ̄c ≠ τ̄c, one more.
    pub fn fitted_parameters(self, polished: bool) -> usize {
        if matches!(self, Model::Interlocking | Model::SlitFlatJoint) {
            return 5; // σ̄c ≠ τ̄c from the start
        }
        4 + usize::from(self == Model::CrackClosure) + usize::from(polished)
    }
}

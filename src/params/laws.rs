//! The parameter side of the interaction laws, registered once in [`LAWS`]: each law's kind
//! (the `bond_kind` of a params file names a genesis bond by it), its name, what its record
//! is, and its own fields with their plausible ranges and validation. Here, below the
//! engine, so that loading a params file checks every field with the file's name; the
//! force laws themselves are `dem::laws`.

use serde::{Deserialize, Serialize};

use super::bounds::Bound;
use super::MicroParams;

/// The law of a pair record; as `bond_kind`, the bond genesis installs. The variant order is
/// the snapshot encoding (bincode writes the index): append new laws at the end, with a row
/// in [`LAWS`] at the same place (a test checks).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// Parallel bond (Potyondy & Cundall 2004): force and moment, rim stresses.
    #[default]
    Parallel,
    /// Contact bond: point bond with normal and shear strength, no moment.
    Contact,
    /// Flat joint (Potyondy 2012): a flat interface of elements that break one by one and
    /// keep resisting rotation while any is in contact (dem/laws/flat_joint.rs).
    FlatJoint,
    /// Gapped contact: no force until its initial gap closes, never bonded
    /// (dem/laws/gapped_contact.rs).
    Gapped,
    /// A parallel bond across a crack whose compression starts past a gap (closing_bond.rs).
    ClosingBond,
}

/// One law's registration.
pub struct Law {
    pub kind: LawKind,
    /// Its name in params files (`bond_kind`) and on the command line (`-` for `_` also works).
    pub name: &'static str,
    /// Can `bond_kind` name it (a bond every genesis contact gets)? The others are installed
    /// by their own fields.
    pub genesis_bond: bool,
    /// Is its record a bond (cement between the balls) rather than a contact with history?
    pub bond: bool,
    /// Does its record carry a `LawState` (snapshot encoding)?
    pub has_state: bool,
    /// Its own fields' plausible ranges (`bounds::check`).
    pub bounds: &'static [Bound],
    /// Its own fields' combined rules; the message names the field.
    pub validate: fn(&MicroParams) -> Result<(), String>,
}

/// Every law, in `LawKind` order.
pub const LAWS: &[Law] = &[
    Law {
        kind: LawKind::Parallel,
        name: "parallel",
        genesis_bond: true,
        bond: true,
        has_state: false,
        bounds: &[],
        validate: no_fields,
    },
    Law {
        kind: LawKind::Contact,
        name: "contact",
        genesis_bond: true,
        bond: true,
        has_state: false,
        bounds: &[],
        validate: no_fields,
    },
    Law {
        kind: LawKind::FlatJoint,
        name: "flat_joint",
        genesis_bond: true,
        bond: true,
        has_state: true,
        bounds: FlatJointParams::BOUNDS,
        validate: checked::<FlatJointParams>,
    },
    Law {
        kind: LawKind::Gapped,
        name: "gapped",
        genesis_bond: false,
        bond: false,
        has_state: false,
        bounds: GappedContactParams::BOUNDS,
        validate: checked::<GappedContactParams>,
    },
    Law {
        kind: LawKind::ClosingBond,
        name: "closing_bond",
        genesis_bond: false,
        bond: true,
        has_state: true,
        bounds: ClosingBondParams::BOUNDS,
        validate: checked::<ClosingBondParams>,
    },
];

impl LawKind {
    /// This law's registration.
    pub fn law(self) -> &'static Law {
        &LAWS[self as usize]
    }

    /// The record law that genesis installs for these parameters: the `bond_kind`'s, a
    /// parallel bond with a closure gap as a closing bond.
    pub fn of_params(p: &MicroParams) -> LawKind {
        match p.bond_kind {
            LawKind::Parallel if p.closure_gap_ratio > 0.0 => LawKind::ClosingBond,
            kind => kind,
        }
    }

    /// The genesis bond of this name (`_` or `-` between words), for the command line.
    pub fn genesis_bond(name: &str) -> Result<LawKind, String> {
        let name = name.replace('-', "_");
        LAWS.iter()
            .find(|l| l.genesis_bond && l.name == name)
            .map(|l| l.kind)
            .ok_or_else(|| {
                format!(
                    "unknown bond kind {name:?} ({})",
                    LawKind::genesis_bond_names()
                )
            })
    }

    /// The names `bond_kind` accepts, for messages: "parallel, contact, flat_joint".
    pub fn genesis_bond_names() -> String {
        let names: Vec<&str> = LAWS
            .iter()
            .filter(|l| l.genesis_bond)
            .map(|l| l.name)
            .collect();
        names.join(", ")
    }
}

/// A law's own fields, read off `MicroParams`, with their ranges and combined rules.
pub trait LawParams: Sized {
    /// Plausible range of each field, inclusive.
    const BOUNDS: &'static [Bound];
    fn of(p: &MicroParams) -> Self;
    /// The rules beyond the ranges; the message names the field.
    fn validate(&self) -> Result<(), String>;
}

fn checked<L: LawParams>(p: &MicroParams) -> Result<(), String> {
    L::of(p).validate()
}

fn no_fields(_: &MicroParams) -> Result<(), String> {
    Ok(())
}

/// `bond_kind` names a genesis bond, and every law's own fields follow its rules.
pub fn validate(p: &MicroParams) -> Result<(), String> {
    if !p.bond_kind.law().genesis_bond {
        return Err(format!(
            "bond_kind \"{}\" is not a bond genesis installs (one of {})",
            p.bond_kind.law().name,
            LawKind::genesis_bond_names()
        ));
    }
    LAWS.iter().try_for_each(|l| (l.validate)(p))
}

/// Flat joint (`bond_kind: "flat_joint"`): the interface's elements.
pub struct FlatJointParams {
    pub radial_elements: u32,
    pub angular_elements: u32,
    pub gapped_fraction: f64,
    pub slit_fraction: f64,
    pub gap_max_ratio: f64,
    pub friction_angle_deg: f64,
}

impl LawParams for FlatJointParams {
    const BOUNDS: &'static [Bound] = &[
        ("fj_radial_elements", 1.0, 16.0, ""),
        ("fj_angular_elements", 1.0, 16.0, ""),
        ("fj_gapped_fraction", 0.0, 1.0, ""),
        ("fj_slit_fraction", 0.0, 1.0, ""),
        ("fj_gap_max_ratio", 0.0, 0.1, ""),
        ("fj_friction_angle_deg", 0.0, 89.9, "°"),
    ];

    fn of(p: &MicroParams) -> Self {
        FlatJointParams {
            radial_elements: p.fj_radial_elements,
            angular_elements: p.fj_angular_elements,
            gapped_fraction: p.fj_gapped_fraction,
            slit_fraction: p.fj_slit_fraction,
            gap_max_ratio: p.fj_gap_max_ratio,
            friction_angle_deg: p.fj_friction_angle_deg,
        }
    }

    /// Element counts 1..=16 each; fractions in [0, 1] with gapped + slit ≤ 1; gap ratio ≥ 0;
    /// friction angle in [0, 90).
    fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("fj_radial_elements", self.radial_elements),
            ("fj_angular_elements", self.angular_elements),
        ] {
            if !(1..=16).contains(&v) {
                return Err(format!("{name} must be in 1..=16, got {v}"));
            }
        }
        for (name, v) in [
            ("fj_gapped_fraction", self.gapped_fraction),
            ("fj_slit_fraction", self.slit_fraction),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("{name} must be in [0, 1], got {v}"));
            }
        }
        if self.gapped_fraction + self.slit_fraction > 1.0 {
            return Err(format!(
                "fj_gapped_fraction + fj_slit_fraction must be at most 1, got {} + {}",
                self.gapped_fraction, self.slit_fraction
            ));
        }
        if !(self.gap_max_ratio.is_finite() && self.gap_max_ratio >= 0.0) {
            return Err(format!(
                "fj_gap_max_ratio must be a non-negative number, got {}",
                self.gap_max_ratio
            ));
        }
        if !(0.0..90.0).contains(&self.friction_angle_deg) {
            return Err(format!(
                "fj_friction_angle_deg must be in [0, 90), got {}",
                self.friction_angle_deg
            ));
        }
        Ok(())
    }
}

/// Gapped contacts: the fraction of genesis contacts given a gap, and the largest gap.
pub struct GappedContactParams {
    pub fraction: f64,
    pub max_ratio: f64,
}

impl LawParams for GappedContactParams {
    const BOUNDS: &'static [Bound] = &[
        ("gapped_contact_fraction", 0.0, 1.0, ""),
        ("gapped_contact_max_ratio", 0.0, 0.1, ""),
    ];

    fn of(p: &MicroParams) -> Self {
        GappedContactParams {
            fraction: p.gapped_contact_fraction,
            max_ratio: p.gapped_contact_max_ratio,
        }
    }

    /// `gapped_contact_fraction` in [0, 1], `gapped_contact_max_ratio` ≥ 0.
    fn validate(&self) -> Result<(), String> {
        if !(0.0..=1.0).contains(&self.fraction) {
            return Err(format!(
                "gapped_contact_fraction must be in [0, 1], got {}",
                self.fraction
            ));
        }
        if !(self.max_ratio.is_finite() && self.max_ratio >= 0.0) {
            return Err(format!(
                "gapped_contact_max_ratio must be a non-negative number, got {}",
                self.max_ratio
            ));
        }
        Ok(())
    }
}

/// Closing bonds: the closure gap of a parallel bond's contact, and the bond it needs.
pub struct ClosingBondParams {
    pub closure_gap_ratio: f64,
    pub bond_kind: LawKind,
}

impl LawParams for ClosingBondParams {
    const BOUNDS: &'static [Bound] = &[("closure_gap_ratio", 0.0, 0.1, "")];

    fn of(p: &MicroParams) -> Self {
        ClosingBondParams {
            closure_gap_ratio: p.closure_gap_ratio,
            bond_kind: p.bond_kind,
        }
    }

    /// `closure_gap_ratio` ≥ 0, and only on parallel bonds (the law it opens the contact of).
    fn validate(&self) -> Result<(), String> {
        let g = self.closure_gap_ratio;
        if !(g.is_finite() && g >= 0.0) {
            return Err(format!(
                "closure_gap_ratio must be a non-negative number, got {g}"
            ));
        }
        if g > 0.0 && self.bond_kind != LawKind::Parallel {
            return Err(format!(
                "closure_gap_ratio {g} needs bond_kind \"parallel\" (closing bonds are parallel bonds), got {:?}",
                self.bond_kind
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The registry is the list of laws: `LAWS[i]` is variant i (bincode's index), there is
    /// no variant past the table, each row has the variant's serde name, and every field in
    /// a row's bounds is a `MicroParams` field.
    #[test]
    fn every_law_kind_has_its_row_in_order() {
        let fields = serde_json::to_value(MicroParams::paper_table4()).unwrap();
        for (i, law) in LAWS.iter().enumerate() {
            let k: LawKind = bincode::deserialize(&(i as u32).to_le_bytes()).unwrap();
            assert_eq!(
                law.kind, k,
                "LAWS row {i} ({}) is not LawKind {k:?}",
                law.name
            );
            assert_eq!(k.law().name, law.name);
            assert_eq!(
                serde_json::to_value(k).unwrap(),
                serde_json::Value::String(law.name.into())
            );
            for b in law.bounds {
                assert!(fields.get(b.0).is_some(), "{}: no field {}", law.name, b.0);
            }
        }
        let past = (LAWS.len() as u32).to_le_bytes();
        assert!(
            bincode::deserialize::<LawKind>(&past).is_err(),
            "a LawKind variant has no row in LAWS"
        );
        assert_eq!(
            LawKind::genesis_bond_names(),
            "parallel, contact, flat_joint"
        );
    }

    #[test]
    fn bond_kind_must_be_a_genesis_bond() {
        let mut p = MicroParams::paper_table4();
        validate(&p).unwrap();
        p.bond_kind = LawKind::Gapped;
        let e = validate(&p).unwrap_err();
        assert!(
            e.contains("bond_kind \"gapped\"") && e.contains("flat_joint"),
            "{e}"
        );
        assert_eq!(LawKind::genesis_bond("flat-joint"), Ok(LawKind::FlatJoint));
        assert!(LawKind::genesis_bond("gapped").is_err());
    }
}

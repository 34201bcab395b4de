//! A knob: the micro-parameter(s) one solver coordinate moves and how the coordinate maps
//! onto them (field = fraction · x · unit, so a tie such as "std = 25 % of the mean" is data).
//! Any numeric `MicroParams` field can be a knob; the paper's knobs are presets.

use anyhow::{anyhow, bail, Result};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::params::MicroParams;

/// Relative std of bond strengths (the paper: 25 % of the mean).
pub const STRENGTH_STD_FRACTION: f64 = 0.25;

/// One field a knob writes: `field = (fraction · x) · unit` (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct FieldMap {
    pub field: String,
    pub fraction: f64,
    pub unit: f64,
}

/// The micro-parameter(s) a stage moves. Serialised as its id (the preset's name, or
/// the field's name for a single-field knob in SI units), as histories always were.
#[derive(Clone, Debug)]
pub struct Knob {
    pub id: String,
    pub label: String,
    /// The first field is the one `get` reads (its fraction must be 1).
    pub fields: Vec<FieldMap>,
}

impl PartialEq for Knob {
    fn eq(&self, other: &Self) -> bool {
        self.id == other.id
    }
}

fn map(field: &str, fraction: f64, unit: f64) -> FieldMap {
    FieldMap {
        field: field.into(),
        fraction,
        unit,
    }
}

fn preset(id: &str, label: &str, fields: Vec<FieldMap>) -> Knob {
    Knob {
        id: id.into(),
        label: label.into(),
        fields,
    }
}

fn strength_maps(which: &str) -> [FieldMap; 2] {
    [
        map(&format!("bond_{which}_mean_pa"), 1.0, 1e6),
        map(&format!("bond_{which}_std_pa"), STRENGTH_STD_FRACTION, 1e6),
    ]
}

impl Knob {
    /// Ec = Ēc, GPa.
    pub fn modulus() -> Knob {
        let f = vec![
            map("contact_modulus_pa", 1.0, 1e9),
            map("bond_modulus_pa", 1.0, 1e9),
        ];
        preset("modulus", "Ec = Ēc (GPa)", f)
    }
    /// kr = k̄r.
    pub fn stiffness_ratio() -> Knob {
        let f = vec![
            map("contact_stiffness_ratio", 1.0, 1.0),
            map("bond_stiffness_ratio", 1.0, 1.0),
        ];
        preset("stiffness_ratio", "kr = k̄r", f)
    }
    /// σ̄c = τ̄c (std 25 % of each), MPa: the paper's tie of the two strengths.
    pub fn bond_strength() -> Knob {
        let mut f = strength_maps("tensile").to_vec();
        f.extend(strength_maps("shear"));
        preset("bond_strength", "σ̄c = τ̄c (MPa)", f)
    }
    /// σ̄c alone (std 25 %), MPa.
    pub fn tensile_strength() -> Knob {
        let f = strength_maps("tensile").to_vec();
        preset("tensile_strength", "σ̄c (MPa)", f)
    }
    /// τ̄c alone (std 25 %), MPa.
    pub fn shear_strength() -> Knob {
        preset(
            "shear_strength",
            "τ̄c (MPa)",
            strength_maps("shear").to_vec(),
        )
    }
    /// μ.
    pub fn friction() -> Knob {
        preset("friction", "μ", vec![map("friction", 1.0, 1.0)])
    }

    fn presets() -> [Knob; 6] {
        [
            Knob::modulus(),
            Knob::stiffness_ratio(),
            Knob::bond_strength(),
            Knob::friction(),
            Knob::tensile_strength(),
            Knob::shear_strength(),
        ]
    }

    /// A knob on one numeric `MicroParams` field, in the field's own (SI) unit.
    pub fn field(name: &str) -> Result<Knob> {
        let v = serde_json::to_value(MicroParams::paper_table4())?;
        match v.get(name) {
            Some(x) if x.is_number() => Ok(preset(name, name, vec![map(name, 1.0, 1.0)])),
            Some(_) => bail!("micro-parameter `{name}` is not a number: it cannot be a knob"),
            None => bail!("no micro-parameter `{name}` (see src/params.rs)"),
        }
    }

    /// A preset by id, else a single-field knob.
    pub fn from_id(id: &str) -> Result<Knob> {
        match Knob::presets().into_iter().find(|k| k.id == id) {
            Some(k) => Ok(k),
            None => Knob::field(id),
        }
    }

    pub fn label(&self) -> &str {
        &self.label
    }

    /// Write x (the knob's unit) into every field it moves.
    pub fn apply(&self, p: &mut MicroParams, x: f64) {
        let mut v = serde_json::to_value(&*p).expect("MicroParams serialise");
        let obj = v.as_object_mut().expect("MicroParams is a JSON object");
        for m in &self.fields {
            obj.insert(
                m.field.clone(),
                serde_json::json!((m.fraction * x) * m.unit),
            );
        }
        *p = serde_json::from_value(v).expect("a knob writes numeric fields only");
    }

    /// The knob's value at p (read from its first field).
    pub fn get(&self, p: &MicroParams) -> f64 {
        let m = &self.fields[0];
        let v = serde_json::to_value(p).expect("MicroParams serialise");
        let raw = v[m.field.as_str()].as_f64().unwrap_or(f64::NAN);
        raw / m.unit / m.fraction
    }
}

impl Serialize for Knob {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.id)
    }
}

impl<'de> Deserialize<'de> for Knob {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Knob, D::Error> {
        let id = String::deserialize(d)?;
        Knob::from_id(&id).map_err(|e| serde::de::Error::custom(anyhow!("knob: {e}")))
    }
}

/// Set bond tensile and shear strength means (MPa), std 25 % of each.
pub fn set_strengths(p: &mut MicroParams, tensile_mpa: f64, shear_mpa: f64) {
    Knob::tensile_strength().apply(p, tensile_mpa);
    Knob::shear_strength().apply(p, shear_mpa);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_write_what_the_paper_ties_and_read_back() {
        let mut p = MicroParams::paper_table4();
        Knob::bond_strength().apply(&mut p, 4.0);
        assert_eq!(p.bond_tensile_mean_pa, 4.0e6);
        assert_eq!(p.bond_shear_mean_pa, 4.0e6);
        assert_eq!(p.bond_tensile_std_pa, 1.0e6);
        assert_eq!(p.bond_shear_std_pa, 1.0e6);
        Knob::shear_strength().apply(&mut p, 6.0);
        assert_eq!(p.bond_tensile_mean_pa, 4.0e6);
        assert_eq!(Knob::shear_strength().get(&p), 6.0);
        Knob::modulus().apply(&mut p, 2.5);
        assert_eq!((p.contact_modulus_pa, p.bond_modulus_pa), (2.5e9, 2.5e9));
        assert_eq!(Knob::modulus().get(&p), 2.5);
        for k in Knob::presets() {
            let json = serde_json::to_string(&k).unwrap();
            let back: Knob = serde_json::from_str(&json).unwrap();
            assert_eq!(back.fields, k.fields, "{json}");
        }
    }

    #[test]
    fn any_numeric_field_is_a_knob_and_others_are_refused() {
        let k = Knob::field("gapped_contact_fraction").unwrap();
        let mut p = MicroParams::paper_table4();
        k.apply(&mut p, 0.3);
        assert_eq!(p.gapped_contact_fraction, 0.3);
        assert_eq!(k.get(&p), 0.3);
        let back: Knob = serde_json::from_str("\"gapped_contact_fraction\"").unwrap();
        assert_eq!(back, k);
        assert!(Knob::field("no_such_field").is_err());
        assert!(Knob::field("bond_kind").is_err());
    }
}

//! Every micro-parameter of the bonded-particle model in one serde struct.
//! SI units inside (Pa, m, kg). Extensions default to values that mean "off",
//! so a params file written today stays valid when a model extension is added.

use std::path::Path;

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

pub mod bounds;
pub mod laws;
pub mod provenance;
pub mod ucs_estimate;
pub use laws::LawKind;
pub use provenance::Provenance;

/// Default bonding gap of genesis (`bond_gap_ratio`), PFC's bonding-gap interval: pairs
/// closer than 5 % of their mean radius are bonded too. The smallest gap measured to bring
/// ν at kr = 1 below 0.20 (L/Dmin 15, Table 4: 0.21 → 0.18), so rocks of ν ≈ 0.2 calibrate
/// with kr ≥ 1; wider gaps lower ν at kr = 2.5 no further and raise E and UCS
/// (docs/virtual_lab.md, "Genesis v4").
pub const DEFAULT_BOND_GAP_RATIO: f64 = 0.05;

/// Micro-parameters of the particle model. Defaults: the paper's Table 4
/// (Mehranpour & Kulatilake 2016), calibrated for the GAA gypsum–sand rock, plus the
/// default bonding gap (the paper does not state PFC's).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MicroParams {
    /// Particle density, kg/m³ (gypsum–sand–water rock).
    pub density_kg_m3: f64,
    /// Ball–ball contact modulus Ec, Pa; kn = 4·Ec·R̃.
    pub contact_modulus_pa: f64,
    /// Normal-to-shear stiffness ratio kr = kn/ks of the contacts.
    pub contact_stiffness_ratio: f64,
    /// Friction coefficient μ of the contacts.
    pub friction: f64,
    /// Bond installed at genesis: one of the `genesis_bond` laws of `laws::LAWS`.
    pub bond_kind: LawKind,
    /// Bond modulus Ēc, Pa; k̄n = Ēc/L.
    pub bond_modulus_pa: f64,
    /// Bond stiffness ratio k̄r = k̄n/k̄s.
    pub bond_stiffness_ratio: f64,
    /// Bond radius multiplier λ̄ (R̄ = λ̄·min(R1, R2)).
    pub bond_radius_multiplier: f64,
    /// Mean bond tensile strength σ̄c, Pa (for contact bonds: normal strength as a stress on π·min(R)²).
    pub bond_tensile_mean_pa: f64,
    /// Standard deviation of σ̄c, Pa.
    pub bond_tensile_std_pa: f64,
    /// Mean bond shear strength τ̄c, Pa.
    pub bond_shear_mean_pa: f64,
    /// Standard deviation of τ̄c, Pa.
    pub bond_shear_std_pa: f64,
    /// Wall normal stiffness as a multiple of the mean ball kn.
    pub wall_stiffness_factor: f64,
    /// Local non-viscous damping coefficient α.
    pub local_damping: f64,
    /// Where these parameters were calibrated (`calibrate` writes it); None (null): not
    /// recorded. Always serialized: bincode snapshots cannot skip fields.
    pub provenance: Option<Provenance>,

    // --- model extensions; the defaults switch them off ---
    /// Pairs whose gap is below this fraction of the mean radius of the pair are also bonded at
    /// genesis (bonding-gap interval). Default DEFAULT_BOND_GAP_RATIO; 0 = contacts only.
    pub bond_gap_ratio: f64,
    /// Fraction of genesis contacts left unbonded, to mimic pre-existing microcracks: they
    /// carry compression and friction but no tension or moment. 0 = off.
    pub initial_crack_fraction: f64,
    /// Rolling-resistance coefficient μr (moment limit μr·R̃·Fn). 0 = off.
    pub rolling_resistance: f64,
    /// Fraction of genesis contacts given an initial normal gap and left unbonded (gapped
    /// contacts: no force until the gap closes; a crack-closure toe). 0 = off.
    #[serde(default)]
    pub gapped_contact_fraction: f64,
    /// Largest initial gap of a gapped contact over the pair's mean radius R̃ (gaps uniform
    /// in [0, this·R̃]).
    #[serde(default)]
    pub gapped_contact_max_ratio: f64,
    /// Flat joint (`bond_kind: "flat_joint"`): rings of elements across the interface.
    #[serde(default = "default_fj_radial_elements")]
    pub fj_radial_elements: u32,
    /// Flat joint: elements around each ring.
    #[serde(default = "default_fj_angular_elements")]
    pub fj_angular_elements: u32,
    /// Flat joint: fraction of elements gapped at genesis (unbonded, open by a gap).
    #[serde(default)]
    pub fj_gapped_fraction: f64,
    /// Flat joint: fraction of elements slit at genesis (unbonded, closed).
    #[serde(default)]
    pub fj_slit_fraction: f64,
    /// Flat joint: largest initial gap of a gapped element over min(R1, R2) (uniform).
    #[serde(default)]
    pub fj_gap_max_ratio: f64,
    /// Flat joint: friction angle φ̄b of the bonded elements' shear strength c̄ + σ·tan φ̄b,
    /// degrees (c̄ = bond_shear_mean_pa, σ̄c = bond_tensile_mean_pa).
    #[serde(default)]
    pub fj_friction_angle_deg: f64,
    /// Closing bonds (parallel bonds only): every bond's frictional contact starts open by a
    /// closure gap uniform in [0, this·R̃] that compression must close before the contact
    /// acts (dem/laws/closing_bond.rs; a crack-closure toe that keeps the bonds). 0 = off.
    #[serde(default)]
    pub closure_gap_ratio: f64,
    /// Grains (dem/grains.rs): mean balls per grain, the sample cut into the Voronoi cells of
    /// random seeds; 0 = off.
    #[serde(default)]
    pub grain_ball_count: f64,
    /// Grains: a bond between two balls of one grain has this many times the strengths
    /// drawn for it (≥ 1 when grains are on).
    #[serde(default)]
    pub grain_strength_factor: f64,
}

fn default_fj_radial_elements() -> u32 {
    1
}

fn default_fj_angular_elements() -> u32 {
    4
}

impl Default for MicroParams {
    fn default() -> Self {
        Self::paper_table4()
    }
}

impl MicroParams {
    /// The paper's Table 4: Ec = Ēc = 1.25 GPa, kr = k̄r = 2.5, μ = 0.6,
    /// σ̄c = τ̄c = 4.25 ± 1.06 MPa, λ̄ = 1.
    pub fn paper_table4() -> Self {
        Self {
            density_kg_m3: 2000.0,
            contact_modulus_pa: 1.25e9,
            contact_stiffness_ratio: 2.5,
            friction: 0.6,
            bond_kind: LawKind::Parallel,
            bond_modulus_pa: 1.25e9,
            bond_stiffness_ratio: 2.5,
            bond_radius_multiplier: 1.0,
            bond_tensile_mean_pa: 4.25e6,
            bond_tensile_std_pa: 1.06e6,
            bond_shear_mean_pa: 4.25e6,
            bond_shear_std_pa: 1.06e6,
            wall_stiffness_factor: 1.0,
            local_damping: 0.7,
            provenance: None,
            bond_gap_ratio: DEFAULT_BOND_GAP_RATIO,
            initial_crack_fraction: 0.0,
            rolling_resistance: 0.0,
            gapped_contact_fraction: 0.0,
            gapped_contact_max_ratio: 0.0,
            fj_radial_elements: default_fj_radial_elements(),
            fj_angular_elements: default_fj_angular_elements(),
            fj_gapped_fraction: 0.0,
            fj_slit_fraction: 0.0,
            fj_gap_max_ratio: 0.0,
            fj_friction_angle_deg: 0.0,
            closure_gap_ratio: 0.0,
            grain_ball_count: 0.0,
            grain_strength_factor: 0.0,
        }
    }

    /// Read a params file: the one place a MicroParams is loaded from disk. It must be a JSON
    /// object (an array would fill the fields by position), every field known, every value
    /// valid and inside the plausibility bounds of `crate::params::bounds`; errors name the
    /// file and the field (parse errors also the line).
    pub fn read_file(path: &Path) -> Result<MicroParams> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading params file {}", path.display()))?;
        Self::parse(&path.display().to_string(), &text)
    }

    /// As [`read_file`](Self::read_file), from text; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<MicroParams> {
        // a UTF-8 byte-order mark (Windows editors) is no JSON value
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let v: serde_json::Value = serde_json::from_str(text)
            .with_context(|| format!("params file {file}: not valid JSON"))?;
        if !v.is_object() {
            let kind = match v {
                serde_json::Value::Array(_) => "an array",
                serde_json::Value::Number(_) => "a number",
                serde_json::Value::String(_) => "a string",
                serde_json::Value::Bool(_) => "a boolean",
                _ => "null",
            };
            bail!("params file {file}: must be a JSON object of MicroParams fields (e.g. {{\"friction\": 0.5}}), got {kind}");
        }
        // From the text, not the Value, so a type error keeps its line and column.
        let p: MicroParams = serde_json::from_str(text)
            .with_context(|| format!("params file {file}: invalid MicroParams field"))?;
        p.validate()
            .and_then(|_| p.provenance.as_ref().map_or(Ok(()), |v| v.validate()))
            .and_then(|_| crate::params::bounds::check(&p))
            .and_then(|_| laws::validate(&p))
            .map_err(|e| anyhow::anyhow!("params file {file}: {e}"))?;
        Ok(p)
    }

    /// `text` (JSON holding one MicroParams object) without the grain fields while they are
    /// off: checkpoint keys written before they existed keep matching (calibrate/store.rs,
    /// campaign/runner.rs). They are the last fields, so the object ends there.
    pub fn key_without_off_grains(text: String) -> String {
        text.replacen(
            ",\"grain_ball_count\":0.0,\"grain_strength_factor\":0.0}",
            "}",
            1,
        )
    }

    /// A short stable hash of every field (FNV-1a 64 over the exact JSON), 16 hex digits:
    /// tells two parameter sets apart in file names and summaries.
    pub fn hash_hex(&self) -> String {
        let text = serde_json::to_string(self).expect("params serialize");
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in text.bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        format!("{h:016x}")
    }

    /// Check physical sense; the message names the offending field.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("density_kg_m3", self.density_kg_m3),
            ("contact_modulus_pa", self.contact_modulus_pa),
            ("contact_stiffness_ratio", self.contact_stiffness_ratio),
            ("bond_modulus_pa", self.bond_modulus_pa),
            ("bond_stiffness_ratio", self.bond_stiffness_ratio),
            ("bond_radius_multiplier", self.bond_radius_multiplier),
            ("bond_tensile_mean_pa", self.bond_tensile_mean_pa),
            ("bond_shear_mean_pa", self.bond_shear_mean_pa),
            ("wall_stiffness_factor", self.wall_stiffness_factor),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive number, got {v}"));
            }
        }
        let non_negative = [
            ("friction", self.friction),
            ("bond_tensile_std_pa", self.bond_tensile_std_pa),
            ("bond_shear_std_pa", self.bond_shear_std_pa),
            ("bond_gap_ratio", self.bond_gap_ratio),
            ("rolling_resistance", self.rolling_resistance),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} must be a non-negative number, got {v}"));
            }
        }
        if !(0.0..1.0).contains(&self.local_damping) {
            return Err(format!(
                "local_damping must be in [0, 1), got {}",
                self.local_damping
            ));
        }
        if !(0.0..=1.0).contains(&self.initial_crack_fraction) {
            return Err(format!(
                "initial_crack_fraction must be in [0, 1], got {}",
                self.initial_crack_fraction
            ));
        }
        self.validate_grains()
    }

    /// Grains: a mean of at least 2 balls per grain (one ball is no grain) and an
    /// intra-grain strength factor ≥ 1 when on; both 0 when off.
    fn validate_grains(&self) -> Result<(), String> {
        let (n, f) = (self.grain_ball_count, self.grain_strength_factor);
        if !(n.is_finite() && f.is_finite() && n >= 0.0 && f >= 0.0) {
            return Err(format!(
                "grain_ball_count and grain_strength_factor must be non-negative numbers, got {n} and {f}"
            ));
        }
        if n > 0.0 && (n < 2.0 || f < 1.0) {
            return Err(format!(
                "grains need grain_ball_count ≥ 2 (mean balls per grain) and grain_strength_factor ≥ 1 \
                 (intra-grain bonds this many times stronger), got {n} and {f}"
            ));
        }
        if n == 0.0 && f != 0.0 {
            return Err(format!(
                "grain_strength_factor {f} needs grain_ball_count > 0 (grains are off)"
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_round_trip_and_partial_files_take_defaults() {
        let p = MicroParams::paper_table4();
        let text = serde_json::to_string(&p).unwrap();
        let back: MicroParams = serde_json::from_str(&text).unwrap();
        assert_eq!(p, back);
        let partial: MicroParams = serde_json::from_str(r#"{"friction": 0.5}"#).unwrap();
        assert_eq!(partial.friction, 0.5);
        assert_eq!(partial.contact_modulus_pa, 1.25e9);
        assert!(serde_json::from_str::<MicroParams>(r#"{"fricton": 0.5}"#).is_err());
    }

    #[test]
    fn only_objects_are_params_files() {
        let e = format!("{:#}", MicroParams::parse("a.json", "[1,2,3]").unwrap_err());
        assert!(
            e.contains("a.json") && e.contains("JSON object") && e.contains("array"),
            "{e}"
        );
        let e = format!(
            "{:#}",
            MicroParams::parse("b.json", "{\"density_kg_m3\": 1e300}").unwrap_err()
        );
        assert!(e.contains("b.json") && e.contains("density_kg_m3"), "{e}");
        let e = format!(
            "{:#}",
            MicroParams::parse("c.json", "{\n\"friction\": \"x\"}").unwrap_err()
        );
        assert!(e.contains("line 2"), "{e}");
        assert_eq!(
            MicroParams::parse("d.json", "{}").unwrap(),
            MicroParams::paper_table4()
        );
        let mut p = MicroParams::paper_table4();
        assert_eq!(p.hash_hex(), MicroParams::paper_table4().hash_hex());
        p.friction = 0.5;
        assert_ne!(p.hash_hex(), MicroParams::paper_table4().hash_hex());
    }

    #[test]
    fn validate_names_the_field() {
        let mut p = MicroParams::paper_table4();
        p.bond_modulus_pa = -1.0;
        assert!(p.validate().unwrap_err().contains("bond_modulus_pa"));
    }
}

//! Plausibility bounds of every micro-parameter, checked when a params file is loaded
//! (`MicroParams::read_file`): a value outside them makes the time step or the sample
//! meaningless (a density of 1e300 kg/m³ gives a 1e142 s step), so it is refused with its range.

use crate::params::MicroParams;

/// (field, lowest, highest, unit): an inclusive range, SI.
pub type Bound = (&'static str, f64, f64, &'static str);

/// The shared fields' ranges (each law's own are in its `laws::LAWS` row). Wide enough for any rock-like
/// material at any resolution (the calibrations here move Ec over 0.1–10 GPa, kr over
/// 0.3–3, bond strengths over 0.1–50 MPa, and studies set a bond cov up to 2).
/// A new numeric field of MicroParams needs a row here or in its law's (a test says so).
pub const BOUNDS: &[Bound] = &[
    ("density_kg_m3", 100.0, 25_000.0, "kg/m³"),
    ("contact_modulus_pa", 1e5, 1e12, "Pa"),
    ("contact_stiffness_ratio", 0.05, 20.0, ""),
    ("friction", 0.0, 10.0, ""),
    ("bond_modulus_pa", 1e5, 1e12, "Pa"),
    ("bond_stiffness_ratio", 0.05, 20.0, ""),
    ("bond_radius_multiplier", 0.01, 2.0, ""),
    ("bond_tensile_mean_pa", 1e3, 1e10, "Pa"),
    ("bond_tensile_std_pa", 0.0, 1e10, "Pa"),
    ("bond_shear_mean_pa", 1e3, 1e10, "Pa"),
    ("bond_shear_std_pa", 0.0, 1e10, "Pa"),
    ("wall_stiffness_factor", 0.01, 100.0, ""),
    ("local_damping", 0.0, 0.999, ""),
    ("bond_gap_ratio", 0.0, 1.0, ""),
    ("initial_crack_fraction", 0.0, 1.0, ""),
    ("rolling_resistance", 0.0, 1.0, ""),
    ("grain_ball_count", 0.0, 1e4, ""),
    ("grain_strength_factor", 0.0, 1e6, ""),
];

/// Every field's range: the shared [`BOUNDS`], then each law's.
pub fn all() -> impl Iterator<Item = &'static Bound> {
    BOUNDS
        .iter()
        .chain(super::laws::LAWS.iter().flat_map(|l| l.bounds))
}

/// Refuse any numeric field outside its range (`all`); the message names the field, its
/// value and the range.
pub fn check(p: &MicroParams) -> Result<(), String> {
    let v = serde_json::to_value(p).map_err(|e| e.to_string())?;
    let obj = v.as_object().expect("MicroParams serializes to an object");
    for &(name, lo, hi, unit) in all() {
        // A bound on a field MicroParams no longer has is a stale row (the test catches it).
        let Some(x) = obj.get(name).and_then(|x| x.as_f64()) else {
            continue;
        };
        if !(x.is_finite() && x >= lo && x <= hi) {
            let u = if unit.is_empty() {
                String::new()
            } else {
                format!(" {unit}")
            };
            let shown = if x != 0.0 && !(1e-3..1e6).contains(&x.abs()) {
                format!("{x:e}")
            } else {
                format!("{x}")
            };
            return Err(format!(
                "{name} = {shown} is outside the plausible range [{lo:e}, {hi:e}]{u}"
            ));
        }
    }
    // null JSON: a non-finite f64 (serde writes NaN/inf as null)
    for (name, x) in obj {
        if x.is_null() && all().any(|b| b.0 == name) {
            return Err(format!("{name} is not a finite number"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_numeric_field_has_a_bound_and_table4_is_inside() {
        let v = serde_json::to_value(MicroParams::paper_table4()).unwrap();
        for (name, x) in v.as_object().unwrap() {
            if x.is_number() {
                assert!(
                    all().any(|b| b.0 == name),
                    "MicroParams field `{name}` has no row in params::bounds::BOUNDS or its law's bounds (params::laws::LAWS): add its plausible range"
                );
            }
        }
        for b in all() {
            assert!(v.get(b.0).is_some(), "stale bound row `{}`", b.0);
        }
        check(&MicroParams::paper_table4()).unwrap();
    }

    #[test]
    fn out_of_range_names_field_and_range() {
        let mut p = MicroParams::paper_table4();
        p.density_kg_m3 = 1e300;
        let e = check(&p).unwrap_err();
        assert!(e.contains("density_kg_m3") && e.contains("2.5e4"), "{e}");
        let mut p = MicroParams::paper_table4();
        p.friction = f64::NAN;
        assert!(check(&p).unwrap_err().contains("friction"));
    }
}

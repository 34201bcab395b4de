//! Range checks of the law-specific fields (flat joint, gapped contacts): here, below the
//! engine, so that loading a params file can check them with the file's name and the laws
//! (dem::laws::validate_params) at world creation, without params depending on dem.

use super::MicroParams;

/// Every law-specific field's range.
pub fn validate(p: &MicroParams) -> Result<(), String> {
    validate_flat_joint(p)?;
    validate_gapped_contact(p)?;
    validate_closing_bond(p)?;
    validate_grains(p)
}

/// Grains: a mean of at least 2 balls per grain (one ball is no grain) and an intra-grain
/// strength factor ≥ 1 when on; both 0 when off.
pub fn validate_grains(p: &MicroParams) -> Result<(), String> {
    let (n, f) = (p.grain_ball_count, p.grain_strength_factor);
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

/// `closure_gap_ratio` ≥ 0, and only on parallel bonds (the law it opens the contact of).
pub fn validate_closing_bond(p: &MicroParams) -> Result<(), String> {
    if !(p.closure_gap_ratio.is_finite() && p.closure_gap_ratio >= 0.0) {
        return Err(format!(
            "closure_gap_ratio must be a non-negative number, got {}",
            p.closure_gap_ratio
        ));
    }
    if p.closure_gap_ratio > 0.0 && p.bond_kind != super::BondKind::Parallel {
        return Err(format!(
            "closure_gap_ratio {} needs bond_kind \"parallel\" (closing bonds are parallel bonds), got {:?}",
            p.closure_gap_ratio, p.bond_kind
        ));
    }
    Ok(())
}

/// Element counts 1..=16 each; fractions in [0, 1] with gapped + slit ≤ 1; gap ratio ≥ 0;
/// friction angle in [0, 90).
pub fn validate_flat_joint(p: &MicroParams) -> Result<(), String> {
    for (name, v) in [
        ("fj_radial_elements", p.fj_radial_elements),
        ("fj_angular_elements", p.fj_angular_elements),
    ] {
        if !(1..=16).contains(&v) {
            return Err(format!("{name} must be in 1..=16, got {v}"));
        }
    }
    for (name, v) in [
        ("fj_gapped_fraction", p.fj_gapped_fraction),
        ("fj_slit_fraction", p.fj_slit_fraction),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(format!("{name} must be in [0, 1], got {v}"));
        }
    }
    if p.fj_gapped_fraction + p.fj_slit_fraction > 1.0 {
        return Err(format!(
            "fj_gapped_fraction + fj_slit_fraction must be at most 1, got {} + {}",
            p.fj_gapped_fraction, p.fj_slit_fraction
        ));
    }
    if !(p.fj_gap_max_ratio.is_finite() && p.fj_gap_max_ratio >= 0.0) {
        return Err(format!(
            "fj_gap_max_ratio must be a non-negative number, got {}",
            p.fj_gap_max_ratio
        ));
    }
    if !(0.0..90.0).contains(&p.fj_friction_angle_deg) {
        return Err(format!(
            "fj_friction_angle_deg must be in [0, 90), got {}",
            p.fj_friction_angle_deg
        ));
    }
    Ok(())
}

/// `gapped_contact_fraction` in [0, 1], `gapped_contact_max_ratio` ≥ 0.
pub fn validate_gapped_contact(p: &MicroParams) -> Result<(), String> {
    if !(0.0..=1.0).contains(&p.gapped_contact_fraction) {
        return Err(format!(
            "gapped_contact_fraction must be in [0, 1], got {}",
            p.gapped_contact_fraction
        ));
    }
    if !(p.gapped_contact_max_ratio.is_finite() && p.gapped_contact_max_ratio >= 0.0) {
        return Err(format!(
            "gapped_contact_max_ratio must be a non-negative number, got {}",
            p.gapped_contact_max_ratio
        ));
    }
    Ok(())
}

//! The model's UCS, for the plausibility of confining stresses (issue 41): a confinement
//! beyond 10× the UCS is most likely a unit slip (kPa typed as MPa), so it is warned about.
//! The calibration's measured UCS when the params file is a calibration's `params.json`
//! beside its `summary.json`, else σ̄c / 0.755 (the paper's σ̄c/UCS; a rough guess).

use std::path::Path;

use super::MicroParams;

/// Confining stresses past this multiple of the model's UCS are warned about.
pub const CONFINEMENT_OVER_UCS: f64 = 10.0;

/// A UCS in MPa and where it comes from, as the warning says it.
#[derive(Clone, Debug, PartialEq)]
pub struct UcsEstimate {
    pub ucs_mpa: f64,
    pub basis: String,
}

/// The measured UCS of the calibration that wrote `params_path`, if it is one.
fn calibrated_ucs(params_path: &Path) -> Option<UcsEstimate> {
    if params_path.file_name()? != "params.json" {
        return None;
    }
    let summary = params_path.with_file_name("summary.json");
    let v: serde_json::Value = crate::io::read_json(&summary).ok()?;
    let ucs = v.pointer("/calibration/model/ucs_mpa/value")?.as_f64()?;
    (ucs.is_finite() && ucs > 0.0).then(|| UcsEstimate {
        ucs_mpa: ucs,
        basis: format!("the calibrated model's UCS in {}", summary.display()),
    })
}

/// The model's UCS: measured by its calibration, or estimated from the bond tensile strength.
/// None when the parameters carry no bond strength to estimate from.
pub fn model_ucs(params: &MicroParams, params_path: Option<&Path>) -> Option<UcsEstimate> {
    if let Some(e) = params_path.and_then(calibrated_ucs) {
        return Some(e);
    }
    let sigma_c_mpa = params.bond_tensile_mean_pa * 1e-6;
    let k = crate::calibrate::plan::PAPER_STRENGTH_TO_UCS;
    (sigma_c_mpa.is_finite() && sigma_c_mpa > 0.0).then(|| UcsEstimate {
        ucs_mpa: sigma_c_mpa / k,
        basis: format!("estimated as σ̄c {sigma_c_mpa:.3} MPa / {k} (the paper's σ̄c/UCS)"),
    })
}

/// A warning when the confining stress `what` = `sigma_mpa` is beyond 10× the model's UCS.
pub fn confinement_warning(what: &str, sigma_mpa: f64, ucs: &UcsEstimate) -> Option<String> {
    (sigma_mpa > CONFINEMENT_OVER_UCS * ucs.ucs_mpa).then(|| {
        format!(
            "warning: {what} {sigma_mpa} MPa is {:.0}× the model's UCS of about {:.3} MPa ({}): beyond {CONFINEMENT_OVER_UCS}× no bond may break (is the value in kPa?)",
            sigma_mpa / ucs.ucs_mpa,
            ucs.ucs_mpa,
            ucs.basis
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kpa_confinement_is_warned_and_a_paper_one_is_not() {
        let p = MicroParams::paper_table4();
        let e = model_ucs(&p, None).unwrap();
        assert!(e.ucs_mpa > 1.0 && e.ucs_mpa < 20.0, "{e:?}");
        assert!(confinement_warning("--sigma3-mpa", 1.128, &e).is_none());
        let w = confinement_warning("--sigma3-mpa", 1128.0, &e).unwrap();
        assert!(w.contains("1128") && w.contains("UCS"), "{w}");
    }

    #[test]
    fn a_calibrations_params_use_its_measured_ucs() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/calibration/gaa/params.json");
        if !path.exists() {
            eprintln!("skipped: {} missing", path.display());
            return;
        }
        let p = MicroParams::read_file(&path).unwrap();
        let e = model_ucs(&p, Some(&path)).unwrap();
        assert!(e.basis.contains("summary.json"), "{e:?}");
        assert!((e.ucs_mpa - 5.608).abs() < 0.01, "{e:?}");
    }
}

//! Where a set of micro-parameters was calibrated: resolution, radius ratio, genesis
//! version, sample sizes and seeds. Written by `calibrate` into params.json as its own
//! `provenance` section; readers use it to default the resolution and to warn on a mismatch.

use serde::{Deserialize, Serialize};

/// The sample set a params file holds for (micro-parameters are resolution dependent).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Cube side over Dmin of the calibration's compression tests.
    pub resolution: f64,
    /// Disc diameter over Dmin of its Brazilian tests.
    pub disc_resolution: f64,
    /// Rmax/Rmin of the packings.
    pub radius_ratio: f64,
    /// `virtual_lab::genesis::GENESIS_VERSION` of the packings.
    pub genesis_version: u32,
    pub cube_side_m: f64,
    pub disc_diameter_m: f64,
    /// Sample seeds each evaluation was averaged over.
    pub seeds: Vec<u64>,
    /// The command that wrote it.
    pub written_by: String,
}

impl Provenance {
    /// Every field within what a calibration can have written; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        let min = crate::virtual_lab::spec::MIN_WORKING_RESOLUTION;
        for (field, v, lo, hi) in [
            ("resolution", self.resolution, min, 200.0),
            ("disc_resolution", self.disc_resolution, min, 200.0),
            ("radius_ratio", self.radius_ratio, 1.0, 10.0),
            // the lab sample sizes' range, 10-1000 mm
            ("cube_side_m", self.cube_side_m, 0.01, 1.0),
            ("disc_diameter_m", self.disc_diameter_m, 0.01, 1.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(format!(
                    "provenance.{field} {v} is outside [{lo}, {hi}] (the range a calibration runs at)"
                ));
            }
        }
        Ok(())
    }
}

/// The resolution to run a params file at: an explicit one wins (with a warning when it
/// differs from the calibrated one); else the calibrated one; else `default` (a file without
/// provenance predates it and is assumed to hold for the resolution it is run at). Returns
/// the resolution and the warnings to print; `genesis_version` is the packer's now
/// (virtual_lab::genesis::GENESIS_VERSION, passed in so params stays below the lab).
pub fn resolve_resolution(
    genesis_version: u32,
    explicit: Option<f64>,
    provenance: Option<&Provenance>,
    calibrated: impl Fn(&Provenance) -> f64,
    default: f64,
    source: &str,
) -> (f64, Vec<String>) {
    let mut warn = vec![];
    let res = match (explicit, provenance) {
        (Some(r), Some(p)) => {
            let c = calibrated(p);
            if (r - c).abs() > 1e-9 * c.abs().max(1.0) {
                warn.push(format!(
                    "warning: {source} was calibrated at L/Dmin {c}, running at --resolution {r}: micro-parameters are resolution dependent, expect other macro-properties"
                ));
            }
            r
        }
        (Some(r), None) => r,
        (None, Some(p)) => calibrated(p),
        (None, None) => default,
    };
    if let Some(p) = provenance {
        let now = genesis_version;
        if p.genesis_version != now {
            warn.push(format!(
                "warning: {source} was calibrated on genesis version {}, this build packs version {now}: re-calibrate",
                p.genesis_version
            ));
        }
    }
    (res, warn)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A packer version for the tests (the lab's own is not needed to test the rule).
    const NOW: u32 = 7;

    fn prov() -> Provenance {
        Provenance {
            resolution: 10.0,
            disc_resolution: 15.0,
            radius_ratio: 1.66,
            genesis_version: NOW,
            cube_side_m: 0.16,
            disc_diameter_m: 0.05,
            seeds: vec![1, 2, 3],
            written_by: "test".into(),
        }
    }

    #[test]
    fn explicit_wins_with_a_warning_naming_both_and_provenance_is_the_default() {
        let p = prov();
        let cube = |p: &Provenance| p.resolution;
        assert_eq!(
            resolve_resolution(NOW, None, Some(&p), cube, 15.0, "f"),
            (10.0, vec![])
        );
        let (r, w) = resolve_resolution(NOW, Some(20.0), Some(&p), cube, 15.0, "f");
        assert_eq!(r, 20.0);
        assert!(
            w.len() == 1 && w[0].contains("L/Dmin 10") && w[0].contains("20"),
            "{w:?}"
        );
        assert_eq!(
            resolve_resolution(NOW, Some(10.0), Some(&p), cube, 15.0, "f")
                .1
                .len(),
            0
        );
        // Old files (no provenance): the given or default resolution, silently.
        assert_eq!(
            resolve_resolution(NOW, None, None, cube, 15.0, "f"),
            (15.0, vec![])
        );
        let mut old = p.clone();
        old.genesis_version = 0;
        assert!(
            resolve_resolution(NOW, None, Some(&old), cube, 15.0, "f").1[0].contains("genesis")
        );
    }

    #[test]
    fn old_params_files_without_provenance_parse() {
        let m: crate::params::MicroParams = serde_json::from_str(r#"{"friction": 0.5}"#).unwrap();
        assert!(m.provenance.is_none());
        let mut with = m.clone();
        with.provenance = Some(prov());
        let text = serde_json::to_string(&with).unwrap();
        let back: crate::params::MicroParams = serde_json::from_str(&text).unwrap();
        assert_eq!(back, with);
    }
}

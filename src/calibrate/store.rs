//! The checkpoint: every finished virtual test, keyed by (params, test, seed,
//! lab fingerprint), kept in one JSON file under the output folder and rewritten
//! atomically after each test, so a killed calibration resumes without recomputing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use super::virtual_tests::{Outcome, VirtualTest};
use crate::params::MicroParams;

/// Bumped when the meaning of a stored outcome changes; older files are ignored.
pub const STORE_VERSION: u32 = 1;

#[derive(Default, Serialize, Deserialize)]
struct StoreFile {
    version: u32,
    entries: BTreeMap<String, Outcome>,
}

/// Thread-safe map key → outcome, mirrored to `path` (None: memory only).
pub struct Store {
    path: Option<PathBuf>,
    inner: Mutex<StoreFile>,
    /// Keys that were in the file when it was opened: what an earlier run left.
    earlier: std::collections::HashSet<String>,
}

/// The key of one test: exact JSON of everything that determines its outcome
/// (f64 are written round-trip exact, fields in a fixed order).
/// Extensions added after checkpoints existed are left out while off (the last fields of
/// MicroParams, at 0), so adding one keeps every earlier checkpoint's keys.
pub fn key(params: &MicroParams, test: &VirtualTest, seed: u64, fingerprint: &str) -> String {
    // Results above the genesis modulus changed with the prestress relief: their keys change.
    let fingerprint = format!(
        "{fingerprint}{}",
        crate::virtual_lab::specimen::relief_key_marker(params)
    );
    let text =
        serde_json::to_string(&(params, test, seed, &fingerprint)).expect("params serialize");
    MicroParams::key_without_off_grains(text).replacen(",\"closure_gap_ratio\":0.0}", "}", 1)
}

impl Store {
    /// A command's checkpoint at `path`: deleted first when `fresh`, then opened, saying on
    /// stderr how many finished tests it resumes from.
    pub fn resume(path: &Path, fresh: bool) -> Result<Store> {
        if fresh && path.exists() {
            std::fs::remove_file(path).with_context(|| format!("removing {}", path.display()))?;
        }
        let store = Store::open(Some(path))?;
        if !store.is_empty() {
            eprintln!(
                "resuming: {} finished tests in {}",
                store.len(),
                path.display()
            );
        }
        Ok(store)
    }

    /// Open (or start) the checkpoint at `path`; a file of another version is set aside.
    pub fn open(path: Option<&Path>) -> Result<Store> {
        let mut file = StoreFile {
            version: STORE_VERSION,
            ..Default::default()
        };
        if let Some(p) = path {
            if p.exists() {
                let text = std::fs::read_to_string(p)
                    .with_context(|| format!("reading checkpoint {}", p.display()))?;
                let old: StoreFile = serde_json::from_str(&text).with_context(|| {
                    format!(
                        "checkpoint {} is corrupt; delete it to start the calibration afresh",
                        p.display()
                    )
                })?;
                if old.version == STORE_VERSION {
                    file = old;
                }
            }
        }
        let earlier = file.entries.keys().cloned().collect();
        Ok(Store {
            path: path.map(Path::to_path_buf),
            inner: Mutex::new(file),
            earlier,
        })
    }

    pub fn get(&self, key: &str) -> Option<Outcome> {
        self.inner.lock().unwrap().entries.get(key).cloned()
    }

    /// Insert and write the whole file atomically (under the lock, so writers never interleave).
    pub fn put(&self, key: String, outcome: Outcome) -> Result<()> {
        let mut g = self.inner.lock().unwrap();
        g.entries.insert(key, outcome);
        if let Some(p) = &self.path {
            let text = serde_json::to_vec(&*g)?;
            crate::io::write_store_entry(p, &text)?;
        }
        Ok(())
    }

    /// Insert many and write the file once (a cluster wave's records).
    pub fn put_all(&self, entries: Vec<(String, Outcome)>) -> Result<()> {
        if entries.is_empty() {
            return Ok(());
        }
        let mut g = self.inner.lock().unwrap();
        g.entries.extend(entries);
        if let Some(p) = &self.path {
            let text = serde_json::to_vec(&*g)?;
            crate::io::write_store_entry(p, &text)?;
        }
        Ok(())
    }

    /// Whether `key` was already in the checkpoint file when this run opened it (as
    /// opposed to computed earlier in this run).
    pub fn from_earlier_run(&self, key: &str) -> bool {
        self.earlier.contains(key)
    }

    /// Entries the file held when this run opened it.
    pub fn earlier_len(&self) -> usize {
        self.earlier.len()
    }

    pub fn len(&self) -> usize {
        self.inner.lock().unwrap().entries.len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measured::Curve;

    /// An extension field added after checkpoints existed is left out of the key while off
    /// (so every earlier key still matches), and in it once on.
    #[test]
    fn extensions_are_out_of_the_key_while_off() {
        let mut p = MicroParams::paper_table4();
        let k = key(&p, &VirtualTest::ucs(), 1, "fp");
        assert!(
            !k.contains("closure_gap_ratio")
                && !k.contains("grain_")
                && k.contains("fj_friction_angle_deg"),
            "{k}"
        );
        let full = serde_json::to_string(&(&p, &VirtualTest::ucs(), 1u64, "fp")).unwrap();
        let old = full.replace(
            ",\"closure_gap_ratio\":0.0,\"grain_ball_count\":0.0,\"grain_strength_factor\":0.0",
            "",
        );
        assert_eq!(k, old);
        p.closure_gap_ratio = 0.004;
        assert!(key(&p, &VirtualTest::ucs(), 1, "fp").contains("\"closure_gap_ratio\":0.004"));
        p.grain_ball_count = 6.0;
        p.grain_strength_factor = 10.0;
        let k = key(&p, &VirtualTest::ucs(), 1, "fp");
        assert!(
            k.contains("\"grain_ball_count\":6.0,\"grain_strength_factor\":10.0}"),
            "{k}"
        );
    }

    /// Stored outcomes feed later probes (proportional steps, the polish simplex), whose
    /// checkpoint keys then depend on every bit of the reloaded f64: a value parsed one
    /// ulp off makes a resumed run recompute (seen on GAA before serde_json's
    /// `float_roundtrip`: 9 of 228 tests re-run). Reloaded values must be bit-identical.
    #[test]
    fn reloaded_outcomes_are_bit_identical() {
        let dir = std::env::temp_dir().join(format!("rockfit_store_rt_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("checkpoint.json");
        let _ = std::fs::remove_file(&path);
        // a deterministic spread of awkward doubles (LCG mantissas over many exponents)
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut vals = Vec::new();
        for i in 0..5000 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let m = (s >> 11) as f64 / (1u64 << 53) as f64;
            vals.push((m + 0.5) * 10f64.powi((i % 17) as i32 - 8));
        }
        let outcome = Outcome {
            peak_mpa: vals[0],
            youngs_modulus_gpa: Some(vals[1]),
            poisson_ratio: Some(vals[2]),
            cracks_tension: 0,
            cracks_shear: 0,
            steps: 1,
            wall_s: vals[3],
            stop: "strain_limit".into(),
            curve: Curve {
                axial_strain: vals.clone(),
                axial_stress_mpa: vals.iter().map(|v| v * 3.7).collect(),
                lateral_strain: None,
            },
        };
        let store = Store::open(Some(&path)).unwrap();
        store.put("k".into(), outcome.clone()).unwrap();
        let back = Store::open(Some(&path)).unwrap().get("k").unwrap();
        let bits = |o: &Outcome| -> Vec<u64> {
            o.curve
                .axial_strain
                .iter()
                .chain(&o.curve.axial_stress_mpa)
                .chain([&o.peak_mpa, &o.wall_s])
                .map(|v| v.to_bits())
                .collect()
        };
        let (a, b) = (bits(&back), bits(&outcome));
        let off = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        assert_eq!(
            off,
            0,
            "{off} of {} values reloaded with other bits",
            b.len()
        );
        assert!(back == outcome);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

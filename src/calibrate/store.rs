//! The checkpoint: every finished virtual test, keyed by (params, test, seed,
//! lab fingerprint), kept in one JSON file under the output folder and rewritten
//! atomically after each test, so a killed calibration resumes without recomputing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use super::virtual_lab::{Outcome, VirtualTest};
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
}

/// The key of one test: exact JSON of everything that determines its outcome
/// (f64 are written round-trip exact, fields in a fixed order).
pub fn key(params: &MicroParams, test: &VirtualTest, seed: u64, fingerprint: &str) -> String {
    serde_json::to_string(&(params, test, seed, fingerprint)).expect("params serialize")
}

impl Store {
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
        Ok(Store {
            path: path.map(Path::to_path_buf),
            inner: Mutex::new(file),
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
            crate::io::write_atomic(p, &text)?;
        }
        Ok(())
    }

    pub fn len(&self) -> usize {
        self.inner.lock().unwrap().entries.len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

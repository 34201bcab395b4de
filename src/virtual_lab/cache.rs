//! Cache of packed sample geometry, keyed by (shape, size, resolution, radius
//! ratio, seed, genesis version): in memory for the process (concurrent callers of
//! one key wait for a single genesis) and on disk as bincode under a cache folder.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use anyhow::{anyhow, Result};

use super::genesis::{self, CoreStats, PackedSample, GENESIS_VERSION};
use super::spec::{SampleShape, SampleSpec};

type Slot = Arc<OnceLock<Result<Arc<PackedSample>, String>>>;

fn memory() -> &'static Mutex<HashMap<String, Slot>> {
    static MEM: OnceLock<Mutex<HashMap<String, Slot>>> = OnceLock::new();
    MEM.get_or_init(|| Mutex::new(HashMap::new()))
}

/// File-name-safe key of a sample spec (sizes in µm, resolution to 1e-4).
pub fn cache_key(spec: &SampleSpec) -> String {
    let um = |m: f64| (m * 1e6).round() as i64;
    let shape = match spec.shape {
        SampleShape::Cube { side_m } => format!("cube{}", um(side_m)),
        SampleShape::Disc {
            diameter_m,
            thickness_m,
        } => format!("disc{}x{}", um(diameter_m), um(thickness_m)),
    };
    format!(
        "v{GENESIS_VERSION}_{shape}_res{}_rr{}_seed{}",
        (spec.resolution * 1e4).round() as i64,
        (spec.radius_ratio * 1e4).round() as i64,
        spec.seed
    )
}

/// Path of the cache file of a spec in `dir`.
pub fn cache_path(dir: &Path, spec: &SampleSpec) -> PathBuf {
    dir.join(format!("{}.bin", cache_key(spec)))
}

/// The packed geometry of `spec`: from memory, else from `dir`, else generated (and
/// written to `dir`). Returns the sample and whether it came from a cache.
pub fn packed_sample(spec: &SampleSpec, dir: Option<&Path>) -> Result<(Arc<PackedSample>, bool)> {
    spec.validate().map_err(anyhow::Error::msg)?;
    let key = cache_key(spec);
    let slot: Slot = memory().lock().unwrap().entry(key).or_default().clone();
    let mut generated_here = false;
    let res = slot.get_or_init(|| {
        if let Some(dir) = dir {
            if let Some(s) = read_file(&cache_path(dir, spec), spec) {
                return Ok(Arc::new(s));
            }
        }
        generated_here = true;
        let s = genesis::pack(spec).map_err(|e| format!("{e:#}"))?;
        if let Some(dir) = dir {
            let bytes = bincode::serialize(&DiskSample::from(&s)).map_err(|e| e.to_string())?;
            crate::io::write_atomic(&cache_path(dir, spec), &bytes)
                .map_err(|e| format!("{e:#}"))?;
        }
        Ok(Arc::new(s))
    });
    match res {
        Ok(s) => Ok((s.clone(), !generated_here)),
        Err(e) => Err(anyhow!(
            "sample genesis failed for {}: {e}",
            cache_key(spec)
        )),
    }
}

/// A cache file that decodes and matches the spec and version; anything else is ignored
/// (and regenerated).
fn read_file(path: &Path, spec: &SampleSpec) -> Option<PackedSample> {
    let bytes = std::fs::read(path).ok()?;
    let d: DiskSample = bincode::deserialize(&bytes).ok()?;
    let ok =
        d.version == GENESIS_VERSION && d.key == cache_key(spec) && d.pos.len() == d.radius.len();
    ok.then(|| PackedSample {
        version: d.version,
        spec: *spec,
        pos: d.pos,
        radius: d.radius,
        box_lo: d.box_lo,
        box_hi: d.box_hi,
        centre: d.centre,
        genesis_steps: d.genesis_steps,
        floaters_removed: d.floaters_removed,
        floaters_grown: d.floaters_grown,
        core: d.core,
    })
}

/// The on-disk form: bincode cannot read serde's tagged enums, so the spec is stored as its key.
#[derive(serde::Serialize, serde::Deserialize)]
struct DiskSample {
    version: u32,
    key: String,
    pos: Vec<[f64; 3]>,
    radius: Vec<f64>,
    box_lo: [f64; 3],
    box_hi: [f64; 3],
    centre: [f64; 3],
    genesis_steps: u64,
    floaters_removed: usize,
    floaters_grown: usize,
    core: CoreStats,
}

impl From<&PackedSample> for DiskSample {
    fn from(s: &PackedSample) -> Self {
        DiskSample {
            version: s.version,
            key: cache_key(&s.spec),
            pos: s.pos.clone(),
            radius: s.radius.clone(),
            box_lo: s.box_lo,
            box_hi: s.box_hi,
            centre: s.centre,
            genesis_steps: s.genesis_steps,
            floaters_removed: s.floaters_removed,
            floaters_grown: s.floaters_grown,
            core: s.core,
        }
    }
}

/// Drop the in-memory cache (tests; long campaigns that change samples).
pub fn clear_memory_cache() {
    memory().lock().unwrap().clear();
}

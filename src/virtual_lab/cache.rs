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
        let plan = GenesisPlan::of(spec);
        // Only a genesis worth waiting for is announced (campaigns pack many small ones).
        let pb = if plan.seconds >= GENESIS_ANNOUNCE_S {
            crate::progress::spinner(&format!("genesis {}: {}", cache_key(spec), plan.describe()))
        } else {
            indicatif::ProgressBar::hidden()
        };
        let s = genesis::pack(spec).map_err(|e| format!("{e:#}"))?;
        pb.finish_and_clear();
        if let Some(dir) = dir {
            let bytes = bincode::serialize(&DiskSample::from(&s)).map_err(|e| e.to_string())?;
            crate::io::write_store_entry(&cache_path(dir, spec), &bytes)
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

/// Write `s` into `dir` as the cache file of its spec (atomically), so that `packed_sample`
/// and every test reading that folder use it: how a packing made with non-default
/// `genesis::GenesisOptions` is tested (keep such folders apart from the default cache).
pub fn store(dir: &Path, s: &PackedSample) -> Result<PathBuf> {
    let path = cache_path(dir, &s.spec);
    let bytes = bincode::serialize(&DiskSample::from(s))?;
    crate::io::write_store_entry(&path, &bytes)?;
    Ok(path)
}

/// A genesis announces itself (planned size, a spinner) when expected to take this long, s.
pub const GENESIS_ANNOUNCE_S: f64 = 5.0;

/// What a genesis will cost, estimated before it starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenesisPlan {
    /// Expected balls (sample volume × (1 − `GENESIS_POROSITY`) / mean ball volume).
    pub balls: f64,
    /// Expected peak memory, bytes (about 2 kB per ball with its contacts and bonds, as
    /// `rockfit bench` measures: 183.6 MB for 100,000 balls).
    pub bytes: f64,
    /// Expected wall time, s, on the current thread pool.
    pub seconds: f64,
}

/// Genesis wall time per (ball × √resolution), s, divided by √threads. Genesis v5 (the fast
/// schedule) with 2 threads on the 2 cores here, 2026-12-22: 12,912 balls at L/Dmin 30 in
/// 20 s and 99,431 at 59.3 in 233 s (4.0e-4 and 4.3e-4); v4's n·resolution law with 2e-4
/// announced 776 s for the latter.
pub const GENESIS_S_PER_BALL_SQRT_RES: f64 = 4.0e-4;

/// The porosity of the bounding box that the ball estimate assumes: genesis v5 packs 1,601
/// balls at L/Dmin 15 and 99,431 at 59.3 (seed 1), 0.378 and 0.377 of the box empty.
pub const GENESIS_POROSITY: f64 = 0.377;

impl GenesisPlan {
    pub fn of(spec: &SampleSpec) -> GenesisPlan {
        let v = match spec.shape {
            SampleShape::Cube { side_m } => side_m.powi(3),
            SampleShape::Disc {
                diameter_m,
                thickness_m,
            } => 0.25 * std::f64::consts::PI * diameter_m * diameter_m * thickness_m,
        };
        let balls = v * (1.0 - GENESIS_POROSITY)
            / genesis::mean_ball_volume(spec.rmin_m(), spec.radius_ratio);
        let threads = rayon::current_num_threads().max(1) as f64;
        GenesisPlan {
            balls,
            bytes: 2.0e3 * balls,
            seconds: GENESIS_S_PER_BALL_SQRT_RES * balls * spec.resolution.sqrt() / threads.sqrt(),
        }
    }
    pub fn describe(&self) -> String {
        format!(
            "about {:.0} balls, {:.0} MB, {:.0} s (estimate)",
            self.balls,
            self.bytes / 1e6,
            self.seconds
        )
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The plan printed before a genesis: the 160 mm cube at L/Dmin 15 packs 1,601 balls
    /// (seed 1, genesis v5); the estimate must be within 10 %.
    #[test]
    fn genesis_plan_estimates_the_ball_count() {
        let plan = GenesisPlan::of(&SampleSpec::cube(0.16, 15.0, 1));
        assert!((plan.balls / 1601.0 - 1.0).abs() < 0.1, "{plan:?}");
        assert!(plan.bytes > 1e6 && plan.seconds > 0.0);
        assert!(plan.describe().contains("balls"));
    }
}

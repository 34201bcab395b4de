//! Snapshots: a whole `World` (or any serde value) saved to one binary file and
//! restored so that the restored world continues bit-identically. Layout: a fixed
//! header (magic, format version, payload kind, length, checksum) and a bincode payload.

use std::fs;
use std::path::Path;

use anyhow::{bail, Context, Result};
use serde::{de::DeserializeOwned, Serialize};

use super::World;
use crate::io::fnv1a64;

/// First bytes of every snapshot file.
pub const MAGIC: [u8; 8] = *b"RFSNAP\r\n";
/// Bumped whenever the header or the meaning of the payload changes incompatibly
/// (2: `MicroParams` gained the gapped-contact and flat-joint fields; 3: and `provenance`;
/// 4: `SimSettings` gained `shear_free_dt`). `tests::world_encoding_is_pinned` fails when
/// the encoding of a world changes, so that the bump is not forgotten.
pub const FORMAT_VERSION: u32 = 6;
/// Payload kind of a whole DEM world.
pub const KIND_WORLD: &str = "rockfit::dem::World";

const KIND_LEN: usize = 32;
/// magic (8) + version (4) + kind (32) + payload length (8) + FNV-1a 64 checksum (8).
pub const HEADER_LEN: usize = 8 + 4 + KIND_LEN + 8 + 8;

/// Serialize `value` behind a header naming `kind` (at most 32 bytes).
pub fn to_bytes<T: Serialize>(kind: &str, value: &T) -> Result<Vec<u8>> {
    if kind.len() > KIND_LEN {
        bail!("snapshot kind {kind:?} is longer than {KIND_LEN} bytes");
    }
    let payload = bincode::serialize(value).context("serializing the snapshot payload")?;
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    let mut k = [0u8; KIND_LEN];
    k[..kind.len()].copy_from_slice(kind.as_bytes());
    out.extend_from_slice(&k);
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a64(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// Check the header and decode a value of `kind`; errors say what is wrong with the bytes.
pub fn from_bytes<T: DeserializeOwned>(kind: &str, bytes: &[u8]) -> Result<T> {
    if bytes.len() < HEADER_LEN || bytes[..8] != MAGIC {
        bail!("not a rockfit snapshot (bad magic or shorter than its {HEADER_LEN}-byte header)");
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if version != FORMAT_VERSION {
        bail!("snapshot format version {version}, this rockfit reads version {FORMAT_VERSION}: rebuild the snapshot");
    }
    let k = &bytes[12..12 + KIND_LEN];
    let k = &k[..k.iter().position(|&c| c == 0).unwrap_or(KIND_LEN)];
    if k != kind.as_bytes() {
        bail!(
            "snapshot holds {:?}, expected {kind:?}",
            String::from_utf8_lossy(k)
        );
    }
    let at = 12 + KIND_LEN;
    let len = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
    let sum = u64::from_le_bytes(bytes[at + 8..at + 16].try_into().unwrap());
    let payload = &bytes[HEADER_LEN..];
    if payload.len() != len {
        bail!(
            "snapshot payload is {} bytes, header says {len}: file truncated or appended to",
            payload.len()
        );
    }
    if fnv1a64(payload) != sum {
        bail!("snapshot checksum mismatch: file damaged");
    }
    bincode::deserialize(payload)
        .context("decoding the snapshot payload (written by an incompatible rockfit build?)")
}

/// Write a value snapshot atomically.
pub fn save_value<T: Serialize>(path: &Path, kind: &str, value: &T) -> Result<()> {
    let bytes = to_bytes(kind, value)?;
    crate::io::write_atomic(path, &bytes)
        .with_context(|| format!("writing snapshot {}", path.display()))
}

/// Read a value snapshot; errors name the file.
pub fn load_value<T: DeserializeOwned>(path: &Path, kind: &str) -> Result<T> {
    let bytes = fs::read(path).with_context(|| format!("reading snapshot {}", path.display()))?;
    from_bytes(kind, &bytes).with_context(|| format!("loading snapshot {}", path.display()))
}

/// Save a whole world (balls, walls, contacts, bonds, cracks, clock) atomically.
pub fn save(path: &Path, world: &World) -> Result<()> {
    save_value(path, KIND_WORLD, world)
}

/// Restore a world saved by [`save`]; stepping it continues exactly as the original would.
pub fn load(path: &Path) -> Result<World> {
    load_value(path, KIND_WORLD)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The payload length of a fixed small world (two bonded balls, Table 4, default
    /// settings). A field added to or removed from anything a world holds changes it: then
    /// bump FORMAT_VERSION and pin the new length here. (cf1efb0 added a bool to
    /// `SimSettings` without the bump, and old bench snapshots decoded shifted by a byte;
    /// version 5: MicroParams::closure_gap_ratio; 6: grain_ball_count, grain_strength_factor.)
    #[test]
    fn world_encoding_is_pinned() {
        let mut p = crate::params::MicroParams::paper_table4();
        p.bond_gap_ratio = 1e-9;
        let mut w = World::new(p, crate::dem::SimSettings::default());
        w.add_ball(crate::dem::Vec3::zeros(), 1e-3);
        w.add_ball(crate::dem::Vec3::new(2e-3, 0.0, 0.0), 1e-3);
        assert_eq!(w.bond_contacts(42), 1);
        let bytes = to_bytes(KIND_WORLD, &w).unwrap();
        assert_eq!(
            (FORMAT_VERSION, bytes.len() - HEADER_LEN),
            (6, 1089),
            "the world's encoding changed: bump FORMAT_VERSION and pin the new length"
        );
    }

    #[test]
    fn header_errors_are_specific() {
        let v: Vec<f64> = vec![1.0, 2.5, -3.0];
        let bytes = to_bytes("test", &v).unwrap();
        let back: Vec<f64> = from_bytes("test", &bytes).unwrap();
        assert_eq!(back, v);
        let e = from_bytes::<Vec<f64>>("other", &bytes)
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected \"other\""), "{e}");
        let e = from_bytes::<Vec<f64>>("test", &bytes[..bytes.len() - 1])
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated"), "{e}");
        let mut bad = bytes.clone();
        *bad.last_mut().unwrap() ^= 1;
        let e = from_bytes::<Vec<f64>>("test", &bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("checksum"), "{e}");
        let mut old = bytes.clone();
        old[8] = 0;
        let e = from_bytes::<Vec<f64>>("test", &old)
            .unwrap_err()
            .to_string();
        assert!(e.contains("version 0"), "{e}");
        let e = from_bytes::<Vec<f64>>("test", b"hello")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a rockfit snapshot"), "{e}");
    }
}

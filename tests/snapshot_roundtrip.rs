//! Snapshots: a world saved mid-test and restored continues bit-identically with the
//! original, and damaged or foreign files are refused with a clear error.

use rockfit::bench::{build_sample, set_uniaxial_loading, BenchSpec};
use rockfit::dem::snapshot;

fn bytes(w: &rockfit::dem::World) -> Vec<u8> {
    snapshot::to_bytes(snapshot::KIND_WORLD, w).unwrap()
}

#[test]
fn restored_world_continues_bit_identically() {
    let mut w = build_sample(&BenchSpec::yade_like(150, 11), None).unwrap();
    assert!(w.num_bonds() > 0);
    // Fast platens: contacts slide, bonds load (and may break) so every kind of state is live.
    set_uniaxial_loading(&mut w, 2.0).unwrap();
    w.cycle(200).unwrap();
    let dir = std::env::temp_dir().join(format!("rockfit-snap-{}", std::process::id()));
    let path = dir.join("mid.snap");
    snapshot::save(&path, &w).unwrap();
    let mut r = snapshot::load(&path).unwrap();
    assert_eq!(
        bytes(&r),
        bytes(&w),
        "restored state differs before stepping"
    );
    for _ in 0..4 {
        w.cycle(100).unwrap();
        r.cycle(100).unwrap();
        assert_eq!(w.steps(), r.steps());
        assert_eq!(w.time_s().to_bits(), r.time_s().to_bits());
        let (a, b) = (w.balls(), r.balls());
        for i in 0..a.len() {
            assert_eq!(
                a.pos[i].map(f64::to_bits),
                b.pos[i].map(f64::to_bits),
                "ball {i} position"
            );
            assert_eq!(
                a.angvel[i].map(f64::to_bits),
                b.angvel[i].map(f64::to_bits),
                "ball {i} spin"
            );
        }
        assert_eq!(w.num_bonds(), r.num_bonds());
        assert_eq!(w.cracks(), r.cracks());
        assert_eq!(bytes(&w), bytes(&r));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_files_are_refused_naming_the_file() {
    let w = build_sample(&BenchSpec::yade_like(40, 2), None).unwrap();
    let dir = std::env::temp_dir().join(format!("rockfit-snapbad-{}", std::process::id()));
    let path = dir.join("w.snap");
    snapshot::save(&path, &w).unwrap();
    let mut b = std::fs::read(&path).unwrap();
    b.truncate(b.len() - 10);
    let cut = dir.join("cut.snap");
    std::fs::write(&cut, &b).unwrap();
    let e = format!("{:#}", snapshot::load(&cut).unwrap_err());
    assert!(e.contains("cut.snap") && e.contains("truncated"), "{e}");
    let e = format!(
        "{:#}",
        snapshot::load(&dir.join("missing.snap")).unwrap_err()
    );
    assert!(e.contains("missing.snap"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

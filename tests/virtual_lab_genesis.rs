//! Sample genesis: deterministic packings, the on-disk cache round trip, a dense
//! packing without floaters, and a disc (packed in its own mould) of the asked size.

use rockfit::virtual_lab::cache::{cache_path, packed_sample};
use rockfit::virtual_lab::genesis::{geometric_coordination, pack};
use rockfit::virtual_lab::{SampleShape, SampleSpec};

#[test]
fn cube_packing_is_dense_deterministic_and_cached() {
    let spec = SampleSpec::cube(0.16, 8.0, 11);
    let a = pack(&spec).unwrap();
    let b = pack(&spec).unwrap();
    assert_eq!(a, b, "same seed, same packing");
    let n = a.pos.len();
    assert!(n > 150 && n < 400, "{n} balls at L/Dmin = 8");
    // Box porosity includes the loose layer along the walls (thick at L/Dmin = 8).
    let por = a.porosity();
    assert!((0.30..0.55).contains(&por), "porosity {por}");
    let rmin = spec.rmin_m();
    for &r in &a.radius {
        assert!(r >= rmin * (1.0 - 1e-9) && r <= 1.66 * rmin * (1.0 + 1e-9));
    }
    // Every ball inside the box.
    for (p, r) in a.pos.iter().zip(&a.radius) {
        for k in 0..3 {
            assert!(p[k] - r > a.box_lo[k] - 0.05 * r && p[k] + r < a.box_hi[k] + 0.05 * r);
        }
    }
    let side = a.box_hi[0] - a.box_lo[0];
    assert!((side / 0.16 - 1.0).abs() < 0.05, "box side {side}");

    let dir =
        std::env::temp_dir().join(format!("rockfit-virtual-lab-cache-{}", std::process::id()));
    let (s1, cached1) = packed_sample(&spec, Some(&dir)).unwrap();
    assert!(cache_path(&dir, &spec).exists());
    assert_eq!(*s1, a);
    // A second call is served from memory.
    let (s2, cached2) = packed_sample(&spec, Some(&dir)).unwrap();
    assert!(!cached1 && cached2);
    assert_eq!(s1, s2);
    // A fresh process (memory cache cleared) reads the disk file.
    rockfit::virtual_lab::cache::clear_memory_cache();
    let (s3, cached3) = packed_sample(&spec, Some(&dir)).unwrap();
    assert!(cached3);
    assert_eq!(*s3, a);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn disc_is_packed_to_size_without_floaters() {
    let spec = SampleSpec::disc(0.05, 10.0, 3);
    let d = pack(&spec).unwrap();
    let SampleShape::Disc {
        diameter_m,
        thickness_m,
    } = spec.shape
    else {
        unreachable!()
    };
    let c = d.centre;
    // Packed in the mould: every centre inside the disc.
    for p in &d.pos {
        let rad = ((p[0] - c[0]).powi(2) + (p[2] - c[2]).powi(2)).sqrt();
        assert!(rad <= 0.5 * diameter_m + 1e-12);
        assert!((p[1] - c[1]).abs() <= 0.5 * thickness_m + 1e-12);
    }
    let coord = geometric_coordination(&d.pos, &d.radius, 1e-6);
    assert!(coord.iter().all(|&k| k >= 1), "a loose ball survived");
    // About the solid volume of the disc.
    let vs: f64 = d
        .radius
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    let vd = 0.25 * std::f64::consts::PI * diameter_m * diameter_m * thickness_m;
    assert!(
        (0.45..0.75).contains(&(vs / vd)),
        "solid fraction {}",
        vs / vd
    );
}

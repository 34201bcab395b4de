//! Genesis output pinned bit for bit: the packed geometry (balls, radii, positions, box,
//! steps, floaters, core statistics) and the bonds installed on it for two seeds of a
//! small cube and one disc with the default (Fast) schedule, pinned 2026-12-21 when its
//! isotropic stress began to settle and made the default of genesis v5 on 2026-12-22, and
//! the same three with the Standard schedule (v4's default), hashed on the code before the
//! genesis speed-up (issue 15).
//! A speed-up of genesis must leave these hashes unchanged; a deliberate change of the
//! procedure bumps GENESIS_VERSION and these hashes together.

use rockfit::params::MicroParams;
use rockfit::virtual_lab::genesis::{pack_with, GenesisOptions, GenesisSchedule, PackedSample};
use rockfit::virtual_lab::specimen::prepare;
use rockfit::virtual_lab::{RunOptions, SampleSpec};

/// FNV-1a, 64 bit: stable across platforms and Rust versions (unlike `DefaultHasher`).
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= x as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
}

fn geometry_hash(s: &PackedSample) -> u64 {
    let mut h = Fnv::new();
    h.u64(s.pos.len() as u64);
    for (p, r) in s.pos.iter().zip(&s.radius) {
        p.iter().for_each(|&x| h.f64(x));
        h.f64(*r);
    }
    for k in 0..3 {
        h.f64(s.box_lo[k]);
        h.f64(s.box_hi[k]);
        h.f64(s.centre[k]);
    }
    h.u64(s.genesis_steps);
    h.u64(s.floaters_removed as u64);
    h.u64(s.floaters_grown as u64);
    h.u64(s.core.balls as u64);
    h.f64(s.core.porosity);
    h.f64(s.core.coordination);
    h.u64(s.core.floaters as u64);
    h.0
}

/// Bonds installed with Table 4 (bonding gap included) right after bonding: count and
/// the pairs of ball ids (genesis order; the specimen renumbers its balls) sorted, with
/// their bond radius.
fn bonds_hash(s: &PackedSample) -> (usize, u64) {
    let opts = RunOptions {
        cache_dir: None,
        ..RunOptions::default()
    };
    let sp = prepare(&MicroParams::paper_table4(), s, &opts).unwrap();
    let id = &sp.world.balls().id;
    let mut bonds: Vec<(u32, u32, f64)> = sp
        .world
        .records()
        .iter()
        .map(|b| {
            let (i, j) = (id[b.i as usize], id[b.j as usize]);
            (i.min(j), i.max(j), b.radius_m)
        })
        .collect();
    bonds.sort_by_key(|b| (b.0, b.1));
    let mut h = Fnv::new();
    for (i, j, r) in bonds {
        h.u64(i as u64);
        h.u64(j as u64);
        h.f64(r);
    }
    (sp.bonds, h.0)
}

fn check(spec: SampleSpec, want_geometry: u64, want_bonds: (usize, u64)) {
    check_with(spec, GenesisSchedule::default(), want_geometry, want_bonds);
}

fn check_with(
    spec: SampleSpec,
    schedule: GenesisSchedule,
    want_geometry: u64,
    want_bonds: (usize, u64),
) {
    let s = pack_with(&spec, &GenesisOptions { schedule }).unwrap().0;
    let g = geometry_hash(&s);
    let b = bonds_hash(&s);
    println!(
        "{spec:?} ({schedule:?}): {} balls, geometry {g:#018x}, bonds {} {:#018x}",
        s.pos.len(),
        b.0,
        b.1
    );
    assert_eq!(g, want_geometry, "genesis geometry changed for {spec:?}");
    assert_eq!(
        b, want_bonds,
        "bonds on the genesis geometry changed for {spec:?}"
    );
}

#[test]
fn cube_seed_1_is_pinned() {
    check(
        SampleSpec::cube(0.16, 10.0, 1),
        0x9cbaece6ccb7e13a,
        (1378, 0xacbbac4c711d5aaf),
    );
}

#[test]
fn cube_seed_2_is_pinned() {
    check(
        SampleSpec::cube(0.16, 10.0, 2),
        0x13dd1bc1a5173de4,
        (1378, 0x98521d1fd1583343),
    );
}

#[test]
fn disc_seed_1_is_pinned() {
    check(
        SampleSpec::disc(0.05, 15.0, 1),
        0xa6b642bc5e19445b,
        (1894, 0xe1b2b26add5ffff3),
    );
}

#[test]
fn the_standard_schedule_is_pinned() {
    for (spec, geometry, bonds) in [
        (
            SampleSpec::cube(0.16, 10.0, 1),
            0x8bafda0db8701afc,
            (1404, 0x4f1794902375e835),
        ),
        (
            SampleSpec::cube(0.16, 10.0, 2),
            0x92d1c52427077028,
            (1315, 0x025bc6018d0be769),
        ),
        (
            SampleSpec::disc(0.05, 15.0, 1),
            0x8d9dd0f7462ea5e2,
            (1896, 0x115336cfc9e24cf2),
        ),
    ] {
        check_with(spec, GenesisSchedule::Standard, geometry, bonds);
    }
}

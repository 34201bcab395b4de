//! VTK output: the .vtp files carry exactly the world's numbers, crack discs lie in
//! the crack plane at the bond radius, and a written world leaves no temp files.

use rockfit::bench::{build_sample, BenchSpec};
use rockfit::dem::vtk::{
    cracks_vtp, pairs_vtp, particles_vtp, write_world, PairLine, ParticleData,
};
use rockfit::dem::{Crack, CrackMode, Vec3};

/// The numbers inside `<DataArray ... Name="name" ...>` … `</DataArray>`.
fn array(xml: &str, name: &str) -> Vec<f64> {
    let key = format!("Name=\"{name}\"");
    let at = xml.find(&key).unwrap_or_else(|| panic!("no array {name}"));
    let body = &xml[at..];
    let start = body.find('>').unwrap() + 1;
    let end = body.find("</DataArray>").unwrap();
    body[start..end]
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect()
}

fn attr(xml: &str, name: &str) -> usize {
    let key = format!("{name}=\"");
    let at = xml.find(&key).unwrap() + key.len();
    xml[at..].split('"').next().unwrap().parse().unwrap()
}

#[test]
fn particle_file_round_trips_every_number() {
    let pos = vec![Vec3::new(0.1, 0.2, 0.3), Vec3::new(-1e-12, 5.0, 1.0 / 3.0)];
    let vel = vec![Vec3::new(1e-300, -2.0, 0.0), Vec3::new(0.5, 0.25, -0.125)];
    let angvel = vec![Vec3::zeros(), Vec3::new(3.0, 2.0, 1.0)];
    let radius = vec![0.0013, 0.00217];
    let id = vec![7, 42];
    let xml = particles_vtp(&ParticleData {
        pos: &pos,
        radius: &radius,
        vel: &vel,
        angvel: &angvel,
        id: &id,
    });
    assert!(xml.starts_with("<?xml") && xml.trim_end().ends_with("</VTKFile>"));
    assert_eq!(attr(&xml, "NumberOfPoints"), 2);
    assert_eq!(attr(&xml, "NumberOfVerts"), 2);
    let flat = |v: &[Vec3]| v.iter().flat_map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>();
    assert_eq!(array(&xml, "Points"), flat(&pos));
    assert_eq!(array(&xml, "velocity_m_s"), flat(&vel));
    assert_eq!(array(&xml, "angular_velocity_rad_s"), flat(&angvel));
    assert_eq!(array(&xml, "radius_m"), radius);
    assert_eq!(array(&xml, "id"), vec![7.0, 42.0]);
    assert_eq!(array(&xml, "offsets"), vec![1.0, 2.0]);
}

#[test]
fn pair_file_has_one_line_per_pair() {
    let pos = vec![Vec3::zeros(), Vec3::x(), Vec3::y()];
    let pairs = vec![
        PairLine {
            a: 0,
            b: 1,
            bonded: true,
            normal_force_n: 12.5,
            shear_force_n: 0.5,
        },
        PairLine {
            a: 2,
            b: 0,
            bonded: false,
            normal_force_n: -3.0,
            shear_force_n: 0.0,
        },
    ];
    let xml = pairs_vtp(&pos, &pairs);
    assert_eq!(attr(&xml, "NumberOfLines"), 2);
    assert_eq!(array(&xml, "connectivity"), vec![0.0, 1.0, 2.0, 0.0]);
    assert_eq!(array(&xml, "offsets"), vec![2.0, 4.0]);
    assert_eq!(array(&xml, "bonded"), vec![1.0, 0.0]);
    assert_eq!(array(&xml, "normal_force_n"), vec![12.5, -3.0]);
}

#[test]
fn crack_discs_lie_in_the_crack_plane() {
    let cracks = vec![
        Crack {
            position: Vec3::new(1.0, 2.0, 3.0),
            normal: Vec3::new(1.0, 1.0, 0.0).normalize(),
            mode: CrackMode::Shear,
            radius_m: 0.002,
            step: 17,
            strain: 0.004,
            balls: [3, 9],
        },
        Crack {
            position: Vec3::zeros(),
            normal: Vec3::z(),
            mode: CrackMode::Tension,
            radius_m: 0.001,
            step: 20,
            strain: 0.005,
            balls: [1, 2],
        },
    ];
    let sides = 12;
    let xml = cracks_vtp(&cracks, sides);
    assert_eq!(attr(&xml, "NumberOfPolys"), 2);
    assert_eq!(attr(&xml, "NumberOfPoints"), 2 * sides);
    assert_eq!(array(&xml, "mode"), vec![1.0, 0.0]);
    assert_eq!(array(&xml, "step"), vec![17.0, 20.0]);
    let pts = array(&xml, "Points");
    for (c, crack) in cracks.iter().enumerate() {
        for k in 0..sides {
            let i = 3 * (c * sides + k);
            let d = Vec3::new(pts[i], pts[i + 1], pts[i + 2]) - crack.position;
            assert!((d.norm() - crack.radius_m).abs() < 1e-12 * (1.0 + crack.radius_m));
            assert!(d.dot(&crack.normal).abs() < 1e-12);
        }
    }
}

#[test]
fn written_world_matches_its_balls_and_pairs() {
    let w = build_sample(&BenchSpec::yade_like(120, 3), None).unwrap();
    let dir = std::env::temp_dir().join(format!("rockfit-vtk-{}", std::process::id()));
    let paths = write_world(&dir, "t", &w).unwrap();
    let parts = std::fs::read_to_string(&paths[0]).unwrap();
    assert_eq!(attr(&parts, "NumberOfPoints"), w.balls().len());
    assert_eq!(array(&parts, "radius_m"), w.balls().radius);
    let pairs = std::fs::read_to_string(&paths[1]).unwrap();
    let lines = attr(&pairs, "NumberOfLines");
    assert_eq!(lines, w.num_contacts());
    let bonded = array(&pairs, "bonded")
        .iter()
        .filter(|&&b| b == 1.0)
        .count();
    assert_eq!(bonded, w.num_bonds());
    let cracks = std::fs::read_to_string(&paths[2]).unwrap();
    assert_eq!(attr(&cracks, "NumberOfPolys"), w.cracks().len());
    // Atomic writes leave only the three files (and the list of what rockfit wrote).
    let left = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name() != rockfit::manifest::MANIFEST)
        .count();
    assert_eq!(left, 3);
    std::fs::remove_dir_all(&dir).ok();
}

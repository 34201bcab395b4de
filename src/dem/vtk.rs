//! VTK XML PolyData (`.vtp`) output of a world for ParaView: particles as points
//! with radius and velocity, bonds and contacts as lines with their forces, cracks
//! as discs (polygons) with their mode. Every file is written atomically.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Result;

use super::{Crack, CrackMode, Vec3, World};

/// Sides of the polygon that stands for a crack disc.
pub const CRACK_DISC_SIDES: usize = 16;

/// One ball–ball interaction drawn as a line between two ball centres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairLine {
    /// Ball indices (into the particle arrays written alongside).
    pub a: usize,
    pub b: usize,
    /// Whether an intact bond joins the pair (else it is a plain contact).
    pub bonded: bool,
    /// Normal force, N, tension positive (bond plus contact).
    pub normal_force_n: f64,
    /// Magnitude of the shear force, N.
    pub shear_force_n: f64,
}

/// Per-point data of the particle file, borrowed from the ball arrays.
pub struct ParticleData<'a> {
    pub pos: &'a [Vec3],
    pub radius: &'a [f64],
    pub vel: &'a [Vec3],
    pub angvel: &'a [Vec3],
    pub id: &'a [u32],
}

fn header(out: &mut String) {
    out.push_str("<?xml version=\"1.0\"?>\n");
    out.push_str("<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n");
}

fn footer(out: &mut String) {
    out.push_str("</Piece>\n</PolyData>\n</VTKFile>\n");
}

// `{:e}` is Rust's shortest round-trip form with an exponent: exact, and short for tiny values.
fn scalars_f64(out: &mut String, name: &str, values: impl Iterator<Item = f64>) {
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
    );
    for v in values {
        let _ = write!(out, "{v:e} ");
    }
    out.push_str("\n</DataArray>\n");
}

fn scalars_i64(out: &mut String, ty: &str, name: &str, values: impl Iterator<Item = i64>) {
    let _ = writeln!(
        out,
        "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">"
    );
    for v in values {
        let _ = write!(out, "{v} ");
    }
    out.push_str("\n</DataArray>\n");
}

fn vectors(out: &mut String, name: &str, values: impl Iterator<Item = Vec3>) {
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for v in values {
        let _ = write!(out, "{:e} {:e} {:e} ", v.x, v.y, v.z);
    }
    out.push_str("\n</DataArray>\n");
}

fn points(out: &mut String, pts: impl Iterator<Item = Vec3>) {
    out.push_str("<Points>\n");
    vectors(out, "Points", pts);
    out.push_str("</Points>\n");
}

/// Cells of one kind (`Verts`, `Lines`, `Polys`) from their connectivity and end offsets.
fn cells(out: &mut String, kind: &str, connectivity: &[usize], offsets: &[usize]) {
    let _ = writeln!(out, "<{kind}>");
    scalars_i64(
        out,
        "Int64",
        "connectivity",
        connectivity.iter().map(|&c| c as i64),
    );
    scalars_i64(out, "Int64", "offsets", offsets.iter().map(|&c| c as i64));
    let _ = writeln!(out, "</{kind}>");
}

/// Particles as points (one vertex cell each) with radius, velocity, angular velocity
/// and stable id as point data. In ParaView: Glyph → Sphere, scale by `radius_m`,
/// scale factor 2 (the sphere glyph has unit diameter).
pub fn particles_vtp(p: &ParticleData) -> String {
    let n = p.pos.len();
    let mut out = String::with_capacity(n * 160 + 1024);
    header(&mut out);
    let _ = writeln!(out, "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">");
    points(&mut out, p.pos.iter().copied());
    out.push_str("<PointData Scalars=\"radius_m\" Vectors=\"velocity_m_s\">\n");
    scalars_f64(&mut out, "radius_m", p.radius.iter().copied());
    vectors(&mut out, "velocity_m_s", p.vel.iter().copied());
    vectors(&mut out, "angular_velocity_rad_s", p.angvel.iter().copied());
    scalars_i64(&mut out, "UInt32", "id", p.id.iter().map(|&i| i as i64));
    out.push_str("</PointData>\n");
    let conn: Vec<usize> = (0..n).collect();
    let offs: Vec<usize> = (1..=n).collect();
    cells(&mut out, "Verts", &conn, &offs);
    footer(&mut out);
    out
}

/// Interactions as lines between ball centres with cell data `bonded` (1 = intact bond,
/// 0 = contact only), `normal_force_n` (tension positive) and `shear_force_n`.
pub fn pairs_vtp(pos: &[Vec3], pairs: &[PairLine]) -> String {
    let n = pos.len();
    let m = pairs.len();
    let mut out = String::with_capacity(n * 80 + m * 60 + 1024);
    header(&mut out);
    let _ = writeln!(out, "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"0\" NumberOfLines=\"{m}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">");
    points(&mut out, pos.iter().copied());
    out.push_str("<CellData Scalars=\"bonded\">\n");
    scalars_i64(
        &mut out,
        "UInt8",
        "bonded",
        pairs.iter().map(|p| p.bonded as i64),
    );
    scalars_f64(
        &mut out,
        "normal_force_n",
        pairs.iter().map(|p| p.normal_force_n),
    );
    scalars_f64(
        &mut out,
        "shear_force_n",
        pairs.iter().map(|p| p.shear_force_n),
    );
    out.push_str("</CellData>\n");
    let conn: Vec<usize> = pairs.iter().flat_map(|p| [p.a, p.b]).collect();
    let offs: Vec<usize> = (1..=m).map(|i| 2 * i).collect();
    cells(&mut out, "Lines", &conn, &offs);
    footer(&mut out);
    out
}

/// Two unit vectors spanning the plane normal to `n` (any orientation; `n` need not be unit).
fn plane_basis(n: Vec3) -> (Vec3, Vec3) {
    let n = n.try_normalize(0.0).unwrap_or(Vec3::z());
    // Cross with the axis least aligned with n: never degenerate.
    let a = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        Vec3::x()
    } else if n.y.abs() <= n.z.abs() {
        Vec3::y()
    } else {
        Vec3::z()
    };
    let u = n.cross(&a).normalize();
    let v = n.cross(&u);
    (u, v)
}

/// Cracks as `sides`-gon discs of the bond radius, centred on the crack, normal to the
/// crack normal; cell data `mode` (0 = tension, 1 = shear), `radius_m`, `step`, `strain`
/// and `normal`.
pub fn cracks_vtp(cracks: &[Crack], sides: usize) -> String {
    let sides = sides.max(3);
    let m = cracks.len();
    let mut out = String::with_capacity(m * sides * 60 + 1024);
    header(&mut out);
    let _ = writeln!(out, "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{m}\">", m * sides);
    let pts = cracks.iter().flat_map(|c| {
        let (u, v) = plane_basis(c.normal);
        (0..sides).map(move |k| {
            let t = std::f64::consts::TAU * k as f64 / sides as f64;
            c.position + c.radius_m * (t.cos() * u + t.sin() * v)
        })
    });
    points(&mut out, pts);
    out.push_str("<CellData Scalars=\"mode\" Normals=\"normal\">\n");
    let mode = |c: &Crack| match c.mode {
        CrackMode::Tension => 0,
        CrackMode::Shear => 1,
    };
    scalars_i64(&mut out, "Int32", "mode", cracks.iter().map(mode));
    scalars_f64(&mut out, "radius_m", cracks.iter().map(|c| c.radius_m));
    scalars_i64(
        &mut out,
        "Int64",
        "step",
        cracks.iter().map(|c| c.step as i64),
    );
    scalars_f64(&mut out, "strain", cracks.iter().map(|c| c.strain));
    vectors(
        &mut out,
        "normal",
        cracks
            .iter()
            .map(|c| c.normal.try_normalize(0.0).unwrap_or(Vec3::z())),
    );
    out.push_str("</CellData>\n");
    let conn: Vec<usize> = (0..m * sides).collect();
    let offs: Vec<usize> = (1..=m).map(|i| i * sides).collect();
    cells(&mut out, "Polys", &conn, &offs);
    footer(&mut out);
    out
}

/// The interactions of `world` that touch or are bonded, as lines.
pub fn world_pairs(world: &World) -> Vec<PairLine> {
    world
        .contacts()
        .into_iter()
        .map(|c| {
            // force_n acts on ball j; along +n (i → j) it pushes the pair apart: compression.
            let fn_along = c.force_n.dot(&c.normal);
            PairLine {
                a: c.i,
                b: c.j,
                bonded: c.bonded,
                normal_force_n: -fn_along,
                shear_force_n: (c.force_n - fn_along * c.normal).norm(),
            }
        })
        .collect()
}

/// Write `<stem>_particles.vtp`, `<stem>_pairs.vtp` and `<stem>_cracks.vtp` into `dir`,
/// each atomically; returns their paths.
pub fn write_world(dir: &Path, stem: &str, world: &World) -> Result<[PathBuf; 3]> {
    let b = world.balls();
    let data = ParticleData {
        pos: &b.pos,
        radius: &b.radius,
        vel: &b.vel,
        angvel: &b.angvel,
        id: &b.id,
    };
    let paths = [
        dir.join(format!("{stem}_particles.vtp")),
        dir.join(format!("{stem}_pairs.vtp")),
        dir.join(format!("{stem}_cracks.vtp")),
    ];
    crate::io::write_atomic(&paths[0], particles_vtp(&data).as_bytes())?;
    crate::io::write_atomic(&paths[1], pairs_vtp(&b.pos, &world_pairs(world)).as_bytes())?;
    crate::io::write_atomic(
        &paths[2],
        cracks_vtp(world.cracks(), CRACK_DISC_SIDES).as_bytes(),
    )?;
    Ok(paths)
}

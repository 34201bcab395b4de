//! Writing a test's outputs: the curve CSV, the summary JSON, the crack list
//! and the SVG pictures, all atomically into one folder.

use std::path::{Path, PathBuf};

use anyhow::Result;

use super::result::{CurvePoint, TestResult};
use super::{plot, stereonet};

/// Header of the curve CSV (units in the names).
pub const CURVE_HEADER: [&str; 17] = [
    "step",
    "axial_strain",
    "strain_x",
    "strain_y",
    "lateral_strain",
    "axial_stress_mpa",
    "stress_x_mpa",
    "stress_y_mpa",
    "sphere_axial_mpa",
    "sphere_x_mpa",
    "sphere_y_mpa",
    "cracks_tension",
    "cracks_shear",
    "platen_force_n",
    "core_strain_x",
    "core_strain_y",
    "core_strain_z",
];

/// The curve as CSV text (stresses in MPa, strains dimensionless).
pub fn curve_csv(curve: &[CurvePoint]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(CURVE_HEADER)?;
    for p in curve {
        let m = |v: f64| format!("{:.6}", v * 1e-6);
        let e = |v: f64| format!("{:.8e}", v);
        w.write_record([
            p.step.to_string(),
            e(p.axial_strain),
            e(p.strain_x),
            e(p.strain_y),
            e(p.lateral_strain),
            m(p.axial_stress_pa),
            m(p.stress_x_pa),
            m(p.stress_y_pa),
            m(p.sphere_axial_pa),
            m(p.sphere_x_pa),
            m(p.sphere_y_pa),
            p.cracks_tension.to_string(),
            p.cracks_shear.to_string(),
            format!("{:.6e}", p.platen_force_n),
            e(p.core_strain[0]),
            e(p.core_strain[1]),
            e(p.core_strain[2]),
        ])?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// The summary JSON: the whole result without the long arrays, plus the micro-parameters
/// and their hash.
pub fn summary_json(
    result: &TestResult,
    params: &crate::params::MicroParams,
) -> Result<serde_json::Value> {
    let mut summary = serde_json::to_value(result)?;
    if let Some(obj) = summary.as_object_mut() {
        obj.remove("curve");
        obj.remove("cracks");
        obj.insert("params_hash".into(), params.hash_hex().into());
        obj.insert("micro_params".into(), serde_json::to_value(params)?);
    }
    Ok(summary)
}

/// The files `write_outputs` writes for `stem`, so a run can refuse a user's file of one of
/// those names before it starts.
pub fn output_names(stem: &str) -> Vec<String> {
    [
        "curve.csv",
        "summary.json",
        "cracks.csv",
        "curve.svg",
        "stereonet.svg",
    ]
    .iter()
    .map(|s| format!("{stem}_{s}"))
    .collect()
}

/// Write `<stem>_curve.csv`, `<stem>_summary.json` (the whole result without the
/// long arrays, plus the micro-parameters and their hash), `<stem>_cracks.csv`,
/// `<stem>_curve.svg` and `<stem>_stereonet.svg`. Returns the written paths.
pub fn write_outputs(
    dir: &Path,
    stem: &str,
    result: &TestResult,
    params: &crate::params::MicroParams,
) -> Result<Vec<PathBuf>> {
    let mut written = vec![];
    let p = dir.join(format!("{stem}_curve.csv"));
    crate::io::write_atomic(&p, curve_csv(&result.curve)?.as_bytes())?;
    written.push(p);

    let p = dir.join(format!("{stem}_summary.json"));
    crate::io::write_json(&p, &summary_json(result, params)?)?;
    written.push(p);

    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "x_m",
        "y_m",
        "z_m",
        "nx",
        "ny",
        "nz",
        "mode",
        "radius_m",
        "strain",
        "step",
        "trend_deg",
        "plunge_deg",
    ])?;
    for c in &result.cracks {
        let sp = stereonet::project(c.normal, c.tensile);
        let (tr, pl) = sp
            .map(|s| (s.trend_deg, s.plunge_deg))
            .unwrap_or((f64::NAN, f64::NAN));
        let mut rec: Vec<String> = c
            .position_m
            .iter()
            .chain(c.normal.iter())
            .map(|v| format!("{v:.6e}"))
            .collect();
        rec.push(if c.tensile { "tension" } else { "shear" }.into());
        rec.push(format!("{:.6e}", c.radius_m));
        rec.push(format!("{:.6e}", c.strain));
        rec.push(c.step.to_string());
        rec.push(format!("{tr:.3}"));
        rec.push(format!("{pl:.3}"));
        w.write_record(rec)?;
    }
    let p = dir.join(format!("{stem}_cracks.csv"));
    crate::io::write_atomic(&p, &w.into_inner()?)?;
    written.push(p);

    let p = dir.join(format!("{stem}_curve.svg"));
    plot::write_stress_strain_svg(&p, result)?;
    written.push(p);

    let p = dir.join(format!("{stem}_stereonet.svg"));
    let pts = stereonet::stereonet_points(&result.cracks);
    stereonet::write_stereonet_svg(&p, &pts, &format!("{} crack normals", result.test.name()))?;
    written.push(p);
    Ok(written)
}

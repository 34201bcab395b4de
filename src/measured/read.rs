//! Reader of the one-file-per-rock laboratory CSV (format: lab_data/README.md)
//! and of the curve files it points to. Every error names the file, the line
//! and the field, so a user can fix a hand-filled sheet without guessing.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::data::{BrazilianTest, CompressionKind, CompressionTest, Curve, LabData};

/// Columns a lab file may have; only `test_type` and `id` are required.
pub const LAB_COLUMNS: &[&str] = &[
    "test_type",
    "id",
    "sigma3_mpa",
    "sigma2_mpa",
    "sigma1_mpa",
    "diameter_mm",
    "thickness_mm",
    "load_kn",
    "tensile_mpa",
    "value",
    "axial_strain",
    "axial_stress_mpa",
    "lateral_strain",
    "curve_file",
    "note",
];

/// Columns of a curve file; `lateral_strain` is optional.
pub const CURVE_COLUMNS: &[&str] = &["axial_strain", "axial_stress_mpa", "lateral_strain"];

/// What went wrong in a lab or curve file.
#[derive(Debug, thiserror::Error)]
pub enum LabError {
    #[error("{file}:{line}: field `{field}`: {msg}")]
    Field {
        file: PathBuf,
        line: u64,
        field: String,
        msg: String,
    },
    #[error("{file}:{line}: {msg}")]
    Line {
        file: PathBuf,
        line: u64,
        msg: String,
    },
    #[error("{file}: {msg}")]
    File { file: PathBuf, msg: String },
    /// Well-formed but outside the ranges of rock (measured::plausible).
    #[error("{file}: implausible for a rock (lab_data/README.md, \"Plausible ranges\"; --allow-implausible runs with it and says so in the report):\n  {}", findings.join("\n  "))]
    Implausible {
        file: PathBuf,
        findings: Vec<String>,
    },
}

/// One parsed CSV row: cells by column name, and its line number.
struct Row<'a> {
    file: &'a Path,
    line: u64,
    cells: HashMap<&'a str, String>,
}

impl<'a> Row<'a> {
    fn err(&self, field: &str, msg: impl Into<String>) -> LabError {
        LabError::Field {
            file: self.file.to_path_buf(),
            line: self.line,
            field: field.to_string(),
            msg: msg.into(),
        }
    }
    fn text(&self, field: &str) -> Option<&str> {
        self.cells
            .get(field)
            .map(|s| s.as_str())
            .filter(|s| !s.is_empty())
    }
    fn opt_num(&self, field: &str) -> Result<Option<f64>, LabError> {
        match self.text(field) {
            None => Ok(None),
            Some(s) => match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some(v)),
                _ => Err(self.err(field, format!("`{s}` is not a number"))),
            },
        }
    }
    fn num(&self, field: &str, test_type: &str) -> Result<f64, LabError> {
        self.opt_num(field)?.ok_or_else(|| {
            self.err(
                field,
                format!("required for a `{test_type}` row but empty or missing"),
            )
        })
    }
    fn positive(&self, field: &str, test_type: &str) -> Result<f64, LabError> {
        let v = self.num(field, test_type)?;
        if v <= 0.0 {
            return Err(self.err(field, format!("must be positive, got {v}")));
        }
        Ok(v)
    }
    fn non_negative(&self, field: &str, v: f64) -> Result<f64, LabError> {
        if v < 0.0 {
            return Err(self.err(
                field,
                format!("must not be negative (compression positive), got {v}"),
            ));
        }
        Ok(v)
    }
}

/// Read rows of a CSV file with `#` comments, checking the header against `allowed`.
fn read_rows<'a>(
    file: &'a Path,
    text: &str,
    allowed: &'a [&'a str],
    required: &[&str],
) -> Result<Vec<Row<'a>>, LabError> {
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let headers = rdr
        .headers()
        .map_err(|e| LabError::File {
            file: file.to_path_buf(),
            msg: format!("cannot read the header: {e}"),
        })?
        .clone();
    let header_line = headers.position().map(|p| p.line()).unwrap_or(1);
    let mut cols: Vec<&'a str> = Vec::new();
    for h in headers.iter() {
        match allowed.iter().find(|a| **a == h) {
            Some(a) => {
                if cols.contains(a) {
                    return Err(LabError::Field {
                        file: file.to_path_buf(),
                        line: header_line,
                        field: h.to_string(),
                        msg: "column appears twice in the header".into(),
                    });
                }
                cols.push(a)
            }
            None => {
                return Err(LabError::Field {
                    file: file.to_path_buf(),
                    line: header_line,
                    field: h.to_string(),
                    msg: format!("unknown column; allowed: {}", allowed.join(", ")),
                })
            }
        }
    }
    for r in required {
        if !cols.contains(r) {
            return Err(LabError::Field {
                file: file.to_path_buf(),
                line: header_line,
                field: r.to_string(),
                msg: "required column missing from the header".into(),
            });
        }
    }
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| p.line()).unwrap_or(0);
            LabError::Line {
                file: file.to_path_buf(),
                line,
                msg: format!("malformed CSV: {e}"),
            }
        })?;
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        if let Some(c) = rec.iter().position(|c| c.contains(['\n', '\r'])) {
            let spans = rec.get(c).map_or(0, |v| v.trim_end().matches('\n').count());
            return Err(LabError::Line {
                file: file.to_path_buf(),
                line,
                msg: format!(
                    "a quoted cell{} runs over {} more line(s): an unterminated quote? (a cell holds one line)",
                    cols.get(c).map_or(String::new(), |n| format!(" (`{n}`)")),
                    spans.max(1)
                ),
            });
        }
        if rec.iter().all(|c| c.is_empty()) {
            continue;
        }
        if rec.len() != cols.len() {
            return Err(LabError::Line {
                file: file.to_path_buf(),
                line,
                msg: format!(
                    "has {} fields but the header has {} ({})",
                    rec.len(),
                    cols.len(),
                    cols.join(",")
                ),
            });
        }
        let cells = cols
            .iter()
            .zip(rec.iter())
            .map(|(c, v)| (*c, v.to_string()))
            .collect();
        rows.push(Row { file, line, cells });
    }
    Ok(rows)
}

/// Read a lab file (and any curve files it names, relative to it).
pub fn read_lab_file(path: &Path) -> Result<LabData, LabError> {
    let text = std::fs::read_to_string(path).map_err(|e| LabError::File {
        file: path.to_path_buf(),
        msg: format!("cannot read: {e}"),
    })?;
    parse_lab(path, &text)
}

/// Parse lab-file text; `path` names the file in errors and anchors curve files.
pub fn parse_lab(path: &Path, text: &str) -> Result<LabData, LabError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // CR-only (old Mac) line ends read as LF, so errors keep their true line numbers
    let text = text.replace("\r\n", "\n").replace('\r', "\n");
    let text = text.as_str();
    let rows = read_rows(path, text, LAB_COLUMNS, &["test_type", "id"])?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "lab".into());
    let mut lab = LabData {
        name: stem,
        source_file: path.to_path_buf(),
        ..Default::default()
    };
    let mut ids: HashMap<String, u64> = HashMap::new();
    // curve points are gathered per test id and attached after all rows are read
    let mut points: HashMap<String, (u64, Vec<(f64, f64, Option<f64>)>)> = HashMap::new();
    for row in &rows {
        let test_type = row
            .text("test_type")
            .ok_or_else(|| row.err("test_type", "empty"))?
            .to_string();
        let id = row
            .text("id")
            .ok_or_else(|| row.err("id", "empty"))?
            .to_string();
        match test_type.as_str() {
            "property" => read_property(row, &id, &mut lab)?,
            "ucs" | "triaxial" | "true_triaxial" => {
                if let Some(first) = ids.insert(id.clone(), row.line) {
                    return Err(row.err("id", format!("test `{id}` already defined on line {first}")));
                }
                lab.compression.push(read_compression(row, &test_type, id)?);
            }
            "brazilian" => {
                if let Some(first) = ids.insert(id.clone(), row.line) {
                    return Err(row.err("id", format!("test `{id}` already defined on line {first}")));
                }
                lab.brazilian.push(read_brazilian(row, id)?);
            }
            "curve_point" => {
                let e = row.num("axial_strain", "curve_point")?;
                let s = row.num("axial_stress_mpa", "curve_point")?;
                let l = row.opt_num("lateral_strain")?;
                let entry = points.entry(id).or_insert((row.line, Vec::new()));
                if let Some(prev) = entry.1.first() {
                    if prev.2.is_some() != l.is_some() {
                        return Err(row.err("lateral_strain", "give it on every point of a curve or on none"));
                    }
                }
                entry.1.push((e, s, l));
            }
            other => {
                return Err(row.err(
                    "test_type",
                    format!("unknown test type `{other}`; use ucs, triaxial, true_triaxial, brazilian, property or curve_point"),
                ))
            }
        }
    }
    let mut points: Vec<_> = points.into_iter().collect();
    points.sort_by_key(|(_, (line, _))| *line);
    for (id, (line, pts)) in points {
        let test = lab.compression.iter_mut().find(|t| t.id == id).ok_or_else(|| LabError::Field {
            file: path.to_path_buf(),
            line,
            field: "id".into(),
            msg: format!("curve_point refers to `{id}`, which is no ucs/triaxial/true_triaxial test in this file"),
        })?;
        if test.curve.is_some() {
            return Err(LabError::Field {
                file: path.to_path_buf(),
                line,
                field: "id".into(),
                msg: format!("test `{id}` has both a curve_file and curve_point rows"),
            });
        }
        let has_lat = pts[0].2.is_some();
        test.curve = Some(Curve {
            axial_strain: pts.iter().map(|p| p.0).collect(),
            axial_stress_mpa: pts.iter().map(|p| p.1).collect(),
            lateral_strain: has_lat.then(|| pts.iter().map(|p| p.2.unwrap()).collect()),
        });
    }
    if lab.compression.is_empty() && lab.brazilian.is_empty() {
        return Err(LabError::File {
            file: path.to_path_buf(),
            msg: "holds no test rows".into(),
        });
    }
    Ok(lab)
}

fn read_property(row: &Row, key: &str, lab: &mut LabData) -> Result<(), LabError> {
    let value = row
        .text("value")
        .ok_or_else(|| row.err("value", format!("property `{key}` needs a value")))?;
    // these hold one value; the others may repeat to carry their scatter
    if ["name", "specimen", "sample_size_mm"].contains(&key) {
        if let Some((_, first)) = lab.property_lines.iter().find(|(k, _)| k == key) {
            return Err(row.err(
                "id",
                format!("property `{key}` already given on line {first}; give it once"),
            ));
        }
    }
    lab.property_lines.push((key.to_string(), row.line));
    let num = || -> Result<f64, LabError> {
        let v = row.opt_num("value")?.unwrap_or(f64::NAN);
        if !(v > 0.0) {
            return Err(row.err(
                "value",
                format!("property `{key}` must be a positive number, got `{value}`"),
            ));
        }
        Ok(v)
    };
    match key {
        "name" => {
            if value.chars().any(|c| !(c.is_ascii_alphanumeric() || c == '-' || c == '_')) {
                return Err(row.err("value", "a rock name may hold only letters, digits, `-` and `_` (it names a folder)"));
            }
            lab.name = value.to_string();
        }
        "specimen" => lab.specimen = Some(value.to_string()),
        "sample_size_mm" => lab.sample_size_mm = Some(num()?),
        "youngs_modulus_gpa" => lab.youngs_modulus_gpa.push(num()?),
        "density_kg_m3" => lab.density_kg_m3.push(num()?),
        "poisson_ratio" => {
            let v = row.opt_num("value")?.unwrap_or(f64::NAN);
            if !(v > -1.0 && v < 0.5) {
                let hint = if (0.0..0.5).contains(&(v / 100.0)) { ": is it in percent?" } else { "" };
                return Err(row.err("value", format!("poisson_ratio must lie in (-1, 0.5), got `{value}`{hint}")));
            }
            lab.poisson_ratio.push(v);
        }
        other => {
            return Err(row.err(
                "id",
                format!("unknown property `{other}`; use name, specimen, sample_size_mm, youngs_modulus_gpa, poisson_ratio or density_kg_m3"),
            ))
        }
    }
    Ok(())
}

fn read_compression(row: &Row, test_type: &str, id: String) -> Result<CompressionTest, LabError> {
    let (kind, s3, s2) = match test_type {
        "ucs" => {
            for f in ["sigma3_mpa", "sigma2_mpa"] {
                if let Some(v) = row.opt_num(f)? {
                    if v != 0.0 {
                        return Err(row.err(
                            f,
                            format!("a ucs test has no confinement; leave empty or 0, got {v}"),
                        ));
                    }
                }
            }
            (CompressionKind::Ucs, 0.0, 0.0)
        }
        "triaxial" => {
            let s3 = row.non_negative("sigma3_mpa", row.num("sigma3_mpa", test_type)?)?;
            if let Some(s2) = row.opt_num("sigma2_mpa")? {
                if (s2 - s3).abs() > 1e-9 {
                    return Err(row.err("sigma2_mpa", format!("a triaxial test has sigma2 = sigma3 = {s3}; got {s2} (use true_triaxial)")));
                }
            }
            (CompressionKind::Triaxial, s3, s3)
        }
        _ => {
            let s3 = row.non_negative("sigma3_mpa", row.num("sigma3_mpa", test_type)?)?;
            let s2 = row.num("sigma2_mpa", test_type)?;
            if s2 < s3 {
                return Err(row.err(
                    "sigma2_mpa",
                    format!("sigma2 = {s2} is below sigma3 = {s3}"),
                ));
            }
            (CompressionKind::TrueTriaxial, s3, s2)
        }
    };
    let s1 = row.positive("sigma1_mpa", test_type)?;
    if s1 < s2 {
        return Err(row.err(
            "sigma1_mpa",
            format!("peak sigma1 = {s1} is below sigma2 = {s2}"),
        ));
    }
    let curve = match row.text("curve_file") {
        None => None,
        Some(rel) => {
            let p = row.file.parent().unwrap_or(Path::new(".")).join(rel);
            Some(read_curve_file(&p).map_err(|e| match e {
                LabError::File { file, msg } if !file.exists() => {
                    row.err("curve_file", format!("{}: {msg}", file.display()))
                }
                other => other,
            })?)
        }
    };
    Ok(CompressionTest {
        id,
        kind,
        sigma3_mpa: s3,
        sigma2_mpa: s2,
        sigma1_peak_mpa: s1,
        curve,
        line: row.line,
    })
}

fn read_brazilian(row: &Row, id: String) -> Result<BrazilianTest, LabError> {
    let t = "brazilian";
    let b = BrazilianTest {
        id,
        diameter_mm: row.positive("diameter_mm", t)?,
        thickness_mm: row.positive("thickness_mm", t)?,
        load_kn: row.positive("load_kn", t)?,
        tensile_reported_mpa: row.opt_num("tensile_mpa")?,
        line: row.line,
    };
    if let Some(v) = b.tensile_reported_mpa {
        if v <= 0.0 {
            return Err(row.err("tensile_mpa", format!("must be positive, got {v}")));
        }
    }
    Ok(b)
}

/// Read a curve file: columns axial_strain, axial_stress_mpa[, lateral_strain].
pub fn read_curve_file(path: &Path) -> Result<Curve, LabError> {
    let text = std::fs::read_to_string(path).map_err(|e| LabError::File {
        file: path.to_path_buf(),
        msg: format!("cannot read curve file: {e}"),
    })?;
    let rows = read_rows(
        path,
        &text,
        CURVE_COLUMNS,
        &["axial_strain", "axial_stress_mpa"],
    )?;
    let has_lat = rows
        .first()
        .map(|r| r.cells.contains_key("lateral_strain"))
        .unwrap_or(false);
    let mut c = Curve {
        lateral_strain: has_lat.then(Vec::new),
        ..Default::default()
    };
    for row in &rows {
        c.axial_strain.push(row.num("axial_strain", "curve")?);
        c.axial_stress_mpa
            .push(row.num("axial_stress_mpa", "curve")?);
        if let Some(l) = c.lateral_strain.as_mut() {
            l.push(row.num("lateral_strain", "curve")?);
        }
    }
    if c.is_empty() {
        return Err(LabError::File {
            file: path.to_path_buf(),
            msg: "curve file holds no points".into(),
        });
    }
    Ok(c)
}

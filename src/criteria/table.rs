//! Stress-state tables: rows of principal stresses at failure (σ3, σ2, σ1 in MPa,
//! compression positive) read from CSV, with errors that name file, line and column
//! and an explicit policy for σ2 slightly below σ3 (digitizing error).

use std::collections::HashMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// One test at failure, MPa, compression positive, σ1 ≥ σ2 ≥ σ3.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StressRow {
    pub sigma3_mpa: f64,
    pub sigma2_mpa: f64,
    pub sigma1_mpa: f64,
    /// Test id when the file has an `id`/`test`/`test_id`/`name` column.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    /// 1-based line in the source file (0 for tables built in code).
    #[serde(default)]
    pub line: usize,
}

/// A table of failure stress states.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct StressTable {
    /// Where the rows came from (file path or a label).
    pub source: String,
    pub rows: Vec<StressRow>,
    /// Visible notes made while reading (e.g. clamped σ2).
    pub warnings: Vec<String>,
}

/// What to do with σ2 slightly below σ3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sigma2BelowSigma3 {
    /// Set σ2 = σ3 and record a warning.
    Clamp,
    /// Refuse the file.
    Refuse,
}

/// Options of the CSV reader.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct ReadOptions {
    pub sigma2_below_sigma3: Sigma2BelowSigma3,
    /// "Slightly below" means σ3 − σ2 ≤ rel·|σ3| + abs_mpa; anything larger is always refused.
    pub clamp_rel: f64,
    pub clamp_abs_mpa: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            sigma2_below_sigma3: Sigma2BelowSigma3::Clamp,
            clamp_rel: 0.1,
            clamp_abs_mpa: 0.5,
        }
    }
}

/// A reading error naming file, line and column.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("{file}: cannot read: {msg}")]
    Io { file: String, msg: String },
    #[error("{file}: no header line with columns sigma3_mpa, sigma2_mpa, sigma1_mpa")]
    NoHeader { file: String },
    #[error("{file}: line {line}: header lacks column `{column}` (found: {found})")]
    MissingColumn {
        file: String,
        line: usize,
        column: String,
        found: String,
    },
    #[error("{file}: line {line}, column `{column}`: missing value")]
    MissingField {
        file: String,
        line: usize,
        column: String,
    },
    #[error("{file}: line {line}, column `{column}`: `{text}` is not a finite number")]
    BadNumber {
        file: String,
        line: usize,
        column: String,
        text: String,
    },
    #[error("{file}: line {line}, column `sigma1_mpa`: σ1 = {s1} MPa is below σ2 = {s2} MPa (need σ1 ≥ σ2 ≥ σ3)")]
    Sigma1BelowSigma2 {
        file: String,
        line: usize,
        s1: f64,
        s2: f64,
    },
    #[error(
        "{file}: line {line}, column `sigma2_mpa`: σ2 = {s2} MPa is below σ3 = {s3} MPa{hint}"
    )]
    Sigma2BelowSigma3 {
        file: String,
        line: usize,
        s2: f64,
        s3: f64,
        hint: String,
    },
    #[error("{file}: line {line}: {msg}")]
    Csv {
        file: String,
        line: usize,
        msg: String,
    },
    #[error("{file}: no data rows")]
    Empty { file: String },
}

const COLS: [&str; 3] = ["sigma3_mpa", "sigma2_mpa", "sigma1_mpa"];

/// Largest |stress| a table may hold, MPa: ten times the strongest rock's UCS (beyond it a
/// value is a unit slip, and sums of its squares overflow in the fits).
pub const MAX_STRESS_MPA: f64 = 10_000.0;
const ID_COLS: [&str; 5] = ["id", "test", "test_id", "name", "sample"];

impl StressTable {
    /// Build a table from (σ3, σ2, σ1) triples in MPa (no checks beyond ordering asserts in debug).
    pub fn from_triples(source: &str, triples: &[(f64, f64, f64)]) -> Self {
        let rows = triples
            .iter()
            .map(|&(s3, s2, s1)| StressRow {
                sigma3_mpa: s3,
                sigma2_mpa: s2,
                sigma1_mpa: s1,
                id: None,
                line: 0,
            })
            .collect();
        Self {
            source: source.to_string(),
            rows,
            warnings: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// A sub-table of the given row indices (same source, no warnings).
    pub fn subset(&self, idx: &[usize]) -> Self {
        Self {
            source: self.source.clone(),
            rows: idx.iter().map(|&i| self.rows[i].clone()).collect(),
            warnings: Vec::new(),
        }
    }

    /// Distinct stress states (σ3, σ2, σ1): repeats of one state add no information a
    /// criterion's parameters could be tested on.
    pub fn distinct_states(&self) -> usize {
        let mut v: Vec<[u64; 3]> = self
            .rows
            .iter()
            .map(|r| [r.sigma3_mpa, r.sigma2_mpa, r.sigma1_mpa].map(f64::to_bits))
            .collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    }

    /// Distinct σ3 levels (ascending); values within 0.5 % of the range (or 1e-9) are one level.
    pub fn sigma3_levels(&self) -> Vec<f64> {
        let mut s3: Vec<f64> = self.rows.iter().map(|r| r.sigma3_mpa).collect();
        s3.sort_by(f64::total_cmp);
        let span = s3.last().copied().unwrap_or(0.0) - s3.first().copied().unwrap_or(0.0);
        let tol = (span * 0.005).max(1e-9);
        let mut levels: Vec<f64> = Vec::new();
        for v in s3 {
            if levels.last().is_none_or(|&l| v - l > tol) {
                levels.push(v);
            }
        }
        levels
    }

    /// Index of the σ3 level of each row (into [`Self::sigma3_levels`]).
    pub fn level_of_rows(&self) -> (Vec<f64>, Vec<usize>) {
        let levels = self.sigma3_levels();
        let idx = self
            .rows
            .iter()
            .map(|r| {
                let mut best = 0;
                for (k, l) in levels.iter().enumerate() {
                    if (r.sigma3_mpa - l).abs() < (r.sigma3_mpa - levels[best]).abs() {
                        best = k;
                    }
                }
                best
            })
            .collect();
        (levels, idx)
    }

    /// Read a CSV file with columns `sigma3_mpa,sigma2_mpa,sigma1_mpa` (any order, extra
    /// columns allowed), `#` comment lines and blank lines skipped.
    pub fn read_csv(path: &Path, opts: &ReadOptions) -> Result<Self, TableError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| TableError::Io {
            file: file.clone(),
            msg: e.to_string(),
        })?;
        Self::parse_csv(&file, &text, opts)
    }

    /// Parse CSV text; `file` names the source in errors.
    pub fn parse_csv(file: &str, text: &str, opts: &ReadOptions) -> Result<Self, TableError> {
        let file = file.to_string();
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        // CR-only (old Mac) and CRLF line ends read as LF
        let text = text.replace("\r\n", "\n").replace('\r', "\n");
        let mut header: Option<(usize, [usize; 3], Option<usize>)> = None;
        let mut table = StressTable {
            source: file.clone(),
            ..Default::default()
        };
        // Line by line, so errors carry the true file line (the csv crate does not count
        // comment lines); each line is one CSV record.
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let trimmed = raw.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            let mut rdr = csv::ReaderBuilder::new()
                .has_headers(false)
                .flexible(true)
                .trim(csv::Trim::All)
                .from_reader(raw.as_bytes());
            let rec = match rdr.records().next() {
                Some(Ok(r)) => r,
                Some(Err(e)) => {
                    return Err(TableError::Csv {
                        file: file.clone(),
                        line,
                        msg: e.to_string(),
                    })
                }
                None => continue,
            };
            if rec.iter().all(|f| f.is_empty()) {
                continue;
            }
            let Some((width, cols, id_col)) = &header else {
                let mut names: HashMap<String, usize> = HashMap::new();
                for (i, f) in rec.iter().enumerate() {
                    let name = f.to_ascii_lowercase();
                    if !name.is_empty() && names.insert(name.clone(), i).is_some() {
                        return Err(TableError::Csv {
                            file: file.clone(),
                            line,
                            msg: format!("column `{name}` appears twice in the header"),
                        });
                    }
                }
                let mut cols = [0usize; 3];
                for (k, c) in COLS.iter().enumerate() {
                    cols[k] = *names.get(*c).ok_or_else(|| TableError::MissingColumn {
                        file: file.clone(),
                        line,
                        column: c.to_string(),
                        found: rec.iter().collect::<Vec<_>>().join(","),
                    })?;
                }
                let id_col = ID_COLS.iter().find_map(|c| names.get(*c).copied());
                header = Some((rec.len(), cols, id_col));
                continue;
            };
            if rec.len() > *width {
                return Err(TableError::Csv {
                    file: file.clone(),
                    line,
                    msg: format!(
                        "has {} fields but the header has {width}: a decimal comma? (write 5.2, not 5,2)",
                        rec.len()
                    ),
                });
            }
            let mut v = [0.0f64; 3];
            for (k, &c) in cols.iter().enumerate() {
                let col = COLS[k].to_string();
                let t = rec.get(c).unwrap_or("");
                if t.is_empty() {
                    return Err(TableError::MissingField {
                        file: file.clone(),
                        line,
                        column: col,
                    });
                }
                let x: f64 = t.parse().map_err(|_| TableError::BadNumber {
                    file: file.clone(),
                    line,
                    column: col.clone(),
                    text: t.to_string(),
                })?;
                if !x.is_finite() {
                    return Err(TableError::BadNumber {
                        file: file.clone(),
                        line,
                        column: col,
                        text: t.to_string(),
                    });
                }
                if x.abs() > MAX_STRESS_MPA {
                    let hint = if x.abs() * 1e-3 <= MAX_STRESS_MPA {
                        ": is the column in kPa?"
                    } else {
                        ""
                    };
                    return Err(TableError::Csv {
                        file: file.clone(),
                        line,
                        msg: format!(
                            "column `{col}`: {t} MPa is beyond {MAX_STRESS_MPA} MPa, no rock's stress at failure{hint}"
                        ),
                    });
                }
                v[k] = x;
            }
            let [s3, mut s2, s1] = v;
            if s1 < s2 {
                return Err(TableError::Sigma1BelowSigma2 {
                    file: file.clone(),
                    line,
                    s1,
                    s2,
                });
            }
            if s2 < s3 {
                let slight = s3 - s2 <= opts.clamp_rel * s3.abs() + opts.clamp_abs_mpa;
                match (opts.sigma2_below_sigma3, slight) {
                    (Sigma2BelowSigma3::Clamp, true) => {
                        table.warnings.push(format!(
                            "{file}: line {line}: σ2 = {s2} MPa is below σ3 = {s3} MPa by {:.3} MPa; clamped to σ2 = σ3",
                            s3 - s2
                        ));
                        s2 = s3;
                    }
                    (Sigma2BelowSigma3::Clamp, false) => {
                        return Err(TableError::Sigma2BelowSigma3 {
                            file: file.clone(),
                            line,
                            s2,
                            s3,
                            hint: format!(
                                " by more than the clamp tolerance ({} × |σ3| + {} MPa)",
                                opts.clamp_rel, opts.clamp_abs_mpa
                            ),
                        })
                    }
                    (Sigma2BelowSigma3::Refuse, _) => return Err(TableError::Sigma2BelowSigma3 {
                        file: file.clone(),
                        line,
                        s2,
                        s3,
                        hint:
                            " (refused; use the clamp policy to set σ2 = σ3 for digitizing errors)"
                                .into(),
                    }),
                }
            }
            let id = id_col
                .and_then(|c| rec.get(c))
                .filter(|s| !s.is_empty())
                .map(str::to_string);
            table.rows.push(StressRow {
                sigma3_mpa: s3,
                sigma2_mpa: s2,
                sigma1_mpa: s1,
                id,
                line,
            });
        }
        if header.is_none() {
            return Err(TableError::NoHeader { file });
        }
        if table.rows.is_empty() {
            return Err(TableError::Empty { file });
        }
        Ok(table)
    }
}

//! What rockfit wrote in a folder: `.rockfit-manifest.jsonl`, one JSON line per file
//! (`{"file": …, "command": …}`), so a command replaces only files rockfit made and refuses
//! a user's file of the same name (issue 41).
//!
//! The manifest is append-only (one `write` of a whole line, `O_APPEND`), so cluster tasks
//! that add records to one shared folder at once never lose each other's lines, and a new
//! file is listed *before* it is renamed into place: whoever sees it finds it listed.
//! Folders written before manifests existed carry no manifest; one whose report (a `.md`
//! that begins with the report header `Regenerate: \``) is rockfit's, in the folder or the
//! one above (a report's plots/), is adopted: its files are listed as adopted on the first
//! write, once. No further up: a folder of the user's inside a report tree stays the user's.

use std::collections::{HashMap, HashSet};
use std::ffi::OsString;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{bail, Context, Result};

/// The manifest's name inside every folder rockfit writes files into.
pub const MANIFEST: &str = ".rockfit-manifest.jsonl";

/// The command recorded for files of a folder adopted without a manifest.
const ADOPTED: &str =
    "adopted: written by rockfit before manifests (the folder's report is rockfit's)";

/// Names this process knows to be listed, per folder (read once per folder, not per write).
static LISTED: Mutex<Option<HashMap<PathBuf, HashSet<OsString>>>> = Mutex::new(None);

fn split(path: &Path) -> Result<(PathBuf, OsString)> {
    let name = path
        .file_name()
        .with_context(|| format!("{} has no file name", path.display()))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((dir, name.to_os_string()))
}

/// The names a folder's manifest lists (empty when it has none).
fn read_listed(dir: &Path) -> HashSet<OsString> {
    let text = fs::read_to_string(dir.join(MANIFEST)).unwrap_or_default();
    text.lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter_map(|v| v.get("file")?.as_str().map(OsString::from))
        .collect()
}

/// Does `dir` or its parent hold a report rockfit wrote (a `.md` beginning with the report
/// header)? Only asked of folders without a manifest.
fn under_rockfit_report(dir: &Path) -> bool {
    let Ok(abs) = dir.canonicalize() else {
        return false;
    };
    abs.ancestors().take(2).any(|d| {
        fs::read_dir(d).is_ok_and(|entries| {
            entries.flatten().any(|e| {
                let p = e.path();
                p.extension().is_some_and(|x| x == "md")
                    && p.is_file()
                    && fs::File::open(&p).is_ok_and(|mut f| {
                        let mut head = [0u8; 16];
                        let mark = crate::io::REPORT_MARK.as_bytes();
                        std::io::Read::read(&mut f, &mut head)
                            .is_ok_and(|n| n >= mark.len() && &head[..mark.len()] == mark)
                    })
            })
        })
    })
}

fn append(dir: &Path, lines: &str) -> Result<()> {
    let path = dir.join(MANIFEST);
    let mut f = fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .with_context(|| format!("opening {}", path.display()))?;
    f.write_all(lines.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

fn line(name: &std::ffi::OsStr, command: &str) -> String {
    let mut l = serde_json::json!({"file": name.to_string_lossy(), "command": command}).to_string();
    l.push('\n');
    l
}

/// Is an existing `path` rockfit's? Listed in its folder's manifest, or in an adoptable
/// folder (no manifest, under a rockfit report), whose files are then listed as adopted.
fn owned(dir: &Path, name: &OsString, listed: &mut HashSet<OsString>) -> Result<bool> {
    if listed.contains(name) {
        return Ok(true);
    }
    *listed = read_listed(dir);
    if listed.contains(name) {
        return Ok(true);
    }
    if dir.join(MANIFEST).exists() || !under_rockfit_report(dir) {
        return Ok(false);
    }
    let mut lines = String::new();
    for e in fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let e = e?;
        let n = e.file_name();
        if e.path().is_file() && n != MANIFEST && !listed.contains(&n) {
            lines.push_str(&line(&n, ADOPTED));
            listed.insert(n);
        }
    }
    append(dir, &lines)?;
    Ok(listed.contains(name))
}

/// Refuse `path` when it exists and rockfit did not write it; nothing is written.
pub fn check_owned(path: &Path) -> Result<()> {
    if !path.is_file() {
        return Ok(());
    }
    let (dir, name) = split(path)?;
    let mut guard = LISTED.lock().unwrap_or_else(|e| e.into_inner());
    let listed = guard
        .get_or_insert_with(HashMap::new)
        .entry(dir.clone())
        .or_default();
    if !owned(&dir, &name, listed)? {
        bail!(
            "{}: a file that rockfit did not write (not in {}); it is left as it is: choose another --out, or move it",
            path.display(),
            dir.join(MANIFEST).display()
        );
    }
    Ok(())
}

/// List `path` (about to be written, its folder existing) in its folder's manifest with this
/// run's command, unless it is listed already.
pub fn claim(path: &Path) -> Result<()> {
    let (dir, name) = split(path)?;
    let mut guard = LISTED.lock().unwrap_or_else(|e| e.into_inner());
    let listed = guard
        .get_or_insert_with(HashMap::new)
        .entry(dir.clone())
        .or_default();
    if listed.contains(&name) {
        return Ok(());
    }
    if path.exists() {
        *listed = read_listed(&dir);
        if listed.contains(&name) {
            return Ok(());
        }
    }
    append(&dir, &line(&name, &crate::io::regenerate_command()))?;
    listed.insert(name);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fresh(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rockfit-manifest-{tag}-{}", std::process::id()));
        fs::remove_dir_all(&d).ok();
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_file_rockfit_wrote_is_replaced_and_a_users_file_is_not() {
        let d = fresh("own");
        let mine = d.join("fits.json");
        crate::io::write_atomic(&mine, b"one").unwrap();
        crate::io::write_atomic(&mine, b"two").unwrap();
        assert_eq!(fs::read_to_string(&mine).unwrap(), "two");
        let users = d.join("notes.csv");
        fs::write(&users, "mine").unwrap();
        let e = crate::io::write_atomic(&users, b"x")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("notes.csv") && e.contains("did not write"),
            "{e}"
        );
        assert_eq!(fs::read_to_string(&users).unwrap(), "mine");
        let listed = read_listed(&d);
        assert!(listed.contains(&OsString::from("fits.json")));
        assert!(!listed.contains(&OsString::from("notes.csv")));
        fs::remove_dir_all(d).ok();
    }

    #[test]
    fn a_report_folder_from_before_manifests_is_adopted() {
        let d = fresh("legacy");
        fs::write(
            d.join("table.md"),
            "Regenerate: `cargo run --release -- calibrate`\n",
        )
        .unwrap();
        fs::create_dir_all(d.join("plots")).unwrap();
        fs::write(d.join("plots/a.svg"), "<svg/>").unwrap();
        fs::write(d.join("summary.json"), "{}").unwrap();
        crate::io::write_atomic(&d.join("plots/a.svg"), b"<svg></svg>").unwrap();
        crate::io::write_atomic(&d.join("summary.json"), b"{\"a\":1}").unwrap();
        assert!(read_listed(&d.join("plots")).contains(&OsString::from("a.svg")));
        // two levels down is a folder of the user's, not the report's
        fs::create_dir_all(d.join("notes/mine")).unwrap();
        fs::write(d.join("notes/mine/a.csv"), "mine").unwrap();
        assert!(crate::io::write_atomic(&d.join("notes/mine/a.csv"), b"x").is_err());
        assert_eq!(
            fs::read_to_string(d.join("notes/mine/a.csv")).unwrap(),
            "mine"
        );
        fs::remove_dir_all(d).ok();
    }
}

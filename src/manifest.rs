//! What rockfit wrote in a folder: `.rockfit-manifest.jsonl`, one JSON line per file
//! version (`{"file": …, "command": …, "fnv1a64": …}`; a store entry such as a checkpoint,
//! rewritten after every test, once, as `"any_content": true`), so a command replaces only files
//! rockfit made, as it made them: a user's file of the same name is refused, and so is a
//! file rockfit wrote that was edited since (its content hash is none the manifest records)
//! (issue 41).
//!
//! The manifest is append-only (one `write` of a whole line, `O_APPEND`), so cluster tasks
//! that add records to one shared folder at once never lose each other's lines, and a new
//! file is listed *before* it is renamed into place: whoever sees it finds it listed. Any
//! hash recorded for a name is rockfit's (two writers of one file may rename in either
//! order). Lines without a hash (manifests from before hashes) list the file as rockfit's,
//! whatever it holds. Folders written before manifests existed carry no manifest; one whose
//! report (a `.md` that begins with the report header `Regenerate: \``) is rockfit's, in the
//! folder or the one above (a report's plots/), is adopted: its files are listed as adopted
//! on the first write, once, with their hashes. No further up: a folder of the user's inside
//! a report tree stays the user's.

use std::collections::{HashMap, HashSet};
use std::ffi::{OsStr, OsString};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use anyhow::{bail, Context, Result};

/// The manifest's name inside every folder rockfit writes files into.
pub const MANIFEST: &str = ".rockfit-manifest.jsonl";

/// The command recorded for files of a folder adopted without a manifest.
const ADOPTED: &str =
    "adopted: written by rockfit before manifests (the folder's report is rockfit's)";
/// The command recorded for a file edited since rockfit wrote it whose content is the
/// git checkout's (a committed report that a pull or merge replaced).
const COMMITTED: &str = "adopted: as committed (the file equals git's HEAD)";

/// The content hashes recorded per listed name (empty: listed without a hash).
type Listed = HashMap<OsString, HashSet<u64>>;

/// What this process knows to be listed, per folder (read once per folder, not per write).
static LISTED: Mutex<Option<HashMap<PathBuf, Listed>>> = Mutex::new(None);

/// Replace files rockfit wrote even where they were edited since (`--fresh`).
static REPLACE_EDITED: AtomicBool = AtomicBool::new(false);

/// Whether this process's writes replace files rockfit wrote that were edited since
/// (`--fresh` of calibrate and posterior: start over); off by default.
pub fn set_replace_edited(on: bool) {
    REPLACE_EDITED.store(on, Ordering::SeqCst);
}

/// This process's listing of `dir` (empty until read or written).
fn known_in<'a>(all: &'a mut Option<HashMap<PathBuf, Listed>>, dir: &Path) -> &'a mut Listed {
    all.get_or_insert_with(HashMap::new)
        .entry(dir.to_path_buf())
        .or_default()
}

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

/// The names a folder's manifest lists, with their hashes (empty when it has none).
fn read_listed(dir: &Path) -> Listed {
    let text = fs::read_to_string(dir.join(MANIFEST)).unwrap_or_default();
    let mut listed = Listed::new();
    let mut any = Vec::new();
    for v in text
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
    {
        let Some(name) = v.get("file").and_then(|f| f.as_str()) else {
            continue;
        };
        if v.get("any_content").and_then(|a| a.as_bool()) == Some(true) {
            any.push(OsString::from(name));
        }
        let hashes = listed.entry(OsString::from(name)).or_default();
        if let Some(h) = v
            .get("fnv1a64")
            .and_then(|h| h.as_str())
            .and_then(|h| u64::from_str_radix(h, 16).ok())
        {
            hashes.insert(h);
        }
    }
    // a store entry: whatever it holds (an empty set of hashes)
    for n in any {
        listed.insert(n, HashSet::new());
    }
    listed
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

/// A manifest line: the file by its content's hash, or (None) as a store entry whatever it
/// holds.
fn line(name: &OsStr, command: &str, hash: Option<u64>) -> String {
    let mut l = match hash {
        Some(h) => serde_json::json!({
            "file": name.to_string_lossy(),
            "command": command,
            "fnv1a64": format!("{h:016x}"),
        }),
        None => serde_json::json!({
            "file": name.to_string_lossy(),
            "command": command,
            "any_content": true,
        }),
    }
    .to_string();
    l.push('\n');
    l
}

fn hash_of(path: &Path) -> Result<u64> {
    let bytes = fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(crate::io::fnv1a64(&bytes))
}

/// Is an existing `path` rockfit's? Listed in its folder's manifest, or in an adoptable
/// folder (no manifest, under a rockfit report), whose files are then listed as adopted.
fn owned(dir: &Path, name: &OsString, listed: &mut Listed) -> Result<bool> {
    if listed.contains_key(name) {
        return Ok(true);
    }
    *listed = read_listed(dir);
    if listed.contains_key(name) {
        return Ok(true);
    }
    if dir.join(MANIFEST).exists() || !under_rockfit_report(dir) {
        return Ok(false);
    }
    let mut lines = String::new();
    for e in fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let e = e?;
        let n = e.file_name();
        if e.path().is_file() && n != MANIFEST && !listed.contains_key(&n) {
            let h = hash_of(&e.path())?;
            lines.push_str(&line(&n, ADOPTED, Some(h)));
            listed.entry(n).or_default().insert(h);
        }
    }
    append(dir, &lines)?;
    Ok(listed.contains_key(name))
}

/// Is `path`'s content one rockfit wrote (a hash its manifest records, or no hash recorded)?
/// Read again from the manifest before saying no: another process may have written it.
fn unedited(dir: &Path, name: &OsString, path: &Path, listed: &mut Listed) -> Result<bool> {
    let h = hash_of(path)?;
    let known = |l: &Listed| l.get(name).is_some_and(|s| s.is_empty() || s.contains(&h));
    if known(listed) {
        return Ok(true);
    }
    *listed = read_listed(dir);
    if known(listed) {
        return Ok(true);
    }
    if committed_unchanged(dir, name) {
        append(dir, &line(name, COMMITTED, Some(h)))?;
        listed.entry(name.clone()).or_default().insert(h);
        return Ok(true);
    }
    Ok(false)
}

/// Is `name` in `dir` tracked by git and equal to its HEAD version? Then replacing it loses
/// nothing: a committed report that a pull or merge replaced after this folder's last run
/// is regenerated as it was before. False where git is not there to ask.
fn committed_unchanged(dir: &Path, name: &OsStr) -> bool {
    let git = |args: &[&OsStr]| {
        std::process::Command::new("git")
            .arg("-C")
            .arg(dir)
            .args(args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    };
    let dashes = OsStr::new("--");
    git(&[
        OsStr::new("ls-files"),
        OsStr::new("--error-unmatch"),
        dashes,
        name,
    ]) && git(&[
        OsStr::new("diff"),
        OsStr::new("--quiet"),
        OsStr::new("HEAD"),
        dashes,
        name,
    ])
}

/// Refuse `path` when it exists and rockfit did not write it, or wrote it and it was edited
/// since (unless `set_replace_edited`); nothing is written.
pub fn check_owned(path: &Path) -> Result<()> {
    check_owned_as(path, REPLACE_EDITED.load(Ordering::SeqCst))
}

fn check_owned_as(path: &Path, replace_edited: bool) -> Result<()> {
    if !path.is_file() {
        return Ok(());
    }
    let (dir, name) = split(path)?;
    let mut guard = LISTED.lock().unwrap_or_else(|e| e.into_inner());
    let listed = known_in(&mut guard, &dir);
    if !owned(&dir, &name, listed)? {
        bail!(
            "{}: a file that rockfit did not write (not in {}); it is left as it is: choose another --out, or move it",
            path.display(),
            dir.join(MANIFEST).display()
        );
    }
    if !replace_edited && !unedited(&dir, &name, path, listed)? {
        bail!(
            "{}: changed since rockfit wrote it (its content is none that {} records); it is left as it is: move or delete it to have it written again, choose another --out, or pass --fresh where the command has it",
            path.display(),
            dir.join(MANIFEST).display()
        );
    }
    Ok(())
}

/// List `path` (about to be written with `bytes`, its folder existing) in its folder's
/// manifest with this run's command and the content's hash, unless that hash is listed.
pub fn claim(path: &Path, bytes: &[u8]) -> Result<()> {
    let (dir, name) = split(path)?;
    let h = crate::io::fnv1a64(bytes);
    let mut guard = LISTED.lock().unwrap_or_else(|e| e.into_inner());
    let listed = known_in(&mut guard, &dir);
    if listed.get(&name).is_some_and(|s| s.contains(&h)) {
        return Ok(());
    }
    append(
        &dir,
        &line(&name, &crate::io::regenerate_command(), Some(h)),
    )?;
    listed.entry(name).or_default().insert(h);
    Ok(())
}

/// As [`claim`], for an entry of one of rockfit's stores (a checkpoint, the sample cache, a
/// campaign's or a wave's records), rewritten as often as tests finish: listed once, as
/// rockfit's whatever it holds (`"any_content": true`), not by the hash of every version.
pub fn claim_once(path: &Path) -> Result<()> {
    let (dir, name) = split(path)?;
    let mut guard = LISTED.lock().unwrap_or_else(|e| e.into_inner());
    let listed = known_in(&mut guard, &dir);
    let any = |l: &Listed| l.get(&name).is_some_and(|h| h.is_empty());
    if any(listed) {
        return Ok(());
    }
    *listed = read_listed(&dir);
    if any(listed) {
        return Ok(());
    }
    append(&dir, &line(&name, &crate::io::regenerate_command(), None))?;
    listed.insert(name, HashSet::new());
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
    fn a_store_entry_rewritten_is_listed_once() {
        let d = fresh("once");
        let ckpt = d.join("checkpoint.json");
        for i in 0..5 {
            crate::io::write_store_entry(&ckpt, format!("{{\"n\": {i}}}").as_bytes()).unwrap();
        }
        crate::io::write_store_entry(&d.join("other.json"), b"{}").unwrap();
        let text = fs::read_to_string(d.join(MANIFEST)).unwrap();
        let names: Vec<String> = text
            .lines()
            .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["file"].to_string())
            .collect();
        assert_eq!(names, ["\"checkpoint.json\"", "\"other.json\""], "{text}");
        // rewritten by hand it is still rockfit's; a report beside it is checked by its hashes
        fs::write(&ckpt, "{}").unwrap();
        crate::manifest::check_owned(&ckpt).unwrap();
        let report = d.join("README.md");
        crate::io::write_atomic(&report, b"one").unwrap();
        fs::write(&report, "edited").unwrap();
        assert!(crate::io::write_atomic(&report, b"two").is_err());
        fs::remove_dir_all(d).ok();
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
        assert!(listed.contains_key(&OsString::from("fits.json")));
        assert!(!listed.contains_key(&OsString::from("notes.csv")));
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
        assert!(read_listed(&d.join("plots")).contains_key(&OsString::from("a.svg")));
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

    #[test]
    fn a_file_edited_since_rockfit_wrote_it_is_refused() {
        let d = fresh("edited");
        let f = d.join("README.md");
        crate::io::write_atomic(&f, b"Regenerate: `x`\n\none").unwrap();
        // unedited: replaced
        crate::io::write_atomic(&f, b"Regenerate: `x`\n\ntwo").unwrap();
        fs::write(&f, "Regenerate: `x`\n\ntwo, and my notes").unwrap();
        let e = crate::io::write_atomic(&f, b"Regenerate: `x`\n\nthree")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("README.md") && e.contains("changed since rockfit wrote it"),
            "{e}"
        );
        assert_eq!(
            fs::read_to_string(&f).unwrap(),
            "Regenerate: `x`\n\ntwo, and my notes"
        );
        // --fresh replaces it
        assert!(check_owned_as(&f, true).is_ok());
        // edited back to what rockfit wrote: rockfit's again
        fs::write(&f, "Regenerate: `x`\n\none").unwrap();
        crate::io::write_atomic(&f, b"Regenerate: `x`\n\nfour").unwrap();
        let listed = read_listed(&d);
        assert_eq!(listed[&OsString::from("README.md")].len(), 3);
        fs::remove_dir_all(d).ok();
    }

    #[test]
    fn a_manifest_line_without_a_hash_still_lists_its_file() {
        let d = fresh("nohash");
        fs::write(d.join("fits.csv"), "whatever is there").unwrap();
        fs::write(
            d.join(MANIFEST),
            "{\"file\":\"fits.csv\",\"command\":\"cargo run --release -- fit t.csv\"}\n",
        )
        .unwrap();
        crate::io::write_atomic(&d.join("fits.csv"), b"new").unwrap();
        assert_eq!(fs::read_to_string(d.join("fits.csv")).unwrap(), "new");
        // from now on its hashes are recorded, and an edit is seen
        fs::write(d.join("fits.csv"), "edited").unwrap();
        assert!(crate::io::write_atomic(&d.join("fits.csv"), b"newer").is_err());
        fs::remove_dir_all(d).ok();
    }

    #[test]
    fn an_adopted_file_edited_after_adoption_is_refused() {
        let d = fresh("adopted-edit");
        fs::write(
            d.join("table.md"),
            "Regenerate: `cargo run --release -- calibrate`\n",
        )
        .unwrap();
        fs::write(d.join("summary.json"), "{}").unwrap();
        crate::io::write_atomic(&d.join("summary.json"), b"{\"a\":1}").unwrap();
        fs::write(
            d.join("table.md"),
            "Regenerate: `cargo run --release -- calibrate`\nmine\n",
        )
        .unwrap();
        let e = crate::io::write_atomic(&d.join("table.md"), b"x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("changed since rockfit wrote it"), "{e}");
        fs::remove_dir_all(d).ok();
    }

    #[test]
    fn a_file_as_committed_in_git_is_replaced() {
        let d = fresh("git");
        let git = |args: &[&str]| {
            std::process::Command::new("git")
                .arg("-C")
                .arg(&d)
                .args([
                    "-c",
                    "user.name=t",
                    "-c",
                    "user.email=t@t",
                    "-c",
                    "commit.gpgsign=false",
                ])
                .args(args)
                .output()
                .is_ok_and(|o| o.status.success())
        };
        if !git(&["init", "-q"]) {
            eprintln!("skipped: no git to commit with");
            return;
        }
        let f = d.join("results.csv");
        crate::io::write_atomic(&f, b"rockfit's").unwrap();
        // a pull brings another version rockfit wrote elsewhere
        fs::write(&f, "committed elsewhere").unwrap();
        assert!(git(&["add", "results.csv"]) && git(&["commit", "-q", "-m", "m"]));
        crate::io::write_atomic(&f, b"regenerated").unwrap();
        // an edit not committed is the user's
        fs::write(&f, "my edit").unwrap();
        assert!(crate::io::write_atomic(&f, b"again").is_err());
        fs::remove_dir_all(d).ok();
    }
}

//! Output that is never half-written: every file is written to a temporary
//! sibling and renamed into place, so an interrupted run leaves either the old
//! file or the new one.

use std::fs;
use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};

/// Write `bytes` to `path` atomically (temp file in the same folder, fsync, rename).
/// Parent folders are created.
/// A file that exists and that rockfit did not write is refused (`check_writable`), and a new
/// one is listed in its folder's manifest before it appears.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    check_writable(path)?;
    write_listed(path, bytes, false)
}

/// As [`write_atomic`], for an entry of one of rockfit's own stores (the sample cache, a
/// campaign's records, a checkpoint), named by its key and replaced when stale: no ownership
/// check, which would refuse such a folder made before manifests existed. Listed once: a
/// checkpoint rewritten after every test would otherwise add a manifest line each time.
pub fn write_store_entry(path: &Path, bytes: &[u8]) -> Result<()> {
    write_listed(path, bytes, true)
}

fn write_listed(path: &Path, bytes: &[u8], once: bool) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(dir) = dir {
        fs::create_dir_all(dir).with_context(|| format!("creating folder {}", dir.display()))?;
    }
    if once {
        crate::manifest::claim_once(path)?;
    } else {
        crate::manifest::claim(path, bytes)?;
    }
    let name = path
        .file_name()
        .with_context(|| format!("{} has no file name", path.display()))?;
    // Unique per host, process and call: cluster tasks on several nodes (same pids possible)
    // or threads of one process may write the same file of a shared folder at once, and each
    // must rename a complete file of its own.
    static SEQ: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let host = fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    let tmp = path.with_file_name(format!(
        ".{}.tmp.{}.{}.{}",
        name.to_string_lossy(),
        host.trim(),
        std::process::id(),
        SEQ.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    ));
    {
        let mut f =
            fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        f.write_all(bytes)
            .with_context(|| format!("writing {}", tmp.display()))?;
        f.sync_all().ok();
    }
    fs::rename(&tmp, path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))?;
    Ok(())
}

/// FNV-1a 64-bit: a cheap checksum that catches truncated or damaged files (snapshots) and
/// files edited since rockfit wrote them (manifests).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The one rule for counts such as `--seeds` and `--threads` in every command: at least 1
/// (omit `--threads` for all cores); the message names the option.
pub fn check_count(option: &str, n: usize) -> Result<()> {
    if n == 0 {
        anyhow::bail!("{option} must be at least 1, got 0");
    }
    Ok(())
}

/// The one rule for lists (options such as `--threads 1,2`, and a spec's lists): each
/// value once, as a repeat would run or fit the same thing twice; the message names the
/// list and the value.
pub fn check_distinct<T: PartialEq>(
    what: &str,
    items: &[T],
    label: impl Fn(&T) -> String,
) -> std::result::Result<(), String> {
    for (i, a) in items.iter().enumerate() {
        if items[..i].contains(a) {
            return Err(format!(
                "{what}: `{}` is listed twice (each value runs once)",
                label(a)
            ));
        }
    }
    Ok(())
}

/// A count past `cap` (a run that would outlast minutes) is refused unless `yes`; `cost`
/// says what one unit costs, for the message.
pub fn check_cap(option: &str, n: usize, cap: usize, cost: &str, yes: bool) -> Result<()> {
    if n > cap && !yes {
        anyhow::bail!(
            "{option} {n} is above {cap}: {cost}, so the run takes about {:.0}× as long as at {cap}; pass --yes to run it anyway",
            n as f64 / cap as f64
        );
    }
    Ok(())
}

/// Serialize `value` as pretty JSON and write it atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// As [`write_json`], for a store entry ([`write_store_entry`]).
pub fn write_store_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_store_entry(path, text.as_bytes())
}

/// Read a JSON file, naming the file in any error.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

/// Is `new` what `old` (a report written by an earlier version) says, up to fields added
/// since at their off defaults (0, false, null, empty)? A rerun that computed nothing then
/// keeps the report and the timings of the run that computed it.
pub fn same_up_to_new_defaults(old: &serde_json::Value, new: &serde_json::Value) -> bool {
    use serde_json::Value;
    let off = |v: &Value| match v {
        Value::Null => true,
        Value::Bool(b) => !b,
        Value::Number(n) => n.as_f64() == Some(0.0),
        Value::String(s) => s.is_empty(),
        Value::Array(a) => a.is_empty(),
        Value::Object(o) => o.is_empty(),
    };
    match (old, new) {
        (Value::Object(a), Value::Object(b)) => {
            a.iter()
                .all(|(k, v)| b.get(k).is_some_and(|w| same_up_to_new_defaults(v, w)))
                && b.iter().all(|(k, w)| a.contains_key(k) || off(w))
        }
        (Value::Array(a), Value::Array(b)) => {
            a.len() == b.len() && a.iter().zip(b).all(|(v, w)| same_up_to_new_defaults(v, w))
        }
        _ => old == new,
    }
}

/// The rayon pool of a command: `threads` workers, or one per core when not given.
pub fn thread_pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    anyhow::Context::context(b.build(), "building the thread pool")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_added_at_its_default_keeps_a_report_the_same() {
        let old = serde_json::json!({"p": {"a": 1.0}, "v": [ {"b": 2} ]});
        let new = serde_json::json!({"p": {"a": 1.0, "gap": 0.0}, "v": [ {"b": 2, "c": false} ]});
        assert!(same_up_to_new_defaults(&old, &new));
        let on = serde_json::json!({"p": {"a": 1.0, "gap": 0.004}, "v": [ {"b": 2} ]});
        assert!(!same_up_to_new_defaults(&old, &on));
        let moved = serde_json::json!({"p": {"a": 1.5}, "v": [ {"b": 2} ]});
        assert!(!same_up_to_new_defaults(&old, &moved));
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("rockfit-io-{}", std::process::id()));
        let p = dir.join("sub/a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "two");
        let n = fs::read_dir(p.parent().unwrap()).unwrap().count();
        assert_eq!(n, 2, "the file and the manifest");
        fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn concurrent_writers_of_one_file_leave_one_complete_file() {
        let dir = std::env::temp_dir().join(format!("rockfit-io-race-{}", std::process::id()));
        let p = dir.join("rec.json");
        let bodies: Vec<Vec<u8>> = (0..8u8).map(|i| vec![b'a' + i; 100_000]).collect();
        std::thread::scope(|s| {
            for b in &bodies {
                let p = &p;
                s.spawn(move || write_atomic(p, b).unwrap());
            }
        });
        let got = fs::read(&p).unwrap();
        assert!(bodies.contains(&got), "the file is a mix of writers");
        assert_eq!(
            fs::read_dir(&dir).unwrap().count(),
            2,
            "a temp file is left (the file and the manifest expected)"
        );
        fs::remove_dir_all(dir).ok();
    }
}

/// A wall time as people read it: "47 s", "3 min 47 s", "1 h 05 min".
pub fn duration_text(wall_s: f64) -> String {
    let t = wall_s.max(0.0).round() as u64;
    match t {
        0..=59 => format!("{t} s"),
        60..=3599 => format!("{} min {} s", t / 60, t % 60),
        _ => format!("{} h {:02} min", t / 3600, (t % 3600) / 60),
    }
}

/// The first lines of every committed report: the command that regenerates it and the
/// wall time it took.
/// How every README.md rockfit writes begins (`report_header`).
pub const REPORT_MARK: &str = "Regenerate: `";

/// May rockfit replace `path`? Yes when it does not exist or rockfit wrote it (listed in its
/// folder's manifest, see `crate::manifest`); a README.md must also begin with the report
/// header. Otherwise an error naming the file: it is the user's and is left as it is.
pub fn check_writable(path: &Path) -> Result<()> {
    refuse_foreign_readme(path)?;
    crate::manifest::check_owned(path)
}

/// A README.md at `path` that rockfit did not write (it lacks the report header) is the
/// user's: an error, never overwritten.
pub fn refuse_foreign_readme(path: &Path) -> Result<()> {
    if path.file_name().is_some_and(|n| n == "README.md") && path.exists() {
        let head = fs::read(path).unwrap_or_default();
        if !head.starts_with(REPORT_MARK.as_bytes()) {
            anyhow::bail!(
                "{}: a README.md that rockfit did not write (it does not begin with `{REPORT_MARK}`); it is left as it is: choose another --out, or move it",
                path.display()
            );
        }
    }
    Ok(())
}

/// Before a run: the output folder `dir` holds no README.md of the user's.
pub fn check_out_folder(dir: &Path) -> Result<()> {
    check_writable(&dir.join("README.md"))
}

/// Before a run: none of `names`, the files a command writes into `dir`, is a file of the
/// user's (`check_writable`), so a refusal comes before anything is written.
pub fn check_out_files(dir: &Path, names: &[&str]) -> Result<()> {
    for n in names {
        check_writable(&dir.join(n))?;
    }
    Ok(())
}

pub fn report_header(command: &str, wall_s: f64) -> String {
    format!(
        "Regenerate: `{command}`\n\nWall time: {}\n\n",
        duration_text(wall_s)
    )
}

/// Deserialize an f64 that serde_json may have written as `null` (it writes NaN and ±inf
/// so): a stored record with a reading that could not be made (NaN) still loads, as NaN.
pub fn f64_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    use serde::Deserialize;
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

static COMMAND_ARGS: std::sync::Mutex<Option<Vec<String>>> = std::sync::Mutex::new(None);

/// The arguments reports record as their command in place of the process's own (an
/// embedding, the Python package, that runs a command's code; None: the process's).
pub fn set_command_args(args: Option<Vec<String>>) {
    *COMMAND_ARGS.lock().unwrap() = args;
}

/// The command that regenerates a report, as the README writes it: this run's arguments
/// after `cargo run --release --`, whatever binary path it was started by.
pub fn regenerate_command() -> String {
    let args: Vec<String> = COMMAND_ARGS
        .lock()
        .unwrap()
        .clone()
        .unwrap_or_else(|| std::env::args().skip(1).collect());
    format!("cargo run --release -- {}", args.join(" "))
}

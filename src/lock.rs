//! Advisory locks on output folders, so two runs never share a checkpoint.
//!
//! Contract: a command that owns a whole output folder (`calibrate --out D`, a whole
//! `campaign --out D`, and anything that writes D's reports, such as a campaign's collect
//! step) holds [`FolderLock::acquire`]`(D)` from before its first write until it returns.
//! The lock is `D/.rockfit.lock`, locked with the OS's advisory file lock (std's
//! `File::try_lock`: `flock` on Unix, `LockFileEx` on Windows), so it is released when the
//! process ends however it ends; the file itself is never deleted (deleting a lock file
//! races with a second process opening it) and holds who has it (pid, host, start, command).
//! A second process waits, printing the holder, or with `Wait::No` refuses naming it.
//! Writers of single records into a shared store (one checkpoint record per Slurm task) do
//! not take the folder lock: each record goes through `crate::io::write_atomic` (temp file
//! + rename, temp names unique per process and call), so concurrent writers of different
//! records never see or leave a partial file, and a reader sees either no record or a whole one.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};

/// The lock file's name inside a locked folder.
pub const LOCK_FILE: &str = ".rockfit.lock";

/// Whether a second process waits for the holder or refuses at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wait {
    /// Wait, printing the holder to stderr once and then every minute.
    Yes,
    /// Refuse with an error naming the holder.
    No,
}

/// A held folder lock; released on drop (or when the process ends).
#[derive(Debug)]
pub struct FolderLock {
    file: File,
    path: PathBuf,
}

fn holder_text(path: &Path) -> String {
    let mut s = String::new();
    if let Ok(mut f) = File::open(path) {
        let _ = f.read_to_string(&mut s);
    }
    let s = s.trim();
    if s.is_empty() {
        "another rockfit process (no holder written yet)".into()
    } else {
        s.to_string()
    }
}

impl FolderLock {
    /// Lock `dir` (created if missing) for this process.
    pub fn acquire(dir: &Path, wait: Wait) -> Result<FolderLock> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating folder {}", dir.display()))?;
        let path = dir.join(LOCK_FILE);
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .with_context(|| format!("opening lock file {}", path.display()))?;
        let t0 = Instant::now();
        let mut told: Option<Instant> = None;
        loop {
            match file.try_lock() {
                Ok(()) => break,
                Err(TryLockError::WouldBlock) => {
                    let who = holder_text(&path);
                    if wait == Wait::No {
                        bail!(
                            "{} is in use by another run ({who}); wait for it to finish or use another --out",
                            dir.display()
                        );
                    }
                    if told.is_none_or(|t| t.elapsed() >= Duration::from_secs(60)) {
                        eprintln!(
                            "waiting for {} (in use by {who}; {:.0} s so far)",
                            dir.display(),
                            t0.elapsed().as_secs_f64()
                        );
                        told = Some(Instant::now());
                    }
                    std::thread::sleep(Duration::from_millis(200));
                }
                Err(TryLockError::Error(e)) => {
                    return Err(e).with_context(|| format!("locking {}", path.display()))
                }
            }
        }
        let mut lock = FolderLock { file, path };
        lock.write_holder()?;
        Ok(lock)
    }

    fn write_holder(&mut self) -> Result<()> {
        let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .map(|s| s.trim().to_string())
            .unwrap_or_else(|_| "unknown host".into());
        let since = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let cmd = std::env::args().collect::<Vec<_>>().join(" ");
        let text = format!(
            "pid {} on {host}, since unix time {since}: {cmd}\n",
            std::process::id()
        );
        self.file.set_len(0)?;
        self.file.seek(SeekFrom::Start(0))?;
        self.file.write_all(text.as_bytes())?;
        self.file.flush()?;
        Ok(())
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let _ = self.file.set_len(0);
        let _ = self.file.unlock();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_lock_refuses_naming_the_holder_and_is_free_after_drop() {
        let dir = std::env::temp_dir().join(format!("rockfit-lock-{}", std::process::id()));
        let a = FolderLock::acquire(&dir, Wait::No).unwrap();
        // flock locks belong to the open file description: a second open in the same
        // process conflicts like another process would.
        let e = format!("{:#}", FolderLock::acquire(&dir, Wait::No).unwrap_err());
        assert!(e.contains(&format!("pid {}", std::process::id())), "{e}");
        drop(a);
        let b = FolderLock::acquire(&dir, Wait::No).unwrap();
        assert!(b.path().exists());
        drop(b);
        std::fs::remove_dir_all(&dir).ok();
    }
}

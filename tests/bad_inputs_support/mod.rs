//! Table-driven bad-input cases for the `rockfit` binary: each case writes its input files
//! into a fresh folder, runs the command there, and must exit with the given code, print a
//! message that names the field or option, and leave the folder exactly as it was
//! (nothing written, not even an empty output folder).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One bad input: `args` after the binary (`{D}` is the case folder), the files to create
/// there first, a text the error must contain, and the exit code (1: refused by rockfit,
/// 2: refused by the argument parser).
pub struct Case {
    pub name: &'static str,
    pub args: &'static str,
    pub files: Vec<(&'static str, &'static str)>,
    pub needle: &'static str,
    pub code: i32,
}

fn listing(dir: &Path) -> BTreeSet<PathBuf> {
    let mut out = BTreeSet::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p.clone());
            }
            out.insert(p.strip_prefix(dir).unwrap().to_path_buf());
        }
    }
    out
}

/// Run every case; panics with the list of those that misbehaved.
pub fn run_cases(family: &str, cases: &[Case]) {
    let root = std::env::temp_dir().join(format!("rockfit-bad-{family}-{}", std::process::id()));
    std::fs::remove_dir_all(&root).ok();
    let mut bad = Vec::new();
    let mut names = BTreeSet::new();
    for c in cases {
        assert!(names.insert(c.name), "duplicate case name {}", c.name);
        let d = root.join(c.name);
        std::fs::create_dir_all(&d).unwrap();
        for (f, body) in &c.files {
            let p = d.join(f);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, body).unwrap();
        }
        let before = listing(&d);
        let ds = d.to_str().unwrap();
        let args: Vec<String> = c
            .args
            .split_whitespace()
            .map(|a| a.replace("{D}", ds))
            .collect();
        let o = Command::new(env!("CARGO_BIN_EXE_rockfit"))
            .current_dir(&d)
            .args(&args)
            .env("CI", "1")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let after = listing(&d);
        let mut why = Vec::new();
        if o.status.code() != Some(c.code) {
            why.push(format!("exit {:?}, expected {}", o.status.code(), c.code));
        }
        if !err.contains(c.needle) {
            why.push(format!("message lacks `{}`", c.needle));
        }
        if after != before {
            let new: Vec<_> = after.difference(&before).collect();
            why.push(format!("wrote {new:?}"));
        }
        if !why.is_empty() {
            bad.push(format!(
                "{} (`rockfit {}`): {}\n    stderr: {}",
                c.name,
                c.args,
                why.join("; "),
                err.trim()
            ));
        }
    }
    std::fs::remove_dir_all(&root).ok();
    println!("{family}: {} bad inputs", cases.len());
    assert!(
        bad.is_empty(),
        "{} of {} {family} bad inputs misbehaved:\n{}",
        bad.len(),
        cases.len(),
        bad.join("\n")
    );
}

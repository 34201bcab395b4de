//! The library has no command-line parser: clap is the binary's (src/main.rs, src/cli/), so
//! other front ends (the Python package) get the library's options and checks without it.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn no_library_module_uses_clap() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let binary = |p: &Path| p == src.join("main.rs") || p.starts_with(src.join("cli"));
    let lib: Vec<&PathBuf> = files.iter().filter(|p| !binary(p)).collect();
    assert!(
        lib.len() > 50,
        "found only {} library files under {}",
        lib.len(),
        src.display()
    );
    let mut found = Vec::new();
    for p in lib {
        let text = std::fs::read_to_string(p).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.trim_start();
            if code.starts_with("//") {
                continue;
            }
            if code.contains("clap")
                || code.starts_with("#[arg(")
                || code.starts_with("#[command(")
                || code.starts_with("#[value(")
            {
                found.push(format!("{}:{}: {}", p.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "clap in the library:\n{}",
        found.join("\n")
    );
}

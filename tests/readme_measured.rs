//! The README cannot drift from the committed reports: every row of its "Measured" table
//! names a report file and a phrase of one of its lines, and that line must hold the
//! row's value; every report's regenerate command (its header line) is quoted in the
//! README; and the README's test command is the one `.ci/run` runs for the release pass.
//! Pure file reading (well under a second).

use std::path::Path;

fn read(rel: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The cells of a markdown table row, trimmed, without surrounding backticks.
fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    inner
        .split('|')
        .map(|c| c.trim().trim_matches('`').to_string())
        .collect()
}

/// The body rows of the table under the README heading `## Measured`.
fn measured_rows(readme: &str) -> Vec<Vec<String>> {
    let start = readme
        .lines()
        .position(|l| l.starts_with("## Measured"))
        .expect("README.md has a \"## Measured\" section");
    let table: Vec<&str> = readme
        .lines()
        .skip(start + 1)
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .collect();
    assert!(table.len() > 2, "the Measured section has no table");
    assert_eq!(
        cells(table[0]),
        ["measured", "value", "report", "on its line with"],
        "the Measured table's header"
    );
    table[2..].iter().map(|l| cells(l)).collect()
}

#[test]
fn every_measured_number_is_in_the_report_it_cites() {
    let readme = read("README.md");
    let rows = measured_rows(&readme);
    assert!(rows.len() >= 8, "only {} measured rows", rows.len());
    let mut wrong = Vec::new();
    for r in &rows {
        assert_eq!(r.len(), 4, "row {r:?}: four cells");
        let (what, value, report, key) = (&r[0], &r[1], &r[2], &r[3]);
        assert!(
            report.starts_with("reports/"),
            "{what}: cites {report}, not a committed report"
        );
        let text = read(report);
        let lines: Vec<&str> = text.lines().filter(|l| l.contains(key.as_str())).collect();
        if lines.is_empty() {
            wrong.push(format!("{what}: no line of {report} contains \"{key}\""));
        } else if !lines.iter().any(|l| l.contains(value.as_str())) {
            wrong.push(format!(
                "{what}: README says \"{value}\"; {report}'s line with \"{key}\" says:\n  {}",
                lines.join("\n  ")
            ));
        }
    }
    assert!(wrong.is_empty(), "README.md drifted:\n{}", wrong.join("\n"));
}

#[test]
fn every_committed_report_is_listed_with_its_regenerate_command() {
    let readme = read("README.md");
    let mut missing = Vec::new();
    for entry in walk(&Path::new(env!("CARGO_MANIFEST_DIR")).join("reports")) {
        let text = std::fs::read_to_string(&entry).unwrap();
        let Some(first) = text.lines().next() else {
            continue;
        };
        let Some(cmd) = first
            .strip_prefix("Regenerate: `")
            .and_then(|c| c.strip_suffix('`'))
        else {
            continue;
        };
        if !readme.contains(cmd) {
            let rel = entry.strip_prefix(env!("CARGO_MANIFEST_DIR")).unwrap();
            missing.push(format!("{}: {cmd}", rel.display()));
        }
    }
    assert!(
        missing.is_empty(),
        "README.md lacks these reports' regenerate commands:\n{}",
        missing.join("\n")
    );
}

#[test]
fn the_readme_test_command_is_what_ci_runs_for_the_release_pass() {
    let ci = read(".ci/run");
    let release: Vec<&str> = ci
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("cargo test --release"))
        .collect();
    assert_eq!(release.len(), 1, ".ci/run's release pass: {release:?}");
    let readme = read("README.md");
    assert!(
        readme
            .lines()
            .any(|l| l.trim_start().starts_with(release[0])),
        "README.md does not give .ci/run's release command `{}`",
        release[0]
    );
}

/// Every README.md and table.md under `dir` (a sub-report carries its parent's command).
fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else if matches!(
            p.file_name().and_then(|n| n.to_str()),
            Some("README.md" | "table.md")
        ) {
            out.push(p);
        }
    }
    out
}

//! What a run of virtual tests costs before it starts, so one that would take hours on a
//! workstation asks for `--yes` (issue 41). The rate is reports/performance's: the 29-state
//! campaign at L/Dmin 15 took 131 CPU s (4.5 s a test); cost grows about as (L/Dmin)^4.

use anyhow::{bail, Result};

/// CPU seconds of one virtual test at L/Dmin 15 (reports/performance).
const CPU_S_AT_15: f64 = 4.5;

/// Estimated CPU time past which a run asks for `--yes`.
pub const MAX_CPU_S_WITHOUT_YES: f64 = 3600.0;

/// Estimated CPU seconds of `tests` virtual tests at L/Dmin `resolution`.
pub fn estimated_cpu_s(tests: u64, resolution: f64) -> f64 {
    tests as f64 * CPU_S_AT_15 * (resolution / 15.0).powi(4)
}

/// Refuse, unless `yes`, `tests` virtual tests at `resolution` estimated past an hour of CPU;
/// `what` says what sets their number (e.g. "--seeds 400").
pub fn check_run_size(what: &str, tests: u64, resolution: f64, yes: bool) -> Result<()> {
    let cpu_s = estimated_cpu_s(tests, resolution);
    if cpu_s > MAX_CPU_S_WITHOUT_YES && !yes {
        bail!(
            "{what}: {tests} virtual tests at L/Dmin {resolution} would take about {} of CPU time ({CPU_S_AT_15} CPU s a test at L/Dmin 15, growing as (L/Dmin)^4; reports/performance), more than {} without asking; pass --yes to run it anyway",
            crate::io::duration_text(cpu_s),
            crate::io::duration_text(MAX_CPU_S_WITHOUT_YES)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_paper_campaign_runs_and_a_huge_one_asks() {
        // the committed true-triaxial campaign: 29 states x 3 seeds at L/Dmin 10
        assert!(check_run_size("schedule", 87, 10.0, false).is_ok());
        let e = check_run_size("--seeds 400", 400, 30.0, false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--yes") && e.contains("400"), "{e}");
        assert!(check_run_size("--seeds 400", 400, 30.0, true).is_ok());
    }
}

//! What a run of virtual tests costs before it starts, so one that would take hours on a
//! workstation asks for `--yes` (issue 41). The rate is reports/performance's: the 29-state
//! campaign at L/Dmin 15 took 131 CPU s (4.5 s a test); cost grows about as (L/Dmin)^4.

use anyhow::{bail, Result};

/// CPU seconds of one virtual test at L/Dmin 15 (reports/performance).
const CPU_S_AT_15: f64 = 4.5;

/// Estimated CPU time past which a run asks for `--yes`.
pub const MAX_CPU_S_WITHOUT_YES: f64 = 3600.0;

/// Estimated CPU seconds of one virtual test at L/Dmin `resolution`.
pub fn test_cpu_s(resolution: f64) -> f64 {
    CPU_S_AT_15 * (resolution / 15.0).powi(4)
}

/// Estimated CPU seconds of `tests` virtual tests at L/Dmin `resolution`.
pub fn estimated_cpu_s(tests: u64, resolution: f64) -> f64 {
    tests as f64 * test_cpu_s(resolution)
}

/// Refuse, unless `yes`, `tests` virtual tests at `resolution` estimated past an hour of CPU;
/// `what` says what sets their number (e.g. "--seeds 400").
pub fn check_run_size(what: &str, tests: u64, resolution: f64, yes: bool) -> Result<()> {
    let cpu_s = estimated_cpu_s(tests, resolution);
    check_estimate(
        what,
        &format!("{tests} virtual tests at L/Dmin {resolution}"),
        cpu_s,
        yes,
    )
}

/// Refuse, unless `yes`, a run of tests at several resolutions (groups of (tests, L/Dmin))
/// estimated past an hour of CPU; `what` names the options or the spec that set it.
pub fn check_tests(what: &str, groups: &[(u64, f64)], yes: bool) -> Result<()> {
    let tests = groups.iter().fold(0u64, |n, g| n.saturating_add(g.0));
    let cpu_s = groups.iter().map(|&(n, r)| estimated_cpu_s(n, r)).sum();
    let lo = groups.iter().map(|g| g.1).fold(f64::INFINITY, f64::min);
    let hi = groups.iter().map(|g| g.1).fold(f64::NEG_INFINITY, f64::max);
    let at = if lo == hi {
        format!("L/Dmin {lo}")
    } else {
        format!("L/Dmin {lo}–{hi}")
    };
    check_estimate(what, &format!("{tests} virtual tests at {at}"), cpu_s, yes)
}

/// Refuse, unless `yes`, a run estimated at `cpu_s` CPU seconds past an hour: `what` names
/// what sets its size, `tests` says what the estimate counts ("87 virtual tests at L/Dmin 10").
pub fn check_estimate(what: &str, tests: &str, cpu_s: f64, yes: bool) -> Result<()> {
    if cpu_s > MAX_CPU_S_WITHOUT_YES && !yes {
        bail!(
            "{what}: {tests} would take about {} of CPU time ({CPU_S_AT_15} CPU s a test at L/Dmin 15, growing as (L/Dmin)^4; reports/performance), more than {} without asking; pass --yes to run it anyway",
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

    #[test]
    fn tests_at_several_resolutions_cost_their_sum() {
        // study_resolution_series: one UCS test at each of L/Dmin 10–40
        let series: Vec<(u64, f64)> = [10.0, 15.0, 20.0, 30.0, 40.0].map(|r| (1, r)).to_vec();
        assert!(check_tests("series", &series, false).is_ok());
        let far = [(1, 10.0), (1, 60.0), (1, 80.0)];
        let e = check_tests("series", &far, false).unwrap_err().to_string();
        assert!(e.contains("3 virtual tests at L/Dmin 10–80"), "{e}");
        assert!(check_tests("series", &far, true).is_ok());
        // a count that would not fit in memory as a job list is priced, not built
        let e = check_tests("seeds", &[(u64::MAX, 10.0)], false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("pass --yes"), "{e}");
    }
}

//! What a run of virtual tests costs before it starts, so one that would take hours on a
//! workstation asks for `--yes` (issue 41): CPU seconds per test by its kind, its resolution
//! and its contact law, measured on the committed calibrations (see [`TestKind::cpu_s_at`]).

use anyhow::{bail, Result};

use super::spec::TestSpec;
use crate::params::laws::LawKind;
use crate::params::MicroParams;

/// Estimated CPU time past which a run asks for `--yes`.
pub const MAX_CPU_S_WITHOUT_YES: f64 = 3600.0;

/// Cost grows as (L/Dmin)^4: balls as the cube of the resolution, steps to failure about
/// linearly (reports/performance: one UCS test 3 s CPU at L/Dmin 15, 45 s at 30, 15 min at
/// 59.3, exponents 3.9 and 4.4).
const RESOLUTION_EXPONENT: i32 = 4;

/// Flat joints cost 4.2× and slit flat joints 3.8× the parallel bond per particle-step
/// (`rockfit bench --bond-kind flat_joint [--fj-slit-fraction 0.5]`, docs/dem.md).
const FLAT_JOINT_FACTOR: f64 = 4.2;
const SLIT_FLAT_JOINT_FACTOR: f64 = 3.8;

/// What a virtual test is, for its price.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TestKind {
    /// Loaded to a small strain on unbreakable bonds (the calibration's E and ν probe).
    Elastic,
    Ucs,
    Triaxial,
    TrueTriaxial,
    /// On a disc, at the disc's own resolution D/Dmin.
    Brazilian,
}

impl TestKind {
    pub const ALL: [TestKind; 5] = [
        TestKind::Elastic,
        TestKind::Ucs,
        TestKind::Triaxial,
        TestKind::TrueTriaxial,
        TestKind::Brazilian,
    ];

    pub fn of(t: &TestSpec) -> TestKind {
        match t {
            TestSpec::Ucs => TestKind::Ucs,
            TestSpec::Triaxial { .. } => TestKind::Triaxial,
            TestSpec::TrueTriaxial { .. } => TestKind::TrueTriaxial,
            TestSpec::Brazilian => TestKind::Brazilian,
        }
    }

    /// CPU seconds of one parallel-bond test at L/Dmin 10 (a disc at D/Dmin 15): the means
    /// over the GAA calibration's checkpoint (reports/calibration/gaa, 2026-12-24, 2
    /// threads: 33 elastic probes 1.31 s, 48 UCS 1.79 s, 45 triaxial 4.51 s, 51 Brazilian
    /// 14.2 s) and, for the true triaxial, the committed campaign (reports/true_triaxial/gaa:
    /// 87 tests, 88 s wall on 2 threads). A soft rock's: a hard one fails at a smaller
    /// strain in fewer steps (the granite's calibration: UCS 0.39 s, triaxial 0.59 s,
    /// Brazilian 1.84 s), so this errs high for it, not low. The Brazilian disc keeps the
    /// constant loading rate.
    fn cpu_s_at(self) -> (f64, f64) {
        match self {
            TestKind::Elastic => (1.3, 10.0),
            TestKind::Ucs => (1.8, 10.0),
            TestKind::Triaxial => (4.5, 10.0),
            TestKind::TrueTriaxial => (2.0, 10.0),
            TestKind::Brazilian => (14.2, 15.0),
        }
    }
}

/// How many times the parallel bond's cost per particle-step these parameters' genesis
/// law costs.
pub fn law_factor(p: &MicroParams) -> f64 {
    match p.bond_kind {
        LawKind::FlatJoint if p.fj_slit_fraction > 0.0 => SLIT_FLAT_JOINT_FACTOR,
        LawKind::FlatJoint => FLAT_JOINT_FACTOR,
        _ => 1.0,
    }
}

/// Tests alike in kind, resolution and law, as a run counts them before it runs them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tests {
    pub count: u64,
    pub kind: TestKind,
    /// L/Dmin of the cube, or D/Dmin of a Brazilian disc.
    pub resolution: f64,
    /// [`law_factor`] of their parameters.
    pub law_factor: f64,
}

impl Tests {
    pub fn new(count: u64, kind: TestKind, resolution: f64, params: &MicroParams) -> Tests {
        Tests {
            count,
            kind,
            resolution,
            law_factor: law_factor(params),
        }
    }
    /// Estimated CPU seconds of them all.
    pub fn cpu_s(&self) -> f64 {
        self.count as f64 * test_cpu_s(self.kind, self.resolution, self.law_factor)
    }
}

/// Estimated CPU seconds of one `kind` test at `resolution` (a disc's D/Dmin for the
/// Brazilian) under a law `law_factor` times the parallel bond's cost.
pub fn test_cpu_s(kind: TestKind, resolution: f64, law_factor: f64) -> f64 {
    let (s, at) = kind.cpu_s_at();
    s * law_factor * (resolution / at).powi(RESOLUTION_EXPONENT)
}

/// Refuse, unless `yes`, a run of `groups` of tests estimated past an hour of CPU; `what`
/// names the options or the spec that set its size.
pub fn check_tests(what: &str, groups: &[Tests], yes: bool) -> Result<()> {
    let tests = groups.iter().fold(0u64, |n, g| n.saturating_add(g.count));
    let cpu_s = groups.iter().map(Tests::cpu_s).sum();
    let cubes = || groups.iter().filter(|g| g.kind != TestKind::Brazilian);
    let lo = cubes().map(|g| g.resolution).fold(f64::INFINITY, f64::min);
    let hi = cubes()
        .map(|g| g.resolution)
        .fold(f64::NEG_INFINITY, f64::max);
    let at = if cubes().next().is_none() {
        "on discs".to_string()
    } else if lo == hi {
        format!("at L/Dmin {lo}")
    } else {
        format!("at L/Dmin {lo}–{hi}")
    };
    check_estimate(what, &format!("{tests} virtual tests {at}"), cpu_s, yes)
}

/// Refuse, unless `yes`, a run estimated at `cpu_s` CPU seconds past an hour: `what` names
/// what sets its size, `tests` says what the estimate counts ("87 virtual tests at L/Dmin 10").
pub fn check_estimate(what: &str, tests: &str, cpu_s: f64, yes: bool) -> Result<()> {
    if cpu_s > MAX_CPU_S_WITHOUT_YES && !yes {
        bail!(
            "{what}: {tests} would take about {} of CPU time (per test at L/Dmin 10: {} s UCS, {} s triaxial, {} s true triaxial, {} s Brazilian at D/Dmin 15, {FLAT_JOINT_FACTOR}× with flat joints, growing as (L/Dmin)^{RESOLUTION_EXPONENT}; measured on the committed calibrations), more than {} without asking; pass --yes to run it anyway",
            crate::io::duration_text(cpu_s),
            TestKind::Ucs.cpu_s_at().0,
            TestKind::Triaxial.cpu_s_at().0,
            TestKind::TrueTriaxial.cpu_s_at().0,
            TestKind::Brazilian.cpu_s_at().0,
            crate::io::duration_text(MAX_CPU_S_WITHOUT_YES)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pb() -> MicroParams {
        MicroParams::paper_table4()
    }

    #[test]
    fn a_paper_campaign_runs_and_a_huge_one_asks() {
        // the committed true-triaxial campaign: 29 states x 3 seeds at L/Dmin 10
        let campaign = Tests::new(87, TestKind::TrueTriaxial, 10.0, &pb());
        assert!(check_tests("schedule", &[campaign], false).is_ok());
        let huge = Tests::new(400, TestKind::TrueTriaxial, 30.0, &pb());
        let e = check_tests("--seeds 400", &[huge], false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--yes") && e.contains("400"), "{e}");
        assert!(check_tests("--seeds 400", &[huge], true).is_ok());
    }

    #[test]
    fn the_price_follows_kind_resolution_and_law() {
        let ucs = test_cpu_s(TestKind::Ucs, 10.0, 1.0);
        assert!((test_cpu_s(TestKind::Ucs, 20.0, 1.0) / ucs - 16.0).abs() < 1e-9);
        // a disc at its own resolution: the calibration's D/Dmin 15 is the measured median
        assert_eq!(test_cpu_s(TestKind::Brazilian, 15.0, 1.0), 14.2);
        assert!(test_cpu_s(TestKind::Brazilian, 15.0, 1.0) > 4.0 * ucs);
        let mut fj = pb();
        fj.bond_kind = LawKind::FlatJoint;
        assert_eq!(law_factor(&fj), FLAT_JOINT_FACTOR);
        fj.fj_slit_fraction = 0.5;
        assert_eq!(law_factor(&fj), SLIT_FLAT_JOINT_FACTOR);
        assert_eq!(law_factor(&pb()), 1.0);
        let t = Tests::new(10, TestKind::Ucs, 10.0, &fj);
        assert!((t.cpu_s() - 10.0 * ucs * SLIT_FLAT_JOINT_FACTOR).abs() < 1e-9);
    }

    #[test]
    fn tests_at_several_resolutions_cost_their_sum() {
        // study_resolution_series: one UCS test at each of L/Dmin 10–40
        let series: Vec<Tests> = [10.0, 15.0, 20.0, 30.0, 40.0]
            .map(|r| Tests::new(1, TestKind::Ucs, r, &pb()))
            .to_vec();
        assert!(check_tests("series", &series, false).is_ok());
        let far = [10.0, 60.0, 80.0].map(|r| Tests::new(1, TestKind::Ucs, r, &pb()));
        let e = check_tests("series", &far, false).unwrap_err().to_string();
        assert!(e.contains("3 virtual tests at L/Dmin 10–80"), "{e}");
        assert!(check_tests("series", &far, true).is_ok());
        // a count that would not fit in memory as a job list is priced, not built
        let seeds = Tests::new(u64::MAX, TestKind::Ucs, 10.0, &pb());
        let e = check_tests("seeds", &[seeds], false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("pass --yes"), "{e}");
    }
}

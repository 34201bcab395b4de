//! reports/performance/README.md: the time-to-solution measurements (time_to_solution.rs,
//! re-exported here for `rockfit bench`) written as markdown, one function per section.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

pub use super::time_to_solution::{
    estimate_campaign, parse_yade_ucs, process_cpu_s, project, project_to, run_yade_ucs,
    schedule_check, schedule_elastic_change, schedule_lines, schedule_verdict, slice_state,
    time_campaign_slice, time_test, timed_state, CampaignEstimate, CampaignSlice, Projection,
    RateSchedule, ScheduleRow, TtsLine, YadeUcs, CAMPAIGN_STATES, SCHEDULE_SEEDS, SLICE_SIGMA2_MPA,
    SLICE_SIGMA3_MPA, TT_SIGMA2_MPA, TT_SIGMA3_MPA, YADE_UCS_QUOTED,
};
use crate::virtual_lab::spec::PAPER_RESOLUTION;

/// Everything reports/performance/README.md says.
pub struct PerfReport<'a> {
    pub command: String,
    pub wall_s: f64,
    pub bench_lines: &'a [String],
    pub ucs: &'a [TtsLine],
    pub tt: &'a TtsLine,
    pub projection: Option<Projection>,
    pub yade: Option<(YadeUcs, String)>,
    /// rockfit's UCS test on a sample of YADE's ball count.
    pub same_size: Option<&'a TtsLine>,
    /// The loading-rate schedule checks (one list of seeds per test) and the schedule.
    pub schedule: Option<(&'a [Vec<ScheduleRow>], RateSchedule)>,
    /// Bytes per ball and the ball count of the world measured.
    pub bytes_per_ball: Option<(f64, usize)>,
    /// True-triaxial tests measured at a high resolution side by side (the campaign's way),
    /// with the projection to it.
    pub measured: Option<(
        &'a CampaignSlice,
        Option<Projection>,
        Option<CampaignEstimate>,
    )>,
    /// A UCS test on the same sample as `measured` (its genesis already done).
    pub measured_ucs: Option<&'a TtsLine>,
    /// The whole campaign at the first resolution (one seed), the campaign's way.
    pub mix: &'a CampaignSlice,
    /// `rockfit bench --genesis`'s table and goal lines (`bench::genesis::text`).
    pub genesis: Option<&'a str>,
}

/// A measured UCS test against the projection's.
pub fn ucs_check_text(u: &TtsLine, p: &Projection) -> String {
    format!(
        "UCS test {} CPU (projected {}, {:.2}×), {} steps, peak {:.2} MPa",
        h(u.test_cpu_s),
        h(p.ucs_test_cpu_s),
        u.test_cpu_s / p.ucs_test_cpu_s,
        u.steps,
        u.peak_mpa
    )
}

/// How a measured test compares with its projection: balls, genesis and test CPU time.
pub fn check_text(m: &TtsLine, p: &Projection) -> String {
    format!(
        "{} balls (projected {:.0}, {:.2}×); genesis {} CPU (projected {}, {:.2}×); test {} CPU \
         (projected {}, {:.2}×)",
        m.balls,
        p.balls,
        m.balls as f64 / p.balls,
        h(m.genesis_cpu_s),
        h(p.genesis_cpu_s),
        m.genesis_cpu_s / p.genesis_cpu_s,
        h(m.test_cpu_s),
        h(p.tt_test_cpu_s),
        m.test_cpu_s / p.tt_test_cpu_s
    )
}

fn h(s: f64) -> String {
    crate::io::duration_text(s)
}

pub fn render(r: &PerfReport) -> String {
    let mut s = crate::io::report_header(&r.command, r.wall_s);
    intro(&mut s, r);
    genesis(&mut s, r);
    whole_tests(&mut s, r);
    campaign(&mut s, r);
    if let Some(p) = &r.projection {
        projection(&mut s, r, p);
    }
    if let Some((checks, schedule)) = r.schedule {
        schedule_section(&mut s, r, checks, schedule);
    }
    yade(&mut s, r);
    memory(&mut s, r);
    s
}

/// What is timed, and the engine bench's lines.
fn intro(s: &mut String, r: &PerfReport) {
    *s += "# Performance: time to solution\n\n";
    *s += "Whole virtual tests on Table 4's 160 mm cube at the default loading rate and \
          schedule, run to the post-peak stop; genesis (packing) timed apart from the test (bonding, relaxation, \
          confinement, loading). Wall time on a shared 2-core machine includes waiting for a \
          core; CPU time is the process's, summed over its threads.\n\n";
    *s += "## Engine bench (`rockfit bench`)\n\n```\n";
    for l in r.bench_lines {
        *s += l;
        *s += "\n";
    }
    *s += "```\n\n";
}

/// `rockfit bench --genesis`'s table, when run.
fn genesis(s: &mut String, r: &PerfReport) {
    if let Some(g) = r.genesis {
        *s += "## Genesis (`rockfit bench --genesis`)\n\n";
        *s += "The packing alone, as every sample is made (placement, growth, equilibrium, \
              isotropic stress, floaters), then bonded with Table 4; one genesis per ball \
              count, never cached.\n\n```\n";
        *s += g;
        *s += "```\n\n";
    }
}

/// The table of whole tests and what its true-triaxial lines are.
fn whole_tests(s: &mut String, r: &PerfReport) {
    *s += "## Whole tests\n\n";
    *s += "| test | L/Dmin | balls | bonds | steps | genesis wall / CPU | test wall / CPU | total wall | peak, MPa |\n";
    *s += "|---|---|---|---|---|---|---|---|---|\n";
    let measured = r.measured.iter().flat_map(|(m, _, _)| m.tests.iter());
    for l in r
        .ucs
        .iter()
        .chain(std::iter::once(r.tt))
        .chain(measured)
        .chain(r.measured_ucs)
    {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} / {} | {} / {} | {} | {:.2} |",
            l.test,
            l.resolution,
            l.balls,
            l.bonds,
            l.steps,
            h(l.genesis_wall_s),
            h(l.genesis_cpu_s),
            h(l.test_wall_s),
            h(l.test_cpu_s),
            h(l.total_wall_s()),
            l.peak_mpa
        );
    }
    let _ = writeln!(
        s,
        "\nThe first true-triaxial line is σ3 = {TT_SIGMA3_MPA} MPa, σ2 = {TT_SIGMA2_MPA} MPa.{}\n",
        match &r.measured {
            Some((m, _, _)) => format!(
                " The {} at L/Dmin {} are that state and σ3 = {SLICE_SIGMA3_MPA} MPa, σ2 = \
                 {SLICE_SIGMA2_MPA} MPa run side by side on one packing, as `rockfit campaign` \
                 runs its states (rayon across the tests, one per thread): each test's wall \
                 time is its own, its CPU time the pair's {} shared evenly ({} wall for the \
                 pair).",
                m.tests.len(),
                m.tests.first().map_or(0.0, |l| l.resolution),
                h(m.cpu_s),
                h(m.wall_s)
            ),
            None => String::new(),
        }
    );
}

/// The whole campaign at the first resolution, the campaign's way.
fn campaign(s: &mut String, r: &PerfReport) {
    let mix_steps: Vec<u64> = r.mix.tests.iter().map(|l| l.steps).collect();
    let state_mix = r.mix.mix_factor(&timed_state()).unwrap_or(f64::NAN);
    let _ = writeln!(
        s,
        "The whole campaign at L/Dmin {} (`rockfit campaign`'s way: the {} states side by side \
         on {} threads, one seed, one packing): {} wall, {} CPU for the tests; from {} to {} \
         loading steps per test, the mean test {state_mix:.3}× the timed state's steps.\n",
        r.tt.resolution,
        r.mix.tests.len(),
        r.mix.threads,
        h(r.mix.wall_s),
        h(r.mix.cpu_s),
        mix_steps.iter().min().copied().unwrap_or(0),
        mix_steps.iter().max().copied().unwrap_or(0),
    );
}

/// The projection to the paper's resolution, its check by measured tests, and the campaign
/// at the constant rate.
fn projection(s: &mut String, r: &PerfReport, p: &Projection) {
    *s += "## Projected to the paper's resolution\n\n";
    let _ = writeln!(
        s,
        "CPU time (wall time on a shared machine measures the other users). At L/Dmin \
         {PAPER_RESOLUTION:.1}: about {:.0} balls; genesis {} (CPU time ∝ balls^{:.2}, fitted \
         to the two largest UCS samples above); one UCS test {} and one true-triaxial test \
         {} after genesis (ball-steps ∝ (L/Dmin)⁴ at the measured rate of the largest \
         sample). The {CAMPAIGN_STATES}-state true-triaxial campaign with one seed: one \
         genesis + {CAMPAIGN_STATES} tests of {:.3}× the timed one (the campaign's mix of \
         states above) = **{} CPU**, at best {} on 2 cores of its own (goal ≤ 6 h). {}\n",
        p.balls,
        h(p.genesis_cpu_s),
        p.genesis_exponent,
        h(p.ucs_test_cpu_s),
        h(p.tt_test_cpu_s),
        p.state_mix,
        h(p.campaign_cpu_s),
        h(0.5 * p.campaign_cpu_s),
        projection_check(r)
    );
    constant_rate(s, r, p);
}

/// What the tests measured where the projection points say of it.
fn projection_check(r: &PerfReport) -> String {
    let Some((m, Some(mp), e)) = &r.measured else {
        return "Projected, not measured: no paper-resolution test was run for this report."
            .to_string();
    };
    let mut t = match m.tests.first() {
        Some(l) => format!(
            "Checked by the first true-triaxial test measured at L/Dmin {} (in \
             the table above; the projection is from tests that each had {} \
             threads, where a campaign runs one test per thread): {}.",
            mp.resolution,
            r.tt.threads,
            check_text(l, mp)
        ),
        None => String::new(),
    };
    if let Some(u) = r.measured_ucs {
        let _ = write!(t, " On the same sample, the {}.", ucs_check_text(u, mp));
    }
    if let Some(e) = e {
        let _ = write!(
            t,
            " From the measured tests, the campaign at L/Dmin {}: the two took \
             {:.3}× their steps at L/Dmin {}; the {} states' steps there scaled \
             so ({:.0} steps) at the pair's CPU time per step, with the genesis: \
             **{} CPU**, at best {} on {} cores of its own; in wall time, at the \
             pair's CPU per wall second: **{}** (goal ≤ 6 h). As {CAMPAIGN_STATES} \
             copies of the timed state, as this report estimated before the \
             mix was measured: {} CPU, {} on {} cores.",
            mp.resolution,
            e.step_scale,
            r.tt.resolution,
            r.mix.tests.len(),
            e.steps,
            h(e.cpu_s),
            h(e.cpu_s / m.threads as f64),
            m.threads,
            h(e.wall_s),
            h(e.copies_cpu_s),
            h(e.copies_cpu_s / m.threads as f64),
            m.threads
        );
    }
    t
}

/// The projected campaign at the constant rate, from the schedule check's gain on the
/// timed state's test (only when the tests above ran the default schedule).
fn constant_rate(s: &mut String, r: &PerfReport, p: &Projection) {
    let tt_check = r.schedule.and_then(|(c, f)| {
        c.iter()
            .find(|rows| rows.iter().any(|x| x.test == r.tt.test))
            .map(|rows| (rows, f))
    });
    let Some((rows, schedule)) = tt_check else {
        return;
    };
    let cpu = |g: &dyn Fn(&ScheduleRow) -> f64| rows.iter().map(g).sum::<f64>();
    let gain = cpu(&|x| x.constant_cpu_s) / cpu(&|x| x.fast_cpu_s);
    if gain.is_finite() && gain > 0.0 && schedule == RateSchedule::default_run() {
        // The tests above ran with the default schedule: undo it for the constant rate.
        // The mix was measured with the schedule only, so the timed state stands for all.
        let without = p.genesis_cpu_s + CAMPAIGN_STATES as f64 * p.tt_test_cpu_s * gain;
        let _ = writeln!(
            s,
            "At the constant rate (`--fast-elastic 1`; below, the true-triaxial tests \
             took {gain:.2}× more CPU time at L/Dmin {} than with the default schedule \
             {}, assumed to carry over), one genesis + {CAMPAIGN_STATES} copies of the \
             timed state's projected test: **{} CPU**, at best {} on 2 cores.\n",
            r.tt.resolution,
            schedule.label(),
            h(without),
            h(0.5 * without),
        );
    }
}

/// The loading-rate schedule against the constant rate and at half its rate, and the
/// verdict on it.
fn schedule_section(
    s: &mut String,
    r: &PerfReport,
    checks: &[Vec<ScheduleRow>],
    schedule: RateSchedule,
) {
    let factor = schedule.fast;
    *s += "## Steps per test: the loading-rate schedule\n\n";
    let middle = if schedule.mid > 1.0 {
        format!(
            " The fast stage ends against the median chord; after it, in the tests with \
             σ3 > 0 whose curve bent, the platens move {}× the set rate until the chord is \
             down to {:.0} % of the fast stage's, near the peak.",
            schedule.mid,
            100.0 * crate::virtual_lab::run::MID_TANGENT_DROP
        )
    } else {
        String::new()
    };
    let _ = writeln!(
        s,
        "At L/Dmin {}, {} seeds per test: the constant rate (`--fast-elastic 1`) against \
         the schedule `{}` (platens {factor}× faster while the sample is elastic, \
         the set rate from the first sign of damage), and the schedule at half its rate \
         (every stage halved: the quasi-static check).{middle} CPU time of each run.\n",
        r.tt.resolution,
        SCHEDULE_SEEDS.len(),
        schedule.flags()
    );
    *s += "| test | seed | constant: steps | peak, MPa | E, GPa | ν | CPU | schedule: steps | peak, MPa | E, GPa | ν | CPU | at half rate: steps | peak, MPa |\n";
    *s += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for row in checks.iter().flatten() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {} | {} | {:.3} | {:.3} | {:.3} | {} | {} | {:.3} |",
            row.test,
            row.seed,
            row.constant_steps,
            row.constant_peak_mpa,
            row.constant_e_gpa,
            row.constant_nu,
            h(row.constant_cpu_s),
            row.fast_steps,
            row.fast_peak_mpa,
            row.fast_e_gpa,
            row.fast_nu,
            h(row.fast_cpu_s),
            row.half_steps,
            row.half_peak_mpa
        );
    }
    *s += "\n";
    let mut all_hold = true;
    for rows in checks.iter() {
        let Some((steps, d_fast, d_half)) = schedule_verdict(rows) else {
            continue;
        };
        let (d_e, d_nu) = schedule_elastic_change(rows).unwrap_or((f64::NAN, f64::NAN));
        let holds = d_half.abs() < 0.02 && d_fast.abs() < 0.02 && d_e.abs() < 0.02;
        all_hold &= holds;
        let _ = writeln!(
            s,
            "- {}: on the {}-seed mean the schedule takes {steps:.2}× fewer steps; its peak \
             differs by {:+.2} % and its E by {:+.2} % from the constant rate's (ν by \
             {d_nu:+.3}), and its peak moves {:+.2} % at half its rate: {}.",
            rows.first().map_or("", |r| r.test.as_str()),
            rows.len(),
            100.0 * d_fast,
            100.0 * d_e,
            100.0 * d_half,
            if holds {
                "all within 2 %"
            } else {
                "not all within 2 %"
            }
        );
    }
    let default = schedule == RateSchedule::default_run();
    *s += &match (all_hold, default) {
        (true, true) => {
            "\nThe schedule holds for every compression test here: it is the default of \
             `simulate`, `campaign` and `calibrate` (the Brazilian test keeps its constant \
             rate; `--fast-elastic 1` restores the constant rate for the others).\n\n"
                .to_string()
        }
        (false, true) => {
            "\n**The default schedule fails its check here**: run with `--fast-elastic 1` \
             until it is mended.\n\n"
                .to_string()
        }
        (_, false) => format!(
            "\nThis is a check of {}; the default schedule is {} (`{}` checks it).\n\n",
            schedule.label(),
            RateSchedule::default_run().label(),
            RateSchedule::default_run().flags()
        ),
    };
}

/// YADE's bonded UCS test against rockfit's on a sample of its size.
fn yade(s: &mut String, r: &PerfReport) {
    *s += "## YADE's bonded UCS test\n\n";
    let Some((y, how)) = &r.yade else { return };
    let similar = r.same_size.or_else(|| {
        r.ucs.iter().min_by(|a, b| {
            (a.balls as f64 - y.bodies as f64)
                .abs()
                .total_cmp(&(b.balls as f64 - y.bodies as f64).abs())
        })
    });
    let _ = writeln!(
        s,
        "YADE 2023.02a, `yade -n -x -j1 ../shared/peers/yade_bonded_ucs.py 10000 0.1` \
             ({how}): {} bodies, {} steps, {} wall (its loading loop), peak {:.2} MPa \
             (its JCFpm material, not Table 4).",
        y.bodies,
        y.steps,
        h(y.wall_s),
        y.peak_mpa
    );
    if let Some(l) = similar {
        let _ = writeln!(
            s,
            "\nrockfit on {} (L/Dmin {}, {} balls, Table 4, its own genesis; {} threads, \
                 at its own quasi-static default rate): {} steps, test {} CPU ({} with \
                 genesis), test wall {}, peak {:.2} MPa: YADE's one-core loading time / \
                 rockfit's test CPU time = **{:.1}×** ({:.1}× with rockfit's genesis; \
                 {:.1}× in wall time). The packings are not the same spheres: each code \
                 packs its own cube of this size.\n",
            if r.same_size.is_some() {
                "a sample of YADE's ball count"
            } else {
                "the most similar sample above"
            },
            l.resolution,
            l.balls,
            l.threads,
            l.steps,
            h(l.test_cpu_s),
            h(l.total_cpu_s()),
            h(l.test_wall_s),
            l.peak_mpa,
            y.wall_s / l.test_cpu_s,
            y.wall_s / l.total_cpu_s(),
            y.wall_s / l.test_wall_s
        );
    }
}

/// Bytes per ball.
fn memory(s: &mut String, r: &PerfReport) {
    *s += "## Memory\n\n";
    match r.bytes_per_ball {
        Some((b, n)) => {
            let _ = writeln!(
                s,
                "{b:.0} bytes per ball including bonds, pairs, outputs and adjacency \
                 (`World::memory_bytes` of a {n}-ball bonded world; goal ≤ 2048)."
            );
        }
        None => *s += "Not measured (`--memory-balls 0`).\n",
    }
}

/// Write the report atomically.
pub fn write(dir: &Path, text: &str) -> Result<()> {
    let path = dir.join("README.md");
    crate::io::write_atomic(&path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::virtual_lab::TestSpec;
    use std::time::Instant;

    fn line(res: f64, balls: usize, gen: f64, test: f64) -> TtsLine {
        TtsLine {
            test: "ucs".into(),
            resolution: res,
            balls,
            bonds: 3 * balls,
            steps: 100,
            preparation_steps: 10,
            genesis_wall_s: gen,
            genesis_cpu_s: gen,
            test_wall_s: test,
            test_cpu_s: test,
            peak_mpa: 1.0,
            threads: 1,
        }
    }

    /// UCS lines at L/Dmin 15 and 30 whose genesis grows as balls^1.5 and test as L/Dmin⁴,
    /// and a true-triaxial line at 15 taking 3× the UCS test's CPU time.
    fn power_law_lines() -> ([TtsLine; 2], TtsLine) {
        let a = line(15.0, 1000, 2.0, 1.0);
        let b = line(30.0, 8000, 2.0 * 8f64.powf(1.5), 16.0);
        let mut tt = line(15.0, 1000, 2.0, 3.0);
        tt.test = "true_triaxial".into();
        ([a, b], tt)
    }

    /// Power laws recovered: genesis ∝ balls^1.5, test ∝ L/Dmin⁴, the campaign from both.
    #[test]
    fn projection_recovers_power_laws() {
        let (ucs, tt) = power_law_lines();
        let p = project(&ucs, &tt, 1.0).unwrap();
        assert!((p.genesis_exponent - 1.5).abs() < 1e-12);
        let s = PAPER_RESOLUTION / 30.0;
        assert!((p.balls - 8000.0 * s.powi(3)).abs() < 1e-6);
        assert!((p.ucs_test_cpu_s - 16.0 * s.powi(4)).abs() < 1e-9);
        assert!((p.tt_test_cpu_s - 3.0 * p.ucs_test_cpu_s).abs() < 1e-9);
        let g = 2.0 * (p.balls / 1000.0).powf(1.5);
        assert!((p.campaign_cpu_s - (g + 29.0 * p.tt_test_cpu_s)).abs() < 1e-6 * g);
        // A mix of states 0.8× the timed one, step for step: 0.8× the tests' time.
        let q = project(&ucs, &tt, 0.8).unwrap();
        assert!((q.campaign_cpu_s - (g + 0.8 * 29.0 * p.tt_test_cpu_s)).abs() < 1e-6 * g);
    }

    /// A test measured where the projection points: the report checks it line by line, and
    /// says so instead of "projected, not measured".
    #[test]
    fn measured_test_checks_the_projection() {
        let (ucs, tt) = power_law_lines();
        let p = project_to(&ucs, &tt, 60.0, 1.0).unwrap();
        assert!((p.balls - 64_000.0).abs() < 1e-6 && p.resolution == 60.0);
        assert!((p.tt_test_cpu_s - 3.0 * 16.0 * 16.0).abs() < 1e-9);
        // Measured: as many balls, genesis 2× and test 1.5× the projection.
        let mut m = line(60.0, 64_000, 2.0 * p.genesis_cpu_s, 1.5 * p.tt_test_cpu_s);
        m.test = "true_triaxial".into();
        let text = check_text(&m, &p);
        assert!(text.contains("1.00×") && text.contains("2.00×") && text.contains("1.50×"));
        // Its UCS test on the same sample: no genesis of its own, 1.25× the projection.
        let mut u = line(60.0, 64_000, 0.0, 1.25 * p.ucs_test_cpu_s);
        u.test = "ucs".into();
        // The campaign at a low resolution: the timed state a, the slice's second b, two more.
        let (a, b) = (timed_state(), slice_state());
        let specs = [a, b, TestSpec::Ucs, TestSpec::triaxial_mpa(1.0)];
        let with_steps = |l: &TtsLine, steps: u64, prep: u64| TtsLine {
            steps,
            preparation_steps: prep,
            ..l.clone()
        };
        let mix = CampaignSlice {
            tests: [100, 50, 80, 30]
                .iter()
                .map(|&n| with_steps(&tt, n, 10))
                .collect(),
            specs: specs.to_vec(),
            wall_s: 1.0,
            cpu_s: 2.0,
            threads: 2,
        };
        assert!((mix.mix_factor(&a).unwrap() - 300.0 / 4.0 / 110.0).abs() < 1e-12);
        assert_eq!(mix.steps_of(&TestSpec::Brazilian), None);
        let report = |measured, measured_ucs| {
            render(&PerfReport {
                command: "cmd".into(),
                wall_s: 1.0,
                bench_lines: &[],
                ucs: &ucs,
                tt: &tt,
                projection: project(&ucs, &tt, 1.0),
                yade: None,
                same_size: None,
                schedule: None,
                bytes_per_ball: None,
                measured,
                measured_ucs,
                mix: &mix,
                genesis: Some(
                    "goal: 12100 balls in <= 15 s: 12017 balls in 13 s wall (25 s CPU), met\n",
                ),
            })
        };
        // The slice at the high resolution: a and b at twice their steps, 1 s CPU per step,
        // both cores busy.
        let mut m2 = with_steps(&m, 100, 20);
        m2.genesis_cpu_s = 0.0;
        m2.genesis_wall_s = 0.0;
        let slice = CampaignSlice {
            tests: vec![with_steps(&m, 200, 20), m2],
            specs: vec![a, b],
            wall_s: 170.0,
            cpu_s: 340.0,
            threads: 2,
        };
        let e = estimate_campaign(&slice, &mix).unwrap();
        assert!((e.step_scale - 2.0).abs() < 1e-12 && (e.steps - 600.0).abs() < 1e-9);
        let c = m.genesis_cpu_s + 600.0;
        assert!((e.cpu_s - c).abs() < 1e-9 * c);
        let w = m.genesis_wall_s + 300.0;
        assert!((e.wall_s - w).abs() < 1e-9 * w);
        assert!((e.copies_cpu_s - (m.genesis_cpu_s + 29.0 * 220.0)).abs() < 1e-9 * c);
        // A state the mix did not run: no estimate.
        let mut other = slice.clone();
        other.specs[1] = TestSpec::Brazilian;
        assert!(estimate_campaign(&other, &mix).is_none());
        let with = report(Some((&slice, Some(p.clone()), Some(e))), Some(&u));
        assert!(with.contains("| true_triaxial | 60 | 64000 |"), "{with}");
        assert!(with.contains("| ucs | 60 | 64000 |"), "{with}");
        assert!(with.contains("Checked by the first true-triaxial test measured at L/Dmin 60"));
        assert!(with.contains("On the same sample, the UCS test"), "{with}");
        assert!(
            with.contains("## Genesis (`rockfit bench --genesis`)")
                && with.contains("```\ngoal: 12100 balls in <= 15 s: 12017 balls in 13 s wall (25 s CPU), met\n```"),
            "{with}"
        );
        assert!(
            with.contains("the mean test 0.682× the timed state's steps"),
            "{with}"
        );
        assert!(ucs_check_text(&u, &p).contains("1.25×"));
        assert!(
            with.contains(&format!("with the genesis: **{} CPU**", h(c))),
            "{with}"
        );
        assert!(with.contains(&format!("CPU per wall second: **{}**", h(w))));
        assert!(!with.contains("Projected, not measured"));
        let without = report(None, None);
        assert!(without.contains("Projected, not measured"));
        assert!(!without.contains("| true_triaxial | 60 |"));
    }

    #[test]
    fn schedule_verdict_is_on_the_seed_means() {
        let row = |c: f64, f: f64, h: f64, cs: u64, fs: u64| ScheduleRow {
            test: "ucs".into(),
            seed: 1,
            constant_steps: cs,
            constant_peak_mpa: c,
            constant_cpu_s: 1.0,
            constant_e_gpa: 1.0,
            constant_nu: 0.25,
            fast_steps: fs,
            fast_peak_mpa: f,
            fast_cpu_s: 1.0,
            fast_e_gpa: 1.0 + 0.01 * f64::from(cs == 200),
            fast_nu: 0.26,
            half_steps: 2 * fs,
            half_peak_mpa: h,
        };
        // Means: constant 10, schedule 10.5, half 10.29; steps 300 / 100.
        let rows = [
            row(9.0, 10.0, 10.3, 200, 50),
            row(11.0, 11.0, 10.28, 400, 150),
        ];
        let (steps, d_fast, d_half) = schedule_verdict(&rows).unwrap();
        assert!((steps - 3.0).abs() < 1e-12);
        assert!((d_fast - 0.05).abs() < 1e-12);
        assert!((d_half - (10.29 - 10.5) / 10.5).abs() < 1e-12);
        let (d_e, d_nu) = schedule_elastic_change(&rows).unwrap();
        assert!((d_e - 0.005).abs() < 1e-12 && (d_nu - 0.01).abs() < 1e-12);
        let two = RateSchedule {
            fast: 4.0,
            mid: 1.0,
        };
        let lines = schedule_lines(&rows, two);
        assert!(lines.last().unwrap().contains("quasi-static check: FAILED"));
        assert!(
            lines[0].contains("×4 steps=") && !lines[0].contains("middle"),
            "{}",
            lines[0]
        );
        // The three-stage schedule names its middle stage and the flags that run it.
        let three = RateSchedule {
            fast: 4.0,
            mid: 2.0,
        };
        assert!(schedule_lines(&rows, three)[0].contains("×4, middle ×2 steps="));
        assert_eq!(three.flags(), "--fast-elastic 4 --mid-rate 2");
        assert_eq!(two.flags(), "--fast-elastic 4");
        // A middle stage asked faster than the fast one runs at the fast one's rate.
        assert_eq!(
            RateSchedule::of(2.0, 4.0),
            RateSchedule {
                fast: 2.0,
                mid: 2.0
            }
        );
        assert_eq!(RateSchedule::of(4.0, 4.0).label(), "×4, middle ×4");
    }

    #[test]
    fn parses_yade_ucs_line() {
        let y = parse_yade_ucs(
            "noise\nYADE_UCS bodies=7127 steps=77000 wall_s=835.10 peak_mpa=6.390 strain_at_stop=0.01440 dt=1e-7\n",
        )
        .unwrap();
        assert_eq!((y.bodies, y.steps), (7127, 77000));
        assert!((y.wall_s - 835.1).abs() < 1e-9 && (y.peak_mpa - 6.39).abs() < 1e-12);
        assert!(parse_yade_ucs("YADE_UCS bodies=x").is_none());
    }

    /// The process's CPU clock moves with work done (the /proc/self/stat fields are parsed).
    #[test]
    fn process_cpu_time_grows() {
        let Some(a) = process_cpu_s() else { return };
        let t = Instant::now();
        let mut x = 0u64;
        while process_cpu_s().unwrap() < a + 0.03 {
            x = x.wrapping_add(std::hint::black_box(1));
            assert!(t.elapsed().as_secs_f64() < 30.0, "CPU time did not advance");
        }
        assert!(x > 0);
    }
}

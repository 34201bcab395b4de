//! True-triaxial campaigns: schedules of (σ3, σ2) states run as independent, checkpointed
//! virtual tests in parallel, written as a strengths table, fitted with every criterion and
//! studied for stability, reported against the paper; plus the paper's parameter studies.
//!
//! API: [`run_pipeline`] (campaign → strengths.csv → fit → stability → report),
//! [`posterior::run_and_report`] (the same on a posterior's base point, plus bands over its
//! draws) and [`sweeps::run_study`] (one parameter study → results.csv, plots, README).

pub mod campaign;
pub mod command;
pub mod plot;
pub mod posterior;
pub mod reach;
pub mod report;
pub mod runner;
pub mod schedule;
pub mod slurm;
pub mod sweeps;

/// Where `calibrate` writes the GAA calibration: the campaign's default parameters (command)
/// and its array tasks' (slurm).
pub const CALIBRATED_PARAMS: &str = "reports/calibration/gaa/params.json";

/// The files a campaign, study or reach writes at the top of its `--out` (checked before it
/// starts; records and logs below are checked as they are written).
pub const REPORT_FILES: &[&str] = &[
    "README.md",
    "campaign.json",
    "strengths.csv",
    "study.json",
    "results.csv",
    "reach.json",
    "tasks.json",
    "posterior_bands.csv",
    "posterior/summary.json",
];

pub use campaign::{run_campaign, strengths_csv, CampaignOptions, CampaignResult, StateResult};
pub use runner::{run_jobs, Job, RunCounts, RunnerOptions, Stats, TestRecord};
pub use schedule::{Schedule, State, StressUnit};

use std::path::Path;
use std::time::Instant;

use anyhow::Result;

use crate::criteria::{fit_all, FitOptions, ReadOptions, StressTable};
use crate::params::MicroParams;
use crate::stability::report::write_fit_report_with_stability;
use crate::stability::{self, StudyOptions};

/// What to do after the tests.
#[derive(Clone, Debug)]
pub struct PipelineOptions {
    pub fit: FitOptions,
    /// None: skip the stability studies.
    pub stability: Option<StudyOptions>,
    /// Commands that reproduce the run (written into the report).
    pub commands: Vec<String>,
    /// Where the params came from (for the report).
    pub params_source: String,
    pub threads: usize,
}

/// What the pipeline produced.
pub struct PipelineOutput {
    /// As reported: a rerun that computed nothing carries the computing run's counts.
    pub result: CampaignResult,
    /// What this run itself computed and reused.
    pub run_counts: RunCounts,
    pub table: StressTable,
    pub fits: crate::criteria::FitSet,
    pub stability: Option<crate::stability::StabilityReport>,
    pub timing: report::Timing,
}

/// Load average line of /proc/loadavg (first three fields), or "n/a".
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|| "n/a".into())
}

/// Timing, counts and commands of the report already in `out` (None without one).
fn previous_run(out: &Path) -> Option<(report::Timing, RunCounts, Vec<String>)> {
    let v: serde_json::Value = crate::io::read_json(&out.join("campaign.json")).ok()?;
    Some((
        serde_json::from_value(v.get("timing")?.clone()).ok()?,
        serde_json::from_value(v.get("counts")?.clone()).ok()?,
        serde_json::from_value(v.get("commands")?.clone()).ok()?,
    ))
}

/// Run the campaign, write `<out>/strengths.csv`, read it back as `rockfit fit` would, fit
/// every criterion, run the stability studies, and write the criterion report to
/// `<out>/criteria/` and the campaign report to `<out>/README.md`.
pub fn run_pipeline(
    params: &MicroParams,
    schedule: &Schedule,
    copts: &CampaignOptions,
    popts: &PipelineOptions,
    out: &Path,
) -> Result<PipelineOutput> {
    run_pipeline_with(
        params,
        schedule,
        copts,
        popts,
        out,
        None,
        Earlier::default(),
    )
}

/// A section of the campaign README written from the point campaign's result (placed
/// after the strengths).
pub type Section<'a> = &'a dyn Fn(&CampaignResult) -> String;

/// What the same command ran before the point campaign (`campaign --posterior`'s draws):
/// its wall time counts in the report's, and its computed tests make the run a new one.
#[derive(Clone, Copy, Debug, Default)]
pub struct Earlier {
    pub wall_s: f64,
    pub computed: usize,
    pub reused: usize,
}

/// As [`run_pipeline`], with `section` in the README after the strengths (the posterior
/// bands of `campaign --posterior`).
pub fn run_pipeline_with(
    params: &MicroParams,
    schedule: &Schedule,
    copts: &CampaignOptions,
    popts: &PipelineOptions,
    out: &Path,
    section: Option<Section>,
    earlier: Earlier,
) -> Result<PipelineOutput> {
    let load_start = load_average();
    let now = Instant::now();
    let t0 = now
        .checked_sub(std::time::Duration::from_secs_f64(earlier.wall_s))
        .unwrap_or(now);
    let result = run_campaign(params, schedule, copts)?;
    let tests_s = t0.elapsed().as_secs_f64();
    let csv = out.join("strengths.csv");
    let comments = vec![
        format!(
            "rockfit campaign {}: {} states x {} seeds, L/Dmin = {}, {} mm cube",
            schedule.name,
            result.states.len(),
            result.seeds.len(),
            result.resolution,
            result.side_m * 1e3
        ),
        format!("micro-parameters: {}", popts.params_source),
        "sigma1_mpa = seed mean of the wall-method peak; stresses MPa, compression positive".into(),
    ];
    campaign::write_strengths(&csv, &result, &comments)?;
    // Read back exactly as `rockfit fit` does, so the report is of the file on disk.
    let table = StressTable::read_csv(&csv, &ReadOptions::default())?;
    let t1 = Instant::now();
    let fits = fit_all(&table, &popts.fit);
    let fit_s = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    let stability = popts.stability.as_ref().map(|o| stability::run(&table, o));
    let stability_s = t2.elapsed().as_secs_f64();
    let mut timing = report::Timing {
        tests_s,
        fit_s,
        stability_s,
        total_s: t0.elapsed().as_secs_f64(),
        threads: popts.threads,
        load_start,
        load_end: load_average(),
    };
    let run_counts = result.counts;
    let mut result = result;
    // the report counts every test the command ran, the earlier ones too
    result.counts.computed += earlier.computed;
    result.counts.reused += earlier.reused;
    let mut commands = popts.commands.clone();
    // A rerun that computed nothing reports the run that computed the results (its timing,
    // counts and command), so the report changes only when the results do; its own time
    // goes to stderr.
    if result.counts.computed == 0 {
        if let Some((t, c, cmd)) = previous_run(out) {
            eprintln!(
                "every test came from {}: the report keeps the timing of the run that computed them ({:.0} s); this run took {:.1} s",
                out.join("runs").display(),
                t.total_s,
                timing.total_s
            );
            timing = t;
            result.counts = c;
            commands = cmd;
        }
    }
    let command = commands.first().map_or("", String::as_str);
    write_fit_report_with_stability(
        &out.join("criteria"),
        &schedule.name,
        &table,
        &fits,
        stability.as_ref(),
        &crate::io::report_header(command, timing.total_s),
    )?;
    let posterior_md = section.map_or(String::new(), |f| f(&result));
    report::write_campaign_report(
        out,
        &report::ReportInputs {
            result: &result,
            table: &table,
            fits: &fits,
            stability: stability.as_ref(),
            params_source: &popts.params_source,
            params,
            commands: &commands,
            timing: &timing,
            criteria_dir: "criteria",
            posterior_md: &posterior_md,
        },
    )?;
    Ok(PipelineOutput {
        result,
        run_counts,
        table,
        fits,
        stability,
        timing,
    })
}

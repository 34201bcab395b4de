//! The campaign report: strengths table, σ2 effect, RMSE of every criterion in both modes
//! beside the paper's published values, limited-vs-full table, plots, crack stereonets, and
//! answers to the paper's questions, all worded from the fits and the numbers of
//! report/findings.rs.

pub mod findings;

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use serde::{Deserialize, Serialize};

use super::campaign::CampaignResult;
use super::plot::{chart_svg, Series};
use super::runner::Stats;
use super::schedule::State;
use crate::criteria::{format_params, CriterionKind, FitMode, FitSet, StressTable};
use crate::io::{write_atomic, write_json};
use crate::paper::{MODEL_BALLS as PAPER_BALLS, MODEL_UCS_MPA as PAPER_MODEL_UCS_MPA};
use crate::stability::StabilityReport;
use crate::virtual_lab::stereonet::{project, write_stereonet_svg};
pub use findings::{
    noise_floor, sigma2_effects, CrackFabric, Sigma2Effect, PAPER_LIMITED_MPA,
    PAPER_MAX_SIGMA2_GAIN_PCT, PAPER_PARAMS, PAPER_RMSE_MPA,
};
use findings::{paper_best, spearman};

/// What the run took and under which load.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Timing {
    pub tests_s: f64,
    pub fit_s: f64,
    pub stability_s: f64,
    pub total_s: f64,
    pub threads: usize,
    /// /proc/loadavg (1, 5, 15 min) at the start and at the end.
    pub load_start: String,
    pub load_end: String,
}

/// Everything the report is written from.
pub struct ReportInputs<'a> {
    pub result: &'a CampaignResult,
    pub table: &'a StressTable,
    pub fits: &'a FitSet,
    pub stability: Option<&'a StabilityReport>,
    /// "reports/calibration/gaa/params.json" or "paper Table 4 (…)".
    pub params_source: &'a str,
    pub params: &'a crate::params::MicroParams,
    /// The commands that reproduce the report.
    pub commands: &'a [String],
    pub timing: &'a Timing,
    /// Folder of the criteria report relative to the campaign report.
    pub criteria_dir: &'a str,
    /// A section after the strengths (`campaign --posterior`'s bands; empty: none).
    pub posterior_md: &'a str,
}

fn f3(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "–".into()
    }
}
fn f2(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "–".into()
    }
}

/// Mean ± sample std; the mean alone from one seed, whose scatter is not measured.
fn pm(s: &Stats) -> String {
    if s.n < 2 {
        return f3(s.mean);
    }
    format!("{} ± {}", f3(s.mean), f3(s.std))
}

/// A gain in % with its standard error, or alone where one seed leaves it unmeasured.
fn pm_pct(gain: f64, se: f64) -> String {
    if se.is_finite() {
        format!("{gain:.1} ± {se:.1} %")
    } else {
        format!("{gain:.1} %")
    }
}

const ONE_SEED: &str = "one seed per state measures no scatter; `--seeds 2` or more does";

fn is_mogi(k: CriterionKind) -> bool {
    matches!(
        k,
        CriterionKind::MogiLinear | CriterionKind::MogiPower | CriterionKind::ModifiedMogi
    )
}

/// Write the crack stereonets of the kept states; returns their fabric summaries.
pub fn write_stereonets(dir: &Path, res: &CampaignResult) -> Result<Vec<CrackFabric>> {
    let mut out = Vec::new();
    for st in &res.stereonet_states {
        let Some(sr) = res.states.iter().find(|s| {
            (s.state.sigma3_mpa - st.sigma3_mpa).abs() < 1e-6
                && (s.state.sigma2_mpa - st.sigma2_mpa).abs() < 1e-6
        }) else {
            continue;
        };
        let mut pts = Vec::new();
        let mut n2 = [0.0; 3];
        let (mut t, mut s) = (0, 0);
        for r in &sr.records {
            for c in &r.cracks {
                let n = c.n.map(|x| x as f64);
                let len2 = n.iter().map(|x| x * x).sum::<f64>();
                if len2 > 0.0 {
                    for k in 0..3 {
                        n2[k] += n[k] * n[k] / len2;
                    }
                }
                if c.tensile {
                    t += 1
                } else {
                    s += 1
                }
                if let Some(p) = project(n, c.tensile) {
                    pts.push(p);
                }
            }
        }
        let tot = (t + s).max(1) as f64;
        let file = format!("stereonets/{}.svg", st.label());
        write_stereonet_svg(
            &dir.join(&file),
            &pts,
            &format!(
                "σ3 = {} MPa, σ2 = {} MPa ({} seeds)",
                st.sigma3_mpa,
                st.sigma2_mpa,
                sr.records.len()
            ),
        )?;
        out.push(CrackFabric {
            state: *st,
            tensile: t,
            shear: s,
            n2: n2.map(|x| x / tot),
            file,
        });
    }
    Ok(out)
}

/// σ1 against σ2 per σ3 level (the paper's Fig. 19) and the σ2 gain plot.
fn write_plots(dir: &Path, res: &CampaignResult, eff: &[Sigma2Effect]) -> Result<()> {
    let mut series = Vec::new();
    for e in eff {
        let pts = res
            .states
            .iter()
            .filter(|s| (s.state.sigma3_mpa - e.sigma3_mpa).abs() < 1e-6)
            .map(|s| (s.state.sigma2_mpa, s.sigma1_mpa.mean, s.sigma1_mpa.std))
            .collect();
        series.push(Series {
            label: format!("σ3 = {} MPa", e.sigma3_mpa),
            points: pts,
            line: true,
            light: false,
        });
    }
    let svg = chart_svg(
        &format!("{}: peak σ1 against σ2 (mean ± std over seeds)", res.name),
        "σ2 (MPa)",
        "σ1 at peak (MPa)",
        &series,
        None,
    )?;
    write_atomic(&dir.join("strengths.svg"), svg.as_bytes())?;
    let series: Vec<Series> = eff
        .iter()
        .map(|e| Series {
            label: format!("σ3 = {} MPa", e.sigma3_mpa),
            points: e
                .gains
                .iter()
                .map(|g| {
                    (
                        g.0 - e.base_sigma2_mpa,
                        g.1,
                        if g.2.is_finite() { g.2 } else { 0.0 },
                    )
                })
                .collect(),
            line: true,
            light: false,
        })
        .collect();
    let svg = chart_svg(
        "strength gain from σ2 over σ2 = σ3 (± standard error)",
        "σ2 − σ3 (MPa)",
        "gain in σ1 (%)",
        &series,
        None,
    )?;
    write_atomic(&dir.join("sigma2_effect.svg"), svg.as_bytes())?;
    Ok(())
}

#[derive(Serialize)]
struct Summary<'a> {
    name: &'a str,
    params_source: &'a str,
    params: &'a crate::params::MicroParams,
    resolution: f64,
    seeds: &'a [u64],
    balls_per_sample: &'a [usize],
    ucs: &'a Option<super::campaign::UcsUsed>,
    counts: super::runner::RunCounts,
    timing: &'a Timing,
    states: Vec<StateSummary>,
    sigma2_effect: &'a [Sigma2Effect],
    crack_fabric: &'a [CrackFabric],
    failures: &'a [String],
    commands: &'a [String],
}

#[derive(Serialize)]
struct StateSummary {
    state: State,
    sigma1_mpa: Stats,
    sphere_sigma1_mpa: Stats,
    per_seed_sigma1_mpa: Vec<f64>,
}

/// Write README.md, campaign.json, strengths.svg, sigma2_effect.svg and the stereonets.
pub fn write_campaign_report(dir: &Path, inp: &ReportInputs) -> Result<()> {
    let res = inp.result;
    let eff = sigma2_effects(&res.states);
    write_plots(dir, res, &eff)?;
    let fabric = write_stereonets(dir, res)?;
    write_json(
        &dir.join("campaign.json"),
        &Summary {
            name: &res.name,
            params_source: inp.params_source,
            params: inp.params,
            resolution: res.resolution,
            seeds: &res.seeds,
            balls_per_sample: &res.balls_per_sample,
            ucs: &res.ucs,
            counts: res.counts,
            timing: inp.timing,
            states: res
                .states
                .iter()
                .map(|s| StateSummary {
                    state: s.state,
                    sigma1_mpa: s.sigma1_mpa,
                    sphere_sigma1_mpa: s.sphere_sigma1_mpa,
                    per_seed_sigma1_mpa: s.records.iter().map(|r| r.peak_mpa).collect(),
                })
                .collect(),
            sigma2_effect: &eff,
            crack_fabric: &fabric,
            failures: &res.failures,
            commands: inp.commands,
        },
    )?;
    let md = markdown(inp, &eff, &fabric);
    write_atomic(&dir.join("README.md"), md.as_bytes())
}

/// What every section of the campaign README reads.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    inp: &'a ReportInputs<'a>,
    eff: &'a [Sigma2Effect],
    fabric: &'a [CrackFabric],
    res: &'a CampaignResult,
    fits: &'a FitSet,
    cd: &'a str,
    d: FitMode,
    p: FitMode,
    n_tests: usize,
    balls: Stats,
    /// RMS seed std per test and the noise floor of a state mean (see `noise_floor`).
    scatter: f64,
    noise: f64,
    /// The level with the largest σ2 gain.
    best: Option<&'a Sigma2Effect>,
}

/// The campaign README: the header (command, wall time), then one function per section.
fn markdown(inp: &ReportInputs, eff: &[Sigma2Effect], fabric: &[CrackFabric]) -> String {
    let res = inp.result;
    let (scatter, noise) = noise_floor(&res.states);
    let c = Ctx {
        inp,
        eff,
        fabric,
        res,
        fits: inp.fits,
        cd: inp.criteria_dir,
        d: FitMode::Direct,
        p: FitMode::Paper,
        n_tests: res.states.len() * res.seeds.len(),
        balls: Stats::of(
            &res.balls_per_sample
                .iter()
                .map(|&b| b as f64)
                .collect::<Vec<_>>(),
        ),
        scatter,
        noise,
        best: eff
            .iter()
            .max_by(|a, b| a.max_gain_pct.total_cmp(&b.max_gain_pct)),
    };
    [
        crate::io::report_header(&inp.commands.join(" && "), inp.timing.total_s),
        intro_md(&c),
        strengths_md(&c),
        inp.posterior_md.to_string(),
        sigma2_md(&c),
        rmse_md(&c),
        limited_md(&c),
        cracks_md(&c),
        questions_md(&c),
        differences_md(&c),
    ]
    .concat()
}

/// Title, the run (states, seeds, resolution, micro-parameters), its timing, failed tests and files.
fn intro_md(c: &Ctx) -> String {
    let Ctx {
        inp,
        res,
        cd,
        n_tests,
        balls,
        ..
    } = *c;
    let mut s = String::new();
    let _ = writeln!(s, "# True-triaxial campaign: {}\n", res.name);
    let _ = writeln!(
        s,
        "{} stress states × {} seeds = {} virtual true-triaxial tests on a {} mm cube at L/Dmin = {} \
         (≈ {:.0} balls per sample; the paper: L/Dmin = 59.3, {} balls). Micro-parameters: {}.\n",
        res.states.len(),
        res.seeds.len(),
        n_tests,
        res.side_m * 1e3,
        res.resolution,
        balls.mean,
        PAPER_BALLS,
        inp.params_source
    );
    if let Some(u) = &res.ucs {
        let _ = writeln!(
            s,
            "Stresses of the schedule are fractions of the UCS = {:.3} MPa ({}).\n",
            u.ucs_mpa, u.source
        );
    }
    let t = inp.timing;
    let _ = writeln!(
        s,
        "Measured: {:.0} s in all ({:.0} s of tests — {} computed, {} from the checkpoint —, {:.1} s fitting, \
         {:.1} s stability) on {} threads; load average {} at the start and {} at the end \
         (a shared 2-core machine, so times are noisy). Scale to the paper's resolution with `--resolution 59.26`.\n",
        t.total_s, t.tests_s, res.counts.computed, res.counts.reused, t.fit_s, t.stability_s,
        t.threads, t.load_start, t.load_end
    );
    if !res.failures.is_empty() {
        let _ = writeln!(s, "**{} of {} tests failed** and were left out of their state's mean (a rerun retries them; the full \
            messages are in `campaign.json`):\n", res.failures.len(), n_tests);
        for f in &res.failures {
            let label = f.split(':').next().unwrap_or(f);
            let why = if f.contains("the specimen failed under the confining stresses") {
                "the specimen failed under the confining stresses, before the axial stage (it flowed out between \
                 the σ3 walls or most of its bonds broke): this state lies beyond the model's strength on the \
                 σ1 = σ2 path, so the strength at this σ3 is below σ1 = σ2"
            } else if f.contains("raising σ1 = σ2") {
                "the servo walls did not settle while σ1 = σ2 was raised to σ2, within the step budget"
            } else if f.contains("hydrostatic") {
                "the hydrostatic stage to σ3 did not settle"
            } else {
                "see campaign.json"
            };
            let _ = writeln!(s, "- `{label}`: {why}");
        }
        for d in &res.dropped {
            let _ = writeln!(
                s,
                "- state σ3 = {}, σ2 = {} MPa dropped from the table: every seed failed",
                d.sigma3_mpa, d.sigma2_mpa
            );
        }
        s.push('\n');
    }
    let _ = writeln!(s, "Files: `strengths.csv` (read directly by `rockfit fit` and `rockfit stability`), `campaign.json` \
        (per-seed peaks, σ2 effect, crack fabric, timing), `{cd}/` (the criterion report: fits.json, plots, RMSE maps, \
        stability.json), `stereonets/`, `runs/` (the checkpoint, not committed).\n");

    s
}

/// Strength per state with its seed scatter (the paper's Fig. 19) and the noise floor.
fn strengths_md(c: &Ctx) -> String {
    let Ctx {
        res,
        scatter,
        noise,
        ..
    } = *c;
    let mut s = String::new();
    let _ = writeln!(s, "## Strengths (paper Fig. 19)\n");
    let _ = if res.seeds.len() < 2 {
        writeln!(s, "σ1 is the wall-method peak ({ONE_SEED}).\n")
    } else {
        writeln!(
            s,
            "σ1 is the wall-method peak, mean ± sample std over seeds; cracks are seed means.\n"
        )
    };
    let _ = writeln!(s, "| σ3 (MPa) | σ2 (MPa) | σ1 (MPa) | min–max | σ1 sphere | E (GPa) | tensile / shear cracks at peak | at end |");
    let _ = writeln!(s, "|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &res.states {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {}–{} | {} | {} | {:.0} / {:.0} | {:.0} / {:.0} |",
            r.state.sigma3_mpa,
            r.state.sigma2_mpa,
            pm(&r.sigma1_mpa),
            f2(r.sigma1_mpa.min),
            f2(r.sigma1_mpa.max),
            f3(r.sphere_sigma1_mpa.mean),
            f2(r.young_modulus_gpa.mean),
            r.cracks_tension_at_peak.mean,
            r.cracks_shear_at_peak.mean,
            r.cracks_tension_total.mean,
            r.cracks_shear_total.mean
        );
    }
    let _ = writeln!(s, "\n![σ1 against σ2](strengths.svg)\n");
    if res.seeds.len() < 2 {
        let _ = writeln!(
            s,
            "Seed-to-seed scatter of σ1, and the noise floor below which differences between criteria's RMSE are not meaningful: not measured ({ONE_SEED}).\n"
        );
        return s;
    }
    let _ = writeln!(
        s,
        "Seed-to-seed scatter of σ1: RMS std {:.3} MPa per state. Every state of a seed uses the same packing, so part of \
         that scatter is a per-seed offset common to all states, which shifts the whole envelope rather than its shape; \
         without it, the standard error of a state mean — the noise floor below which differences between criteria's \
         RMSE are not meaningful — is {:.3} MPa.\n",
        scatter, noise
    );

    s
}

/// How σ2 raises the strength at each σ3, against the paper's largest gain.
fn sigma2_md(c: &Ctx) -> String {
    let Ctx { eff, best, .. } = *c;
    let mut s = String::new();
    let _ = writeln!(s, "## σ2 effect\n");
    let _ = writeln!(
        s,
        "Gain of σ1 over the state σ2 = σ3 at the same σ3 (± standard error of the difference).\n"
    );
    let _ = writeln!(s, "| σ3 (MPa) | σ1 at σ2 = σ3 | largest gain | at σ2 (MPa) | gains along σ2 (%) | falls after the maximum |");
    let _ = writeln!(s, "|---:|---:|---:|---:|---|---|");
    for e in eff {
        let g: Vec<String> = e
            .gains
            .iter()
            .skip(1)
            .map(|g| format!("{:.1}", g.1))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            e.sigma3_mpa,
            f3(e.base_sigma1_mpa),
            pm_pct(e.max_gain_pct, e.max_gain_pm_pct),
            e.sigma2_at_max_mpa,
            g.join(", "),
            if !e.max_gain_pm_pct.is_finite() {
                "not tested (one seed)"
            } else if e.falls_after_max {
                "yes"
            } else {
                "no"
            }
        );
    }
    if let Some(b) = best {
        let cmp = if (b.max_gain_pct - PAPER_MAX_SIGMA2_GAIN_PCT).abs()
            <= 2.0 * b.max_gain_pm_pct.max(2.5)
        {
            "about the same as"
        } else if b.max_gain_pct > PAPER_MAX_SIGMA2_GAIN_PCT {
            "larger than"
        } else {
            "smaller than"
        };
        let n_fall = eff.iter().filter(|e| e.falls_after_max).count();
        let falls = if b.max_gain_pm_pct.is_finite() {
            format!("At {n_fall} of {} σ3 levels σ1 falls again beyond its maximum (by more than twice the standard error).", eff.len())
        } else {
            format!("Whether σ1 falls again beyond its maximum is not tested ({ONE_SEED}).")
        };
        let _ = writeln!(
            s,
            "\nThe largest σ2 gain is {} (σ3 = {} MPa, σ2 = {} MPa), {cmp} the paper's up to {} %. {falls}\n",
            pm_pct(b.max_gain_pct, b.max_gain_pm_pct), b.sigma3_mpa, b.sigma2_at_max_mpa,
            PAPER_MAX_SIGMA2_GAIN_PCT
        );
    }
    let _ = writeln!(s, "![σ2 effect](sigma2_effect.svg)\n");

    s
}

/// Every criterion's σ1 RMSE in both modes beside the paper's published values.
fn rmse_md(c: &Ctx) -> String {
    let Ctx {
        inp,
        fits,
        cd,
        d,
        p,
        ..
    } = *c;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## Criteria: σ1 RMSE, ours against the paper's (Figs. 22–39)\n"
    );
    let _ = writeln!(s, "RMSE = √(Σ(σ1,pred − σ1,obs)²/n), MPa, on the {} seed-mean strengths. *paper mode*: the paper's \
        regressions and (c, φ) grid; *direct*: Nelder–Mead on the RMSE itself. Details, equations and plots: \
        [{cd}/README.md]({cd}/README.md).\n", inp.table.len());
    let _ = writeln!(s, "| criterion | ours, paper mode | ours, direct | paper's published | ours (direct) / paper | our parameters (direct) | paper's parameters |");
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---|---|");
    for k in CriterionKind::ALL {
        let (fp, fd) = (fits.get(k, p), fits.get(k, d));
        if fp.is_none() && fd.is_none() {
            continue;
        }
        let pub_ = PAPER_RMSE_MPA.iter().find(|x| x.0 == k).map(|x| x.1);
        let ours = fits.rmse(k, d);
        let _ = writeln!(
            s,
            "| [{}]({cd}/plots/{}.svg) | {} | {} | {} | {} | {} | {} |",
            k.label(),
            k.slug(),
            f3(fits.rmse(k, p)),
            f3(ours),
            pub_.map_or("–".into(), f3),
            pub_.map_or("–".into(), |v| f2(ours / v)),
            fd.map_or("–".into(), |f| format_params(&f.params)),
            PAPER_PARAMS.iter().find(|x| x.0 == k).map_or("–", |x| x.1)
        );
    }
    for f in &fits.failures {
        let _ = writeln!(s, "\nNot fitted: {f}");
    }
    let _ = writeln!(
        s,
        "\nRMSE landscapes: [modified Lade over (c, φ)]({cd}/maps/modified_lade_rmse_map.svg), \
        [modified Wiebols–Cook over (c, φ)]({cd}/maps/modified_wiebols_cook_rmse_map.svg), \
        [modified Mogi against β]({cd}/maps/modified_mogi_rmse_vs_beta.svg).\n"
    );

    s
}

/// The limited-data study beside the paper's.
fn limited_md(c: &Ctx) -> String {
    let Ctx {
        inp,
        fits,
        cd,
        d,
        p,
        ..
    } = *c;
    let mut s = String::new();
    if let Some(st) = inp.stability {
        let _ = writeln!(s, "## Limited against full data\n");
        let _ = writeln!(s, "Fitted on the lowest {} σ2 of each σ3 level ({} of {} points), predicted on all points (MPa). \
            Paper: 12 of 29 points.\n", st.options.limited_lowest, st.limited.rows.len(), st.n_points);
        let _ = writeln!(s, "| criterion | full fit (direct) | limited fit, paper mode | predict all, paper mode | limited fit, direct | predict all, direct | paper: limited fit | paper: predict all |");
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
        for k in CriterionKind::ALL {
            let lf = |m: FitMode| {
                st.limited
                    .fits
                    .iter()
                    .find(|f| f.criterion == k && f.mode == m)
            };
            if lf(d).is_none() && lf(p).is_none() {
                continue;
            }
            let pl = PAPER_LIMITED_MPA.iter().find(|x| x.0 == k);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                k.label(),
                f3(fits.rmse(k, d)),
                f3(lf(p).map_or(f64::NAN, |f| f.fit_rmse_mpa)),
                f3(lf(p).map_or(f64::NAN, |f| f.predict_rmse_mpa)),
                f3(lf(d).map_or(f64::NAN, |f| f.fit_rmse_mpa)),
                f3(lf(d).map_or(f64::NAN, |f| f.predict_rmse_mpa)),
                pl.map_or("–".into(), |x| f2(x.1)),
                pl.map_or("–".into(), |x| f2(x.2)),
            );
        }
        let _ = writeln!(
            s,
            "\nCross-validation, bootstrap intervals and the ranking by leave-one-out error: \
            [{cd}/README.md#stability]({cd}/README.md#stability).\n"
        );
    }

    s
}

/// Crack normals per stress state (the paper's Fig. 20).
fn cracks_md(c: &Ctx) -> String {
    let Ctx { fabric, .. } = *c;
    let mut s = String::new();
    if !fabric.is_empty() {
        let _ = writeln!(s, "## Crack normals (paper Fig. 20)\n");
        let _ = writeln!(s, "Equal-area lower-hemisphere nets about σ1 (z); x = σ3, y = σ2; every crack to the end of \
            the test, all seeds pooled. ⟨n²⟩ are the mean squared direction cosines (1/3 each when isotropic).\n");
        let _ = writeln!(s, "| σ3 (MPa) | σ2 (MPa) | net | tensile | shear | ⟨nx²⟩ (σ3) | ⟨ny²⟩ (σ2) | ⟨nz²⟩ (σ1) |");
        let _ = writeln!(s, "|---:|---:|---|---:|---:|---:|---:|---:|");
        for f in fabric {
            let _ = writeln!(
                s,
                "| {} | {} | [svg]({}) | {} | {} | {:.3} | {:.3} | {:.3} |",
                f.state.sigma3_mpa,
                f.state.sigma2_mpa,
                f.file,
                f.tensile,
                f.shear,
                f.n2[0],
                f.n2[1],
                f.n2[2]
            );
        }
        // How the fabric moves with σ2 − σ3 at each σ3.
        let mut lines = Vec::new();
        let mut s3s: Vec<f64> = fabric.iter().map(|f| f.state.sigma3_mpa).collect();
        s3s.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
        for l in s3s {
            let mut g: Vec<&CrackFabric> = fabric
                .iter()
                .filter(|f| (f.state.sigma3_mpa - l).abs() < 1e-6)
                .collect();
            g.sort_by(|a, b| a.state.sigma2_mpa.total_cmp(&b.state.sigma2_mpa));
            if g.len() < 2 {
                continue;
            }
            let (a, b) = (g[0], g[g.len() - 1]);
            let ra = a.n2[0] / a.n2[1].max(1e-12);
            let rb = b.n2[0] / b.n2[1].max(1e-12);
            let word = if rb > ra * 1.1 {
                "grows"
            } else if rb < ra / 1.1 {
                "shrinks"
            } else {
                "stays about the same"
            };
            lines.push(format!(
                "at σ3 = {l} MPa the ratio ⟨nx²⟩/⟨ny²⟩ {word} from {ra:.2} (σ2 = {}) to {rb:.2} (σ2 = {}), and the crack count goes from {} to {}",
                a.state.sigma2_mpa, b.state.sigma2_mpa, a.tensile + a.shear, b.tensile + b.shear
            ));
        }
        if !lines.is_empty() {
            let _ = writeln!(s, "\nAs σ2 rises above σ3, {}. A ratio above 1 means crack normals lean towards the σ3 axis, \
                i.e. cracks open against the least stress and strike parallel to the σ1–σ2 plane.\n", lines.join("; "));
        }
        let mut grid: Vec<&CrackFabric> = fabric.iter().collect();
        grid.sort_by(|a, b| {
            a.state
                .sigma3_mpa
                .total_cmp(&b.state.sigma3_mpa)
                .then(a.state.sigma2_mpa.total_cmp(&b.state.sigma2_mpa))
        });
        for f in grid {
            let _ = writeln!(
                s,
                "<img src=\"{}\" width=\"31%\" alt=\"σ3 = {}, σ2 = {}\">",
                f.file, f.state.sigma3_mpa, f.state.sigma2_mpa
            );
        }
        s.push('\n');
    }

    s
}

/// The paper's questions answered from the numbers above.
fn questions_md(c: &Ctx) -> String {
    let Ctx {
        inp,
        eff,
        fits,
        d,
        p,
        noise,
        ..
    } = *c;
    let mut s = String::new();
    let _ = writeln!(s, "## The paper's questions, answered with these numbers\n");
    let mut ranked: Vec<(CriterionKind, f64)> = CriterionKind::ALL
        .iter()
        .map(|&k| (k, fits.rmse(k, d)))
        .filter(|x| x.1.is_finite())
        .collect();
    ranked.sort_by(|a, b| a.1.total_cmp(&b.1));
    if ranked.len() >= 3 {
        let top: Vec<String> = ranked
            .iter()
            .take(3)
            .map(|(k, r)| format!("{} ({:.3} MPa)", k.label(), r))
            .collect();
        let worst = ranked.last().unwrap();
        let spread = ranked[2].1 - ranked[0].1;
        let resolved = if !noise.is_finite() {
            format!("whether the gap from the first to the third ({spread:.3} MPa) is beyond the seed noise is not known ({ONE_SEED})")
        } else if spread > 2.0 * noise {
            format!("the gap from the first to the third ({spread:.3} MPa) is more than twice the noise floor (2 × {noise:.3} MPa), so the order is resolved")
        } else {
            format!("the gap from the first to the third ({spread:.3} MPa) is within twice the noise floor (2 × {noise:.3} MPa), so their order is not resolved by this campaign")
        };
        let mut paper_sorted: Vec<(CriterionKind, f64)> = PAPER_RMSE_MPA.to_vec();
        paper_sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
        let paper_top: Vec<CriterionKind> = paper_sorted.iter().take(3).map(|x| x.0).collect();
        let overlap = ranked
            .iter()
            .take(3)
            .filter(|(k, _)| paper_top.contains(k))
            .count();
        let both: Vec<(f64, f64)> = PAPER_RMSE_MPA
            .iter()
            .filter_map(|&(k, v)| {
                let o = fits.rmse(k, d);
                o.is_finite().then_some((o, v))
            })
            .collect();
        let rho = spearman(
            &both.iter().map(|x| x.0).collect::<Vec<_>>(),
            &both.iter().map(|x| x.1).collect::<Vec<_>>(),
        );
        let paper_names: Vec<&str> = paper_top.iter().map(|k| k.label()).collect();
        let _ = writeln!(
            s,
            "1. **Which criteria fit best?** By direct-mode RMSE: {}; worst {} ({:.3} MPa); {}. The paper's best three were \
             {} ({:.3}–{:.3} MPa); {} of our best three are among them. \
             Rank correlation (Spearman) of our RMSE with the paper's over the {} criteria it published: {:.2} ({}).",
            top.join(", "),
            worst.0.label(),
            worst.1,
            resolved,
            paper_names.join(", "),
            paper_sorted[0].1,
            paper_sorted[2].1,
            overlap,
            both.len(),
            rho,
            if rho > 0.7 { "the orders largely agree" } else if rho > 0.3 { "partial agreement" } else { "the orders disagree" }
        );
    }
    // Q2: do MC and HB miss the σ2 effect?
    let tri = fits
        .rmse(CriterionKind::MohrCoulomb, d)
        .min(fits.rmse(CriterionKind::HoekBrown, d));
    let poly_k = [
        CriterionKind::ModifiedLade,
        CriterionKind::ModifiedWiebolsCook,
        CriterionKind::MogiLinear,
        CriterionKind::MogiPower,
        CriterionKind::ModifiedMogi,
    ];
    let (poly_kind, poly) = poly_k
        .iter()
        .map(|&k| (k, fits.rmse(k, d)))
        .filter(|x| x.1.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((CriterionKind::ModifiedLade, f64::NAN));
    // Within-level spread of σ1: what a σ3-only criterion cannot follow.
    let (levels, level_of) = inp.table.level_of_rows();
    let mut within = 0.0;
    for l in 0..levels.len() {
        let v: Vec<f64> = (0..inp.table.len())
            .filter(|&i| level_of[i] == l)
            .map(|i| inp.table.rows[i].sigma1_mpa)
            .collect();
        let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
        within += v.iter().map(|x| (x - m).powi(2)).sum::<f64>();
    }
    let within = (within / inp.table.len().max(1) as f64).sqrt();
    // Residual trend of MC with σ2 − σ3 (observed − predicted against σ2 − σ3).
    let slope = fits
        .get(CriterionKind::MohrCoulomb, d)
        .map_or(f64::NAN, |f| {
            let xs: Vec<f64> = inp
                .table
                .rows
                .iter()
                .map(|r| r.sigma2_mpa - r.sigma3_mpa)
                .collect();
            let ys: Vec<f64> = f.points.iter().map(|q| -q.residual_mpa).collect();
            crate::stats::slope(&xs, &ys).unwrap_or(f64::NAN)
        });
    let ratio = poly / tri;
    // The σ2 gain paired by seed cancels each packing's common offset, so it resolves a σ2
    // effect that the state-mean noise floor alone would hide.
    let paired = eff
        .iter()
        .filter(|e| {
            e.max_gain_pm_pct.is_finite()
                && e.max_gain_pct > 2.0 * e.max_gain_pm_pct
                && e.max_gain_pct > 0.0
        })
        .max_by(|a, b| a.max_gain_pct.total_cmp(&b.max_gain_pct));
    let sigma2_real = within > 2.0 * noise || paired.is_some();
    let miss = sigma2_real && ratio < 0.75;
    let paired_note = paired.map_or(String::new(), |e| {
        format!(
            " The seed-paired σ2 gain reaches {:.1} ± {:.1} % (σ3 = {} MPa), well beyond its uncertainty.",
            e.max_gain_pct, e.max_gain_pm_pct, e.sigma3_mpa
        )
    });
    let paper_tri = paper_best(&[CriterionKind::MohrCoulomb, CriterionKind::HoekBrown]);
    let paper_poly = paper_best(&poly_k);
    let _ = writeln!(
        s,
        "2. **Do Mohr–Coulomb and Hoek–Brown miss the σ2 effect?** {} Their best RMSE is {:.3} MPa against {:.3} MPa for \
         {} (ratio {:.2}; the paper: {:.3} / {:.3} = {:.2}). Within each σ3 level σ1 varies by {:.3} MPa RMS with σ2 — \
         a variation a σ3-only criterion cannot follow — against {}; the Mohr–Coulomb residual \
         (observed − predicted) rises by {:.3} MPa per MPa of σ2 − σ3.{}",
        if !noise.is_finite() && paired.is_none() {
            if ratio < 0.75 {
                "On the RMSE, yes; whether the σ2 effect is beyond the seed noise is not measured with one seed per state."
            } else {
                "Not on the RMSE; whether the σ2 effect is beyond the seed noise is not measured with one seed per state."
            }
        } else if miss {
            "Yes."
        } else if sigma2_real {
            "Partly: the σ2 effect is real here but the σ2-aware criteria do not gain much on them."
        } else {
            "Not measurably here: the σ2 effect is within the seed noise of this campaign."
        },
        tri,
        poly,
        poly_kind.label(),
        ratio,
        paper_poly,
        paper_tri,
        paper_poly / paper_tri,
        within,
        if noise.is_finite() {
            format!("a noise floor of {noise:.3} MPa")
        } else {
            format!("no noise floor ({ONE_SEED})")
        },
        slope,
        paired_note
    );
    // Q3: is Mogi the most stable under limited data?
    if let Some(st) = inp.stability {
        for m in [p, d] {
            let mut v: Vec<(CriterionKind, f64, f64)> = st
                .limited
                .fits
                .iter()
                .filter(|f| f.mode == m && f.predict_rmse_mpa.is_finite())
                .map(|f| (f.criterion, f.fit_rmse_mpa, f.predict_rmse_mpa))
                .collect();
            v.sort_by(|a, b| a.2.total_cmp(&b.2));
            if v.is_empty() {
                continue;
            }
            let listed: Vec<String> = v
                .iter()
                .take(4)
                .map(|x| format!("{} {:.3}", x.0.label(), x.2))
                .collect();
            let trio: Vec<String> = PAPER_LIMITED_MPA
                .iter()
                .filter_map(|&(k, _, _)| {
                    v.iter()
                        .find(|x| x.0 == k)
                        .map(|x| format!("{} {:.3}", k.label(), x.2))
                })
                .collect();
            let mogi_best = is_mogi(v[0].0);
            let trio_best = PAPER_LIMITED_MPA
                .iter()
                .filter_map(|&(k, _, _)| v.iter().find(|x| x.0 == k))
                .min_by(|a, b| a.2.total_cmp(&b.2))
                .map(|x| x.0);
            let _ = writeln!(
                s,
                "{}. **Is Mogi the most stable under limited data?** ({} mode.) Prediction RMSE on all points after fitting \
                 the lowest σ2: best {}. {}. Among the paper's three (Mogi, modified Lade, modified Wiebols–Cook; paper \
                 0.23 / 0.40 / 0.47): {} — {}.",
                if m == p { "3" } else { "4" },
                m.label(),
                listed.join(", "),
                if mogi_best {
                    "A Mogi form is the most stable, as in the paper"
                } else {
                    "A Mogi form is not the most stable here, unlike the paper"
                },
                trio.join(", "),
                match trio_best {
                    Some(k) if is_mogi(k) => "Mogi beats both, as in the paper",
                    Some(_) => "Mogi does not beat both, unlike the paper",
                    None => "not available",
                }
            );
        }
    }
    s
}

/// Where and why this result may differ from the paper's.
fn differences_md(c: &Ctx) -> String {
    let Ctx {
        res,
        balls,
        scatter,
        noise,
        best,
        ..
    } = *c;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\n### Where and why our result may differ from the paper's\n"
    );
    let base = res
        .states
        .iter()
        .find(|r| r.state.sigma3_mpa.abs() < 1e-9 && r.state.sigma2_mpa.abs() < 1e-9);
    if let Some(b) = base {
        let _ = writeln!(
            s,
            "- Our unconfined strength (σ3 = σ2 = 0) is {} MPa against the paper model's {PAPER_MODEL_UCS_MPA} MPa ({:+.0} %): {}.",
            pm(&b.sigma1_mpa),
            100.0 * (b.sigma1_mpa.mean / PAPER_MODEL_UCS_MPA - 1.0),
            if (b.sigma1_mpa.mean / PAPER_MODEL_UCS_MPA - 1.0).abs() < 0.1 {
                "the same rock to within 10 %"
            } else {
                "a different model rock, so absolute RMSE values are not comparable one to one (compare ratios)"
            }
        );
    }
    let _ = if res.seeds.len() < 2 {
        writeln!(
            s,
            "- Resolution: L/Dmin = {} with ≈ {:.0} balls against the paper's 59.3 and {} balls. Like the paper, this \
             campaign ran one sample per state, so its RMSE, like the paper's best ({:.3} MPa), includes that sample's \
             noise ({ONE_SEED}).",
            res.resolution, balls.mean, PAPER_BALLS, paper_best(&CriterionKind::ALL)
        )
    } else {
        writeln!(
            s,
            "- Resolution: L/Dmin = {} with ≈ {:.0} balls against the paper's 59.3 and {} balls. Coarse samples have more \
             seed scatter (here {:.3} MPa RMS std per test) than the paper's best RMSE ({:.3} MPa); the paper ran one sample \
             per state, so its RMSE includes that sample's noise, while ours fits seed means (noise floor {:.3} MPa).",
            res.resolution, balls.mean, PAPER_BALLS, scatter, paper_best(&CriterionKind::ALL), noise
        )
    };
    if let Some(b) = best {
        let _ = writeln!(
            s,
            "- The σ2 effect sets how much the σ2-aware criteria can gain: ours peaks at {:.1} % against the paper's {} %.",
            b.max_gain_pct, PAPER_MAX_SIGMA2_GAIN_PCT
        );
    }
    let _ = writeln!(
        s,
        "- Fitting: our *paper mode* follows the paper's procedures; *direct* minimises the RMSE itself, so direct RMSE ≤ paper \
         mode by construction. The paper's 29 points are only in its figures, so its RMSE cannot be recomputed on its data."
    );
    s
}

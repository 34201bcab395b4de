//! `campaign --posterior`: the schedule's states run on a thinned set of posterior draws
//! (each draw is the posterior's base point with that draw's knob values), giving each
//! state's σ1 a band and each criterion's parameters and ranking a spread over the draws.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;

use super::campaign::{run_campaign, CampaignOptions, CampaignResult};
use super::runner::RunCounts;
use super::schedule::{Schedule, State};
use crate::calibrate::knob::Knob;
use crate::criteria::{fit_all, CriterionKind, FitMode, FitOptions, FitSet, StressTable};
use crate::io::{write_atomic, write_json};
use crate::params::MicroParams;

/// Draws a campaign runs when `--posterior-draws` is not given.
pub const DEFAULT_DRAWS: usize = 8;
/// At most this many draws: each is a whole campaign.
pub const MAX_DRAWS: usize = 32;
/// RMSEs closer than this (MPa) tie for first place and share the draw.
const TIE_MPA: f64 = 1e-6;

/// One thinned posterior draw and the micro-parameters it stands for.
#[derive(Clone, Debug, Serialize)]
pub struct Draw {
    /// The `draw` column of samples.csv (names the draw's checkpoint folder).
    pub id: u64,
    /// Line of samples.csv.
    pub line: usize,
    /// Knob values in the knobs' units, in the order of [`PosteriorDraws::knobs`].
    pub values: Vec<f64>,
    #[serde(skip)]
    pub params: MicroParams,
}

/// What a posterior folder gives a campaign.
#[derive(Clone, Debug)]
pub struct PosteriorDraws {
    pub dir: PathBuf,
    /// The point the knobs move (posterior.json `base_params`, or for a posterior written
    /// before that field, the params file its `run.params_file` names).
    pub base: MicroParams,
    pub base_source: String,
    pub knobs: Vec<Knob>,
    /// Samples in samples.csv.
    pub samples: usize,
    pub draws: Vec<Draw>,
}

/// Indices of `n` picks from weighted samples: evenly spaced quantiles of the cumulative
/// weight, pick i being the first sample whose normalised cumulative weight exceeds
/// (i + ½)/n. This is systematic resampling with its random offset fixed at ½, so it needs
/// no seed and gives the same draws on every machine; a sample of weight w is picked ⌊wn⌋
/// or ⌈wn⌉ times (never missed when w ≥ 1/n); and on the equally weighted MCMC draws that
/// `rockfit posterior` writes it takes draws (2i + 1)·M/(2n), evenly spread along the
/// chain, as the posterior's own DEM verification does (`posterior::pipeline::thinned`).
pub fn thin_by_weight(weights: &[f64], n: usize) -> Vec<usize> {
    let total: f64 = weights.iter().sum();
    let mut out = Vec::with_capacity(n);
    let (mut j, mut cum) = (0, weights.first().copied().unwrap_or(0.0) / total);
    for i in 0..n {
        let u = (i as f64 + 0.5) / n as f64;
        // C(j-1) ≤ u < C(j); the margin keeps a sum of equal weights that lands on u (0.1 +
        // 0.1 + 0.1 > 0.3 in floating point) from moving the pick a sample early
        while cum <= u + 1e-12 && j + 1 < weights.len() {
            j += 1;
            cum += weights[j] / total;
        }
        out.push(j);
    }
    out
}

fn field<'a>(file: &str, line: usize, name: &str, cells: &[&'a str], i: usize) -> Result<&'a str> {
    cells
        .get(i)
        .map(|c| c.trim())
        .ok_or_else(|| anyhow!("{file} line {line}: no `{name}` value (the header has it)"))
}

fn number(file: &str, line: usize, name: &str, text: &str) -> Result<f64> {
    let v: f64 = text
        .parse()
        .map_err(|_| anyhow!("{file} line {line}: `{name}` is `{text}`, not a number"))?;
    if !v.is_finite() {
        bail!("{file} line {line}: `{name}` is {v}: it must be finite");
    }
    Ok(v)
}

/// The base params of a posterior folder and where they came from.
fn base_params(dir: &Path) -> Result<(MicroParams, String, serde_json::Value)> {
    let path = dir.join("posterior.json");
    let file = path.display().to_string();
    if !path.exists() {
        bail!("--posterior {}: no posterior.json (rockfit posterior writes it beside samples.csv; it names the base params the knobs move)", dir.display());
    }
    let v: serde_json::Value = crate::io::read_json(&path)?;
    if let Some(b) = v.get("base_params") {
        let p = MicroParams::parse(&format!("{file} `base_params`"), &b.to_string())?;
        return Ok((p, format!("`{file}` `base_params`"), v));
    }
    // a posterior written before it kept its base params: the file it read them from
    let Some(pf) = v["run"]["params_file"].as_str() else {
        bail!("{file}: neither `base_params` nor `run.params_file`: cannot tell the base params the knobs move");
    };
    let p = MicroParams::read_file(Path::new(pf))
        .with_context(|| format!("{file}: `run.params_file`"))?;
    Ok((p, format!("`{pf}` (`run.params_file` of `{file}`)"), v))
}

/// Read `dir`/samples.csv and `dir`/posterior.json and thin the samples to `n` draws
/// (see [`thin_by_weight`]); every draw's micro-parameters are checked here, before
/// anything runs. Errors name the file, line and column.
pub fn read_draws(dir: &Path, n: usize) -> Result<PosteriorDraws> {
    if !(1..=MAX_DRAWS).contains(&n) {
        bail!("--posterior-draws must be in [1, {MAX_DRAWS}], got {n}");
    }
    let path = dir.join("samples.csv");
    let file = path.display().to_string();
    if !path.exists() {
        bail!(
            "--posterior {}: no samples.csv (the folder `rockfit posterior --out` wrote)",
            dir.display()
        );
    }
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {file}"))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| anyhow!("{file}: {e}"))?.clone();
    if header.is_empty() || header.iter().all(str::is_empty) {
        bail!("{file}: empty (expected the header draw,weight,<knobs>,log_posterior)");
    }
    let hl = header.position().map_or(1, |p| p.line() as usize);
    let cols: Vec<&str> = header.iter().collect();
    let at = |name: &str| cols.iter().position(|c| *c == name);
    let (Some(id_col), Some(w_col)) = (at("draw"), at("weight")) else {
        bail!(
            "{file} line {hl}: the header needs the columns `draw` and `weight` (got `{}`)",
            cols.join(",")
        );
    };
    let knob_cols: Vec<usize> = (0..cols.len())
        .filter(|&i| i != id_col && i != w_col && cols[i] != "log_posterior")
        .collect();
    if knob_cols.is_empty() {
        bail!("{file} line {hl}: no knob columns between `weight` and `log_posterior`");
    }
    let knobs = knob_cols
        .iter()
        .map(|&i| {
            Knob::from_id(cols[i]).with_context(|| format!("{file} line {hl} column `{}`", cols[i]))
        })
        .collect::<Result<Vec<_>>>()?;
    let (base, base_source, json) = base_params(dir)?;
    if let Some(axes) = json["axes"].as_array() {
        let ids: Vec<&str> = axes.iter().filter_map(|a| a["knob"].as_str()).collect();
        let csv: Vec<&str> = knob_cols.iter().map(|&i| cols[i]).collect();
        if ids != csv {
            bail!("{file}: knob columns {csv:?} differ from posterior.json's axes {ids:?}");
        }
    }
    let mut rows: Vec<(u64, usize, f64, Vec<f64>)> = Vec::new();
    // each draw id's first line, so a repeat is found without a scan of the rows
    let mut first_line: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| match e.kind() {
            csv::ErrorKind::UnequalLengths { pos, len, .. } => anyhow!(
                "{file} line {}: {len} values, the header has {}",
                pos.as_ref().map_or(0, |p| p.line()),
                cols.len()
            ),
            _ => anyhow!("{file}: {e}"),
        })?;
        let line = rec.position().map_or(0, |p| p.line() as usize);
        let cells: Vec<&str> = rec.iter().collect();
        let id_text = field(&file, line, "draw", &cells, id_col)?;
        let id: u64 = id_text.parse().map_err(|_| {
            anyhow!("{file} line {line}: `draw` is `{id_text}`, not a whole number")
        })?;
        if let Some(first) = first_line.insert(id, line) {
            bail!("{file} line {line}: draw {id} is listed twice (also line {first})");
        }
        let w = number(
            &file,
            line,
            "weight",
            field(&file, line, "weight", &cells, w_col)?,
        )?;
        if w < 0.0 {
            bail!("{file} line {line}: `weight` is {w}: weights must be ≥ 0");
        }
        let values = knob_cols
            .iter()
            .map(|&i| {
                number(
                    &file,
                    line,
                    cols[i],
                    field(&file, line, cols[i], &cells, i)?,
                )
            })
            .collect::<Result<Vec<_>>>()?;
        rows.push((id, line, w, values));
    }
    if rows.is_empty() {
        bail!("{file}: no samples below the header");
    }
    let weights: Vec<f64> = rows.iter().map(|r| r.2).collect();
    if weights.iter().sum::<f64>() <= 0.0 {
        bail!("{file}: every weight is zero: no sample carries posterior mass");
    }
    let draws = thin_by_weight(&weights, n)
        .into_iter()
        .map(|k| {
            let (id, line, _, values) = rows[k].clone();
            let mut params = base.clone();
            // as the point campaign runs its params (command.rs): the calibration's record
            // sets the resolution, it is no micro-parameter
            params.provenance = None;
            for (kn, &x) in knobs.iter().zip(&values) {
                kn.apply(&mut params, x);
            }
            params
                .validate()
                .and_then(|_| crate::params::bounds::check(&params))
                .map_err(|e| anyhow!("{file} line {line} (draw {id}): {e}"))?;
            Ok(Draw {
                id,
                line,
                values,
                params,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(PosteriorDraws {
        dir: dir.to_path_buf(),
        base,
        base_source,
        knobs,
        samples: rows.len(),
        draws,
    })
}

/// The `q` quantile of the draws' empirical distribution (inverse CDF, no interpolation):
/// the smallest value with at least a fraction q of the values at or below it. With fewer
/// than 20 draws the 5–95 % band is their whole range: never narrower than what was drawn.
pub fn ecdf_quantile(v: &[f64], q: f64) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let k = ((q * s.len() as f64 - 1e-9).ceil() as usize).clamp(1, s.len());
    s[k - 1]
}

/// Median, 5 % and 95 % of a list (NaN when it holds no finite value).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Spread {
    pub median: f64,
    pub q05: f64,
    pub q95: f64,
}

impl Spread {
    pub fn of(v: &[f64]) -> Spread {
        let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        Spread {
            median: crate::stats::median_range(&f).map_or(f64::NAN, |m| m.0),
            q05: ecdf_quantile(&f, 0.05),
            q95: ecdf_quantile(&f, 0.95),
        }
    }
}

/// One state's σ1 over the draws.
#[derive(Clone, Debug, Serialize)]
pub struct Band {
    pub state: State,
    pub sigma1_mpa: Spread,
    /// Each draw's seed-mean σ1, in draw order (NaN where every seed of the draw failed).
    pub per_draw_mpa: Vec<f64>,
}

/// One fitted parameter over the draws.
#[derive(Clone, Debug, Serialize)]
pub struct ParamSpread {
    pub name: String,
    pub unit: String,
    pub spread: Spread,
}

/// One criterion (direct mode) over the draws.
#[derive(Clone, Debug, Serialize)]
pub struct CriterionSpread {
    pub criterion: CriterionKind,
    pub rmse_mpa: Spread,
    pub params: Vec<ParamSpread>,
    /// Share of the fitted draws in which it has the lowest RMSE (ties share), 0–100.
    pub first_pct: f64,
    pub n_fitted: usize,
}

/// One draw's campaign and fits.
pub struct DrawRun {
    pub draw: Draw,
    pub result: CampaignResult,
    pub fits: FitSet,
}

/// Everything the draws gave.
pub struct PosteriorCampaign {
    pub runs: Vec<DrawRun>,
    pub bands: Vec<Band>,
    pub criteria: Vec<CriterionSpread>,
    /// What this run computed and reused over all draws.
    pub counts: RunCounts,
}

/// A draw's checkpoint folder: `<out>/runs/posterior_draw<id>/` (a draw picked twice reuses it).
pub fn draw_dir(out: &Path, id: u64) -> PathBuf {
    out.join("runs").join(format!("posterior_draw{id}"))
}

/// Run the schedule on every draw (one after another, each through the checkpointed runner
/// in its own folder, its tests in parallel), fit every criterion to each draw's strengths,
/// and gather the bands, the parameter spreads and the ranking shares. `ucs_mpa` scales a
/// fractional schedule (the caller makes every draw run the same states).
pub fn run_draws(
    post: &PosteriorDraws,
    schedule: &Schedule,
    copts: &CampaignOptions,
    fit: &FitOptions,
    out: &Path,
) -> Result<PosteriorCampaign> {
    let mut counts = RunCounts::default();
    let mut runs = Vec::new();
    for (i, d) in post.draws.iter().enumerate() {
        let mut o = copts.clone();
        o.runner.checkpoint_dir = Some(draw_dir(out, d.id));
        let result = run_campaign(&d.params, schedule, &o)
            .with_context(|| format!("posterior draw {} (samples.csv line {})", d.id, d.line))?;
        counts.computed += result.counts.computed;
        counts.reused += result.counts.reused;
        eprintln!(
            "posterior draw {}/{} (draw {}): {} tests computed, {} reused",
            i + 1,
            post.draws.len(),
            d.id,
            result.counts.computed,
            result.counts.reused
        );
        for f in &result.failures {
            eprintln!(
                "warning: draw {}: test failed (left out of its state's mean): {f}",
                d.id
            );
        }
        let triples: Vec<(f64, f64, f64)> = result
            .states
            .iter()
            .map(|s| (s.state.sigma3_mpa, s.state.sigma2_mpa, s.sigma1_mpa.mean))
            .collect();
        let table = StressTable::from_triples(&format!("posterior draw {}", d.id), &triples);
        let fits = fit_all(&table, fit);
        runs.push(DrawRun {
            draw: d.clone(),
            result,
            fits,
        });
    }
    let k = copts.ucs_mpa.unwrap_or(1.0);
    let bands = schedule
        .states(k)
        .into_iter()
        .map(|st| {
            let per: Vec<f64> = runs
                .iter()
                .map(|r| {
                    r.result
                        .states
                        .iter()
                        .find(|s| s.state.label() == st.label())
                        .map_or(f64::NAN, |s| s.sigma1_mpa.mean)
                })
                .collect();
            Band {
                state: st,
                sigma1_mpa: Spread::of(&per),
                per_draw_mpa: per,
            }
        })
        .collect();
    let criteria = criteria_spreads(&runs.iter().map(|r| &r.fits).collect::<Vec<_>>());
    Ok(PosteriorCampaign {
        runs,
        bands,
        criteria,
        counts,
    })
}

/// Each criterion's direct-mode RMSE and parameters over the draws' fits, and how often it
/// ranks first by RMSE.
pub fn criteria_spreads(fits: &[&FitSet]) -> Vec<CriterionSpread> {
    let mut first = vec![0.0; CriterionKind::ALL.len()];
    let mut ranked = 0usize;
    for f in fits {
        let r: Vec<f64> = CriterionKind::ALL
            .iter()
            .map(|&k| f.rmse(k, FitMode::Direct))
            .collect();
        let best = r
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .fold(f64::INFINITY, f64::min);
        if !best.is_finite() {
            continue;
        }
        ranked += 1;
        let tied: Vec<usize> = (0..r.len()).filter(|&i| r[i] <= best + TIE_MPA).collect();
        for &i in &tied {
            first[i] += 1.0 / tied.len() as f64;
        }
    }
    CriterionKind::ALL
        .iter()
        .enumerate()
        .filter_map(|(i, &k)| {
            let got: Vec<_> = fits
                .iter()
                .filter_map(|f| f.get(k, FitMode::Direct))
                .collect();
            let one = got.first()?;
            let params = one
                .params
                .iter()
                .enumerate()
                .map(|(j, q)| ParamSpread {
                    name: q.name.clone(),
                    unit: q.unit.clone(),
                    spread: Spread::of(
                        &got.iter()
                            .map(|g| g.params.get(j).map_or(f64::NAN, |p| p.value))
                            .collect::<Vec<_>>(),
                    ),
                })
                .collect();
            Some(CriterionSpread {
                criterion: k,
                rmse_mpa: Spread::of(&got.iter().map(|g| g.rmse_mpa).collect::<Vec<_>>()),
                params,
                first_pct: if ranked > 0 {
                    100.0 * first[i] / ranked as f64
                } else {
                    0.0
                },
                n_fitted: got.len(),
            })
        })
        .collect()
}

fn f3(v: f64) -> String {
    crate::criteria::report::f3(v)
}

/// σ1 of `st` in the point campaign (NaN when absent).
fn point_sigma1(point: &CampaignResult, st: &State) -> f64 {
    point
        .states
        .iter()
        .find(|s| s.state.label() == st.label())
        .map_or(f64::NAN, |s| s.sigma1_mpa.mean)
}

/// posterior_bands.csv: per state the point σ1 and the draws' 5 %, median and 95 %.
pub fn bands_csv(post: &PosteriorDraws, pc: &PosteriorCampaign, point: &CampaignResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# rockfit campaign --posterior {}: {} draws of {} samples (evenly spaced quantiles of the cumulative weight)",
        post.dir.display(),
        post.draws.len(),
        post.samples
    );
    let _ = writeln!(s, "# sigma1 = seed mean of the wall-method peak, MPa; 5 % / 95 %: empirical quantiles over the draws, no interpolation");
    s.push_str("id,sigma3_mpa,sigma2_mpa,sigma1_point_mpa,sigma1_q05_mpa,sigma1_median_mpa,sigma1_q95_mpa,n_draws\n");
    for b in &pc.bands {
        let g = |v: f64| {
            if v.is_finite() {
                format!("{v:.4}")
            } else {
                "nan".into()
            }
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{}",
            b.state.label(),
            b.state.sigma3_mpa,
            b.state.sigma2_mpa,
            g(point_sigma1(point, &b.state)),
            g(b.sigma1_mpa.q05),
            g(b.sigma1_mpa.median),
            g(b.sigma1_mpa.q95),
            b.per_draw_mpa.iter().filter(|x| x.is_finite()).count()
        );
    }
    s
}

/// The README section: the bands, the criteria's spreads and ranking shares, the plots.
pub fn section_md(post: &PosteriorDraws, pc: &PosteriorCampaign, point: &CampaignResult) -> String {
    let mut s = String::new();
    let n = pc.runs.len();
    let _ = writeln!(s, "## Posterior bands\n");
    let knobs: Vec<&str> = post.knobs.iter().map(|k| k.label()).collect();
    let _ = writeln!(
        s,
        "The states above rerun on {n} draws of the posterior in `{}` ({} samples, thinned by evenly spaced quantiles of \
         their cumulative weight; knobs {}; every other micro-parameter from {}), on the same seeds and resolution. A draw's σ1 \
         is its seed mean; 5 % and 95 % are the draws' empirical quantiles without interpolation, so with fewer than 20 \
         draws the band is their whole range. Per state in `posterior_bands.csv`; every draw's numbers in \
         `posterior/summary.json`; checkpoints in `runs/posterior_draw<id>/`.\n",
        post.dir.display(),
        post.samples,
        knobs.join(", "),
        post.base_source
    );
    let _ = writeln!(
        s,
        "| σ3 (MPa) | σ2 (MPa) | σ1 point (MPa) | 5 % | median | 95 % | width (MPa) | draws |"
    );
    let _ = writeln!(s, "|---:|---:|---:|---:|---:|---:|---:|---:|");
    for b in &pc.bands {
        let m = &b.sigma1_mpa;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            b.state.sigma3_mpa,
            b.state.sigma2_mpa,
            f3(point_sigma1(point, &b.state)),
            f3(m.q05),
            f3(m.median),
            f3(m.q95),
            f3(m.q95 - m.q05),
            b.per_draw_mpa.iter().filter(|x| x.is_finite()).count()
        );
    }
    let rel = |b: &Band| (b.sigma1_mpa.q95 - b.sigma1_mpa.q05) / b.sigma1_mpa.median;
    let finite: Vec<&Band> = pc.bands.iter().filter(|b| rel(b).is_finite()).collect();
    if let (Some(w), Some(nw)) = (
        finite.iter().max_by(|a, b| rel(a).total_cmp(&rel(b))),
        finite.iter().min_by(|a, b| rel(a).total_cmp(&rel(b))),
    ) {
        let outside = pc
            .bands
            .iter()
            .filter(|b| {
                let p = point_sigma1(point, &b.state);
                p.is_finite() && (p < b.sigma1_mpa.q05 || p > b.sigma1_mpa.q95)
            })
            .count();
        let _ = writeln!(
            s,
            "\nThe band is widest relative to its median at σ3 = {}, σ2 = {} MPa ({:.0} %) and narrowest at σ3 = {}, σ2 = {} MPa \
             ({:.0} %); the point campaign's σ1 lies outside the band at {} of {} states.\n",
            w.state.sigma3_mpa,
            w.state.sigma2_mpa,
            100.0 * rel(w),
            nw.state.sigma3_mpa,
            nw.state.sigma2_mpa,
            100.0 * rel(nw),
            outside,
            pc.bands.len()
        );
    }
    let _ = writeln!(s, "### Criteria over the posterior draws\n");
    let _ = writeln!(
        s,
        "Every criterion fitted (direct mode) to each draw's strengths; median [5 %, 95 %] over the draws. *first*: the share \
         of draws in which the criterion has the lowest RMSE (RMSEs within {TIE_MPA:e} MPa tie and share the draw).\n"
    );
    let _ = writeln!(s, "| criterion | RMSE (MPa) | parameters | first |");
    let _ = writeln!(s, "|---|---:|---|---:|");
    for c in &pc.criteria {
        let sp = |x: &Spread| format!("{} [{}, {}]", f3(x.median), f3(x.q05), f3(x.q95));
        let params: Vec<String> = c
            .params
            .iter()
            .map(|p| {
                let unit = match p.unit.as_str() {
                    "" => String::new(),
                    "deg" => "°".into(),
                    u => format!(" {u}"),
                };
                format!(
                    "{} = {}{unit}",
                    crate::criteria::symbol(&p.name),
                    sp(&p.spread)
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.0} % |",
            c.criterion.label(),
            sp(&c.rmse_mpa),
            params.join(", "),
            c.first_pct
        );
    }
    let mut firsts: Vec<&CriterionSpread> =
        pc.criteria.iter().filter(|c| c.first_pct > 0.0).collect();
    firsts.sort_by(|a, b| b.first_pct.total_cmp(&a.first_pct));
    let words: Vec<String> = firsts
        .iter()
        .map(|c| format!("{} first in {:.0} %", c.criterion.label(), c.first_pct))
        .collect();
    if !words.is_empty() {
        let _ = writeln!(
            s,
            "\nRanking by RMSE over the {n} posterior draws: {}.\n",
            words.join("; ")
        );
    }
    let _ = writeln!(s, "Envelopes with the band (5 % and 95 % dashed, shaded between; the point campaign's direct fit solid):\n");
    for c in &pc.criteria {
        let _ = writeln!(
            s,
            "- [{}](posterior/plots/{}.svg)",
            c.criterion.label(),
            c.criterion.slug()
        );
    }
    s.push('\n');
    s
}

/// The whole `campaign --posterior`: the draws, then the point campaign on the base params
/// (its report as without `--posterior`, plus the bands section), then the band files.
pub fn run_and_report(
    post: &PosteriorDraws,
    params: &MicroParams,
    schedule: &Schedule,
    copts: &CampaignOptions,
    popts: &super::PipelineOptions,
    out: &Path,
) -> Result<(super::PipelineOutput, PosteriorCampaign)> {
    // the draws' maps are not reported: only their parameters and RMSE
    let fit = FitOptions {
        keep_maps: false,
        ..popts.fit.clone()
    };
    let t0 = std::time::Instant::now();
    let pc = run_draws(post, schedule, copts, &fit, out)?;
    let earlier = super::Earlier {
        wall_s: t0.elapsed().as_secs_f64(),
        computed: pc.counts.computed,
        reused: pc.counts.reused,
    };
    let section = |r: &CampaignResult| section_md(post, &pc, r);
    let po =
        super::run_pipeline_with(params, schedule, copts, popts, out, Some(&section), earlier)?;
    write_files(out, post, &pc, &po.result, &po.table, &po.fits)?;
    Ok((po, pc))
}

#[derive(Serialize)]
struct DrawSummary<'a> {
    draw: &'a Draw,
    counts: RunCounts,
    failures: &'a [String],
    sigma1_mpa: Vec<(State, f64)>,
}

/// Write posterior_bands.csv, posterior/summary.json and the banded envelope plots.
pub fn write_files(
    out: &Path,
    post: &PosteriorDraws,
    pc: &PosteriorCampaign,
    point: &CampaignResult,
    point_table: &StressTable,
    point_fits: &FitSet,
) -> Result<()> {
    write_atomic(
        &out.join("posterior_bands.csv"),
        bands_csv(post, pc, point).as_bytes(),
    )?;
    let draws: Vec<DrawSummary> = pc
        .runs
        .iter()
        .map(|r| DrawSummary {
            draw: &r.draw,
            counts: r.result.counts,
            failures: &r.result.failures,
            sigma1_mpa: r
                .result
                .states
                .iter()
                .map(|s| (s.state, s.sigma1_mpa.mean))
                .collect(),
        })
        .collect();
    write_json(
        &out.join("posterior/summary.json"),
        &serde_json::json!({
            "posterior": post.dir.display().to_string(),
            "base_params": post.base_source,
            "knobs": post.knobs,
            "samples": post.samples,
            "thinning": "evenly spaced quantiles (i + 1/2)/N of the cumulative weight",
            "draws": draws,
            "bands": pc.bands,
            "criteria": pc.criteria,
        }),
    )?;
    // the band of each row of the point table (the file on disk), matched by state
    let band: Vec<(f64, f64)> = point_table
        .rows
        .iter()
        .map(|r| {
            pc.bands
                .iter()
                .find(|b| {
                    (b.state.sigma3_mpa - r.sigma3_mpa).abs() < 1e-6
                        && (b.state.sigma2_mpa - r.sigma2_mpa).abs() < 1e-6
                })
                .map_or((f64::NAN, f64::NAN), |b| {
                    (b.sigma1_mpa.q05, b.sigma1_mpa.q95)
                })
        })
        .collect();
    for c in &pc.criteria {
        if point_fits.get(c.criterion, FitMode::Direct).is_none() {
            continue;
        }
        let svg = crate::criteria::plot::criterion_svg_with_band(
            point_table,
            point_fits,
            c.criterion,
            &point.name,
            Some(&band),
        )?;
        write_atomic(
            &out.join(format!("posterior/plots/{}.svg", c.criterion.slug())),
            svg.as_bytes(),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_takes_evenly_spaced_draws_and_follows_the_weights() {
        assert_eq!(thin_by_weight(&[1.0; 10], 5), vec![1, 3, 5, 7, 9]);
        assert_eq!(thin_by_weight(&[1.0, 1.0], 2), vec![0, 1]);
        // a sample with 3/4 of the mass takes 3 of 4 picks; a weightless one none
        assert_eq!(thin_by_weight(&[0.75, 0.0, 0.25], 4), vec![0, 0, 0, 2]);
    }

    #[test]
    fn ecdf_band_covers_few_draws_and_trims_many() {
        let v = [3.0, 1.0];
        assert_eq!(
            (ecdf_quantile(&v, 0.05), ecdf_quantile(&v, 0.95)),
            (1.0, 3.0)
        );
        let v: Vec<f64> = (1..=40).map(f64::from).collect();
        assert_eq!(
            (ecdf_quantile(&v, 0.05), ecdf_quantile(&v, 0.95)),
            (2.0, 38.0)
        );
        assert!(ecdf_quantile(&[f64::NAN], 0.5).is_nan());
    }
}

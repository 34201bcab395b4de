//! Report folders for a fitted table: `fits.json` (every criterion, both modes),
//! `README.md` (summary tables), SVG plots, RMSE map and β-curve data, and the
//! stability results; plus the cross-rock comparison of several tables.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use serde::Serialize;

use super::fit::{FitMode, FitSet};
use super::maps::{BetaCurve, RmseMap};
use super::model::CriterionKind;
use super::table::StressTable;
use super::{format_params, plot};
use crate::io::{write_atomic, write_json};

#[derive(Serialize)]
struct FitsJson<'a> {
    name: &'a str,
    source: &'a str,
    n_points: usize,
    warnings: &'a [String],
    rows: &'a [super::table::StressRow],
    /// Fits without the (large) RMSE maps, which are in maps/*.csv.
    fits: &'a FitSet,
}

/// The map as a matrix: first row the c values, then one row per φ (RMSE, 6 significant digits).
fn map_csv(map: &RmseMap) -> String {
    let mut s =
        String::from("# sigma1 RMSE (MPa); first column phi_deg, header row c_mpa\nphi_deg\\c_mpa");
    for c in &map.c_mpa {
        let _ = write!(s, ",{}", g6(*c));
    }
    s.push('\n');
    for (ip, p) in map.phi_deg.iter().enumerate() {
        let _ = write!(s, "{}", g6(*p));
        for ic in 0..map.c_mpa.len() {
            let _ = write!(s, ",{}", g6(map.rmse_mpa[ip * map.c_mpa.len() + ic]));
        }
        s.push('\n');
    }
    s
}

/// Six significant digits.
fn g6(v: f64) -> String {
    if !v.is_finite() {
        return "inf".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let d = (5 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.d$}")
}

fn beta_csv(c: &BetaCurve) -> String {
    let mut s = String::from("beta,a,b_mpa,rmse_mpa\n");
    for i in 0..c.beta.len() {
        let _ = writeln!(
            s,
            "{},{},{},{}",
            c.beta[i], c.a[i], c.b_mpa[i], c.rmse_mpa[i]
        );
    }
    s
}

/// Three decimals, or – when not finite (every report table of the crate).
pub fn f3(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "–".into()
    }
}

/// Every file `write_fit_report` (and the stability layer above it) may write into a report
/// folder, so a run can refuse a user's file of one of these names before it starts.
pub fn report_files() -> Vec<String> {
    let mut v: Vec<String> = ["README.md", "fits.json", "stability.json"]
        .map(String::from)
        .to_vec();
    v.extend(
        CriterionKind::ALL
            .iter()
            .map(|k| format!("plots/{}.svg", k.slug())),
    );
    for k in [
        CriterionKind::ModifiedLade,
        CriterionKind::ModifiedWiebolsCook,
    ] {
        v.push(format!("maps/{}_rmse_map.csv", k.slug()));
        v.push(format!("maps/{}_rmse_map.svg", k.slug()));
    }
    v.push("maps/modified_mogi_rmse_vs_beta.csv".into());
    v.push("maps/modified_mogi_rmse_vs_beta.svg".into());
    v
}

/// Write the report of one table into `dir` (created): fits.json, README.md (opening with
/// `header`, the command and wall time, and closing with `appendix`, e.g. the stability
/// section of the layer above), plots/ and maps/. Every file is written atomically.
pub fn write_fit_report(
    dir: &Path,
    name: &str,
    table: &StressTable,
    fits: &FitSet,
    header: &str,
    appendix: &str,
) -> Result<()> {
    let mut slim = fits.clone();
    slim.lade_map = None;
    slim.wiebols_cook_map = None;
    write_json(
        &dir.join("fits.json"),
        &FitsJson {
            name,
            source: &table.source,
            n_points: table.len(),
            warnings: &table.warnings,
            rows: &table.rows,
            fits: &slim,
        },
    )?;
    let kinds: Vec<CriterionKind> = CriterionKind::ALL
        .into_iter()
        .filter(|k| fits.get(*k, FitMode::Direct).is_some())
        .collect();
    for &k in &kinds {
        let svg = plot::criterion_svg(table, fits, k, name)?;
        write_atomic(&dir.join(format!("plots/{}.svg", k.slug())), svg.as_bytes())?;
    }
    for map in [&fits.lade_map, &fits.wiebols_cook_map]
        .into_iter()
        .flatten()
    {
        write_atomic(
            &dir.join(format!("maps/{}_rmse_map.csv", map.criterion.slug())),
            map_csv(map).as_bytes(),
        )?;
        write_atomic(
            &dir.join(format!("maps/{}_rmse_map.svg", map.criterion.slug())),
            plot::map_svg(map, name)?.as_bytes(),
        )?;
    }
    if let Some(c) = &fits.beta_curve {
        write_atomic(
            &dir.join("maps/modified_mogi_rmse_vs_beta.csv"),
            beta_csv(c).as_bytes(),
        )?;
        write_atomic(
            &dir.join("maps/modified_mogi_rmse_vs_beta.svg"),
            plot::beta_svg(c, name)?.as_bytes(),
        )?;
    }
    let md = [header, &markdown(name, table, fits), appendix].concat();
    write_atomic(&dir.join("README.md"), md.as_bytes())?;
    Ok(())
}

/// The README of one table, one function per section.
fn markdown(name: &str, table: &StressTable, fits: &FitSet) -> String {
    [
        data_md(name, table),
        rmse_table_md(fits),
        equations_md(table, fits),
        plots_md(fits),
    ]
    .concat()
}

/// Title, the data's source and σ3 levels, reading warnings.
fn data_md(name: &str, table: &StressTable) -> String {
    let mut s = String::new();
    let levels = table.sigma3_levels();
    let _ = writeln!(s, "# Failure-criterion fits: {name}\n");
    let _ = writeln!(
        s,
        "Data: `{}` — {} tests at {} σ3 levels ({} MPa).\n",
        table.source,
        table.len(),
        levels.len(),
        levels
            .iter()
            .map(|l| format!("{l}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if !table.warnings.is_empty() {
        let _ = writeln!(s, "Reading warnings ({}):\n", table.warnings.len());
        for w in &table.warnings {
            let _ = writeln!(s, "- {w}");
        }
        s.push('\n');
    }
    s
}

/// σ1 RMSE and parameters of every criterion in both modes.
fn rmse_table_md(fits: &FitSet) -> String {
    let mut s = String::new();
    let grid = fits
        .lade_map
        .as_ref()
        .or(fits.wiebols_cook_map.as_ref())
        .map_or("(c, φ) grid".to_string(), |m| {
            format!("{}×{} (c, φ) grid", m.c_mpa.len(), m.phi_deg.len())
        });
    let _ = writeln!(s, "σ1 RMSE = √(Σ(σ1,pred − σ1,obs)²/n) in MPa. *paper*: the regressions and {grid} of \
        Mehranpour & Kulatilake (2016); *direct*: Nelder–Mead on the σ1 RMSE itself, seeded by the paper fit (never worse). \
        *flagged*: points where no σ1 ≥ σ2 satisfies the criterion (predicted σ1 = σ2, counted in the RMSE).\n");
    let _ = writeln!(s, "| criterion | RMSE paper | RMSE direct | flagged p/d | parameters (direct) | parameters (paper) |");
    let _ = writeln!(s, "|---|---:|---:|---:|---|---|");
    for k in CriterionKind::ALL {
        let (p, d) = (fits.get(k, FitMode::Paper), fits.get(k, FitMode::Direct));
        if p.is_none() && d.is_none() {
            continue;
        }
        let _ = writeln!(
            s,
            "| {} | {} | {} | {}/{} | {} | {} |",
            k.label(),
            f3(p.map_or(f64::NAN, |f| f.rmse_mpa)),
            f3(d.map_or(f64::NAN, |f| f.rmse_mpa)),
            p.map_or("–".into(), |f| f.flagged_rows.len().to_string()),
            d.map_or("–".into(), |f| f.flagged_rows.len().to_string()),
            d.map_or("–".into(), |f| format_params(&f.params)),
            p.map_or("–".into(), |f| format_params(&f.params)),
        );
    }
    for f in &fits.failures {
        let _ = writeln!(s, "\nNot fitted: {f}");
    }
    let _ = writeln!(
        s,
        "\nDrucker–Prager inscribed and circumscribed: the *paper* column is the cone built from the \
         Mohr–Coulomb (c, φ) above (its meaning in Colmenares & Zoback); in *direct* mode their (c, φ) are \
         fitted freely, which reparametrises the free cone, so they equal it wherever the form can reach it."
    );
    s
}

/// The direct fits' equations, flagged points by file line, how each paper fit was found.
fn equations_md(table: &StressTable, fits: &FitSet) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "\nEquations (direct fits):\n");
    for f in fits.fits.iter().filter(|f| f.mode == FitMode::Direct) {
        let _ = writeln!(s, "- {}: {}", f.label, f.equation);
    }
    let flagged: Vec<String> = fits
        .fits
        .iter()
        .filter(|f| !f.flagged_rows.is_empty())
        .map(|f| {
            let lines: Vec<String> = f
                .flagged_rows
                .iter()
                .map(|&i| table.rows[i].line.to_string())
                .collect();
            format!(
                "- {} ({}): file lines {}",
                f.label,
                f.mode.label(),
                lines.join(", ")
            )
        })
        .collect();
    if !flagged.is_empty() {
        let _ = writeln!(
            s,
            "\nFlagged points (no σ1 ≥ σ2 under the fit):\n\n{}",
            flagged.join("\n")
        );
    }
    let _ = writeln!(s, "\nHow each paper fit was found:\n");
    for f in fits.fits.iter().filter(|f| f.mode == FitMode::Paper) {
        let _ = writeln!(s, "- {}: {}", f.label, f.method);
    }
    s
}

/// Links to the fit plots, RMSE maps and β curve.
fn plots_md(fits: &FitSet) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "\n## Plots\n\nσ1 against σ2, one colour per σ3 level, direct fit solid, paper fit dashed:\n");
    for k in CriterionKind::ALL
        .into_iter()
        .filter(|k| fits.get(*k, FitMode::Direct).is_some())
    {
        let _ = writeln!(s, "- [{}](plots/{}.svg)", k.label(), k.slug());
    }
    if let Some(k) = [
        CriterionKind::ModifiedLade,
        CriterionKind::ModifiedWiebolsCook,
    ]
    .iter()
    .find(|k| fits.get(**k, FitMode::Direct).is_some())
    {
        let _ = writeln!(s, "\n![{}](plots/{}.svg)", k.label(), k.slug());
    }
    let _ = writeln!(s, "\nRMSE landscapes (data in `maps/*.csv`):\n");
    for m in [&fits.lade_map, &fits.wiebols_cook_map]
        .into_iter()
        .flatten()
    {
        let _ = writeln!(
            s,
            "- [{} over (c, φ)](maps/{}_rmse_map.svg): grid minimum {:.3} MPa at c = {:.3} MPa, φ = {:.2}°",
            m.criterion.label(),
            m.criterion.slug(),
            m.best_rmse_mpa,
            m.best_c_mpa,
            m.best_phi_deg
        );
    }
    if let Some(c) = &fits.beta_curve {
        let _ = writeln!(s, "- [modified Mogi RMSE against β](maps/modified_mogi_rmse_vs_beta.svg): least {:.3} MPa at β = {:.3}", c.rmse_mpa[c.best_index], c.beta[c.best_index]);
    }
    s
}

/// A data set of a comparison: its name (the sub-folder), table and fits.
pub type NamedFits = (String, StressTable, FitSet);

/// A comparison README (and bar chart) over several reports written in sub-folders of
/// `dir`: `header` (command and wall time), then one section per function below, with
/// `middle` (the layer above's additions, e.g. leave-one-out errors) after the RMSE table.
pub fn write_comparison(dir: &Path, sets: &[NamedFits], header: &str, middle: &str) -> Result<()> {
    let shown = [
        CriterionKind::MohrCoulomb,
        CriterionKind::HoekBrown,
        CriterionKind::ModifiedLade,
        CriterionKind::ModifiedWiebolsCook,
        CriterionKind::MogiLinear,
        CriterionKind::DruckerPragerFree,
    ];
    let pairs: Vec<(String, FitSet)> = sets.iter().map(|x| (x.0.clone(), x.2.clone())).collect();
    write_atomic(
        &dir.join("rmse_relative_to_mohr_coulomb.svg"),
        plot::comparison_svg(&pairs, &shown)?.as_bytes(),
    )?;
    let md = [
        header,
        &comparison_rmse_md(sets),
        middle,
        &sigma2_matters_md(sets),
        &cones_and_mogi_md(sets),
        &best_three_md(sets),
        &params_md(sets),
        &shared_states_md(sets),
        "\n![RMSE relative to Mohr–Coulomb](rmse_relative_to_mohr_coulomb.svg)\n",
    ]
    .concat();
    write_atomic(&dir.join("README.md"), md.as_bytes())
}

/// Every criterion's direct-mode parameters on every set, and with two sets how far
/// each moved from the first to the second (the question a resolution or a rock change asks).
fn params_md(sets: &[NamedFits]) -> String {
    let two = sets.len() == 2;
    let mut s = String::new();
    let _ = writeln!(s, "\n## Fitted parameters (direct mode)\n");
    if two {
        let _ = writeln!(
            s,
            "*change*: {} relative to {} (– where the first value shows as 0.000).\n",
            sets[1].0, sets[0].0
        );
    }
    let _ = write!(s, "| criterion | parameter |");
    for (n, _, _) in sets {
        let _ = write!(s, " {n} |");
    }
    if two {
        s.push_str(" change |");
    }
    let _ = write!(s, "\n|---|---|");
    for _ in sets {
        s.push_str("---:|");
    }
    if two {
        s.push_str("---:|");
    }
    s.push('\n');
    for k in CriterionKind::ALL {
        let Some(first) = sets.iter().find_map(|x| x.2.get(k, FitMode::Direct)) else {
            continue;
        };
        for p in &first.params {
            let values: Vec<f64> = sets
                .iter()
                .map(|(_, _, f)| {
                    f.get(k, FitMode::Direct)
                        .and_then(|c| c.params.iter().find(|q| q.name == p.name))
                        .map_or(f64::NAN, |q| q.value)
                })
                .collect();
            let unit = if p.unit.is_empty() {
                String::new()
            } else {
                format!(" ({})", p.unit)
            };
            let _ = write!(s, "| {} | {}{unit} |", k.label(), p.name);
            for v in &values {
                let _ = write!(s, " {} |", f3(*v));
            }
            if two {
                let change = (values[1] - values[0]) / values[0].abs();
                if change.is_finite() && values[0].abs() >= 5e-4 {
                    let _ = write!(s, " {:+.1} % |", 100.0 * change);
                } else {
                    s.push_str(" – |");
                }
            }
            s.push('\n');
        }
    }
    s
}

/// σ1 of the stress states (σ3, σ2 to 1 kPa) that every set holds, side by side.
fn shared_states_md(sets: &[NamedFits]) -> String {
    let key = |r: &crate::criteria::table::StressRow| {
        (
            (r.sigma3_mpa * 1e3).round() as i64,
            (r.sigma2_mpa * 1e3).round() as i64,
        )
    };
    let mut shared: Vec<(i64, i64)> = Vec::new();
    for k in sets[0].1.rows.iter().map(key) {
        if !shared.contains(&k) {
            shared.push(k);
        }
    }
    shared.retain(|k| {
        sets[1..]
            .iter()
            .all(|x| x.1.rows.iter().any(|r| key(r) == *k))
    });
    if sets.len() < 2 || shared.is_empty() {
        return String::new();
    }
    let mean = |t: &StressTable, k: (i64, i64)| {
        let v: Vec<f64> = t
            .rows
            .iter()
            .filter(|r| key(r) == k)
            .map(|r| r.sigma1_mpa)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\n## Shared stress states\n\nσ1 (MPa; the mean where a set has several rows of a state) of the {} (σ3, σ2) states that every set holds{}.\n",
        shared.len(),
        if sets.len() == 2 { format!("; *ratio* = {} ÷ {}", sets[1].0, sets[0].0) } else { String::new() }
    );
    let _ = write!(s, "| σ3 (MPa) | σ2 (MPa) |");
    for (n, _, _) in sets {
        let _ = write!(s, " {n} |");
    }
    if sets.len() == 2 {
        s.push_str(" ratio |");
    }
    let _ = write!(s, "\n|---:|---:|");
    for _ in 0..sets.len() + usize::from(sets.len() == 2) {
        s.push_str("---:|");
    }
    s.push('\n');
    let mut ratios = Vec::new();
    for k in shared {
        let _ = write!(s, "| {:.3} | {:.3} |", k.0 as f64 / 1e3, k.1 as f64 / 1e3);
        let v: Vec<f64> = sets.iter().map(|x| mean(&x.1, k)).collect();
        for x in &v {
            let _ = write!(s, " {} |", f3(*x));
        }
        if v.len() == 2 {
            ratios.push(v[1] / v[0]);
            let _ = write!(s, " {:.3} |", v[1] / v[0]);
        }
        s.push('\n');
    }
    if !ratios.is_empty() {
        let lo = ratios.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let m = ratios.iter().sum::<f64>() / ratios.len() as f64;
        let _ = writeln!(s, "\nRatio {:.3} on average, from {lo:.3} to {hi:.3}.", m);
    }
    s
}

/// Direct (paper) σ1 RMSE of every criterion on every set.
fn comparison_rmse_md(sets: &[NamedFits]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Failure criteria on {} data sets\n", sets.len());
    let _ = writeln!(s, "Direct-mode σ1 RMSE (MPa; paper mode in brackets). Per-set details, plots and stability in the sub-folders.\n");
    let _ = write!(s, "| criterion |");
    for (n, t, _) in sets {
        let _ = write!(s, " [{n}]({n}/README.md) (n = {}) |", t.len());
    }
    let _ = write!(s, "\n|---|");
    for _ in sets {
        s.push_str("---:|");
    }
    s.push('\n');
    for k in CriterionKind::ALL {
        let _ = write!(s, "| {} |", k.label());
        for (_, _, f) in sets {
            let _ = write!(
                s,
                " {} ({}) |",
                f3(f.rmse(k, FitMode::Direct)),
                f3(f.rmse(k, FitMode::Paper))
            );
        }
        s.push('\n');
    }
    s
}

/// Colmenares & Zoback's question per set: do the polyaxial criteria beat the triaxial ones?
fn sigma2_matters_md(sets: &[NamedFits]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "\n## Does σ2 matter? (Colmenares & Zoback 2002)\n");
    let _ = writeln!(
        s,
        "Direct-mode σ1 RMSE (MPa) of the two triaxial criteria (Mohr–Coulomb, Hoek–Brown) and the two \
         polyaxial ones (modified Lade, modified Wiebols–Cook). *ratio* = worse of Lade/WC ÷ better of MC/HB. \
         *found*: **clearly better** when even the worse polyaxial criterion is below {:.2} × the better \
         triaxial one; **not better** when the better polyaxial one is above {:.2} × it; *slightly better* \
         between. *published*: Colmenares & Zoback's finding for that rock as summarised in `../shared/data/polyaxial/README.md` (– where it states none).\n",
        Sigma2Comparison::CLEARLY,
        Sigma2Comparison::NOT_BETTER
    );
    let _ = writeln!(
        s,
        "| data | MC | HB | Lade | WC | ratio | found | published | agrees |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---|---|---|");
    for (n, _, f) in sets {
        let c = Sigma2Comparison::of(f);
        let published = colmenares_zoback_finding(n);
        let agrees = match published {
            None => "–",
            Some(p) if p == c.verdict() => "yes",
            Some(_) => "**no**",
        };
        let _ = writeln!(
            s,
            "| {n} | {} | {} | {} | {} | {:.2} | {} | {} | {agrees} |",
            f3(c.mohr_coulomb_mpa),
            f3(c.hoek_brown_mpa),
            f3(c.lade_mpa),
            f3(c.wiebols_cook_mpa),
            c.ratio(),
            c.verdict().label(),
            published.map_or("–", |p| p.label()),
        );
    }
    s
}

/// The Drucker–Prager cones' C0 against Mohr–Coulomb's, and the Mogi misfits.
fn cones_and_mogi_md(sets: &[NamedFits]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nDrucker–Prager C0 (paper-mode cones from the Mohr–Coulomb c, φ) and the Mogi misfit:\n"
    );
    let _ = writeln!(s, "| data | inscribed DP C0 | MC C0 | circumscribed DP C0 | Mogi linear RMSE | Mogi power RMSE |");
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|");
    for (n, _, f) in sets {
        let d = FitMode::Direct;
        let c0 = |k: CriterionKind| {
            f.get(k, FitMode::Paper)
                .and_then(|x| x.params.iter().find(|p| p.name == "C0").map(|p| p.value))
                .unwrap_or(f64::NAN)
        };
        let _ = writeln!(
            s,
            "| {n} | {} | {} | {} | {} | {} |",
            f3(c0(CriterionKind::DruckerPragerInscribed)),
            f3(c0(CriterionKind::MohrCoulomb)),
            f3(c0(CriterionKind::DruckerPragerCircumscribed)),
            f3(f.rmse(CriterionKind::MogiLinear, d)),
            f3(f.rmse(CriterionKind::MogiPower, d)),
        );
    }
    let _ = writeln!(
        s,
        "\nThe C0 columns use the paper-mode cones built from the Mohr–Coulomb (c, φ): the circumscribed cone \
         passes through the Mohr–Coulomb compressive meridian, so its C0 equals the Mohr–Coulomb C0, and the \
         inscribed cone's C0 lies below it."
    );
    s
}

/// The three lowest direct-mode RMSE per set.
fn best_three_md(sets: &[NamedFits]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "\nBest three by fit RMSE (direct):\n");
    for (n, _, f) in sets {
        let mut v: Vec<(f64, CriterionKind)> = CriterionKind::ALL
            .iter()
            .map(|&k| (f.rmse(k, FitMode::Direct), k))
            .filter(|x| x.0.is_finite())
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        let top: Vec<String> = v
            .iter()
            .take(3)
            .map(|(r, k)| format!("{} {:.2}", k.label(), r))
            .collect();
        let _ = writeln!(s, "- {n}: {}", top.join("; "));
    }
    s
}

/// How much better the polyaxial criteria fit than the triaxial ones (direct mode).
#[derive(Clone, Copy, Debug)]
pub struct Sigma2Comparison {
    pub mohr_coulomb_mpa: f64,
    pub hoek_brown_mpa: f64,
    pub lade_mpa: f64,
    pub wiebols_cook_mpa: f64,
}

/// A finding about whether σ2 matters for a rock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sigma2Verdict {
    /// Both polyaxial criteria fit clearly better than both triaxial ones.
    ClearlyBetter,
    /// Somewhere between.
    SlightlyBetter,
    /// The polyaxial criteria fit no better (or hardly better) than the triaxial ones.
    NotBetter,
}

impl Sigma2Verdict {
    pub fn label(self) -> &'static str {
        match self {
            Sigma2Verdict::ClearlyBetter => "clearly better",
            Sigma2Verdict::SlightlyBetter => "slightly better",
            Sigma2Verdict::NotBetter => "not better",
        }
    }
}

impl Sigma2Comparison {
    /// Worse polyaxial below this fraction of the better triaxial RMSE: clearly better.
    pub const CLEARLY: f64 = 0.75;
    /// Better polyaxial above this fraction of the better triaxial RMSE: not better.
    pub const NOT_BETTER: f64 = 0.9;

    pub fn of(f: &FitSet) -> Self {
        let d = FitMode::Direct;
        Self {
            mohr_coulomb_mpa: f.rmse(CriterionKind::MohrCoulomb, d),
            hoek_brown_mpa: f.rmse(CriterionKind::HoekBrown, d),
            lade_mpa: f.rmse(CriterionKind::ModifiedLade, d),
            wiebols_cook_mpa: f.rmse(CriterionKind::ModifiedWiebolsCook, d),
        }
    }

    /// Better of Mohr–Coulomb and Hoek–Brown.
    pub fn triaxial_mpa(&self) -> f64 {
        self.mohr_coulomb_mpa.min(self.hoek_brown_mpa)
    }

    /// Worse of modified Lade and modified Wiebols–Cook ÷ better triaxial.
    pub fn ratio(&self) -> f64 {
        self.lade_mpa.max(self.wiebols_cook_mpa) / self.triaxial_mpa()
    }

    pub fn verdict(&self) -> Sigma2Verdict {
        let tri = self.triaxial_mpa();
        if self.lade_mpa.max(self.wiebols_cook_mpa) < Self::CLEARLY * tri {
            Sigma2Verdict::ClearlyBetter
        } else if self.lade_mpa.min(self.wiebols_cook_mpa) > Self::NOT_BETTER * tri {
            Sigma2Verdict::NotBetter
        } else {
            Sigma2Verdict::SlightlyBetter
        }
    }
}

/// Colmenares & Zoback's (2002) finding for a published data set, by file stem (None
/// for rocks outside their comparison of this point).
pub fn colmenares_zoback_finding(name: &str) -> Option<Sigma2Verdict> {
    match name {
        "dunham_dolomite" | "solnhofen_limestone" => Some(Sigma2Verdict::ClearlyBetter),
        "shirahama_sandstone" | "yuubari_shale" => Some(Sigma2Verdict::NotBetter),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::criteria::fit::{fit_all, FitOptions};

    /// Two Mohr–Coulomb rocks of one friction angle, the second's C0 1.5× the first's:
    /// c moves +50 %, φ not at all, and every shared state's σ1 by the C0 ratio at σ3 = 0.
    #[test]
    fn side_by_side_sections_recover_a_known_change() {
        let rock = |c0: f64| {
            let t: Vec<(f64, f64, f64)> = (0..5)
                .map(|i| (i as f64, i as f64, c0 + 3.0 * i as f64))
                .collect();
            StressTable::from_triples("synthetic", &t)
        };
        let opts = FitOptions {
            kinds: vec![CriterionKind::MohrCoulomb],
            ..Default::default()
        };
        let sets: Vec<NamedFits> = [("a", 10.0), ("b", 15.0)]
            .into_iter()
            .map(|(n, c0)| {
                let t = rock(c0);
                let f = fit_all(&t, &opts);
                (n.to_string(), t, f)
            })
            .collect();
        let p = params_md(&sets);
        let row = |name: &str| {
            p.lines()
                .find(|l| l.starts_with(&format!("| Mohr–Coulomb | {name} ")))
                .unwrap_or_else(|| panic!("no {name} row in\n{p}"))
                .to_string()
        };
        assert!(row("c").ends_with("| +50.0 % |"), "{}", row("c"));
        assert!(row("phi").ends_with("| +0.0 % |"), "{}", row("phi"));
        let s = shared_states_md(&sets);
        assert!(
            s.contains("| 0.000 | 0.000 | 10.000 | 15.000 | 1.500 |"),
            "{s}"
        );
        assert!(
            s.contains("| 4.000 | 4.000 | 22.000 | 27.000 | 1.227 |"),
            "{s}"
        );
        assert!(shared_states_md(&sets[..1]).is_empty());
    }
}

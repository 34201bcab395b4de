//! SVG pictures of fits: σ1 against σ2 per σ3 level with each criterion's curves over
//! the data (the paper's Figs. 23–35), (c, φ) RMSE maps, and RMSE against β.

use anyhow::Result;
use plotters::prelude::*;

use super::fit::{FitMode, FitSet};
use super::maps::{BetaCurve, RmseMap};
use super::model::CriterionKind;
use super::table::StressTable;
use crate::svg::{clip_polyline, clipped_line, colour, err};

/// A number with at most four decimals and no trailing zeros.
pub fn short(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// Colour-bar tick text: three significant digits, no exponent for usual RMSE sizes.
fn plot_num(v: f64) -> String {
    if v >= 100.0 {
        format!("{v:.0}")
    } else if v >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// Contiguous runs of unflagged curve points (a flagged point breaks the line).
fn runs(pts: &[(f64, f64, bool)]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(x, y, flagged) in pts {
        if flagged {
            if !out.last().unwrap().is_empty() {
                out.push(Vec::new());
            }
        } else {
            out.last_mut().unwrap().push((x, y));
        }
    }
    out.retain(|r| r.len() >= 2);
    out
}

/// σ1 against σ2 for each σ3 level: data points and the criterion's curves
/// (direct mode solid, paper mode dashed).
pub fn criterion_svg(
    table: &StressTable,
    fits: &FitSet,
    kind: CriterionKind,
    name: &str,
) -> Result<String> {
    criterion_svg_with_band(table, fits, kind, name, None)
}

/// As [`criterion_svg`], with a band of σ1 per row (low, high; NaN: none at that row),
/// e.g. a posterior's 5–95 % range: per σ3 level shaded between the two edges, each edge
/// dashed in the level's colour.
pub fn criterion_svg_with_band(
    table: &StressTable,
    fits: &FitSet,
    kind: CriterionKind,
    name: &str,
    band: Option<&[(f64, f64)]>,
) -> Result<String> {
    let (levels, level_of) = table.level_of_rows();
    let direct = fits.get(kind, FitMode::Direct);
    let paper = fits.get(kind, FitMode::Paper);
    let s2_min = table
        .rows
        .iter()
        .map(|r| r.sigma2_mpa)
        .fold(f64::INFINITY, f64::min);
    let s2_max = table
        .rows
        .iter()
        .map(|r| r.sigma2_mpa)
        .fold(f64::NEG_INFINITY, f64::max);
    let s1_min = table
        .rows
        .iter()
        .map(|r| r.sigma1_mpa)
        .fold(f64::INFINITY, f64::min);
    let s1_max = table
        .rows
        .iter()
        .map(|r| r.sigma1_mpa)
        .fold(f64::NEG_INFINITY, f64::max);
    // Curves per level over the level's σ2 span, a little beyond.
    let mut curves: Vec<(usize, bool, Vec<(f64, f64, bool)>)> = Vec::new();
    for (l, &s3) in levels.iter().enumerate() {
        let hi = table
            .rows
            .iter()
            .zip(&level_of)
            .filter(|(_, &k)| k == l)
            .map(|(r, _)| r.sigma2_mpa)
            .fold(s3, f64::max);
        let hi = s3 + (hi - s3) * 1.08 + 1e-9;
        for (solid, f) in [(true, direct), (false, paper)] {
            let Some(f) = f else { continue };
            let pts = (0..=48)
                .map(|i| {
                    let s2 = s3 + (hi - s3) * i as f64 / 48.0;
                    let p = f.model.predict(s2, s3);
                    (s2, p.sigma1_mpa, p.flagged)
                })
                .collect();
            curves.push((l, solid, pts));
        }
    }
    let cy: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.2.iter().filter(|p| !p.2).map(|p| p.1))
        .collect();
    let banded: Vec<f64> = band
        .into_iter()
        .flatten()
        .flat_map(|b| [b.0, b.1])
        .filter(|v| v.is_finite())
        .collect();
    let y_lo = cy.iter().chain(&banded).copied().fold(s1_min, f64::min);
    let y_hi = cy
        .iter()
        .copied()
        .fold(s1_max, f64::max)
        .min(s1_max + 1.0 * (s1_max - s1_min).max(1.0))
        .max(banded.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let pad_y = 0.05 * (y_hi - y_lo).max(1e-3);
    let pad_x = 0.05 * (s2_max - s2_min).max(1e-3);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 650)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let rmse = |m: FitMode| fits.rmse(kind, m);
        let title = format!(
            "{name}: {} (RMSE direct {:.3}, paper {:.3} MPa)",
            kind.label(),
            rmse(FitMode::Direct),
            rmse(FitMode::Paper)
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(
                (s2_min - pad_x)..(s2_max + pad_x),
                (y_lo - pad_y)..(y_hi + pad_y),
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("σ2 (MPa)")
            .y_desc("σ1 (MPa)")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .max_light_lines(1)
            .draw()
            .map_err(err)?;
        let x_range = (s2_min - pad_x, s2_max + pad_x);
        let y_range = (y_lo - pad_y, y_hi + pad_y);
        if let Some(band) = band {
            for l in 0..levels.len() {
                let c = colour(l);
                let mut pts: Vec<(f64, f64, f64)> = table
                    .rows
                    .iter()
                    .zip(&level_of)
                    .zip(band)
                    .filter(|((_, &k), b)| k == l && b.0.is_finite() && b.1.is_finite())
                    .map(|((r, _), b)| (r.sigma2_mpa, b.0, b.1))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let lo: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
                let hi: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.2)).collect();
                if pts.len() > 1 {
                    let ring: Vec<(f64, f64)> = lo.iter().chain(hi.iter().rev()).copied().collect();
                    chart
                        .draw_series(std::iter::once(Polygon::new(ring, c.mix(0.15).filled())))
                        .map_err(err)?;
                    for edge in [lo, hi] {
                        chart
                            .draw_series(DashedLineSeries::new(edge, 4, 3, c.stroke_width(1)))
                            .map_err(err)?;
                    }
                } else {
                    // one state at this level: the band as a bar
                    for p in &pts {
                        chart
                            .draw_series(std::iter::once(PathElement::new(
                                vec![(p.0, p.1), (p.0, p.2)],
                                c.stroke_width(3),
                            )))
                            .map_err(err)?;
                    }
                }
            }
        }
        for (l, solid, pts) in &curves {
            let c = colour(*l);
            let inside = runs(pts)
                .into_iter()
                .flat_map(|r| clip_polyline(&r, x_range, y_range));
            for run in inside {
                if *solid {
                    chart
                        .draw_series(LineSeries::new(run, c.stroke_width(2)))
                        .map_err(err)?;
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(run, 6, 4, c.mix(0.7).stroke_width(1)))
                        .map_err(err)?;
                }
            }
        }
        for (l, &s3) in levels.iter().enumerate() {
            let c = colour(l);
            let pts: Vec<(f64, f64)> = table
                .rows
                .iter()
                .zip(&level_of)
                .filter(|(_, &k)| k == l)
                .map(|(r, _)| (r.sigma2_mpa, r.sigma1_mpa))
                .collect();
            chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 4, c.filled())))
                .map_err(err)?
                .label(format!("σ3 = {} MPa", short(s3)))
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
        }
        // Flagged data points (no σ1 ≥ σ2 under the direct fit) get a black ring.
        if let Some(d) = direct {
            let flagged: Vec<(f64, f64)> = d
                .flagged_rows
                .iter()
                .map(|&i| (table.rows[i].sigma2_mpa, table.rows[i].sigma1_mpa))
                .collect();
            if !flagged.is_empty() {
                chart
                    .draw_series(
                        flagged
                            .into_iter()
                            .map(|p| Circle::new(p, 7, BLACK.stroke_width(2))),
                    )
                    .map_err(err)?
                    .label("flagged: no σ1 ≥ σ2 (predicted σ2)")
                    .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
            }
        }
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(err)?
            .label("direct fit")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        if paper.is_some() {
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                .map_err(err)?
                .label("paper fit")
                .legend(|(x, y)| {
                    plotters::element::DashedPathElement::new(
                        vec![(x, y), (x + 22, y)],
                        6,
                        4,
                        BLACK.mix(0.7),
                    )
                });
        }
        if band.is_some() {
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                .map_err(err)?
                .label("posterior 5–95 % band")
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 20, y + 5)], BLACK.mix(0.15).filled())
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Blue (low) to red (high) on t ∈ [0, 1].
fn heat(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * t) as u8;
    if t < 0.5 {
        let t2 = t * 2.0;
        RGBColor(
            (49.0 + (255.0 - 49.0) * t2) as u8,
            (54.0 + (255.0 - 54.0) * t2) as u8,
            (149.0 + (191.0 - 149.0) * t2) as u8,
        )
    } else {
        let _ = lerp;
        let t2 = (t - 0.5) * 2.0;
        RGBColor(
            255,
            (255.0 - (255.0 - 50.0) * t2) as u8,
            (191.0 - (191.0 - 38.0) * t2) as u8,
        )
    }
}

/// Heat map of σ1 RMSE over (c, φ) on a log colour scale, best point marked. At most
/// 50×50 cells are drawn (the data file holds the full grid).
pub fn map_svg(map: &RmseMap, name: &str) -> Result<String> {
    let (nc, np) = (map.c_mpa.len(), map.phi_deg.len());
    let stride = nc.max(np).div_ceil(50).max(1);
    let finite: Vec<f64> = map
        .rmse_mpa
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let lo = finite
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .max(1e-12);
    let hi = finite
        .iter()
        .copied()
        .fold(0.0, f64::max)
        .min(lo * 100.0)
        .max(lo * 1.0001);
    let t = |v: f64| {
        if v.is_finite() {
            ((v.max(lo)).ln() - lo.ln()) / (hi.ln() - lo.ln())
        } else {
            1.0
        }
    };
    let dc = (map.c_mpa[nc - 1] - map.c_mpa[0]) / (nc.max(2) - 1) as f64;
    let dp = (map.phi_deg[np - 1] - map.phi_deg[0]) / (np.max(2) - 1) as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 650)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (main, bar) = root.split_horizontally(790);
        let title = format!(
            "{name}: {} σ1 RMSE over (c, φ); min {:.3} MPa at c = {:.3} MPa, φ = {:.2}°",
            map.criterion.label(),
            map.best_rmse_mpa,
            map.best_c_mpa,
            map.best_phi_deg
        );
        let mut chart = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 16))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (map.c_mpa[0] - dc / 2.0)..(map.c_mpa[nc - 1] + dc / 2.0),
                (map.phi_deg[0] - dp / 2.0)..(map.phi_deg[np - 1] + dp / 2.0),
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("c (MPa)")
            .y_desc("φ (°)")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(err)?;
        let mut cells = Vec::new();
        for ip in (0..np).step_by(stride) {
            for ic in (0..nc).step_by(stride) {
                let v = map.rmse_mpa[ip * nc + ic];
                let (c0, p0) = (map.c_mpa[ic] - dc / 2.0, map.phi_deg[ip] - dp / 2.0);
                let (c1, p1) = (c0 + dc * stride as f64, p0 + dp * stride as f64);
                cells.push(Rectangle::new([(c0, p0), (c1, p1)], heat(t(v)).filled()));
            }
        }
        chart.draw_series(cells).map_err(err)?;
        chart
            .draw_series(std::iter::once(Cross::new(
                (map.best_c_mpa, map.best_phi_deg),
                8,
                BLACK.stroke_width(2),
            )))
            .map_err(err)?;
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(50)
            .margin_bottom(60)
            .y_label_area_size(60)
            .caption("RMSE (MPa)", ("sans-serif", 14))
            .build_cartesian_2d(0.0..1.0, (lo.ln())..(hi.ln()))
            .map_err(err)?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .label_style(("sans-serif", 13))
            .y_label_formatter(&|v| plot_num(v.exp()))
            .draw()
            .map_err(err)?;
        let steps = 40;
        cb.draw_series((0..steps).map(|i| {
            let a = lo.ln() + (hi.ln() - lo.ln()) * i as f64 / steps as f64;
            let b = lo.ln() + (hi.ln() - lo.ln()) * (i + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                heat((i as f64 + 0.5) / steps as f64).filled(),
            )
        }))
        .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// σ1 RMSE of the modified Mogi against β (each β with its regressed a, b).
pub fn beta_svg(curve: &BetaCurve, name: &str) -> Result<String> {
    let pts: Vec<(f64, f64)> = curve
        .beta
        .iter()
        .zip(&curve.rmse_mpa)
        .filter(|(_, r)| r.is_finite())
        .map(|(b, r)| (*b, *r))
        .collect();
    let lo = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let hi = pts.iter().map(|p| p.1).fold(0.0, f64::max);
    let pad = 0.05 * (hi - lo).max(1e-6);
    let bi = curve.best_index;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 550)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let title = format!(
            "{name}: modified Mogi σ1 RMSE against β (best β = {:.3}, {:.3} MPa)",
            curve.beta[bi], curve.rmse_mpa[bi]
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("β (weight of σ2)")
            .y_desc("σ1 RMSE (MPa)")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(clipped_line(&chart, &pts, colour(0).stroke_width(2)))
            .map_err(err)?
            .label("RMSE, τoct = a(σ1 + βσ2 + σ3) + b regressed per β")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour(0).stroke_width(2))
            });
        chart
            .draw_series(std::iter::once(Circle::new(
                (curve.beta[bi], curve.rmse_mpa[bi]),
                6,
                colour(3).filled(),
            )))
            .map_err(err)?
            .label("least RMSE")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, colour(3).filled()));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Grouped bars of direct-mode σ1 RMSE per criterion for several data sets, each
/// normalised by that set's Mohr–Coulomb RMSE (so rocks of different strength compare).
pub fn comparison_svg(sets: &[(String, FitSet)], kinds: &[CriterionKind]) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let nk = kinds.len();
        let rel = |s: &FitSet, k: CriterionKind| {
            s.rmse(k, FitMode::Direct) / s.rmse(CriterionKind::MohrCoulomb, FitMode::Direct)
        };
        let y_hi = sets
            .iter()
            .flat_map(|(_, s)| kinds.iter().map(move |&k| rel(s, k)))
            .filter(|v| v.is_finite())
            .fold(1.0f64, f64::max)
            .min(4.0)
            * 1.45; // headroom for the legend above the bars
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "σ1 RMSE relative to Mohr–Coulomb (direct fits)",
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..sets.len() as f64, 0.0..y_hi)
            .map_err(err)?;
        let names: Vec<String> = sets.iter().map(|s| s.0.clone()).collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .max_light_lines(1)
            .x_labels(sets.len() * 2 + 1)
            .x_label_formatter(&|x| {
                let i = x.floor() as usize;
                if (x - i as f64 - 0.5).abs() < 0.01 && i < names.len() {
                    names[i].clone()
                } else {
                    String::new()
                }
            })
            .y_desc("RMSE / RMSE(Mohr–Coulomb)")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(err)?;
        let w = 0.8 / nk as f64;
        for (j, &k) in kinds.iter().enumerate() {
            let c = colour(j);
            chart
                .draw_series(sets.iter().enumerate().map(|(i, (_, s))| {
                    let x0 = i as f64 + 0.1 + j as f64 * w;
                    Rectangle::new([(x0, 0.0), (x0 + w * 0.9, rel(s, k).min(y_hi))], c.filled())
                }))
                .map_err(err)?
                .label(k.label())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], c.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::criteria::mohr_coulomb::MohrCoulomb;
    use crate::criteria::{fit_all, FitOptions, Model};

    /// Every x,y pair of every `points="…"` attribute of an SVG.
    fn polyline_points(svg: &str) -> Vec<(f64, f64)> {
        svg.split("points=\"")
            .skip(1)
            .flat_map(|s| s.split('"').next().unwrap().split_whitespace())
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect()
    }

    #[test]
    fn a_curve_far_outside_the_plotted_range_is_clipped_to_the_picture() {
        let table = StressTable::from_triples(
            "far",
            &[
                (0.0, 0.0, 10.0),
                (0.0, 4.0, 12.0),
                (5.0, 5.0, 30.0),
                (5.0, 15.0, 34.0),
            ],
        );
        let opts = FitOptions {
            kinds: vec![CriterionKind::MohrCoulomb],
            keep_maps: false,
            ..FitOptions::default()
        };
        let mut fits = fit_all(&table, &opts);
        // σ1 = 10 + 1e5·σ3: in the chart at σ3 = 0, 5·10⁵ MPa (10⁷ pixels up) at σ3 = 5
        for f in &mut fits.fits {
            f.model = Model::MohrCoulomb(MohrCoulomb {
                c0_mpa: 10.0,
                q: 1e5,
            });
        }
        let svg = criterion_svg(&table, &fits, CriterionKind::MohrCoulomb, "far").unwrap();
        let pts = polyline_points(&svg);
        assert!(pts.len() >= 4, "the σ3 = 0 curves are drawn: {pts:?}");
        for (x, y) in pts {
            assert!(
                (0.0..=900.0).contains(&x) && (0.0..=650.0).contains(&y),
                "({x}, {y}) off the picture"
            );
        }
    }
}

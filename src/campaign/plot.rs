//! Small SVG line charts for campaign and study reports: series of points with optional
//! error bars (seed scatter), drawn with plotters into a string.

use anyhow::Result;
use plotters::prelude::*;

use crate::svg::{clipped_line, colour, err};

/// One series: label, points (x, y, ± error), and whether to join the points.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64, f64)>,
    pub line: bool,
    /// Dashed-looking (thin, lighter) style.
    pub light: bool,
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-9 + hi.abs() * 0.02);
    (lo - pad, hi + pad)
}

/// An XY chart as SVG text. `x_ticks`: labels for categorical x (x = 0, 1, …).
pub fn chart_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    x_ticks: Option<&[String]>,
) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let all = || series.iter().flat_map(|s| s.points.iter());
        let (x0, x1) = range(all().map(|p| p.0));
        let (y0, y1) = range(all().flat_map(|p| [p.1 - p.2.max(0.0), p.1 + p.2.max(0.0)]));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let ticks: Option<Vec<String>> = x_ticks.map(|t| t.to_vec());
        let fmt = move |x: &f64| -> String {
            match &ticks {
                Some(t) => {
                    let i = x.round();
                    if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < t.len() {
                        t[i as usize].clone()
                    } else {
                        String::new()
                    }
                }
                None => crate::criteria::plot::short(*x),
            }
        };
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&fmt)
            .draw()
            .map_err(err)?;
        for (i, s) in series.iter().enumerate() {
            let c = colour(i);
            let style = if s.light {
                c.mix(0.55).stroke_width(1)
            } else {
                c.stroke_width(2)
            };
            let line: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, p.1)).collect();
            // a missing (non-finite) point is left out: it breaks the line and gets no marker
            let pts: Vec<(f64, f64)> = line
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            if s.line && pts.len() > 1 {
                chart
                    .draw_series(clipped_line(&chart, &line, style))
                    .map_err(err)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c));
            }
            let marked = chart
                .draw_series(pts.iter().map(|&(x, y)| Circle::new((x, y), 3, c.filled())))
                .map_err(err)?;
            if !(s.line && pts.len() > 1) {
                marked
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 8, y), 3, c.filled()));
            }
            let bars: Vec<_> = s
                .points
                .iter()
                .filter(|p| p.2 > 0.0 && p.2.is_finite() && p.0.is_finite() && p.1.is_finite())
                .map(|&(x, y, e)| PathElement::new(vec![(x, y - e), (x, y + e)], c.stroke_width(1)))
                .collect();
            chart.draw_series(bars).map_err(err)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.85))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

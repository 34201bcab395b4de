//! SVG pictures of a test: stress against axial and lateral strain (wall
//! method and measurement sphere), and cumulative crack counts by mode
//! against axial strain.

use std::path::Path;

use anyhow::{anyhow, Result};
use plotters::prelude::*;

use super::result::TestResult;
use crate::svg::clipped_line;

fn range(vals: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let lo = vals.clone().fold(f64::INFINITY, f64::min);
    let hi = vals.fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-12);
    (lo - pad, hi + pad)
}

/// Two panels: stress–strain (axial and lateral branches) and cracks vs strain.
pub fn write_stress_strain_svg(path: &Path, result: &TestResult) -> Result<()> {
    let c = &result.curve;
    let brazilian = result.tensile_strength_pa.is_some();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (820, 900)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let (top, bottom) = root.split_vertically(560);
        let pct = |e: f64| 100.0 * e;
        let mpa = |s: f64| 1e-6 * s;
        let xs = c.iter().flat_map(|p| {
            [
                pct(p.axial_strain),
                if brazilian {
                    0.0
                } else {
                    pct(p.lateral_strain)
                },
            ]
        });
        let (x0, x1) = range(xs);
        let ys = c
            .iter()
            .flat_map(|p| [mpa(p.axial_stress_pa), mpa(p.sphere_axial_pa), 0.0]);
        let (y0, y1) = range(ys);
        let title = format!(
            "{} — wall peak {:.3} MPa, sphere peak {:.3} MPa",
            result.test.name(),
            mpa(result.peak_stress_pa),
            mpa(result.sphere_peak_stress_pa)
        );
        let mut chart = ChartBuilder::on(&top)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| anyhow!("{e}"))?;
        let (xl, yl) = if brazilian {
            ("platen displacement / D (%)", "2P/(πDt) (MPa)")
        } else {
            (
                "strain (%): axial > 0, lateral < 0",
                "axial stress σ1 (MPa)",
            )
        };
        let (fx, fy) = (tick_format(x1 - x0), tick_format(y1 - y0));
        chart
            .configure_mesh()
            .x_desc(xl)
            .y_desc(yl)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        let blue = RGBColor(30, 60, 200);
        let orange = RGBColor(230, 120, 20);
        let green = RGBColor(20, 140, 60);
        chart
            .draw_series(clipped_line(
                &chart,
                &c.iter()
                    .map(|p| (pct(p.axial_strain), mpa(p.axial_stress_pa)))
                    .collect::<Vec<_>>(),
                blue.stroke_width(2),
            ))
            .map_err(|e| anyhow!("{e}"))?
            .label(if brazilian {
                "wall method vs platen displacement / D"
            } else {
                "wall method vs axial strain"
            })
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2))
            });
        let sphere_label = if brazilian {
            "measurement sphere −σxx"
        } else {
            "measurement sphere σzz"
        };
        chart
            .draw_series(clipped_line(
                &chart,
                &c.iter()
                    .map(|p| (pct(p.axial_strain), mpa(p.sphere_axial_pa)))
                    .collect::<Vec<_>>(),
                orange,
            ))
            .map_err(|e| anyhow!("{e}"))?
            .label(sphere_label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], orange));
        if !brazilian {
            chart
                .draw_series(clipped_line(
                    &chart,
                    &c.iter()
                        .map(|p| (pct(p.lateral_strain), mpa(p.axial_stress_pa)))
                        .collect::<Vec<_>>(),
                    green.stroke_width(2),
                ))
                .map_err(|e| anyhow!("{e}"))?
                .label("wall method vs lateral strain")
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], green.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.85))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;

        let (cx0, cx1) = range(c.iter().map(|p| pct(p.axial_strain)));
        let cmax = c
            .iter()
            .map(|p| p.cracks_tension.max(p.cracks_shear))
            .max()
            .unwrap_or(0)
            .max(1);
        let cmax = (cmax as f64 * 1.05).ceil();
        let mut chart = ChartBuilder::on(&bottom)
            .caption("cracks (bond breaks) by mode", ("sans-serif", 16))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(cx0..cx1, 0.0..cmax)
            .map_err(|e| anyhow!("{e}"))?;
        let fcx = tick_format(cx1 - cx0);
        chart
            .configure_mesh()
            .x_label_formatter(&fcx)
            // Crack counts are whole numbers: ticks read 500, not 500.0.
            .y_label_formatter(&|v: &f64| format!("{v:.0}"))
            .x_desc(if brazilian {
                "platen displacement / D (%)"
            } else {
                "axial strain (%)"
            })
            .y_desc("cumulative cracks (count)")
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        let red = RGBColor(200, 30, 30);
        chart
            .draw_series(clipped_line(
                &chart,
                &c.iter()
                    .map(|p| (pct(p.axial_strain), p.cracks_tension as f64))
                    .collect::<Vec<_>>(),
                red.stroke_width(2),
            ))
            .map_err(|e| anyhow!("{e}"))?
            .label("tensile")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], red.stroke_width(2)));
        chart
            .draw_series(clipped_line(
                &chart,
                &c.iter()
                    .map(|p| (pct(p.axial_strain), p.cracks_shear as f64))
                    .collect::<Vec<_>>(),
                blue.stroke_width(2),
            ))
            .map_err(|e| anyhow!("{e}"))?
            .label("shear")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2))
            });
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.85))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    crate::io::write_atomic(path, svg.as_bytes())
}

/// Tick labels with as many decimals as a span of about 8 ticks needs, and never "-0.0"
/// (a tick at zero reached from below).
fn tick_format(span: f64) -> impl Fn(&f64) -> String {
    let d = if span > 0.0 && span.is_finite() {
        (-(span / 8.0).log10()).ceil().clamp(0.0, 9.0) as usize
    } else {
        1
    };
    move |v: &f64| {
        let s = format!("{v:.d$}");
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    }
}

#[cfg(test)]
mod tick_tests {
    #[test]
    fn no_negative_zero_and_enough_decimals() {
        let f = super::tick_format(0.4);
        assert_eq!(f(&-0.00001), "0.00");
        assert_eq!(f(&-0.05), "-0.05");
        assert_eq!(super::tick_format(800.0)(&500.0), "500");
    }
}

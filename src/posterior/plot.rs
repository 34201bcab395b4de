//! The corner plot: each knob's marginal histogram on the diagonal (the calibrated value
//! and the 90 % interval marked) and every pair's draws below it, in log knob units.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;

use super::pipeline::{thinned, Posterior};
use super::summary::{quantile, NOT_IDENTIFIED_FRACTION};
use crate::svg::{colour, err};

const BINS: usize = 30;
const CELL: u32 = 190;

pub fn write_corner_svg(path: &Path, p: &Posterior) -> Result<()> {
    let d = p.axes.len();
    let s = &p.chain.samples;
    let shown: Vec<&Vec<f64>> = thinned(s.len(), 1500).into_iter().map(|i| &s[i]).collect();
    let mut svg = String::new();
    {
        let side = CELL * d as u32 + 40;
        let root = SVGBackend::with_string(&mut svg, (side, side)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root
            .titled(
                &format!(
                    "posterior of the knobs (log axes; interval narrower than {:.0} % of the prior's: identified)",
                    NOT_IDENTIFIED_FRACTION * 100.0
                ),
                ("sans-serif", 13),
            )
            .map_err(err)?;
        let cells = root.split_evenly((d, d));
        let lg = |a: &super::design::Axis| (a.lo.log10(), a.hi.log10());
        for i in 0..d {
            for j in 0..=i {
                let area = &cells[i * d + j];
                let (x0, x1) = lg(&p.axes[j]);
                let xj = |u: f64| p.axes[j].value(u).log10();
                if i == j {
                    let mut counts = vec![0usize; BINS];
                    for x in s {
                        let b = ((x[j] * BINS as f64) as usize).min(BINS - 1);
                        counts[b] += 1;
                    }
                    let top = *counts.iter().max().unwrap_or(&1) as f64 * 1.1;
                    let mut ch = ChartBuilder::on(area)
                        .margin(6)
                        .x_label_area_size(28)
                        .y_label_area_size(10)
                        .caption(p.axes[j].knob.label(), ("sans-serif", 12))
                        .build_cartesian_2d(x0..x1, 0.0..top.max(1.0))
                        .map_err(err)?;
                    ch.configure_mesh()
                        .disable_y_mesh()
                        .disable_y_axis()
                        .x_labels(4)
                        .x_desc("log10")
                        .draw()
                        .map_err(err)?;
                    ch.draw_series(counts.iter().enumerate().map(|(b, &c)| {
                        let a = xj(b as f64 / BINS as f64);
                        let e = xj((b + 1) as f64 / BINS as f64);
                        Rectangle::new([(a, 0.0), (e, c as f64)], colour(0).mix(0.6).filled())
                    }))
                    .map_err(err)?;
                    let mut u: Vec<f64> = s.iter().map(|x| x[j]).collect();
                    u.sort_by(|a, b| a.total_cmp(b));
                    for q in [0.05, 0.95] {
                        let x = xj(quantile(&u, q));
                        ch.draw_series(std::iter::once(PathElement::new(
                            vec![(x, 0.0), (x, top)],
                            colour(7).stroke_width(1),
                        )))
                        .map_err(err)?;
                    }
                    let pt = p.axes[j].point.log10();
                    ch.draw_series(std::iter::once(PathElement::new(
                        vec![(pt, 0.0), (pt, top)],
                        colour(3).stroke_width(2),
                    )))
                    .map_err(err)?;
                } else {
                    let (y0, y1) = lg(&p.axes[i]);
                    let yi = |u: f64| p.axes[i].value(u).log10();
                    let mut ch = ChartBuilder::on(area)
                        .margin(6)
                        .x_label_area_size(28)
                        .y_label_area_size(40)
                        .build_cartesian_2d(x0..x1, y0..y1)
                        .map_err(err)?;
                    ch.configure_mesh()
                        .x_labels(4)
                        .y_labels(4)
                        .disable_mesh()
                        .draw()
                        .map_err(err)?;
                    ch.draw_series(shown.iter().map(|x| {
                        Circle::new((xj(x[j]), yi(x[i])), 1, colour(0).mix(0.3).filled())
                    }))
                    .map_err(err)?;
                    ch.draw_series(p.design.iter().map(|pt| {
                        Cross::new((xj(pt.u[j]), yi(pt.u[i])), 3, colour(7).stroke_width(1))
                    }))
                    .map_err(err)?;
                    ch.draw_series(std::iter::once(Circle::new(
                        (p.axes[j].point.log10(), p.axes[i].point.log10()),
                        4,
                        colour(3).filled(),
                    )))
                    .map_err(err)?;
                }
            }
        }
        root.present().map_err(err)?;
    }
    crate::io::write_atomic(path, svg.as_bytes())
}

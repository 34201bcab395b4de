//! SVG figures of a calibration: σ1 against σ3 for the lab and the model with
//! their Mohr–Coulomb lines (the paper's Fig. 3), and lab-vs-model stress–strain
//! curves (axial and lateral strain against axial stress).

use std::path::Path;

use anyhow::{anyhow, Result};
use plotters::prelude::*;

use super::driver::{Calibration, ModelProps};
use super::virtual_tests::VirtualTest;
use crate::measured::{fit_mohr_coulomb, LabData, MacroProps};
use crate::svg::clipped_line;

const LAB: RGBColor = RGBColor(20, 20, 20);
const PAPER: RGBColor = RGBColor(200, 40, 40);
const POLISH: RGBColor = RGBColor(30, 90, 200);

fn model_points(m: &ModelProps) -> Vec<(f64, f64, f64)> {
    m.tests
        .iter()
        .filter(|t| t.test.is_compression())
        .map(|t| (t.test.sigma3_mpa(), t.peak_mpa.mean, t.peak_mpa.std))
        .collect()
}

/// σ1 vs σ3: lab tests, model means ± seed std, and each one's Mohr–Coulomb line.
pub fn write_sigma1_sigma3_svg(path: &Path, lab: &LabData, cal: &Calibration) -> Result<()> {
    let lab_pts: Vec<(f64, f64)> = lab
        .compression
        .iter()
        .filter(|t| t.kind != crate::measured::CompressionKind::TrueTriaxial)
        .map(|t| (t.sigma3_mpa, t.sigma1_peak_mpa))
        .collect();
    let mut models = vec![(
        "model, σ̄c = τ̄c (paper-style)",
        PAPER,
        model_points(&cal.model),
    )];
    if let Some((_, m)) = &cal.polished {
        models.push(("model, polished (σ̄c ≠ τ̄c)", POLISH, model_points(m)));
    }
    let x_max = lab_pts.iter().map(|p| p.0).fold(0.5, f64::max) * 1.15;
    let y_max = lab_pts
        .iter()
        .map(|p| p.1)
        .chain(models.iter().flat_map(|m| m.2.iter().map(|p| p.1 + p.2)))
        .fold(1.0, f64::max)
        * 1.15;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 540)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let mut ch = ChartBuilder::on(&root)
            .caption(
                format!("{}: peak σ1 against σ3", lab.name),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..x_max, 0.0..y_max)
            .map_err(|e| anyhow!("{e}"))?;
        ch.configure_mesh()
            .x_desc("σ3 (MPa)")
            .y_desc("σ1 at peak (MPa)")
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        let line = |pts: &[(f64, f64)]| -> Option<Vec<(f64, f64)>> {
            let f = fit_mohr_coulomb(pts)?;
            Some(vec![(0.0, f.c0_mpa), (x_max, f.c0_mpa + f.q * x_max)])
        };
        ch.draw_series(
            lab_pts
                .iter()
                .map(|&(x, y)| Circle::new((x, y), 5, LAB.filled())),
        )
        .map_err(|e| anyhow!("{e}"))?
        .label("lab")
        .legend(|(x, y)| Circle::new((x, y), 5, LAB.filled()));
        if let Some(l) = line(&lab_pts) {
            let f = fit_mohr_coulomb(&lab_pts).unwrap();
            ch.draw_series(clipped_line(&ch, &l, LAB.stroke_width(1)))
                .map_err(|e| anyhow!("{e}"))?
                .label(format!(
                    "lab Mohr–Coulomb: c = {:.2} MPa, φ = {:.1}°",
                    f.cohesion_mpa, f.friction_angle_deg
                ))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], LAB));
        }
        let n_models = models.len();
        for (k, (name, col, pts)) in models.iter().enumerate() {
            let col = *col;
            // side by side where both models are shown, so neither hides the other
            let dx = (k as f64 - 0.5 * (n_models as f64 - 1.0)) * 0.012 * x_max;
            let pts: Vec<(f64, f64, f64)> = pts.iter().map(|&(x, y, s)| (x + dx, y, s)).collect();
            // error bars as plain paths (plotters' ErrorBar needs a feature the crate leaves off)
            ch.draw_series(pts.iter().map(|&(x, y, s)| {
                PathElement::new(vec![(x, y - s), (x, y + s)], col.stroke_width(2))
            }))
            .map_err(|e| anyhow!("{e}"))?;
            ch.draw_series(
                pts.iter()
                    .map(|&(x, y, _)| TriangleMarker::new((x, y), 7, col.filled())),
            )
            .map_err(|e| anyhow!("{e}"))?
            .label(format!("{name}: mean ± seed std"))
            .legend(move |(x, y)| TriangleMarker::new((x, y), 6, col.filled()));
            let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.0 - dx, p.1)).collect();
            if let (Some(l), Some(f)) = (line(&xy), fit_mohr_coulomb(&xy)) {
                ch.draw_series(clipped_line(&ch, &l, col.stroke_width(2)))
                    .map_err(|e| anyhow!("{e}"))?
                    .label(format!(
                        "c = {:.2} MPa, φ = {:.1}°",
                        f.cohesion_mpa, f.friction_angle_deg
                    ))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                    });
            }
        }
        ch.configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    crate::io::write_atomic(path, svg.as_bytes())
}

/// UCS stress–strain: the model's per-seed curves (axial strain right, lateral
/// strain left of zero) against the lab's curves, or, where the lab has none,
/// its E as a line up to its mean UCS.
pub fn write_stress_strain_svg(
    path: &Path,
    lab: &LabData,
    mac: &MacroProps,
    cal: &Calibration,
) -> Result<()> {
    let ucs_of = |m: &ModelProps| {
        m.tests
            .iter()
            .find(|t| t.test == VirtualTest::ucs())
            .cloned()
    };
    let mut sets = vec![("model, paper-style", PAPER, ucs_of(&cal.model))];
    if let Some((_, m)) = &cal.polished {
        sets.push(("model, polished", POLISH, ucs_of(m)));
    }
    let lab_curves: Vec<_> = lab
        .ucs_tests()
        .filter_map(|t| t.curve.as_ref().map(|c| (t.id.clone(), c)))
        .collect();
    let mut x_max: f64 = 0.0;
    let mut x_min: f64 = 0.0;
    let mut y_max: f64 = mac
        .ucs_mpa
        .as_ref()
        .map_or(1.0, |s| s.mean + s.std_or_zero());
    for (_, _, s) in &sets {
        for o in s.iter().flat_map(|s| &s.outcomes) {
            x_max = x_max.max(o.curve.axial_strain.iter().cloned().fold(0.0, f64::max));
            if let Some(l) = &o.curve.lateral_strain {
                x_min = x_min.min(l.iter().cloned().fold(0.0, f64::min));
            }
            y_max = y_max.max(o.curve.axial_stress_mpa.iter().cloned().fold(0.0, f64::max));
        }
    }
    for (_, c) in &lab_curves {
        x_max = x_max.max(c.axial_strain.iter().cloned().fold(0.0, f64::max));
        if let Some(l) = &c.lateral_strain {
            x_min = x_min.min(l.iter().cloned().fold(0.0, f64::min));
        }
        y_max = y_max.max(c.axial_stress_mpa.iter().cloned().fold(0.0, f64::max));
    }
    // post-peak dilation runs the lateral strain far out; show it to twice the axial
    // range so the pre-peak part (where ν is read) keeps most of the width
    let x_min = x_min.max(-2.0 * x_max);
    let lat_floor = x_min * 100.0;
    let (x_min, x_max, y_max) = (
        x_min * 100.0 * 1.1 - 0.02,
        x_max * 100.0 * 1.1 + 0.02,
        y_max * 1.12,
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 540)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let mut ch = ChartBuilder::on(&root)
            .caption(
                format!("{}: UCS stress–strain, lab and model", lab.name),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(x_min..x_max, 0.0..y_max)
            .map_err(|e| anyhow!("{e}"))?;
        ch.configure_mesh()
            .x_desc("strain (%): lateral < 0 < axial")
            .y_desc("axial stress (MPa)")
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        for (name, col, s) in &sets {
            let col = *col;
            let Some(s) = s else { continue };
            for (i, o) in s.outcomes.iter().enumerate() {
                let c = &o.curve;
                let ax: Vec<(f64, f64)> = c
                    .axial_strain
                    .iter()
                    .zip(&c.axial_stress_mpa)
                    .map(|(e, s)| (e * 100.0, *s))
                    .collect();
                let series = ch
                    .draw_series(clipped_line(&ch, &ax, col.stroke_width(2)))
                    .map_err(|e| anyhow!("{e}"))?;
                if i == 0 {
                    series
                        .label(format!("{name} ({} seeds)", s.outcomes.len()))
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                        });
                }
                if let Some(l) = &c.lateral_strain {
                    let lat: Vec<(f64, f64)> = l
                        .iter()
                        .zip(&c.axial_stress_mpa)
                        .map(|(e, s)| (e * 100.0, *s))
                        .take_while(|p| p.0 >= lat_floor)
                        .collect();
                    ch.draw_series(clipped_line(&ch, &lat, col.mix(0.6).stroke_width(1)))
                        .map_err(|e| anyhow!("{e}"))?;
                }
            }
        }
        if lab_curves.is_empty() {
            if let (Some(e), Some(u)) = (&mac.youngs_modulus_gpa, &mac.ucs_mpa) {
                let eps = u.mean / (e.mean * 1000.0) * 100.0;
                ch.draw_series(clipped_line(
                    &ch,
                    &vec![(0.0, 0.0), (eps, u.mean)],
                    LAB.stroke_width(2),
                ))
                .map_err(|e| anyhow!("{e}"))?
                .label(format!(
                    "lab: no curve measured; E = {:.2} GPa up to mean UCS",
                    e.mean
                ))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], LAB.stroke_width(2)));
                if let Some(nu) = &mac.poisson_ratio {
                    ch.draw_series(clipped_line(
                        &ch,
                        &vec![(0.0, 0.0), (-eps * nu.mean, u.mean)],
                        LAB.stroke_width(1),
                    ))
                    .map_err(|e| anyhow!("{e}"))?
                    .label(format!("lab: lateral with ν = {:.2}", nu.mean))
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], LAB));
                }
                ch.draw_series(
                    lab.ucs_tests()
                        .map(|t| Circle::new((eps, t.sigma1_peak_mpa), 4, LAB.filled())),
                )
                .map_err(|e| anyhow!("{e}"))?;
            }
        } else {
            for (i, (_, c)) in lab_curves.iter().enumerate() {
                let ax: Vec<(f64, f64)> = c
                    .axial_strain
                    .iter()
                    .zip(&c.axial_stress_mpa)
                    .map(|(e, s)| (e * 100.0, *s))
                    .collect();
                let s = ch
                    .draw_series(clipped_line(&ch, &ax, LAB.stroke_width(2)))
                    .map_err(|e| anyhow!("{e}"))?;
                if i == 0 {
                    s.label("lab").legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], LAB.stroke_width(2))
                    });
                }
                if let Some(l) = &c.lateral_strain {
                    let lat: Vec<(f64, f64)> = l
                        .iter()
                        .zip(&c.axial_stress_mpa)
                        .map(|(e, s)| (e * 100.0, *s))
                        .collect();
                    ch.draw_series(clipped_line(&ch, &lat, LAB.stroke_width(1)))
                        .map_err(|e| anyhow!("{e}"))?;
                }
            }
        }
        ch.configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    crate::io::write_atomic(path, svg.as_bytes())
}

//! Crack normals as stereonet data: lower-hemisphere equal-area (Schmidt)
//! projection about the σ1 (z) axis, and an SVG stereonet in the style of the
//! paper's Fig. 20 (tensile and shear cracks in two colours).

use std::path::Path;

use anyhow::{anyhow, Result};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::result::CrackRecord;

/// One crack normal on the net. x east (+x), y north (+y), unit circle = horizontal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StereoPoint {
    /// Azimuth of the downward normal, degrees clockwise from +y.
    pub trend_deg: f64,
    /// Angle below the x–y plane, degrees (90 = normal along σ1).
    pub plunge_deg: f64,
    pub x: f64,
    pub y: f64,
    pub tensile: bool,
}

/// Equal-area lower-hemisphere projection of a (not necessarily unit) normal.
pub fn project(normal: [f64; 3], tensile: bool) -> Option<StereoPoint> {
    let len = (normal[0].powi(2) + normal[1].powi(2) + normal[2].powi(2)).sqrt();
    if !(len > 0.0) {
        return None;
    }
    let mut n = normal.map(|c| c / len);
    if n[2] > 0.0 {
        n = n.map(|c| -c); // the lower hemisphere: a normal and its opposite are one plane
    }
    let theta = (-n[2]).clamp(-1.0, 1.0).acos(); // angle from straight down
    let r = std::f64::consts::SQRT_2 * (0.5 * theta).sin();
    let az = n[0].atan2(n[1]);
    let (x, y) = if r > 0.0 {
        (r * az.sin(), r * az.cos())
    } else {
        (0.0, 0.0)
    };
    Some(StereoPoint {
        trend_deg: az.to_degrees().rem_euclid(360.0),
        plunge_deg: 90.0 - theta.to_degrees(),
        x,
        y,
        tensile,
    })
}

/// Project every crack.
pub fn stereonet_points(cracks: &[CrackRecord]) -> Vec<StereoPoint> {
    cracks
        .iter()
        .filter_map(|c| project(c.normal, c.tensile))
        .collect()
}

/// Write an SVG equal-area stereonet of crack normals.
pub fn write_stereonet_svg(path: &Path, points: &[StereoPoint], title: &str) -> Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (620, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let (nt, ns) = points.iter().fold(
            (0, 0),
            |(t, s), p| if p.tensile { (t + 1, s) } else { (t, s + 1) },
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{title} (tensile {nt}, shear {ns})"),
                ("sans-serif", 18),
            )
            .margin(15)
            .build_cartesian_2d(-1.15f64..1.15f64, -1.15f64..1.15f64)
            .map_err(|e| anyhow!("{e}"))?;
        let circle: Vec<(f64, f64)> = (0..=360)
            .map(|d| {
                let a = (d as f64).to_radians();
                (a.cos(), a.sin())
            })
            .collect();
        chart
            .draw_series(LineSeries::new(circle, BLACK.stroke_width(2)))
            .map_err(|e| anyhow!("{e}"))?;
        // Graticule: small circles of plunge 30° and 60°, and the two axes.
        for plunge in [30.0f64, 60.0] {
            let r = std::f64::consts::SQRT_2 * (0.5 * (90.0 - plunge).to_radians()).sin();
            let ring: Vec<(f64, f64)> = (0..=360)
                .map(|d| {
                    let a = (d as f64).to_radians();
                    (r * a.cos(), r * a.sin())
                })
                .collect();
            chart
                .draw_series(LineSeries::new(ring, RGBColor(190, 190, 190)))
                .map_err(|e| anyhow!("{e}"))?;
        }
        for seg in [[(-1.0, 0.0), (1.0, 0.0)], [(0.0, -1.0), (0.0, 1.0)]] {
            chart
                .draw_series(LineSeries::new(seg, RGBColor(190, 190, 190)))
                .map_err(|e| anyhow!("{e}"))?;
        }
        let red = RGBColor(200, 30, 30);
        let blue = RGBColor(30, 60, 200);
        chart
            .draw_series(
                points
                    .iter()
                    .filter(|p| p.tensile)
                    .map(|p| Circle::new((p.x, p.y), 2, red.filled())),
            )
            .map_err(|e| anyhow!("{e}"))?
            .label("tensile crack normal")
            .legend(move |(x, y)| Circle::new((x, y), 4, red.filled()));
        chart
            .draw_series(
                points
                    .iter()
                    .filter(|p| !p.tensile)
                    .map(|p| TriangleMarker::new((p.x, p.y), 3, blue.filled())),
            )
            .map_err(|e| anyhow!("{e}"))?
            .label("shear crack normal")
            .legend(move |(x, y)| TriangleMarker::new((x, y), 4, blue.filled()));
        for (txt, x, y) in [("N (+y)", -0.08, 1.1), ("E (+x)", 1.01, 0.04)] {
            chart
                .draw_series(std::iter::once(Text::new(txt, (x, y), ("sans-serif", 13))))
                .map_err(|e| anyhow!("{e}"))?;
        }
        chart
            .draw_series(std::iter::once(Text::new(
                "equal area, lower hemisphere, centre = σ1 axis (z)",
                (-1.12, -1.1),
                ("sans-serif", 12),
            )))
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    crate::io::write_atomic(path, svg.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_closed_forms() {
        // Vertical normal → centre; horizontal → unit circle; 45° → r = √2·sin(22.5°).
        let p = project([0.0, 0.0, 1.0], true).unwrap();
        assert!(p.x.abs() < 1e-12 && p.y.abs() < 1e-12 && (p.plunge_deg - 90.0).abs() < 1e-9);
        let p = project([1.0, 0.0, 0.0], false).unwrap();
        assert!(
            (p.x - 1.0).abs() < 1e-12 && p.y.abs() < 1e-12 && (p.trend_deg - 90.0).abs() < 1e-9
        );
        let p = project([0.0, 1.0, 1.0], true).unwrap();
        let r = std::f64::consts::SQRT_2 * (22.5f64).to_radians().sin();
        // the normal is flipped down: (0, −1, −1)/√2 → trend 180°, plunge 45°
        assert!(
            (p.y + r).abs() < 1e-12
                && (p.trend_deg - 180.0).abs() < 1e-9
                && (p.plunge_deg - 45.0).abs() < 1e-9
        );
        assert!(project([0.0; 3], true).is_none());
    }

    #[test]
    fn equal_area_uniform_normals_fill_the_net_evenly() {
        // Uniform directions on the sphere → uniform density on the disc: half the points
        // fall inside r = 1/√2.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let n = 20000;
        let inside = (0..n)
            .filter(|_| {
                let z: f64 = rng.gen_range(-1.0..1.0);
                let a: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
                let s = (1.0 - z * z).sqrt();
                let p = project([s * a.cos(), s * a.sin(), z], true).unwrap();
                p.x * p.x + p.y * p.y < 0.5
            })
            .count();
        let frac = inside as f64 / n as f64;
        assert!((frac - 0.5).abs() < 0.015, "{frac}");
    }

    #[test]
    fn svg_is_written() {
        let dir = std::env::temp_dir().join(format!("rockfit-stereo-{}", std::process::id()));
        let path = dir.join("net.svg");
        let pts: Vec<_> = [[1.0, 0.2, 0.3], [0.0, 0.3, -1.0]]
            .iter()
            .enumerate()
            .filter_map(|(i, n)| project(*n, i == 0))
            .collect();
        write_stereonet_svg(&path, &pts, "test").unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("<svg") && text.contains("tensile"));
        std::fs::remove_dir_all(dir).ok();
    }
}

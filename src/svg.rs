//! What every SVG plot of the crate shares: the palette, the plotting error, and the
//! clipping of polylines to the plotted rectangle (plotters does integer pixel
//! arithmetic that overflows on points far outside the chart, so nothing unclipped
//! may reach it).

use anyhow::anyhow;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The report palette (matplotlib's tab10), shared by every SVG plot of the crate.
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A plotters error as an anyhow error (every SVG plot of the crate uses it).
pub(crate) fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("plotting: {e:?}")
}

/// The part of segment a→b inside [x0, x1] × [y0, y1] as parameters (t0, t1) on it
/// (Liang–Barsky), or None when it misses the rectangle.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// A polyline cut to the plotted rectangle: the runs of it inside x_range × y_range,
/// each to be drawn as its own line. A non-finite point breaks the line; a run that
/// leaves the rectangle ends on its edge and the next starts where it comes back.
pub fn clip_polyline(
    pts: &[(f64, f64)],
    x_range: (f64, f64),
    y_range: (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let at = |a: (f64, f64), b: (f64, f64), t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    // whether the last segment kept its end point, so the next one continues the run
    let mut open = false;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let finite = a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite();
        match clip_segment(a, b, x_range, y_range).filter(|_| finite) {
            Some((t0, t1)) => {
                if !(open && t0 == 0.0) {
                    out.push(std::mem::take(&mut run));
                    run.push(if t0 == 0.0 { a } else { at(a, b, t0) });
                }
                run.push(if t1 == 1.0 { b } else { at(a, b, t1) });
                open = t1 == 1.0;
            }
            None => open = false,
        }
    }
    out.push(run);
    out.retain(|r| r.len() >= 2);
    out
}

/// A curve as path elements clipped to the chart's ranges, one per run inside it:
/// draw it with `chart.draw_series(clipped_line(&chart, &pts, style))` where a
/// `LineSeries` would go.
pub fn clipped_line<DB: DrawingBackend>(
    chart: &ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    pts: &[(f64, f64)],
    style: impl Into<ShapeStyle>,
) -> Vec<PathElement<(f64, f64)>> {
    let (x, y) = (chart.x_range(), chart.y_range());
    let style = style.into();
    clip_polyline(pts, (x.start, x.end), (y.start, y.end))
        .into_iter()
        .map(|run| PathElement::new(run, style))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_curve_inside_is_kept_whole() {
        let pts = vec![(0.0, 0.0), (0.5, 0.5), (1.0, 0.2)];
        assert_eq!(clip_polyline(&pts, (0.0, 1.0), (0.0, 1.0)), vec![pts]);
    }

    #[test]
    fn a_curve_leaving_and_coming_back_is_split_on_the_edges() {
        let pts = vec![(0.0, 0.5), (1.0, 1e12), (2.0, 0.5)];
        let runs = clip_polyline(&pts, (0.0, 2.0), (0.0, 1.0));
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0][0], (0.0, 0.5));
        assert!((runs[0][1].1 - 1.0).abs() < 1e-12 && runs[0][1].0 < 1e-9);
        assert!((runs[1][0].1 - 1.0).abs() < 1e-12 && runs[1][0].0 > 2.0 - 1e-9);
        assert_eq!(runs[1][1], (2.0, 0.5));
    }

    #[test]
    fn non_finite_points_break_the_line_and_misses_vanish() {
        let pts = vec![
            (0.0, 0.1),
            (0.1, 0.2),
            (0.2, f64::NAN),
            (0.3, 0.2),
            (0.4, 0.3),
        ];
        let runs = clip_polyline(&pts, (0.0, 1.0), (0.0, 1.0));
        assert_eq!(
            runs,
            vec![vec![(0.0, 0.1), (0.1, 0.2)], vec![(0.3, 0.2), (0.4, 0.3)]]
        );
        assert!(clip_polyline(&[(5.0, 5.0), (6.0, 7.0)], (0.0, 1.0), (0.0, 1.0)).is_empty());
    }
}

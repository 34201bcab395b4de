//! The crate's one mean and standard deviation and its one least-squares line: lab
//! scatter, seed scatter, campaign statistics, curve slopes and the criteria's
//! regressions all go through these, with one rule for a single value.

/// Mean and sample standard deviation (n − 1) of a list; None for an empty list. With
/// one value the standard deviation is None: one value says nothing of the scatter
/// (callers that need a number, e.g. a noise band, read that as zero scatter).
pub fn mean_std(v: &[f64]) -> Option<(f64, Option<f64>)> {
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let std = (v.len() > 1)
        .then(|| (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    Some((mean, std))
}

/// Median, minimum and maximum of a list (the middle two averaged for an even count);
/// None for an empty list or one holding a NaN.
pub fn median_range(v: &[f64]) -> Option<(f64, f64, f64)> {
    if v.is_empty() || v.iter().any(|x| x.is_nan()) {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    let median = if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    };
    Some((median, s[0], s[n - 1]))
}

/// Intercept and slope of y = b + m·x by least squares; None with fewer than two
/// points or when x has no spread (below 10⁻⁶ of its mean, in any unit).
pub fn line(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    if x.len() < 2 || x.len() != y.len() {
        return None;
    }
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    if !(sxx > 1e-12 * n * mx * mx) || sxx == 0.0 {
        return None;
    }
    let m = sxy / sxx;
    Some((my - m * mx, m))
}

/// Least-squares slope of y on x (see [`line`]).
pub fn slope(x: &[f64], y: &[f64]) -> Option<f64> {
    line(x, y).map(|l| l.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_lists() {
        assert_eq!(median_range(&[3.0, 1.0, 2.0]), Some((2.0, 1.0, 3.0)));
        assert_eq!(median_range(&[4.0, 1.0, 2.0, 3.0]), Some((2.5, 1.0, 4.0)));
        assert_eq!(median_range(&[]), None);
        assert_eq!(median_range(&[1.0, f64::NAN]), None);
    }

    #[test]
    fn one_value_has_no_scatter_and_a_line_needs_spread() {
        assert_eq!(mean_std(&[]), None);
        assert_eq!(mean_std(&[2.0]), Some((2.0, None)));
        let (m, s) = mean_std(&[1.0, 2.0, 3.0]).unwrap();
        assert_eq!((m, s), (2.0, Some(1.0)));
        let (b, k) = line(&[1e-4, 2e-4, 3e-4], &[1.0, 3.0, 5.0]).unwrap();
        assert!((k - 2e4).abs() < 1e-6 && (b + 1.0).abs() < 1e-9, "{b} {k}");
        assert_eq!(line(&[5.0, 5.0, 5.0], &[1.0, 2.0, 3.0]), None);
        assert_eq!(line(&[1.0], &[1.0]), None);
    }
}

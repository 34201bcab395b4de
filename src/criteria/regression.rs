//! Ordinary least-squares straight lines, as the paper's spreadsheet trendlines do
//! (σ1 on σ3, τoct on σ1+σ3, √J2 on J1, and log–log for power laws).

pub use crate::stats::line;

/// (a, n) of y = a·xⁿ by least squares on ln y against ln x, using the pairs with x, y > 0.
pub fn power(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let (lx, ly): (Vec<f64>, Vec<f64>) = x
        .iter()
        .zip(y)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0)
        .map(|(a, b)| (a.ln(), b.ln()))
        .unzip();
    let (b, n) = line(&lx, &ly)?;
    Some((b.exp(), n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_lines_and_powers() {
        let x = [1.0, 2.0, 3.0, 5.0];
        let y: Vec<f64> = x.iter().map(|v| 2.0 + 0.5 * v).collect();
        let (b, m) = line(&x, &y).unwrap();
        assert!((b - 2.0).abs() < 1e-12 && (m - 0.5).abs() < 1e-12);
        let y: Vec<f64> = x.iter().map(|v: &f64| 3.0 * v.powf(0.7)).collect();
        let (a, n) = power(&x, &y).unwrap();
        assert!((a - 3.0).abs() < 1e-12 && (n - 0.7).abs() < 1e-12);
        assert!(line(&[1.0, 1.0], &[2.0, 3.0]).is_none());
    }
}

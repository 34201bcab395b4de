//! Reading E and ν off a measured stress–strain curve the way a lab does: the
//! tangent at 50 % of the peak, a least-squares slope over the pre-peak points
//! between 40 % and 60 % of the peak (interpolated when too few points lie there).

use super::data::Curve;

/// Tangent Young's modulus (MPa per unit strain → returned in GPa) and
/// Poisson's ratio at 50 % of the peak; ν is None without a lateral strain.
pub fn modulus_at_half_peak(c: &Curve) -> Option<(f64, Option<f64>)> {
    let n = c.len();
    if n < 2 {
        return None;
    }
    let (ipk, peak) = c
        .axial_stress_mpa
        .iter()
        .enumerate()
        .fold(
            (0, f64::MIN),
            |acc, (i, &s)| if s > acc.1 { (i, s) } else { acc },
        );
    if ipk == 0 || peak <= 0.0 {
        return None;
    }
    let (lo, hi) = (0.4 * peak, 0.6 * peak);
    let idx: Vec<usize> = (0..=ipk)
        .filter(|&i| (lo..=hi).contains(&c.axial_stress_mpa[i]))
        .collect();
    let (xs, ys, ls): (Vec<f64>, Vec<f64>, Option<Vec<f64>>) = if idx.len() >= 3 {
        (
            idx.iter().map(|&i| c.axial_strain[i]).collect(),
            idx.iter().map(|&i| c.axial_stress_mpa[i]).collect(),
            c.lateral_strain
                .as_ref()
                .map(|l| idx.iter().map(|&i| l[i]).collect()),
        )
    } else {
        // too few points in the window: secant between the first crossings of 40 % and 60 %
        let at = |level: f64| -> Option<(f64, Option<f64>)> {
            let k = (1..=ipk).find(|&k| c.axial_stress_mpa[k] >= level)?;
            let (s0, s1) = (c.axial_stress_mpa[k - 1], c.axial_stress_mpa[k]);
            let w = if s1 > s0 {
                (level - s0) / (s1 - s0)
            } else {
                1.0
            };
            let e = c.axial_strain[k - 1] + w * (c.axial_strain[k] - c.axial_strain[k - 1]);
            let l = c
                .lateral_strain
                .as_ref()
                .map(|l| l[k - 1] + w * (l[k] - l[k - 1]));
            Some((e, l))
        };
        let (a, b) = (at(lo)?, at(hi)?);
        (
            vec![a.0, b.0],
            vec![lo, hi],
            a.1.zip(b.1).map(|(x, y)| vec![x, y]),
        )
    };
    let e_mpa = slope(&xs, &ys)?;
    let nu = ls.and_then(|l| slope(&xs, &l)).map(|s| -s);
    Some((e_mpa / 1000.0, nu))
}

/// Least-squares slope of y on x; None when x does not vary.
pub fn slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_curve_gives_its_modulus_and_ratio() {
        // σ = 1000 MPa·ε up to ε = 0.005, then softening; lateral = −0.25 ε
        let mut c = Curve {
            lateral_strain: Some(vec![]),
            ..Default::default()
        };
        for i in 0..=70 {
            let e = i as f64 * 1e-4;
            let s = if e <= 0.005 {
                1000.0 * e
            } else {
                5.0 - 800.0 * (e - 0.005)
            };
            c.axial_strain.push(e);
            c.axial_stress_mpa.push(s);
            c.lateral_strain.as_mut().unwrap().push(-0.25 * e);
        }
        let (e_gpa, nu) = modulus_at_half_peak(&c).unwrap();
        assert!((e_gpa - 1.0).abs() < 1e-9, "{e_gpa}");
        assert!((nu.unwrap() - 0.25).abs() < 1e-9);
    }
}

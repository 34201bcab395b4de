//! The post-peak stop rule that ends a virtual test once the peak is certainly behind
//! it. Curves are read (peak, E and ν at 50 % of peak) by `measured::curve::analyse`,
//! the same function that reads measured curves, re-exported here.

pub use crate::measured::curve::analyse;

/// The post-peak stop rule, fed one point at a time.
#[derive(Clone, Debug)]
pub struct StopRule {
    /// Stop once the increment falls below this fraction of the peak increment.
    pub fraction: f64,
    /// Stop at this strain regardless.
    pub max_strain: f64,
    /// The drop only counts beyond this strain (ignores start-up noise).
    pub min_strain: f64,
    /// The drop only counts once the strain exceeds the peak strain by this fraction of it
    /// (0 = at once). The Brazilian test uses it: a contact crushing under a platen drops
    /// the load for a moment, and the disc reloads to its real (splitting) peak.
    pub persist_ratio: f64,
    base: Option<f64>,
    peak: f64,
    peak_strain: f64,
}

/// What the stop rule says about the latest point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopVerdict {
    Continue,
    PostPeakDrop,
    StrainLimit,
}

impl StopRule {
    pub fn new(fraction: f64, max_strain: f64, min_strain: f64) -> Self {
        Self {
            fraction,
            max_strain,
            min_strain,
            persist_ratio: 0.0,
            base: None,
            peak: 0.0,
            peak_strain: 0.0,
        }
    }
    /// Builder: see `persist_ratio`.
    pub fn with_persistence(mut self, ratio: f64) -> Self {
        self.persist_ratio = ratio;
        self
    }
    /// Feed a point (strain from the start of loading, stress, bonds broken so far); the
    /// first point is the base. A drop counts only once a bond has broken: before that it
    /// is the platens' start-up ringing, not failure. Under the loading-rate schedule ×4 the
    /// 1e-4 `min_strain` comes after 126–189 steps, and samples with most contacts gapped
    /// (stress near zero until the gaps close) were stopped there at a 0.04 MPa "peak"
    /// with no crack (reports/extensions, 2026-12-17: 6 of 315 tests, some at the constant
    /// rate before).
    pub fn feed(&mut self, strain: f64, stress: f64, bonds_broken: usize) -> StopVerdict {
        let base = *self.base.get_or_insert(stress);
        let q = stress - base;
        if q > self.peak {
            self.peak = q;
            self.peak_strain = strain;
        }
        if strain >= self.max_strain {
            return StopVerdict::StrainLimit;
        }
        let persisted = strain >= self.peak_strain * (1.0 + self.persist_ratio);
        if strain >= self.min_strain
            && bonds_broken > 0
            && persisted
            && self.peak > 0.0
            && q < self.fraction * self.peak
        {
            return StopVerdict::PostPeakDrop;
        }
        StopVerdict::Continue
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Linear-elastic then softening curve with known E and ν.
    fn synthetic(e: f64, nu: f64, s0: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (mut x, mut y, mut l) = (vec![], vec![], vec![]);
        let peak_strain = 0.005;
        for i in 0..=200 {
            let eps = i as f64 * 5e-5;
            let q = if eps <= peak_strain {
                e * eps
            } else {
                e * peak_strain - 0.5 * e * (eps - peak_strain)
            };
            x.push(eps);
            y.push(s0 + q);
            l.push(-nu * eps);
        }
        (x, y, l)
    }

    #[test]
    fn linear_curve_recovers_e_nu_and_peak() {
        let (x, y, l) = synthetic(1.0e9, 0.22, 0.0);
        let r = analyse(&x, &y, &l).unwrap();
        assert!((r.peak_pa - 5.0e6).abs() < 1.0);
        assert!((r.peak_strain - 0.005).abs() < 1e-12);
        for e in [r.e_tangent_pa, r.e_secant_pa] {
            assert!((e / 1.0e9 - 1.0).abs() < 1e-9, "E {e}");
        }
        for nu in [r.nu_tangent, r.nu_secant] {
            assert!((nu - 0.22).abs() < 1e-9, "nu {nu}");
        }
    }

    #[test]
    fn confined_curve_uses_the_increment_and_tangent_differs_from_secant_on_a_toe() {
        let (x, y, l) = synthetic(2.0e9, 0.3, 1.0e6);
        let r = analyse(&x, &y, &l).unwrap();
        assert!((r.peak_pa - 11.0e6).abs() < 1.0);
        assert!((r.e_tangent_pa / 2.0e9 - 1.0).abs() < 1e-9);
        // Concave toe: σ = E ε²/(2 ε_t) below ε_t, then linear; tangent > secant at 50 %.
        let et = 0.002;
        let x: Vec<f64> = (0..=100).map(|i| i as f64 * 1e-4).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|&e| {
                if e < et {
                    1e9 * e * e / (2.0 * et)
                } else {
                    1e9 * (e - et / 2.0)
                }
            })
            .collect();
        let l = vec![0.0; x.len()];
        let r = analyse(&x, &y, &l).unwrap();
        assert!(
            (r.e_tangent_pa / 1e9 - 1.0).abs() < 1e-6,
            "{}",
            r.e_tangent_pa
        );
        assert!(r.e_secant_pa < 0.95e9);
    }

    #[test]
    fn stop_rule_waits_for_the_drop_and_the_strain_limit() {
        let mut rule = StopRule::new(0.8, 0.01, 1e-4);
        assert_eq!(rule.feed(0.0, 2.0e6, 1), StopVerdict::Continue);
        assert_eq!(rule.feed(0.001, 4.0e6, 1), StopVerdict::Continue);
        // Increment 1.9e6 ≥ 0.8 × 2e6 goes on; 1.5e6 stops.
        assert_eq!(rule.feed(0.002, 3.9e6, 1), StopVerdict::Continue);
        assert_eq!(rule.feed(0.003, 3.5e6, 1), StopVerdict::PostPeakDrop);
        let mut rule = StopRule::new(0.8, 0.01, 1e-4);
        rule.feed(0.0, 0.0, 1);
        assert_eq!(rule.feed(0.011, 1.0, 1), StopVerdict::StrainLimit);
        // With persistence 0.5 a drop right after the peak (at 0.002) is ignored until the
        // strain passes 1.5 × 0.002; a reload to a higher peak moves that point on.
        let mut rule = StopRule::new(0.8, 0.1, 1e-4).with_persistence(0.5);
        rule.feed(0.0, 0.0, 1);
        assert_eq!(rule.feed(0.002, 1.0, 1), StopVerdict::Continue);
        assert_eq!(rule.feed(0.0025, 0.5, 1), StopVerdict::Continue);
        assert_eq!(rule.feed(0.004, 2.0, 1), StopVerdict::Continue);
        assert_eq!(rule.feed(0.005, 1.0, 1), StopVerdict::Continue);
        assert_eq!(rule.feed(0.006, 1.0, 1), StopVerdict::PostPeakDrop);
        // A drop with no bond broken (start-up ringing in the toe of a gapped sample) goes
        // on; the first broken bond lets the same drop count.
        let mut rule = StopRule::new(0.8, 0.1, 1e-4);
        rule.feed(0.0, 0.0, 0);
        assert_eq!(rule.feed(1e-4, 4.0e4, 0), StopVerdict::Continue);
        assert_eq!(rule.feed(2e-4, 1.0e4, 0), StopVerdict::Continue);
        assert_eq!(rule.feed(3e-4, 1.0e4, 1), StopVerdict::PostPeakDrop);
    }

    #[test]
    fn degenerate_curves_give_none() {
        assert!(analyse(&[0.0, 1.0], &[0.0, 1.0], &[0.0, 0.0]).is_none());
        assert!(analyse(&[0.0, 1.0, 2.0], &[3.0, 2.0, 1.0], &[0.0; 3]).is_none());
    }
}

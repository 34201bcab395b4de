//! Nelder–Mead minimisation through argmin: a problem wrapping any cost closure,
//! a simplex built around a start point, and the best point found.

use argmin::core::{CostFunction, Error, Executor};
use argmin::solver::neldermead::NelderMead;

struct Problem<'a, F: Fn(&[f64]) -> f64> {
    cost: &'a F,
}

impl<F: Fn(&[f64]) -> f64> CostFunction for Problem<'_, F> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Self::Param) -> Result<f64, Error> {
        Ok((self.cost)(p))
    }
}

/// Minimise `cost` from `x0` with initial simplex steps `step` (one per coordinate).
/// Stops when the simplex's cost spread falls below 1e-11 of the start cost (or after
/// `max_iters`). Returns the best point and its cost; never worse than `x0`.
pub fn minimize(
    cost: &impl Fn(&[f64]) -> f64,
    x0: &[f64],
    step: &[f64],
    max_iters: u64,
) -> (Vec<f64>, f64) {
    let f0 = cost(x0);
    let mut simplex = vec![x0.to_vec()];
    for (i, s) in step.iter().enumerate() {
        let mut v = x0.to_vec();
        v[i] += s;
        simplex.push(v);
    }
    let solver =
        match NelderMead::new(simplex).with_sd_tolerance(1e-11 * (1.0 + f0.abs().min(1e20))) {
            Ok(s) => s,
            Err(_) => return (x0.to_vec(), f0),
        };
    let res = Executor::new(Problem { cost }, solver)
        .configure(|st| st.max_iters(max_iters))
        .run();
    match res {
        Ok(r) => {
            let best = r.state.best_param.clone();
            let fb = r.state.best_cost;
            match best {
                Some(b) if fb < f0 => (b, fb),
                _ => (x0.to_vec(), f0),
            }
        }
        Err(_) => (x0.to_vec(), f0),
    }
}

/// Simplex steps: 10 % of each coordinate, at least `floor`.
pub fn default_steps(x0: &[f64], floor: f64) -> Vec<f64> {
    x0.iter().map(|v| (0.1 * v.abs()).max(floor)).collect()
}

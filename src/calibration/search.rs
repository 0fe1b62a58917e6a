//! One-dimensional minimisation over an interval with argmin.

use argmin::core::{CostFunction, Error, Executor};
use argmin::solver::brent::BrentOpt;

/// Grid intervals of the first scan: the fitted objective is a low-order polynomial, so one
/// bracket in 200 contains the global minimum and Brent's method refines it.
const SCAN_INTERVALS: usize = 200;

struct Cost<F>(F);

impl<F: Fn(f64) -> f64> CostFunction for Cost<F> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, x: &f64) -> Result<f64, Error> {
        Ok((self.0)(*x))
    }
}

/// The x in [lo, hi] minimising `f`: a grid scan finds the best bracket (Brent alone finds only
/// a local minimum, and a squared error of a quadratic fit can have two), then argmin's
/// `BrentOpt` refines inside it. Returns the grid point if Brent does no better.
pub fn minimise(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Result<f64, Error> {
    let step = (hi - lo) / SCAN_INTERVALS as f64;
    let grid = |i: usize| lo + step * i as f64;
    let values: Vec<f64> = (0..=SCAN_INTERVALS).map(|i| f(grid(i))).collect();
    let best = (0..=SCAN_INTERVALS)
        .min_by(|&a, &b| values[a].total_cmp(&values[b]))
        .unwrap_or(0);
    let (a, b) = (
        grid(best.saturating_sub(1)),
        grid((best + 1).min(SCAN_INTERVALS)),
    );
    let x_grid = grid(best);
    if b <= a {
        return Ok(x_grid);
    }
    let result = Executor::new(Cost(&f), BrentOpt::new(a, b))
        .configure(|state| state.max_iters(100))
        .run()?;
    let x = result.state().best_param.unwrap_or(x_grid).clamp(lo, hi);
    Ok(if f(x) <= f(x_grid) { x } else { x_grid })
}

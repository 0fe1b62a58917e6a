//! Least-squares polynomial fits of a mean angle against the friction angle.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// c0 + c1 x + c2 x^2 + ...; x is the friction angle [deg], the value an angle [deg].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Polynomial {
    /// Coefficients, constant first.
    pub coefficients: Vec<f64>,
}

impl Polynomial {
    /// The least-squares polynomial of `degree` through `points` (x, y); None when there are
    /// fewer distinct x than coefficients. x is centred and scaled before solving, so the normal
    /// equations of a quadratic in degrees stay well conditioned.
    pub fn fit(points: &[(f64, f64)], degree: usize) -> Option<Self> {
        let mut xs: Vec<f64> = points.iter().map(|p| p.0).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        if xs.len() <= degree {
            return None;
        }
        let centre = 0.5 * (xs[0] + xs[xs.len() - 1]);
        let half = (0.5 * (xs[xs.len() - 1] - xs[0])).max(f64::MIN_POSITIVE);
        let a = DMatrix::from_fn(points.len(), degree + 1, |i, j| {
            ((points[i].0 - centre) / half).powi(j as i32)
        });
        let b = DVector::from_iterator(points.len(), points.iter().map(|p| p.1));
        let u = a.svd(true, true).solve(&b, 1e-12).ok()?;
        // Expand sum_j u_j ((x - c)/h)^j into powers of x.
        let mut coefficients = vec![0.0; degree + 1];
        for (j, uj) in u.iter().enumerate() {
            for (k, c) in coefficients.iter_mut().enumerate().take(j + 1) {
                *c += uj * binomial(j, k) * (-centre).powi((j - k) as i32) / half.powi(j as i32);
            }
        }
        coefficients
            .iter()
            .all(|c| c.is_finite())
            .then_some(Self { coefficients })
    }

    pub fn eval(&self, x: f64) -> f64 {
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * x + c)
    }
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

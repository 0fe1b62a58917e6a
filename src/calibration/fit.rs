//! Least-squares polynomial fits of a mean angle against the friction angle, with the
//! uncertainty of the fitted curve and of its slope.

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
    /// fewer distinct x than coefficients.
    pub fn fit(points: &[(f64, f64)], degree: usize) -> Option<Self> {
        ResponseFit::fit(points, degree).map(|f| f.polynomial)
    }

    pub fn eval(&self, x: f64) -> f64 {
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * x + c)
    }
}

/// An ordinary least-squares fit of one angle against the friction angle over individual runs
/// (so an angle with more runs weighs more), with the residual variance of the runs about it:
/// seed noise plus any lack of fit, the variance the fit's uncertainty is built from
/// (Draper & Smith, Applied Regression Analysis, ch. 2-3).
///
/// x is centred and scaled to u = (x - centre) / half in [-1, 1] before solving, so the normal
/// equations of a quadratic in degrees stay well conditioned.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseFit {
    pub polynomial: Polynomial,
    centre: f64,
    half: f64,
    /// Coefficients in u.
    u_coefficients: DVector<f64>,
    /// A^T A of the design matrix A in u, and its inverse: the coefficients' covariance over
    /// the residual variance.
    gram: DMatrix<f64>,
    inverse_gram: DMatrix<f64>,
    /// Sum of squared residuals [deg^2].
    pub residual_ss: f64,
    /// Residual degrees of freedom: runs minus coefficients.
    pub dof: usize,
}

impl ResponseFit {
    /// The fit of `degree` through `points` (friction [deg], angle [deg]); None when there are
    /// fewer distinct friction angles than coefficients.
    pub fn fit(points: &[(f64, f64)], degree: usize) -> Option<Self> {
        let mut xs: Vec<f64> = points.iter().map(|p| p.0).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        if xs.len() <= degree {
            return None;
        }
        let centre = 0.5 * (xs[0] + xs[xs.len() - 1]);
        let half = (0.5 * (xs[xs.len() - 1] - xs[0])).max(f64::MIN_POSITIVE);
        let basis = |x: f64| basis_in_u((x - centre) / half, degree);
        let a = DMatrix::from_fn(points.len(), degree + 1, |i, j| basis(points[i].0)[j]);
        let b = DVector::from_iterator(points.len(), points.iter().map(|p| p.1));
        let gram = a.transpose() * &a;
        let inverse_gram = gram.clone().try_inverse()?;
        let u = &inverse_gram * a.transpose() * &b;
        let residual_ss = (&a * &u - &b).norm_squared();
        // Expand sum_j u_j ((x - c)/h)^j into powers of x.
        let mut coefficients = vec![0.0; degree + 1];
        for (j, uj) in u.iter().enumerate() {
            for (k, c) in coefficients.iter_mut().enumerate().take(j + 1) {
                *c += uj * binomial(j, k) * (-centre).powi((j - k) as i32) / half.powi(j as i32);
            }
        }
        (coefficients.iter().all(|c| c.is_finite()) && residual_ss.is_finite()).then_some(Self {
            polynomial: Polynomial { coefficients },
            centre,
            half,
            u_coefficients: u,
            gram,
            inverse_gram,
            residual_ss,
            dof: points.len() - (degree + 1),
        })
    }

    pub fn degree(&self) -> usize {
        self.u_coefficients.len() - 1
    }

    pub fn eval(&self, x: f64) -> f64 {
        self.polynomial.eval(x)
    }

    /// d angle / d friction at `x` [deg/deg].
    pub fn slope(&self, x: f64) -> f64 {
        self.slope_basis(x).dot(&self.u_coefficients)
    }

    /// The residual variance of a run about the fit [deg^2]; None without residual degrees of
    /// freedom.
    pub fn residual_variance(&self) -> Option<f64> {
        (self.dof > 0).then(|| self.residual_ss / self.dof as f64)
    }

    /// Standard error of the fitted slope at `x` [deg/deg], from the residual variance.
    pub fn slope_se(&self, x: f64) -> Option<f64> {
        let g = self.slope_basis(x);
        Some((self.residual_variance()? * g.dot(&(&self.inverse_gram * &g))).sqrt())
    }

    /// Standard error of the fitted angle at `x` [deg], from the residual variance.
    pub fn value_se(&self, x: f64) -> Option<f64> {
        Some((self.residual_variance()? * self.leverage(x)).sqrt())
    }

    /// b(x)^T (A^T A)^-1 b(x): the variance of the fitted angle at `x` over the residual
    /// variance of a run [-].
    pub fn leverage(&self, x: f64) -> f64 {
        let b = self.value_basis(x);
        b.dot(&(&self.inverse_gram * &b))
    }

    /// sum over `xs` of b(x)^T (A^T A + sum_k n_k b(x_k) b(x_k)^T)^-1 b(x): the variance of
    /// the fitted angle at each x, over the residual variance, after `added` (friction [deg],
    /// runs) were added to the design. What an experimental design minimises to pin the
    /// response across `xs` (a c-optimal criterion; Atkinson, Donev & Tobias, Optimum
    /// Experimental Designs, ch. 10).
    pub fn value_factor_with(&self, xs: &[f64], added: &[(f64, usize)]) -> f64 {
        let mut gram = self.gram.clone();
        for &(xa, n) in added {
            let ba = self.value_basis(xa);
            gram += &ba * ba.transpose() * n as f64;
        }
        let Some(inverse) = gram.try_inverse() else {
            return f64::INFINITY;
        };
        xs.iter()
            .map(|&x| {
                let b = self.value_basis(x);
                b.dot(&(&inverse * &b))
            })
            .sum()
    }

    fn value_basis(&self, x: f64) -> DVector<f64> {
        DVector::from_vec(basis_in_u((x - self.centre) / self.half, self.degree()))
    }

    fn slope_basis(&self, x: f64) -> DVector<f64> {
        let u = (x - self.centre) / self.half;
        DVector::from_iterator(
            self.degree() + 1,
            (0..=self.degree()).map(|j| {
                if j == 0 {
                    0.0
                } else {
                    j as f64 * u.powi(j as i32 - 1) / self.half
                }
            }),
        )
    }
}

fn basis_in_u(u: f64, degree: usize) -> Vec<f64> {
    (0..=degree).map(|j| u.powi(j as i32)).collect()
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

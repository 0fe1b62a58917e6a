//! Least-squares fits of a mean angle against the friction angle, polynomials and a curve that
//! levels off, with the uncertainty of the fitted curve and of its slope.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::search::minimise;

/// c0 + c1 x + c2 x^2 + ...; x is the friction angle \[deg\], the value an angle \[deg\].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Polynomial {
    /// Coefficients, constant first.
    pub coefficients: Vec<f64>,
}

impl Polynomial {
    /// The least-squares polynomial of `degree` through `points` (x, y); None when there are
    /// fewer distinct x than coefficients.
    pub fn fit(points: &[(f64, f64)], degree: usize) -> Option<Self> {
        match ResponseFit::fit(points, degree)?.shape {
            Shape::Polynomial { polynomial, .. } => Some(polynomial),
            Shape::Saturating { .. } => None,
        }
    }

    /// The value at `x`.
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
/// (Draper & Smith, Applied Regression Analysis, ch. 2-3). A [`Shape::Saturating`] fit is
/// nonlinear in its rate; its uncertainty is the linearised one, from the Jacobian at the
/// least-squares point (Seber & Wild, Nonlinear Regression, ch. 2 and 5).
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseFit {
    shape: Shape,
    /// The design (or Jacobian) matrix J, a row per run, J^T J, and its (pseudo-)inverse: the
    /// parameters' covariance over the residual variance.
    design: DMatrix<f64>,
    gram: DMatrix<f64>,
    inverse_gram: DMatrix<f64>,
    /// Sum of squared residuals [deg^2].
    pub residual_ss: f64,
    /// Residual degrees of freedom: runs minus parameters.
    pub dof: usize,
}

/// The curve a [`ResponseFit`] is.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// In x, and its coefficients in u = (x - centre) / half in [-1, 1], where it is solved so
    /// the normal equations of a quadratic in degrees stay well conditioned.
    Polynomial {
        /// The polynomial in x.
        polynomial: Polynomial,
        /// Centre of the fitted x \[deg\].
        centre: f64,
        /// Half the span of the fitted x \[deg\].
        half: f64,
        /// The coefficients in u, constant first.
        u_coefficients: DVector<f64>,
    },
    /// A curve that levels off ([`LevellingCurve`]).
    Saturating(LevellingCurve),
}

/// c0 + c1 (1 - exp(-kappa u)) / kappa with u = (phi - start_deg) / width_deg in [0, 1] over
/// the fitted angles: c0 the angle at start_deg \[deg\], c1 / width_deg the slope there
/// [deg/deg], kappa the fall of the log-slope across the width [-]. A straight line at kappa =
/// 0 and near a quadratic at small kappa; a response that levels off (alpha1 and alpha2 against
/// phi_mu, BENCHMARKS.md 8.3, 10.2) is one exactly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LevellingCurve {
    /// The friction angle where u = 0: the lowest fitted \[deg\].
    pub start_deg: f64,
    /// The span of the fitted friction angles, where u = 1 \[deg\].
    pub width_deg: f64,
    /// c0: the angle at `start_deg` \[deg\].
    pub c0_deg: f64,
    /// c1: the slope at `start_deg` times `width_deg` \[deg\].
    pub c1_deg: f64,
    /// kappa: the fall of the log-slope over the width [-] (0: a straight line).
    pub kappa: f64,
}

impl LevellingCurve {
    fn u(&self, phi: f64) -> f64 {
        (phi - self.start_deg) / self.width_deg
    }

    /// The fitted angle at `phi` \[deg\].
    pub fn eval(&self, phi: f64) -> f64 {
        self.c0_deg + self.c1_deg * rise_basis(self.kappa, self.u(phi))
    }

    /// d angle / d friction at `phi` [deg/deg].
    pub fn slope(&self, phi: f64) -> f64 {
        self.c1_deg * (-self.kappa * self.u(phi)).exp() / self.width_deg
    }

    /// d angle / d (c0, c1, kappa) at `phi`.
    fn value_gradient(&self, phi: f64) -> DVector<f64> {
        let u = self.u(phi);
        DVector::from_vec(vec![
            1.0,
            rise_basis(self.kappa, u),
            self.c1_deg * rise_basis_d_kappa(self.kappa, u),
        ])
    }

    /// d slope / d (c0, c1, kappa) at `phi`.
    fn slope_gradient(&self, phi: f64) -> DVector<f64> {
        let u = self.u(phi);
        let e = (-self.kappa * u).exp() / self.width_deg;
        DVector::from_vec(vec![0.0, e, -self.c1_deg * u * e])
    }
}

/// |kappa| of a [`Shape::Saturating`] fit at most: the slope changes by at most e^8 across the
/// fitted angles.
const MAX_KAPPA: f64 = 8.0;

/// (1 - exp(-k u)) / k, u at k = 0.
fn rise_basis(kappa: f64, u: f64) -> f64 {
    if (kappa * u).abs() < 1e-8 {
        u
    } else {
        -(-kappa * u).exp_m1() / kappa
    }
}

/// d/dk of [`rise_basis`]: (k u e^{-k u} - (1 - e^{-k u})) / k^2, -u^2/2 at k = 0.
fn rise_basis_d_kappa(kappa: f64, u: f64) -> f64 {
    let x = kappa * u;
    if x.abs() < 1e-3 {
        u * u * (-0.5 + x / 3.0 - x * x / 8.0)
    } else {
        (x * (-x).exp() + (-x).exp_m1()) / (kappa * kappa)
    }
}

impl ResponseFit {
    /// The fit of `degree` through `points` (friction \[deg\], angle \[deg\]); None when there are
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
            shape: Shape::Polynomial {
                polynomial: Polynomial { coefficients },
                centre,
                half,
                u_coefficients: u,
            },
            design: a,
            gram,
            inverse_gram,
            residual_ss,
            dof: points.len() - (degree + 1),
        })
    }

    /// The [`Shape::Saturating`] fit through `points` (friction \[deg\], angle \[deg\]): for each
    /// rate kappa the line in (1 - exp(-kappa u)) / kappa is linear least squares, so the rate
    /// is found on its profile over +-`MAX_KAPPA` ([`minimise`]). None with fewer than 4 distinct friction angles (3 parameters and one to spare
    /// for the lack of fit the shape is for).
    pub fn fit_saturating(points: &[(f64, f64)]) -> Option<Self> {
        let mut xs: Vec<f64> = points.iter().map(|p| p.0).collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        if xs.len() < 4 {
            return None;
        }
        let (start, width) = (xs[0], xs[xs.len() - 1] - xs[0]);
        let us: Vec<f64> = points.iter().map(|p| (p.0 - start) / width).collect();
        // The line in the rate's basis g: (c0, c1) and the residual sum of squares, from the
        // sums of the normal equations.
        let n = points.len() as f64;
        let line = |kappa: f64| -> Option<(f64, f64, f64)> {
            let (mut sg, mut sgg, mut sy, mut sgy, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for (&u, p) in us.iter().zip(points) {
                let g = rise_basis(kappa, u);
                (sg, sgg, sy, sgy, syy) = (
                    sg + g,
                    sgg + g * g,
                    sy + p.1,
                    sgy + g * p.1,
                    syy + p.1 * p.1,
                );
            }
            let det = n * sgg - sg * sg;
            if det <= 1e-12 * n * sgg {
                return None;
            }
            let c1 = (n * sgy - sg * sy) / det;
            let c0 = (sy - c1 * sg) / n;
            let rss = syy - c0 * sy - c1 * sgy;
            Some((c0, c1, rss.max(0.0)))
        };
        let rss = |kappa: f64| line(kappa).map_or(f64::INFINITY, |l| l.2);
        let kappa = minimise(rss, -MAX_KAPPA, MAX_KAPPA).ok()?;
        let (c0, c1, residual_ss) = line(kappa)?;
        let curve = LevellingCurve {
            start_deg: start,
            width_deg: width,
            c0_deg: c0,
            c1_deg: c1,
            kappa,
        };
        let jacobian =
            DMatrix::from_fn(points.len(), 3, |i, j| curve.value_gradient(points[i].0)[j]);
        let gram = jacobian.transpose() * &jacobian;
        let inverse_gram = gram.clone().pseudo_inverse(1e-10 * gram.norm()).ok()?;
        (c0.is_finite() && c1.is_finite() && residual_ss.is_finite()).then_some(Self {
            shape: Shape::Saturating(curve),
            design: jacobian,
            gram,
            inverse_gram,
            residual_ss,
            dof: points.len() - 3,
        })
    }

    /// The fitted curve.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The fitted angle at friction angle `x` \[deg\].
    pub fn eval(&self, x: f64) -> f64 {
        match &self.shape {
            Shape::Polynomial { polynomial, .. } => polynomial.eval(x),
            Shape::Saturating(curve) => curve.eval(x),
        }
    }

    /// d angle / d friction at `x` [deg/deg].
    pub fn slope(&self, x: f64) -> f64 {
        match &self.shape {
            Shape::Polynomial { u_coefficients, .. } => self.slope_basis(x).dot(u_coefficients),
            Shape::Saturating(curve) => curve.slope(x),
        }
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

    /// Standard error of the fitted angle at `x` \[deg\], from the residual variance.
    pub fn value_se(&self, x: f64) -> Option<f64> {
        Some((self.residual_variance()? * self.leverage(x)).sqrt())
    }

    /// b(x)^T (A^T A)^-1 b(x): the variance of the fitted angle at `x` over the residual
    /// variance of a run [-].
    pub fn leverage(&self, x: f64) -> f64 {
        let b = self.value_basis(x);
        b.dot(&(&self.inverse_gram * &b))
    }

    /// (J^T J)^-1 J^T K (K^T K)^-1 with J this fit's design and K `other`'s, over the same runs
    /// in the same order: b(x)^T C c(x) is the dot product of the two fits' weights of the runs
    /// in their angles at x, so the angles covary by it times their residuals' covariance
    /// (it is [`Self::leverage`]'s matrix when the two designs are one).
    pub fn cross_gram(&self, other: &ResponseFit) -> DMatrix<f64> {
        &self.inverse_gram * self.design.transpose() * &other.design * &other.inverse_gram
    }

    /// b(x)^T `cross` c(x), with `cross` from [`Self::cross_gram`] of this fit and `other` [-].
    pub fn cross_leverage(&self, other: &ResponseFit, cross: &DMatrix<f64>, x: f64) -> f64 {
        self.value_basis(x).dot(&(cross * other.value_basis(x)))
    }

    /// sum over `xs` of b(x)^T (A^T A + sum_k n_k b(x_k) b(x_k)^T)^-1 b(x): the variance of
    /// the fitted angle at each x, over the residual variance, after `added` (friction \[deg\],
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

    /// d fitted angle / d parameters at `x`.
    fn value_basis(&self, x: f64) -> DVector<f64> {
        match &self.shape {
            Shape::Polynomial {
                centre,
                half,
                u_coefficients,
                ..
            } => DVector::from_vec(basis_in_u((x - centre) / half, u_coefficients.len() - 1)),
            Shape::Saturating(curve) => curve.value_gradient(x),
        }
    }

    /// d slope / d parameters at `x`.
    fn slope_basis(&self, x: f64) -> DVector<f64> {
        match &self.shape {
            Shape::Polynomial {
                centre,
                half,
                u_coefficients,
                ..
            } => {
                let u = (x - centre) / half;
                let degree = u_coefficients.len() - 1;
                DVector::from_iterator(
                    degree + 1,
                    (0..=degree).map(|j| {
                        if j == 0 {
                            0.0
                        } else {
                            j as f64 * u.powi(j as i32 - 1) / half
                        }
                    }),
                )
            }
            Shape::Saturating(curve) => curve.slope_gradient(x),
        }
    }
}

fn basis_in_u(u: f64, degree: usize) -> Vec<f64> {
    (0..=degree).map(|j| u.powi(j as i32)).collect()
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

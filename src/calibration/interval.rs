//! Intervals of the estimates: the set of friction angles at which the local fit is
//! consistent with the lab's mean, by a t test ([`IntervalMethod::Inversion`]), whatever the
//! number of seeds. A seed bootstrap (seeds drawn with replacement, the lab's tests drawn
//! whole) was used from 10 seeds at every angle until it was measured against a lab with a
//! real lab's noise: two tests give three distinct means, and it covered 70-87% where the
//! inversion covers 95-96% (BENCHMARKS.md 9.4). A resampled interval drawn about the fit
//! (runs drawn with its residual variance) covered 88% at 2 replicates where the inversion
//! covers 93% (BENCHMARKS.md A.5): about a fit that misses, resamples stay as narrow
//! as its slope.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

use super::analysis::{CalibrationSettings, Fits, LocalFit, RunMeans};
use super::objective::{LabTarget, Objective};

/// How the interval was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntervalMethod {
    /// The friction angles at which the fitted response is consistent with the lab's mean
    /// (a t test on the local fit at each angle, inverted).
    Inversion,
    /// Not possible (one seed and no residual degrees of freedom): the interval is the whole
    /// range.
    None,
}

/// What the interval is and how it was made.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IntervalReport {
    /// How the interval was made.
    pub method: IntervalMethod,
    /// Its coverage [-] (0.95 by default).
    pub confidence: f64,
    /// Distinct seeds with a deposit, and the lab's tests.
    pub seeds: usize,
    /// Tests in the lab's record.
    pub lab_tests: usize,
    /// At the estimate, the lab mean's share of the variance of the objective's statistic
    /// (the rest is the simulations', the local fit's) [-]; None without residual degrees of
    /// freedom. Near 1, more runs cannot narrow the interval; more lab tests can.
    pub lab_variance_share: Option<f64>,
    /// The degrees of freedom of the inversion's t quantile: the local fit's residual ones
    /// and the lab's tests less one, pooled [-]; None without residual degrees of freedom.
    pub dof: Option<usize>,
    /// What more runs or more lab tests could do to the interval; None without residual
    /// degrees of freedom.
    pub forecast: Option<IntervalForecast>,
    /// The method in words.
    pub note: String,
}

/// Lab tests an [`IntervalForecast`] adds to the lab's.
pub const FORECAST_LAB_TESTS: usize = 4;

/// What more simulations or more lab tests could do to the chosen interval, read at the
/// estimate, where the interval's width scales with the t quantile times the standard error
/// of the objective's statistic.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IntervalForecast {
    /// The most that runs, however many, could narrow the interval by [-]: with the fit's
    /// variance gone and the t quantile become the normal one, 1 - (z / t) sqrt(lab share).
    pub runs_could_narrow_by: f64,
    /// [`FORECAST_LAB_TESTS`].
    pub more_lab_tests: usize,
    /// About the width those lab tests would give, the scatter of a test as now estimated and
    /// the runs as they are \[deg\].
    pub width_with_more_lab_tests_deg: f64,
}

/// The interval of each objective (in [`Objective::ALL`] order) from its local fit \[deg\], and
/// the report of the chosen one (`chosen`, an index into [`Objective::ALL`]).
pub(crate) fn estimate_intervals(
    data: &RunMeans,
    locals: &[LocalFit],
    chosen: usize,
    lab: &LabTarget,
    settings: &CalibrationSettings,
) -> ([[f64; 2]; 3], IntervalReport) {
    let seeds = data.seeds.len();
    let lab_tests = lab.tests.len();
    let mut intervals = [settings.friction_range_deg; 3];
    for (k, (&objective, local)) in Objective::ALL.iter().zip(locals).enumerate() {
        if local.fits.alpha1.dof > 0 {
            intervals[k] = inverted(local, objective, lab, settings);
        }
    }
    let local = &locals[chosen];
    let dof = local.fits.alpha1.dof;
    let test = Consistency::new(
        &local.data,
        &local.fits,
        Objective::ALL[chosen],
        lab,
        settings.confidence,
    );
    let share = test.as_ref().and_then(|c| c.lab_share(local.best));
    let [lo, hi] = intervals[chosen];
    let forecast = test.and_then(|c| c.forecast(local.best, hi - lo));
    let (method, note) = if dof > 0 {
        (
            IntervalMethod::Inversion,
            format!(
                "the friction angles where the local fit ({dof} degrees of freedom, {seeds} \
                 seed(s)) is consistent with the lab's mean of {lab_tests} tests (a t test at \
                 each angle, the scatter of a test's mean pooled from the runs and the lab's \
                 tests, inverted)"
            ),
        )
    } else {
        (
            IntervalMethod::None,
            "one run per coefficient of the local fit leaves no residual to measure the seed \
             noise by: the interval is the whole searched range"
                .to_string(),
        )
    };
    (
        intervals,
        IntervalReport {
            method,
            confidence: settings.confidence,
            seeds,
            lab_tests,
            lab_variance_share: share,
            dof: (dof > 0).then(|| dof + lab_tests.saturating_sub(1)),
            forecast,
            note,
        },
    )
}

/// The correlation of the runs' alpha1 and alpha2 residuals about the fits (a heap that
/// stands higher steepens both angles) [-].
fn residual_correlation(data: &RunMeans, fits: &Fits) -> f64 {
    let (mut s11, mut s22, mut s12) = (0.0, 0.0, 0.0);
    for &(phi, _, a1, a2) in &data.runs {
        let (r1, r2) = (a1 - fits.alpha1.eval(phi), a2 - fits.alpha2.eval(phi));
        s11 += r1 * r1;
        s22 += r2 * r2;
        s12 += r1 * r2;
    }
    if s11 > 0.0 && s22 > 0.0 {
        (s12 / (s11 * s22).sqrt()).clamp(-1.0, 1.0)
    } else {
        0.0
    }
}

/// Grid points over the searched span at which [`inverted`] tests the friction angle.
const INVERSION_GRID: usize = 2000;

/// Whether a friction angle is consistent with the lab on a fit: the objective's statistic, the
/// fitted angle's distance from the lab's mean over its standard error, within the t quantile.
/// A lab test and a simulated test are alike (a deposit of the same grains, read the same
/// way), so the scatter of one test's mean angles is estimated once, pooled from the runs'
/// residuals about the fit (its degrees of freedom) and the spread of the lab's tests (their
/// number less one): the error's variance is that scatter times (leverage of the fit at the
/// angle + 1 / lab tests), on the pooled degrees of freedom (Student's pooled two-sample
/// t, here with a regression on one side). The lab's own spread alone rests on one degree of
/// freedom with the paper's two tests, and an interval built on it (by Welch-Satterthwaite's
/// degrees of freedom) covered 85-92% of noisy synthetic labs (BENCHMARKS.md 9.5). For the
/// combined objective the statistic is Eq. 1's gradient, (f1 - L1) f1' / s1^2 + (f2 - L2) f2'
/// / s2^2, with the slopes taken as known. None without residual degrees of freedom.
struct Consistency<'a> {
    fits: &'a Fits,
    objective: Objective,
    means: (f64, f64),
    scales: (f64, f64),
    /// Pooled variance of one test's mean alpha1 and alpha2 and their covariance [deg^2].
    test_covariance: (f64, f64, f64),
    lab_tests: f64,
    /// The pooled degrees of freedom, the confidence's two-sided quantile level, and the t
    /// quantile there.
    dof: f64,
    level: f64,
    t: f64,
}

/// The variance of a statistic split into the simulations' part (the fit's) and the lab's (its
/// mean's) [deg^2, or the statistic's unit squared].
#[derive(Debug, Clone, Copy, PartialEq)]
struct SplitVariance {
    fit: f64,
    lab: f64,
}

impl SplitVariance {
    fn total(self) -> f64 {
        self.fit + self.lab
    }
}

/// [`Consistency::misfit`]: fit minus lab mean (alpha1, alpha2) \[deg\], and the parts of their
/// variances and covariance [deg^2].
struct Misfit {
    d: (f64, f64),
    v1: SplitVariance,
    v2: SplitVariance,
    c12: SplitVariance,
}

impl<'a> Consistency<'a> {
    fn new(
        data: &RunMeans,
        fits: &'a Fits,
        objective: Objective,
        lab: &LabTarget,
        confidence: f64,
    ) -> Option<Self> {
        let fit_dof = fits.alpha1.dof as f64;
        let (r1, r2) = (
            fits.alpha1.residual_variance()?,
            fits.alpha2.residual_variance()?,
        );
        let n = lab.tests.len() as f64;
        let lab_dof = n - 1.0;
        let (l1, l2, l12) = lab.mean_covariance();
        let pool = |fit: f64, lab: f64| pooled_test_variance(fit, fit_dof, lab, n);
        let rho = residual_correlation(data, fits);
        let dof = fit_dof + lab_dof;
        let level = 0.5 + 0.5 * confidence;
        let t = t_quantile(dof, level)?;
        Some(Self {
            fits,
            objective,
            means: lab.means(),
            scales: lab.scales(),
            test_covariance: (
                pool(r1, l1),
                pool(r2, l2),
                pool(rho * (r1 * r2).sqrt(), l12),
            ),
            lab_tests: n,
            dof,
            level,
            t,
        })
    }

    fn misfit(&self, phi: f64) -> Option<Misfit> {
        let fits = self.fits;
        // Each angle's fit has its own leverage: a levelling curve bends differently in each.
        let split = |var: f64, leverage: f64| SplitVariance {
            fit: var * leverage,
            lab: var / self.lab_tests,
        };
        let (s1, s2, s12) = self.test_covariance;
        Some(Misfit {
            d: (
                fits.alpha1.eval(phi) - self.means.0,
                fits.alpha2.eval(phi) - self.means.1,
            ),
            v1: split(s1, fits.alpha1.leverage(phi)),
            v2: split(s2, fits.alpha2.leverage(phi)),
            c12: split(s12, fits.cross_leverage(phi)),
        })
    }

    /// The objective's statistic at `phi` and the split of its variance.
    fn statistic(&self, phi: f64) -> Option<(f64, SplitVariance)> {
        let m = self.misfit(phi)?;
        let (d, var) = match self.objective {
            Objective::Alpha1 => (m.d.0, m.v1),
            Objective::Alpha2 => (m.d.1, m.v2),
            Objective::Combined => {
                let a1 = self.fits.alpha1.slope(phi) / (self.scales.0 * self.scales.0);
                let a2 = self.fits.alpha2.slope(phi) / (self.scales.1 * self.scales.1);
                let part =
                    |v1: f64, v2: f64, c12: f64| a1 * a1 * v1 + a2 * a2 * v2 + 2.0 * a1 * a2 * c12;
                (
                    a1 * m.d.0 + a2 * m.d.1,
                    SplitVariance {
                        fit: part(m.v1.fit, m.v2.fit, m.c12.fit),
                        lab: part(m.v1.lab, m.v2.lab, m.c12.lab),
                    },
                )
            }
        };
        (var.total() > 0.0).then_some((d, var))
    }

    /// The lab's share of the statistic's variance at `phi` [-].
    fn lab_share(&self, phi: f64) -> Option<f64> {
        let (_, v) = self.statistic(phi)?;
        Some(v.lab / v.total())
    }

    /// [`IntervalForecast`] at `phi` for an interval `width` wide \[deg\].
    fn forecast(&self, phi: f64, width: f64) -> Option<IntervalForecast> {
        let (_, v) = self.statistic(phi)?;
        let z = Normal::new(0.0, 1.0).ok()?.inverse_cdf(self.level);
        let n = self.lab_tests;
        let more = FORECAST_LAB_TESTS as f64;
        let t_more = t_quantile(self.dof + more, self.level)?;
        let narrowed = (t_more / self.t) * ((v.fit + v.lab * n / (n + more)) / v.total()).sqrt();
        Some(IntervalForecast {
            runs_could_narrow_by: 1.0 - (z / self.t) * (v.lab / v.total()).sqrt(),
            more_lab_tests: FORECAST_LAB_TESTS,
            width_with_more_lab_tests_deg: width * narrowed,
        })
    }

    /// `d` lies within the t quantile of its standard error.
    fn within(&self, d: f64, v: SplitVariance) -> bool {
        d.abs() <= self.t * v.total().sqrt()
    }

    /// The objective's statistic is within its t quantile at `phi`.
    fn accepts(&self, phi: f64) -> bool {
        self.statistic(phi).is_some_and(|(d, v)| self.within(d, v))
    }

    /// Every angle the objective uses matches the lab's mean within its t quantile at `phi`:
    /// the fitted deposit is one the lab could have measured.
    fn matches_lab(&self, phi: f64) -> bool {
        let Some(m) = self.misfit(phi) else {
            return false;
        };
        match self.objective {
            Objective::Alpha1 => self.within(m.d.0, m.v1),
            Objective::Alpha2 => self.within(m.d.1, m.v2),
            Objective::Combined => self.within(m.d.0, m.v1) && self.within(m.d.1, m.v2),
        }
    }
}

/// The (co)variance of one test's mean angles [deg^2], pooled from a fit's residual one
/// `fit` on `fit_dof` degrees of freedom and the lab's `n` tests, whose mean has the
/// (co)variance `lab_mean` from their spread (n times it is a test's, on n - 1 degrees of
/// freedom): a lab test and a simulated test are alike.
pub(crate) fn pooled_test_variance(fit: f64, fit_dof: f64, lab_mean: f64, n: f64) -> f64 {
    let lab_dof = n - 1.0;
    (fit_dof * fit + lab_dof * n * lab_mean) / (fit_dof + lab_dof)
}

/// Student's t quantile at `level` on `dof` degrees of freedom.
fn t_quantile(dof: f64, level: f64) -> Option<f64> {
    Some(StudentsT::new(0.0, 1.0, dof).ok()?.inverse_cdf(level))
}

/// The grid of [`INVERSION_GRID`] steps over `span` \[deg\].
fn grid(span: [f64; 2]) -> impl Iterator<Item = f64> {
    (0..=INVERSION_GRID)
        .map(move |i| span[0] + (span[1] - span[0]) * i as f64 / INVERSION_GRID as f64)
}

/// The interval of friction angles consistent with the lab (Fieller's inverse of a
/// calibration curve; Draper & Smith, Applied Regression Analysis, ch. 3.2): every angle,
/// connected to the estimate, that the local fit finds consistent with the lab
/// ([`Consistency`]). A response that is flat at the estimate gives a wide interval where a
/// resampled one would stay as narrow as the fit's slope says. An angle set that excludes the
/// estimate (the lab is beyond the fit's reach) gives the whole span.
fn inverted(
    local: &LocalFit,
    objective: Objective,
    lab: &LabTarget,
    settings: &CalibrationSettings,
) -> [f64; 2] {
    let span = settings.friction_range_deg;
    let Some(test) = Consistency::new(
        &local.data,
        &local.fits,
        objective,
        lab,
        settings.confidence,
    ) else {
        return span;
    };
    let step = (span[1] - span[0]) / INVERSION_GRID as f64;
    let best = local.best.clamp(span[0], span[1]);
    if !test.accepts(best) {
        return span;
    }
    let reach = |dir: f64| {
        let mut edge = best;
        loop {
            let next = edge + dir * step;
            if next < span[0] - 1e-12 || next > span[1] + 1e-12 || !test.accepts(next) {
                return edge;
            }
            edge = next;
        }
    };
    [reach(-1.0), reach(1.0)]
}

/// What a NOT-identified estimate reports instead of an interval: the lowest and highest angle
/// of the range at which the whole-range fit `global` matches the lab's mean in every angle
/// the objective uses ([`Consistency::matches_lab`], connected or not), None when no angle
/// does; the whole range when the fit has no residual to judge by. Never narrower than what
/// the runs and the lab allow, where an interval about an estimate the data do not pin would
/// be a false precision.
pub(crate) fn consistent_angles(
    data: &RunMeans,
    global: &Fits,
    objective: Objective,
    lab: &LabTarget,
    settings: &CalibrationSettings,
) -> Option<[f64; 2]> {
    let range = settings.friction_range_deg;
    let Some(test) = Consistency::new(data, global, objective, lab, settings.confidence) else {
        return Some(range);
    };
    let mut accepted = grid(range).filter(|&phi| test.matches_lab(phi));
    let first = accepted.next()?;
    Some([first, accepted.last().unwrap_or(first)])
}

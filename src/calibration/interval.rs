//! Intervals of the estimates. With many replicates, by resampling what is uncertain: the
//! seeds with replacement (the same draw at every angle, as replicates share seeds) and the
//! lab's tests whole (a deposit's eight directions are one test); each resample refits
//! alpha1(phi) and alpha2(phi) and re-minimises every objective, and the interval is the
//! percentile interval of the resampled estimates (Efron & Tibshirani, An Introduction to the
//! Bootstrap, ch. 13). With few, a percentile bootstrap of n seeds has too few distinct draws
//! (10 for three) and collapses, so the interval is the set of friction angles at which the
//! local fit is consistent with the lab's mean, by a t test ([`IntervalMethod::Inversion`]).
//! A resampled interval drawn about the fit (runs drawn with its residual variance) covered
//! the truth in 88% of synthetic cases at 2 replicates where this one covers 93%
//! (BENCHMARKS.md section 7): about a fit that misses, resamples stay as narrow as its slope.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

use super::analysis::{CalibrationSettings, Fits, LocalFit, RunMeans};
use super::objective::{LabTarget, Objective};
use crate::material::quantile;

/// Distinct seeds at every friction angle of a local fit from which the runs are bootstrapped
/// by seed; fewer use the inversion. BENCHMARKS.md (section 7) shows the seed
/// bootstrap's coverage falling short below it. An adaptive design, whose steps add new seeds
/// at a few angles each, has few seeds at most angles: a seed drawn there brings two runs.
pub const MIN_BOOTSTRAP_SEEDS: usize = 10;

/// How the interval was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntervalMethod {
    /// Seeds drawn with replacement.
    Bootstrap,
    /// The friction angles at which the fitted response is consistent with the lab's mean
    /// (a t test on the local fit at each angle, inverted).
    Inversion,
    /// Neither is possible (one seed and no residual degrees of freedom): the interval is the
    /// whole range.
    None,
}

/// What the interval is and how it was made.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IntervalReport {
    pub method: IntervalMethod,
    /// Bootstrap resamples drawn (0 for the other methods).
    pub resamples: usize,
    /// Resamples that could be fitted and minimised for the chosen objective.
    pub used: usize,
    pub seed: u64,
    pub confidence: f64,
    /// Distinct seeds with a deposit, and lab tests resampled whole.
    pub seeds: usize,
    pub lab_tests: usize,
    /// At the estimate, the lab mean's share of the variance of the objective's statistic
    /// (the rest is the simulations', the local fit's) [-]; None without residual degrees of
    /// freedom. Near 1, more runs cannot narrow the interval; more lab tests can.
    pub lab_variance_share: Option<f64>,
    /// The degrees of freedom of the inversion's t quantile: the local fit's residual ones
    /// and the lab's tests less one, pooled [-]; None without residual degrees of freedom.
    pub dof: Option<usize>,
    /// The method in words.
    pub note: String,
}

/// The interval of each objective (in [`Objective::ALL`] order) from its local fit [deg], and
/// the report of the chosen one (`chosen`, an index into [`Objective::ALL`]).
pub(crate) fn resampled_estimates(
    data: &RunMeans,
    locals: &[LocalFit],
    chosen: usize,
    lab: &LabTarget,
    settings: &CalibrationSettings,
) -> ([[f64; 2]; 3], IntervalReport) {
    let range = settings.friction_range_deg;
    let seeds = data.seeds.len();
    let lab_tests = lab.tests.len();
    let method_of = |local: &LocalFit| {
        if local.data.fewest_seeds_per_angle() >= MIN_BOOTSTRAP_SEEDS {
            IntervalMethod::Bootstrap
        } else if local.fits.alpha1.dof > 0 {
            IntervalMethod::Inversion
        } else {
            IntervalMethod::None
        }
    };
    let tail = 0.5 * (1.0 - settings.confidence);
    let mut intervals = [[range[0], range[1]]; 3];
    let mut used = [0; 3];
    for (k, (&objective, local)) in Objective::ALL.iter().zip(locals).enumerate() {
        match method_of(local) {
            IntervalMethod::Bootstrap => {
                let mut draws = resample(local, objective, lab, settings);
                draws.sort_by(f64::total_cmp);
                used[k] = draws.len();
                if !draws.is_empty() {
                    intervals[k] = [quantile(&draws, tail), quantile(&draws, 1.0 - tail)];
                }
            }
            IntervalMethod::Inversion => intervals[k] = inverted(local, objective, lab, settings),
            IntervalMethod::None => {}
        }
    }
    let local = &locals[chosen];
    let method = method_of(local);
    let dof = local.fits.alpha1.dof;
    let share = Consistency::new(
        &local.data,
        &local.fits,
        Objective::ALL[chosen],
        lab,
        settings.confidence,
    )
    .and_then(|c| c.lab_share(local.best));
    let note = match method {
        IntervalMethod::Bootstrap => format!(
            "percentile bootstrap: the {seeds} seeds drawn with replacement (the same draw at \
             every friction angle), the lab's {lab_tests} tests drawn whole"
        ),
        IntervalMethod::Inversion => format!(
            "{} seed(s) at the local fit's sparsest angle, under the {MIN_BOOTSTRAP_SEEDS} a \
             seed bootstrap needs: the friction angles where the local fit ({dof} degrees of \
             freedom) is consistent with the lab's mean of {lab_tests} tests (a t test at each \
             angle, the scatter of a test's mean pooled from the runs and the lab's tests, \
             inverted)",
            local.data.fewest_seeds_per_angle()
        ),
        IntervalMethod::None => "one run per coefficient of the local fit leaves no residual \
             to measure the seed noise by: the interval is the whole searched range"
            .to_string(),
    };
    (
        intervals,
        IntervalReport {
            method,
            resamples: if method == IntervalMethod::Bootstrap {
                settings.resamples
            } else {
                0
            },
            used: used[chosen],
            seed: settings.seed,
            confidence: settings.confidence,
            seeds,
            lab_tests,
            lab_variance_share: share,
            dof: (dof > 0).then(|| dof + lab_tests.saturating_sub(1)),
            note,
        },
    )
}

/// Seed-bootstrap estimates of `objective` on `local`'s runs [deg].
fn resample(
    local: &LocalFit,
    objective: Objective,
    lab: &LabTarget,
    settings: &CalibrationSettings,
) -> Vec<f64> {
    let data = &local.data;
    let degree = local.fits.alpha1.degree();
    let search = local.search(settings.friction_range_deg);
    let seeds = data.seeds.len();
    let lab_tests = lab.tests.len();
    let scales = lab.scales();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let mut draws = Vec::with_capacity(settings.resamples);
    for _ in 0..settings.resamples {
        let picks: Vec<usize> = (0..lab_tests)
            .map(|_| rng.random_range(0..lab_tests))
            .collect();
        let lab_means = lab.means_over(&picks);
        let drawn: Vec<u64> = (0..seeds)
            .map(|_| data.seeds[rng.random_range(0..seeds)])
            .collect();
        let refit = Fits::of(
            drawn.iter().flat_map(|&s| {
                data.runs
                    .iter()
                    .filter(move |r| r.1 == s)
                    .map(|r| (r.0, r.2, r.3))
            }),
            degree,
        );
        if let Some(phi) = refit.and_then(|f| {
            f.best(objective, lab_means, scales, search, Some(local.best))
                .ok()
        }) {
            draws.push(phi);
        }
    }
    draws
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
/// degrees of freedom) covered 85-92% of noisy synthetic labs (BENCHMARKS.md 14.1). For the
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

/// [`Consistency::misfit`]: fit minus lab mean (alpha1, alpha2) [deg], and the parts of their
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
        // The lab's spread of test means: n times its mean's (co)variance.
        let (l1, l2, l12) = lab.mean_covariance();
        let pool = |fit: f64, lab: f64| (fit_dof * fit + lab_dof * n * lab) / (fit_dof + lab_dof);
        let rho = residual_correlation(data, fits);
        let t = StudentsT::new(0.0, 1.0, fit_dof + lab_dof)
            .ok()?
            .inverse_cdf(0.5 + 0.5 * confidence);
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
            t,
        })
    }

    fn misfit(&self, phi: f64) -> Option<Misfit> {
        let fits = self.fits;
        let leverage = fits.alpha1.leverage(phi);
        let split = |var: f64| SplitVariance {
            fit: var * leverage,
            lab: var / self.lab_tests,
        };
        let (s1, s2, s12) = self.test_covariance;
        Some(Misfit {
            d: (
                fits.alpha1.eval(phi) - self.means.0,
                fits.alpha2.eval(phi) - self.means.1,
            ),
            v1: split(s1),
            v2: split(s2),
            c12: split(s12),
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

/// The grid of [`INVERSION_GRID`] steps over `span` [deg].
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
    let accepted: Vec<f64> = grid(range).filter(|&phi| test.matches_lab(phi)).collect();
    Some([*accepted.first()?, *accepted.last()?])
}

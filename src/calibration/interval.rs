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
    let note = match method {
        IntervalMethod::Bootstrap => format!(
            "percentile bootstrap: the {seeds} seeds drawn with replacement (the same draw at \
             every friction angle), the lab's {lab_tests} tests drawn whole"
        ),
        IntervalMethod::Inversion => format!(
            "{} seed(s) at the local fit's sparsest angle, under the {MIN_BOOTSTRAP_SEEDS} a \
             seed bootstrap needs: the friction angles where the local fit ({dof} degrees of \
             freedom) is consistent with the lab's mean of {lab_tests} tests (a t test at each \
             angle, inverted)",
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

/// The interval of friction angles consistent with the lab (Fieller's inverse of a
/// calibration curve; Draper & Smith, Applied Regression Analysis, ch. 3.2): every angle,
/// connected to the estimate, at which the objective's statistic, the fitted angle's distance
/// from the lab's mean over its standard error (the fit's at that angle and the lab mean's,
/// from its tests), is within the t quantile of the local fit's degrees of freedom. For the
/// combined objective the statistic is Eq. 1's gradient, (f1 - L1) f1' / s1^2 + (f2 - L2) f2'
/// / s2^2, with the slopes taken as known. A response that is flat at the estimate gives a
/// wide interval where a resampled one would stay as narrow as the fit's slope says. An angle
/// set that excludes the estimate (the lab is beyond the fit's reach) gives the whole span.
fn inverted(
    local: &LocalFit,
    objective: Objective,
    lab: &LabTarget,
    settings: &CalibrationSettings,
) -> [f64; 2] {
    let span = local.search(settings.friction_range_deg);
    let fits = &local.fits;
    let Some(t) = StudentsT::new(0.0, 1.0, fits.alpha1.dof as f64)
        .ok()
        .map(|d| d.inverse_cdf(0.5 + 0.5 * settings.confidence))
    else {
        return span;
    };
    let (means, scales) = (lab.means(), lab.scales());
    let (lab1, lab2, lab12) = lab.mean_covariance();
    let rho = residual_correlation(&local.data, fits);
    let statistic = |phi: f64| -> Option<f64> {
        let (se1, se2) = (fits.alpha1.value_se(phi)?, fits.alpha2.value_se(phi)?);
        let (v1, v2) = (se1 * se1 + lab1, se2 * se2 + lab2);
        let c12 = rho * se1 * se2 + lab12;
        let (d1, d2) = (
            fits.alpha1.eval(phi) - means.0,
            fits.alpha2.eval(phi) - means.1,
        );
        match objective {
            Objective::Alpha1 => Some(d1 / v1.sqrt()),
            Objective::Alpha2 => Some(d2 / v2.sqrt()),
            Objective::Combined => {
                let a1 = fits.alpha1.slope(phi) / (scales.0 * scales.0);
                let a2 = fits.alpha2.slope(phi) / (scales.1 * scales.1);
                let v = a1 * a1 * v1 + a2 * a2 * v2 + 2.0 * a1 * a2 * c12;
                (v > 0.0).then(|| (a1 * d1 + a2 * d2) / v.sqrt())
            }
        }
    };
    let accepted = |phi: f64| statistic(phi).is_some_and(|z| z.abs() <= t);
    let step = (span[1] - span[0]) / INVERSION_GRID as f64;
    let best = local.best.clamp(span[0], span[1]);
    if !accepted(best) {
        return span;
    }
    let reach = |dir: f64| {
        let mut edge = best;
        loop {
            let next = edge + dir * step;
            if next < span[0] - 1e-12 || next > span[1] + 1e-12 || !accepted(next) {
                return edge;
            }
            edge = next;
        }
    };
    [reach(-1.0), reach(1.0)]
}

//! Intervals of the estimates, by resampling what is uncertain: the simulated runs (their
//! seed noise) and the lab's mean (its tests). Each resample refits alpha1(phi) and
//! alpha2(phi) and re-minimises every objective; the interval is the percentile interval of
//! the resampled estimates (Efron & Tibshirani, An Introduction to the Bootstrap, ch. 13).
//!
//! The lab's tests are resampled whole (a deposit's eight directions are one test). The runs
//! are resampled by one of two methods ([`IntervalMethod`]): with many replicates, their seeds
//! with replacement (the same draw at every angle, as replicates share seeds); with few, a
//! percentile bootstrap of n seeds has too few distinct draws (10 for three) and collapses, so
//! the runs are drawn about the fits with the fits' residual variance instead, that variance
//! itself drawn from its chi-square law (so a variance estimated from few runs widens the
//! interval as a t quantile would; Davison & Hinkley, Bootstrap Methods, ch. 2.2 and 6.3).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{ChiSquared, Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::analysis::{CalibrationSettings, Fits, LocalFit, RunMeans};
use super::objective::{LabTarget, Objective};
use crate::material::quantile;

/// Distinct seeds at every friction angle of a local fit from which the runs are bootstrapped
/// by seed; fewer use the residual method. BENCHMARKS.md (section 7) shows the seed
/// bootstrap's coverage falling short below it. An adaptive design, whose steps add new seeds
/// at a few angles each, has few seeds at most angles: a seed drawn there brings two runs.
pub const MIN_BOOTSTRAP_SEEDS: usize = 10;

/// How the runs were resampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntervalMethod {
    /// Seeds drawn with replacement.
    Bootstrap,
    /// Runs drawn about the fits with their residual variance.
    Residual,
    /// Neither is possible (one seed and no residual degrees of freedom): the interval is the
    /// whole range.
    None,
}

/// What the interval is and how it was made.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IntervalReport {
    pub method: IntervalMethod,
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
            IntervalMethod::Residual
        } else {
            IntervalMethod::None
        }
    };
    let tail = 0.5 * (1.0 - settings.confidence);
    let mut intervals = [[range[0], range[1]]; 3];
    let mut used = [0; 3];
    for (k, (&objective, local)) in Objective::ALL.iter().zip(locals).enumerate() {
        let mut draws = resample(local, objective, method_of(local), lab, settings);
        draws.sort_by(f64::total_cmp);
        used[k] = draws.len();
        if !draws.is_empty() {
            intervals[k] = [quantile(&draws, tail), quantile(&draws, 1.0 - tail)];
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
        IntervalMethod::Residual => format!(
            "{} seed(s) at the local fit's sparsest angle, under the {MIN_BOOTSTRAP_SEEDS} a \
             seed bootstrap needs: runs drawn about the local fit with its residual variance \
             ({dof} degrees of freedom, the variance drawn from its chi-square law), the lab's \
             {lab_tests} tests drawn whole",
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
            resamples: settings.resamples,
            used: used[chosen],
            seed: settings.seed,
            confidence: settings.confidence,
            seeds,
            lab_tests,
            note,
        },
    )
}

/// Resampled estimates of `objective` on `local`'s runs [deg].
fn resample(
    local: &LocalFit,
    objective: Objective,
    method: IntervalMethod,
    lab: &LabTarget,
    settings: &CalibrationSettings,
) -> Vec<f64> {
    if method == IntervalMethod::None {
        return Vec::new();
    }
    let data = &local.data;
    let degree = local.fits.alpha1.degree();
    let search = local.search(settings.friction_range_deg);
    let seeds = data.seeds.len();
    let lab_tests = lab.tests.len();
    let scales = lab.scales();
    let residual = ResidualModel::new(data, &local.fits);
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let mut draws = Vec::with_capacity(settings.resamples);
    for _ in 0..settings.resamples {
        let picks: Vec<usize> = (0..lab_tests)
            .map(|_| rng.random_range(0..lab_tests))
            .collect();
        let lab_means = lab.means_over(&picks);
        let refit = if method == IntervalMethod::Bootstrap {
            let drawn: Vec<u64> = (0..seeds)
                .map(|_| data.seeds[rng.random_range(0..seeds)])
                .collect();
            Fits::of(
                drawn.iter().flat_map(|&s| {
                    data.runs
                        .iter()
                        .filter(move |r| r.1 == s)
                        .map(|r| (r.0, r.2, r.3))
                }),
                degree,
            )
        } else {
            residual.draw(data, &local.fits, degree, &mut rng)
        };
        if let Some(phi) = refit.and_then(|f| {
            f.best(objective, lab_means, scales, search, Some(local.best))
                .ok()
        }) {
            draws.push(phi);
        }
    }
    draws
}

/// Gaussian residuals of the runs about the fits: alpha1's and alpha2's variances and their
/// correlation (a heap that stands higher steepens both angles).
struct ResidualModel {
    variance: (f64, f64),
    correlation: f64,
    chi2: Option<ChiSquared<f64>>,
    dof: f64,
}

impl ResidualModel {
    fn new(data: &RunMeans, fits: &Fits) -> Self {
        let (mut s11, mut s22, mut s12) = (0.0, 0.0, 0.0);
        for &(phi, _, a1, a2) in &data.runs {
            let (r1, r2) = (a1 - fits.alpha1.eval(phi), a2 - fits.alpha2.eval(phi));
            s11 += r1 * r1;
            s22 += r2 * r2;
            s12 += r1 * r2;
        }
        let dof = fits.alpha1.dof as f64;
        Self {
            variance: (
                fits.alpha1.residual_variance().unwrap_or(0.0),
                fits.alpha2.residual_variance().unwrap_or(0.0),
            ),
            correlation: if s11 > 0.0 && s22 > 0.0 {
                (s12 / (s11 * s22).sqrt()).clamp(-1.0, 1.0)
            } else {
                0.0
            },
            chi2: ChiSquared::new(dof).ok(),
            dof,
        }
    }

    /// Refits to runs drawn at the same friction angles about `fits`, with variances drawn
    /// as dof s^2 / chi2(dof).
    fn draw(
        &self,
        data: &RunMeans,
        fits: &Fits,
        degree: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<Fits> {
        let chi2 = self.chi2?;
        let factor = |rng: &mut ChaCha8Rng| self.dof / chi2.sample(rng).max(f64::MIN_POSITIVE);
        let sd1 = (self.variance.0 * factor(rng)).sqrt();
        let sd2 = (self.variance.1 * factor(rng)).sqrt();
        let rho = self.correlation;
        let drawn: Vec<(f64, f64, f64)> = data
            .runs
            .iter()
            .map(|&(phi, ..)| {
                let z1: f64 = StandardNormal.sample(rng);
                let z2: f64 = StandardNormal.sample(rng);
                let (f1, f2) = fits.eval(phi);
                (
                    phi,
                    f1 + sd1 * z1,
                    f2 + sd2 * (rho * z1 + (1.0 - rho * rho).sqrt() * z2),
                )
            })
            .collect();
        Fits::of(drawn.into_iter(), degree)
    }
}

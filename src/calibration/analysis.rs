//! The calibration proper: fits of alpha1(phi) and alpha2(phi) over the simulated runs, the
//! best angle of each objective on the fits, whether the data identify it, and its interval.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::fit::{LevellingCurve, Polynomial, ResponseFit, Shape};
use super::identify::{Identification, identify};
use super::interval::{IntervalReport, consistent_angles, estimate_intervals};
use super::objective::{LabTarget, Objective, discrepancy};
use super::search::minimise;
use super::summary::RunAngles;

/// How the best friction angle and its interval are found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CalibrationSettings {
    /// The objective whose estimate is the job's answer (all three are reported).
    pub objective: Objective,
    /// Friction angles searched \[deg\].
    pub friction_range_deg: [f64; 2],
    /// Coverage of the interval [-].
    pub confidence: f64,
}

impl CalibrationSettings {
    /// A 95% interval.
    pub fn new(objective: Objective, friction_range_deg: [f64; 2]) -> Self {
        Self {
            objective,
            friction_range_deg,
            confidence: 0.95,
        }
    }
}

/// Why no friction angle could be chosen.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error(
        "no run left a deposit ({runs} runs, all flagged no_deposit), so no simulated angle can \
         be compared with the lab's: simulate more material (fidelity.fill_mass_fraction) or \
         search higher friction angles"
    )]
    /// No run left a deposit to measure.
    NoDeposit {
        /// Runs simulated.
        runs: usize,
    },
    #[error(
        "only {found} friction angle(s) left a deposit; fitting alpha(phi) needs at least 2: \
         simulate more material (fidelity.fill_mass_fraction) or search higher friction angles"
    )]
    /// Fewer than two friction angles left a deposit: no curve can be fitted.
    TooFewPoints {
        /// Friction angles with a deposit.
        found: usize,
    },
    #[error("the search for the best friction angle failed: {0}")]
    /// The minimiser on the fits failed (argmin's message).
    Search(String),
}

/// Mean angles at one evaluated friction angle, over the replicates that left a deposit \[deg\].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvaluatedPoint {
    /// The friction angle simulated \[deg\].
    pub friction_deg: f64,
    /// Replicates (seeds) at this angle that left a deposit.
    pub deposit_runs: usize,
    /// Mean alpha1 over those replicates \[deg\].
    pub alpha1_mean_deg: f64,
    /// Mean alpha2 over those replicates \[deg\].
    pub alpha2_mean_deg: f64,
}

/// One angle's fit as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveReport {
    #[serde(flatten)]
    /// The curve itself (its shape and coefficients).
    pub curve: Curve,
    /// Standard deviation of a run's mean angle about the fit (seed noise and lack of fit)
    /// \[deg\]; None without residual degrees of freedom.
    pub residual_sd_deg: Option<f64>,
}

/// A fitted curve alpha(phi) [deg against deg], by its shape ([`Shape`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum Curve {
    /// c0 + c1 phi + c2 phi^2 + ... (`coefficients`, constant first)
    Polynomial(Polynomial),
    /// A curve levelling off towards an asymptote ([`LevellingCurve`]).
    Saturating(LevellingCurve),
}

impl Curve {
    fn of(fit: &ResponseFit) -> Self {
        match fit.shape() {
            Shape::Polynomial { polynomial, .. } => Self::Polynomial(polynomial.clone()),
            &Shape::Saturating(curve) => Self::Saturating(curve),
        }
    }

    /// The fitted angle at `phi` \[deg\].
    pub fn eval(&self, phi: f64) -> f64 {
        match self {
            Self::Polynomial(polynomial) => polynomial.eval(phi),
            Self::Saturating(curve) => curve.eval(phi),
        }
    }

    /// The curve in a figure's legend.
    pub fn label(&self) -> String {
        match self {
            Self::Polynomial(p) => format!("degree {}", p.coefficients.len().saturating_sub(1)),
            Self::Saturating { .. } => "levelling off".to_string(),
        }
    }
}

/// The least-squares fits, over every run with a deposit (degree by AICc, see
/// `MAX_DEGREE`), and over the runs near the chosen estimate, which it is read from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport {
    /// Polynomial degree of the global fits, chosen by AICc (at most `MAX_DEGREE`, 3).
    pub degree: usize,
    /// Runs minus coefficients.
    pub dof: usize,
    /// alpha1(phi) over every run with a deposit.
    pub alpha1: CurveReport,
    /// alpha2(phi) over every run with a deposit.
    pub alpha2: CurveReport,
    /// The friction angles the local fit covers \[deg\].
    pub local_span_deg: [f64; 2],
    /// alpha1(phi) over the runs within `local_span_deg`.
    pub local_alpha1: CurveReport,
    /// alpha2(phi) over the runs within `local_span_deg`.
    pub local_alpha2: CurveReport,
}

/// The best friction angle of one objective.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// \[deg\]
    pub friction_deg: f64,
    /// Identified: the interval of [`Calibration::interval`]'s method \[deg\]. Not identified:
    /// that interval widened to the lowest and highest angle of the range the runs find
    /// consistent with the lab, or None when no angle is: never an interval about a number the
    /// data do not pin.
    pub interval_deg: Option<[f64; 2]>,
    /// The minimum lies on an end of the searched range: the answer may lie beyond it.
    pub at_bound: bool,
    /// The fits at the estimate \[deg\].
    pub fitted_alpha1_deg: f64,
    /// alpha2's fit at the estimate \[deg\] (alpha1's is `fitted_alpha1_deg`).
    pub fitted_alpha2_deg: f64,
    /// The objective's value there [-].
    pub discrepancy: f64,
    /// Whether the data pin this estimate, and why not.
    pub identification: Identification,
}

impl Estimate {
    /// \[deg\]; None when no angle is consistent with the lab.
    pub fn interval_width_deg(&self) -> Option<f64> {
        self.interval_deg.map(|[lo, hi]| hi - lo)
    }

    /// The interval holds `phi_deg`.
    pub fn covers(&self, phi_deg: f64) -> bool {
        self.interval_deg
            .is_some_and(|[lo, hi]| lo <= phi_deg && phi_deg <= hi)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
/// The best friction angle of each of the three objectives (paper Eq. 1 on alpha1, alpha2,
/// or both).
pub struct Estimates {
    /// Matching alpha1 alone.
    pub alpha1: Estimate,
    /// Matching alpha2 alone.
    pub alpha2: Estimate,
    /// Matching alpha1 and alpha2 together (the sum of both standardised errors).
    pub combined: Estimate,
}

impl Estimates {
    /// The estimate of `objective`.
    pub fn of(&self, objective: Objective) -> &Estimate {
        match objective {
            Objective::Alpha1 => &self.alpha1,
            Objective::Alpha2 => &self.alpha2,
            Objective::Combined => &self.combined,
        }
    }
}

/// The lab's means and the spreads that standardise the errors \[deg\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LabReport {
    /// Mean of the lab's alpha1 observations \[deg\].
    pub alpha1_mean_deg: f64,
    /// Standardising spread of alpha1: sample standard deviation, floored \[deg\].
    pub alpha1_scale_deg: f64,
    /// Mean of the lab's alpha2 observations \[deg\].
    pub alpha2_mean_deg: f64,
    /// Standardising spread of alpha2: sample standard deviation, floored \[deg\].
    pub alpha2_scale_deg: f64,
    /// Lab deposit tests.
    pub tests: usize,
    /// Angle observations over all tests (directions of a test counted each).
    pub observations: usize,
}

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// The objective whose estimate is the answer.
    pub objective: Objective,
    /// The chosen objective's estimate and interval \[deg\] (see [`Estimate::interval_deg`]).
    pub friction_deg: f64,
    /// The interval of the chosen estimate \[deg\]; None when no angle is consistent with the lab.
    pub interval_deg: Option<[f64; 2]>,
    /// The chosen estimate is identified: inside the range, the lab's angle reached, matched
    /// within a lab standard deviation, and the response resolved there.
    pub identified: bool,
    /// Why it is not, in words (empty when identified).
    pub reasons: Vec<String>,
    /// The three objectives' estimates.
    pub estimates: Estimates,
    /// The least-squares fits of alpha1(phi) and alpha2(phi).
    pub fit: FitReport,
    /// The simulated friction angles with their mean deposit angles.
    pub points: Vec<EvaluatedPoint>,
    /// The lab's means and spreads.
    pub lab: LabReport,
    /// How the interval was computed and how far to trust it.
    pub interval: IntervalReport,
    /// The fits themselves, for the design of the next step.
    #[serde(skip)]
    pub(crate) fits: Fits,
}

impl Calibration {
    /// The estimate of the chosen objective (`objective`).
    pub fn chosen(&self) -> &Estimate {
        self.estimates.of(self.objective)
    }
}

/// The runs with a deposit, as (friction \[deg\], seed, alpha1 mean, alpha2 mean \[deg\]).
#[derive(Debug, Clone)]
pub(crate) struct RunMeans {
    pub runs: Vec<(f64, u64, f64, f64)>,
    /// Distinct seeds, ascending.
    pub seeds: Vec<u64>,
}

impl RunMeans {
    fn new(runs: &[RunAngles]) -> Self {
        Self::of(
            runs.iter()
                .filter_map(|r| r.means().map(|(a1, a2)| (r.friction_deg, r.seed, a1, a2)))
                .collect(),
        )
    }

    fn of(runs: Vec<(f64, u64, f64, f64)>) -> Self {
        let mut seeds: Vec<u64> = runs.iter().map(|r| r.1).collect();
        seeds.sort_unstable();
        seeds.dedup();
        Self { runs, seeds }
    }

    /// The runs at friction angles inside `span` \[deg\].
    fn within(&self, span: [f64; 2]) -> Self {
        Self::of(
            self.runs
                .iter()
                .copied()
                .filter(|r| span[0] <= r.0 && r.0 <= span[1])
                .collect(),
        )
    }

    /// Mean angles per friction angle, ascending.
    fn points(&self) -> Vec<EvaluatedPoint> {
        let mut frictions: Vec<f64> = self.runs.iter().map(|r| r.0).collect();
        frictions.sort_by(f64::total_cmp);
        frictions.dedup();
        frictions
            .into_iter()
            .map(|phi| {
                let at: Vec<_> = self.runs.iter().filter(|r| r.0 == phi).collect();
                let n = at.len() as f64;
                EvaluatedPoint {
                    friction_deg: phi,
                    deposit_runs: at.len(),
                    alpha1_mean_deg: at.iter().map(|r| r.2).sum::<f64>() / n,
                    alpha2_mean_deg: at.iter().map(|r| r.3).sum::<f64>() / n,
                }
            })
            .collect()
    }
}

/// alpha1(phi) and alpha2(phi), fitted to the same runs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Fits {
    pub alpha1: ResponseFit,
    pub alpha2: ResponseFit,
    /// [`ResponseFit::cross_gram`] of alpha1's fit and alpha2's.
    cross: DMatrix<f64>,
}

impl Fits {
    /// Fits of `degree` to runs (friction, alpha1, alpha2).
    pub fn of(runs: impl Iterator<Item = (f64, f64, f64)>, degree: usize) -> Option<Self> {
        Self::each(runs, |points| ResponseFit::fit(points, degree))
    }

    /// [`ResponseFit::fit_saturating`] fits to runs (friction, alpha1, alpha2).
    pub fn saturating(runs: impl Iterator<Item = (f64, f64, f64)>) -> Option<Self> {
        Self::each(runs, ResponseFit::fit_saturating)
    }

    /// `fit` of each angle against the friction.
    fn each(
        runs: impl Iterator<Item = (f64, f64, f64)>,
        fit: impl Fn(&[(f64, f64)]) -> Option<ResponseFit>,
    ) -> Option<Self> {
        type Points = Vec<(f64, f64)>;
        let (p1, p2): (Points, Points) = runs.map(|(phi, a1, a2)| ((phi, a1), (phi, a2))).unzip();
        let (alpha1, alpha2) = (fit(&p1)?, fit(&p2)?);
        Some(Self {
            cross: alpha1.cross_gram(&alpha2),
            alpha1,
            alpha2,
        })
    }

    pub fn eval(&self, phi: f64) -> (f64, f64) {
        (self.alpha1.eval(phi), self.alpha2.eval(phi))
    }

    /// The covariance of the fitted alpha1 and alpha2 at `phi` over their runs' residual
    /// covariance ([`ResponseFit::cross_gram`]): each fit's own leverage when the two are
    /// alike (polynomials of one degree on the same runs), less when a levelling curve bends
    /// differently in each angle [-].
    pub fn cross_leverage(&self, phi: f64) -> f64 {
        self.alpha1.cross_leverage(&self.alpha2, &self.cross, phi)
    }

    /// The friction angle minimising `objective` on the fits over `range` \[deg\].
    pub fn best(
        &self,
        objective: Objective,
        means: (f64, f64),
        scales: (f64, f64),
        range: [f64; 2],
    ) -> Result<f64, CalibrationError> {
        let cost = |phi: f64| discrepancy(objective, self.eval(phi), means, scales);
        minimise(cost, range[0], range[1]).map_err(|e| CalibrationError::Search(e.to_string()))
    }
}

/// Highest polynomial degree tried for alpha(phi).
pub const MAX_DEGREE: usize = 3;

/// The degree of the fits: the one of lowest corrected Akaike criterion (AICc, Hurvich & Tsai
/// 1989) summed over alpha1 and alpha2, from 1 to [`MAX_DEGREE`], each with at least two more
/// evaluated angles than coefficients. A saturating response (alpha1 levels off with phi_mu)
/// leaves a quadratic over the whole range biased by more than the seed noise once the
/// replicates are many; the criterion raises the degree when the runs show it.
fn choose_degree(data: &RunMeans, points: usize) -> Option<(usize, Fits)> {
    let n = data.runs.len() as f64;
    let max = MAX_DEGREE.min(points.saturating_sub(2)).max(1);
    (1..=max)
        .filter_map(|d| {
            let fits = Fits::of(data.runs.iter().map(|r| (r.0, r.2, r.3)), d)?;
            let k = (d + 2) as f64;
            let aicc = |f: &ResponseFit| {
                if n - k - 1.0 <= 0.0 {
                    return f64::INFINITY;
                }
                n * (f.residual_ss / n).max(f64::MIN_POSITIVE).ln()
                    + 2.0 * k
                    + 2.0 * k * (k + 1.0) / (n - k - 1.0)
            };
            let score = aicc(&fits.alpha1) + aicc(&fits.alpha2);
            Some((d, fits, score))
        })
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .map(|(d, f, _)| (d, f))
}

/// Distinct evaluated angles a local fit spans at least: the nearest this many to the estimate,
/// and every angle as near.
pub const LOCAL_ANGLES: usize = 5;

/// A local fit reaches at least this fraction of the range either side of the estimate [-]:
/// once an adaptive design has clustered angles around the estimate, a window of the nearest
/// few would be narrower than the estimate's uncertainty and would cut its interval short.
pub const LOCAL_MIN_HALF_WIDTH: f64 = 0.25;

/// Re-centrings of a local fit whose estimate lands on the edge of its window.
const LOCAL_ITERATIONS: usize = 4;

/// A fit over the runs near one objective's estimate.
#[derive(Debug, Clone)]
pub(crate) struct LocalFit {
    pub data: RunMeans,
    pub fits: Fits,
    /// The friction angles it covers: its evaluated angles, and on to the range's end past
    /// the outermost evaluated angle \[deg\].
    pub span: [f64; 2],
    pub best: f64,
}

/// The local fit of `objective` started at `start` \[deg\]: the runs at the [`LOCAL_ANGLES`]
/// evaluated angles nearest the estimate, refitted around a new estimate while it lands on an
/// inner edge of the window, as a curve that levels off ([`ResponseFit::fit_saturating`];
/// a line over fewer than 4 angles). A polynomial over the whole range is biased where the
/// response bends (alpha1 rises steeply, then levels off): the synthetic study of
/// BENCHMARKS.md A.5 finds whole-range quadratics covering the truth in 70-80% of cases,
/// not 95%. A local quadratic still was where the bend or the plateau lies inside the window
/// (M2's alpha2 at its knee: 68-87% with noisy labs), where the levelling curve covers
/// 92-94% (BENCHMARKS.md 9.2).
fn local_fit(
    data: &RunMeans,
    objective: Objective,
    lab: &LabTarget,
    range: [f64; 2],
    start: f64,
) -> Result<LocalFit, CalibrationError> {
    let (means, scales) = (lab.means(), lab.scales());
    let mut angles: Vec<f64> = data.runs.iter().map(|r| r.0).collect();
    angles.sort_by(f64::total_cmp);
    angles.dedup();
    let mut centre = start;
    let mut last: Option<LocalFit> = None;
    for _ in 0..LOCAL_ITERATIONS {
        let mut near = angles.clone();
        near.sort_by(|a, b| (a - centre).abs().total_cmp(&(b - centre).abs()));
        let half = near
            .get(LOCAL_ANGLES - 1)
            .map_or(f64::INFINITY, |a| (a - centre).abs())
            .max(LOCAL_MIN_HALF_WIDTH * (range[1] - range[0]));
        let inside: Vec<f64> = near
            .into_iter()
            .filter(|a| (a - centre).abs() <= half + 1e-9)
            .collect();
        // A window holding the outermost evaluated angle reaches on to the range's end, as
        // the whole-range fit does: an answer beyond the last angle is still searched.
        let lowest = inside.iter().copied().fold(f64::INFINITY, f64::min);
        let highest = inside.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let span = [
            if lowest <= angles[0] {
                range[0]
            } else {
                lowest
            },
            if highest >= angles[angles.len() - 1] {
                range[1]
            } else {
                highest
            },
        ];
        if last.as_ref().is_some_and(|l| l.span == span) {
            break;
        }
        let local = data.within(span);
        let points = local.points().len();
        let runs = || local.runs.iter().map(|r| (r.0, r.2, r.3));
        let fits = if points >= 4 {
            Fits::saturating(runs())
        } else {
            Fits::of(runs(), 1)
        }
        .ok_or(CalibrationError::TooFewPoints { found: points })?;
        let best = fits.best(objective, means, scales, span)?;
        let tol = 1e-3 * (range[1] - range[0]);
        let inner_edge = (best - span[0] < tol && span[0] > range[0] + tol)
            || (span[1] - best < tol && span[1] < range[1] - tol);
        last = Some(LocalFit {
            data: local,
            fits,
            span,
            best,
        });
        if !inner_edge {
            break;
        }
        centre = best;
    }
    last.ok_or(CalibrationError::TooFewPoints { found: 0 })
}

/// Calibrates: fits alpha1(phi) and alpha2(phi) to the runs' mean angles over the whole range,
/// minimises each objective there, refits locally around each estimate (`LOCAL_ANGLES`),
/// checks whether the data identify each estimate (reach on the whole-range fit, the rest on
/// the local one), and inverts a t test on the local fits for the intervals ([`IntervalMethod`](super::IntervalMethod)).
pub fn calibrate(
    runs: &[RunAngles],
    lab: &LabTarget,
    settings: &CalibrationSettings,
) -> Result<Calibration, CalibrationError> {
    let data = RunMeans::new(runs);
    let points = data.points();
    if points.is_empty() {
        return Err(CalibrationError::NoDeposit { runs: runs.len() });
    }
    if points.len() < 2 {
        return Err(CalibrationError::TooFewPoints {
            found: points.len(),
        });
    }
    let (degree, global) =
        choose_degree(&data, points.len()).ok_or(CalibrationError::TooFewPoints {
            found: points.len(),
        })?;
    let range = settings.friction_range_deg;
    let scales = lab.scales();
    let means = lab.means();
    let locals: Vec<LocalFit> = Objective::ALL
        .iter()
        .map(|&o| local_fit(&data, o, lab, range, global.best(o, means, scales, range)?))
        .collect::<Result<_, _>>()?;
    let chosen_k = Objective::ALL
        .iter()
        .position(|&o| o == settings.objective)
        .unwrap_or(2);
    let (intervals, interval) = estimate_intervals(&data, &locals, chosen_k, lab, settings);
    let single = (locals[0].best, locals[1].best);
    let estimate = |k: usize| -> Estimate {
        let objective = Objective::ALL[k];
        let local = &locals[k];
        let phi = local.best;
        let fitted = local.fits.eval(phi);
        let tol = 1e-3 * (range[1] - range[0]);
        let at_bound = phi - range[0] < tol || range[1] - phi < tol;
        let identification = identify(
            objective,
            phi,
            at_bound,
            (&global, &local.fits),
            lab,
            range,
            single,
        );
        // Not identified: never narrower than the angles consistent with the lab.
        let interval_deg = if identification.identified {
            Some(intervals[k])
        } else {
            consistent_angles(&data, &global, objective, lab, settings)
                .map(|[lo, hi]| [lo.min(intervals[k][0]), hi.max(intervals[k][1])])
        };
        Estimate {
            friction_deg: phi,
            interval_deg,
            at_bound,
            fitted_alpha1_deg: fitted.0,
            fitted_alpha2_deg: fitted.1,
            discrepancy: discrepancy(objective, fitted, means, scales),
            identification,
        }
    };
    let estimates = Estimates {
        alpha1: estimate(0),
        alpha2: estimate(1),
        combined: estimate(2),
    };
    let chosen = estimates.of(settings.objective).clone();
    let curve = |f: &ResponseFit| CurveReport {
        curve: Curve::of(f),
        residual_sd_deg: f.residual_variance().map(f64::sqrt),
    };
    let local = &locals[chosen_k];
    Ok(Calibration {
        objective: settings.objective,
        friction_deg: chosen.friction_deg,
        interval_deg: chosen.interval_deg,
        identified: chosen.identification.identified,
        reasons: chosen.identification.reasons.clone(),
        estimates,
        fit: FitReport {
            degree,
            dof: global.alpha1.dof,
            alpha1: curve(&global.alpha1),
            alpha2: curve(&global.alpha2),
            local_span_deg: local.span,
            local_alpha1: curve(&local.fits.alpha1),
            local_alpha2: curve(&local.fits.alpha2),
        },
        points,
        lab: LabReport {
            alpha1_mean_deg: means.0,
            alpha1_scale_deg: scales.0,
            alpha2_mean_deg: means.1,
            alpha2_scale_deg: scales.1,
            tests: lab.tests.len(),
            observations: lab.observations(),
        },
        interval,
        fits: local.fits.clone(),
    })
}

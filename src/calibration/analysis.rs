//! The calibration proper: fits of alpha1(phi) and alpha2(phi) over the evaluated friction
//! angles, the best angle of each objective on the fits, and bootstrap intervals.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::fit::Polynomial;
use super::objective::{LabTarget, Objective, discrepancy};
use super::search::minimise;
use super::summary::RunAngles;
use crate::material::quantile;

/// How the best friction angle and its interval are found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CalibrationSettings {
    /// The objective whose estimate is the job's answer (all three are reported).
    pub objective: Objective,
    /// Friction angles searched [deg].
    pub friction_range_deg: [f64; 2],
    /// Bootstrap resamples for the interval.
    pub bootstrap_resamples: usize,
    /// Seed of the bootstrap's random draws: the same runs give the same interval.
    pub bootstrap_seed: u64,
    /// Coverage of the percentile interval [-].
    pub confidence: f64,
}

impl CalibrationSettings {
    /// 1000 resamples, seed 1, a 95% interval.
    pub fn new(objective: Objective, friction_range_deg: [f64; 2]) -> Self {
        Self {
            objective,
            friction_range_deg,
            bootstrap_resamples: 1000,
            bootstrap_seed: 1,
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
    NoDeposit { runs: usize },
    #[error(
        "only {found} friction angle(s) left a deposit; fitting alpha(phi) needs at least 2: \
         simulate more material (fidelity.fill_mass_fraction) or search higher friction angles"
    )]
    TooFewPoints { found: usize },
    #[error("the search for the best friction angle failed: {0}")]
    Search(String),
}

/// Mean angles at one evaluated friction angle, over the replicates that left a deposit [deg].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvaluatedPoint {
    pub friction_deg: f64,
    pub deposit_runs: usize,
    pub alpha1_mean_deg: f64,
    pub alpha2_mean_deg: f64,
}

/// The least-squares fits the search runs on: degree 2 from four evaluated angles on (alpha1
/// grows non-linearly with phi, paper Figure 3), else a line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport {
    pub degree: usize,
    pub alpha1: Polynomial,
    pub alpha2: Polynomial,
}

/// The best friction angle of one objective.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// [deg]
    pub friction_deg: f64,
    /// Bootstrap percentile interval [deg].
    pub interval_deg: [f64; 2],
    /// The minimum lies on an end of the searched range: the answer may lie beyond it.
    pub at_bound: bool,
    /// The fits at the estimate [deg].
    pub fitted_alpha1_deg: f64,
    pub fitted_alpha2_deg: f64,
    /// The objective's value there [-].
    pub discrepancy: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimates {
    pub alpha1: Estimate,
    pub alpha2: Estimate,
    pub combined: Estimate,
}

/// The lab's means and the spreads that standardise the errors [deg].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LabReport {
    pub alpha1_mean_deg: f64,
    pub alpha1_scale_deg: f64,
    pub alpha2_mean_deg: f64,
    pub alpha2_scale_deg: f64,
    pub observations: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BootstrapReport {
    pub resamples: usize,
    /// Resamples that could be fitted (one whose drawn seeds leave too few angles with a
    /// deposit is skipped).
    pub used: usize,
    pub seed: u64,
    pub confidence: f64,
}

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    pub objective: Objective,
    /// The chosen objective's estimate and interval [deg].
    pub friction_deg: f64,
    pub interval_deg: [f64; 2],
    pub estimates: Estimates,
    pub fit: FitReport,
    pub points: Vec<EvaluatedPoint>,
    pub lab: LabReport,
    pub bootstrap: BootstrapReport,
}

/// Runs as a friction x seed table of mean angles.
struct Table {
    frictions: Vec<f64>,
    /// cells[friction][seed]: the run's mean angles, None without a deposit or without a run.
    cells: Vec<Vec<Option<(f64, f64)>>>,
}

impl Table {
    fn new(runs: &[RunAngles]) -> Self {
        let mut frictions: Vec<f64> = runs.iter().map(|r| r.friction_deg).collect();
        frictions.sort_by(f64::total_cmp);
        frictions.dedup();
        let mut seeds: Vec<u64> = runs.iter().map(|r| r.seed).collect();
        seeds.sort_unstable();
        seeds.dedup();
        let mut cells = vec![vec![None; seeds.len()]; frictions.len()];
        for r in runs {
            let i = frictions.partition_point(|&f| f < r.friction_deg);
            let j = seeds.partition_point(|&s| s < r.seed);
            cells[i][j] = r.means();
        }
        Self { frictions, cells }
    }

    fn seeds(&self) -> usize {
        self.cells.first().map_or(0, Vec::len)
    }

    /// Mean angles per friction over the seed columns `picks` (repeats count again).
    fn points(&self, picks: &[usize]) -> Vec<EvaluatedPoint> {
        self.frictions
            .iter()
            .zip(&self.cells)
            .filter_map(|(&phi, row)| {
                let values: Vec<(f64, f64)> = picks.iter().filter_map(|&j| row[j]).collect();
                let n = values.len();
                (n > 0).then(|| EvaluatedPoint {
                    friction_deg: phi,
                    deposit_runs: n,
                    alpha1_mean_deg: values.iter().map(|v| v.0).sum::<f64>() / n as f64,
                    alpha2_mean_deg: values.iter().map(|v| v.1).sum::<f64>() / n as f64,
                })
            })
            .collect()
    }
}

fn degree_for(points: usize) -> usize {
    if points >= 4 { 2 } else { 1 }
}

fn fit_curves(points: &[EvaluatedPoint], degree: usize) -> Option<FitReport> {
    let curve = |f: fn(&EvaluatedPoint) -> f64| {
        let xy: Vec<(f64, f64)> = points.iter().map(|p| (p.friction_deg, f(p))).collect();
        Polynomial::fit(&xy, degree)
    };
    Some(FitReport {
        degree,
        alpha1: curve(|p| p.alpha1_mean_deg)?,
        alpha2: curve(|p| p.alpha2_mean_deg)?,
    })
}

fn best_on_fit(
    fit: &FitReport,
    objective: Objective,
    means: (f64, f64),
    scales: (f64, f64),
    range: [f64; 2],
) -> Result<f64, CalibrationError> {
    let cost = |phi: f64| {
        discrepancy(
            objective,
            (fit.alpha1.eval(phi), fit.alpha2.eval(phi)),
            means,
            scales,
        )
    };
    minimise(cost, range[0], range[1]).map_err(|e| CalibrationError::Search(e.to_string()))
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The points and fits of all runs, or why there are too few.
fn full_fit(
    runs: &[RunAngles],
) -> Result<(Table, Vec<EvaluatedPoint>, FitReport), CalibrationError> {
    let table = Table::new(runs);
    let all: Vec<usize> = (0..table.seeds()).collect();
    let points = table.points(&all);
    if points.is_empty() {
        return Err(CalibrationError::NoDeposit { runs: runs.len() });
    }
    if points.len() < 2 {
        return Err(CalibrationError::TooFewPoints {
            found: points.len(),
        });
    }
    let fit =
        fit_curves(&points, degree_for(points.len())).ok_or(CalibrationError::TooFewPoints {
            found: points.len(),
        })?;
    Ok((table, points, fit))
}

/// The best friction angle of `objective` on the fits of all runs (no interval): what a
/// calibration refines around.
pub fn best_friction(
    runs: &[RunAngles],
    lab: &LabTarget,
    objective: Objective,
    range: [f64; 2],
) -> Result<f64, CalibrationError> {
    let (_, _, fit) = full_fit(runs)?;
    let means = (mean(&lab.alpha1_deg), mean(&lab.alpha2_deg));
    best_on_fit(&fit, objective, means, lab.scales(), range)
}

/// Calibrates: fits alpha1(phi) and alpha2(phi) to the runs' mean angles, minimises each
/// objective on the fits over the range, and bootstraps the estimates. A bootstrap resample
/// draws the seeds with replacement (the same draw at every friction angle, since replicates
/// share seeds across angles) and the lab's observations with replacement (the lab means are
/// uncertain too), refits and re-minimises; the interval is the percentile interval of the
/// resampled estimates.
pub fn calibrate(
    runs: &[RunAngles],
    lab: &LabTarget,
    settings: &CalibrationSettings,
) -> Result<Calibration, CalibrationError> {
    let (table, points, fit) = full_fit(runs)?;
    let range = settings.friction_range_deg;
    let scales = lab.scales();
    let means = (mean(&lab.alpha1_deg), mean(&lab.alpha2_deg));
    let best: Vec<f64> = Objective::ALL
        .iter()
        .map(|&o| best_on_fit(&fit, o, means, scales, range))
        .collect::<Result<_, _>>()?;

    let mut rng = ChaCha8Rng::seed_from_u64(settings.bootstrap_seed);
    let mut draws: Vec<Vec<f64>> = vec![Vec::new(); Objective::ALL.len()];
    let n_seeds = table.seeds();
    for _ in 0..settings.bootstrap_resamples {
        let picks: Vec<usize> = (0..n_seeds).map(|_| rng.random_range(0..n_seeds)).collect();
        let resample = |v: &[f64], rng: &mut ChaCha8Rng| -> f64 {
            mean(
                &(0..v.len())
                    .map(|_| v[rng.random_range(0..v.len())])
                    .collect::<Vec<_>>(),
            )
        };
        let lab_means = (
            resample(&lab.alpha1_deg, &mut rng),
            resample(&lab.alpha2_deg, &mut rng),
        );
        let Some(resampled) = fit_curves(&table.points(&picks), fit.degree) else {
            continue;
        };
        for (o, d) in Objective::ALL.iter().zip(draws.iter_mut()) {
            if let Ok(phi) = best_on_fit(&resampled, *o, lab_means, scales, range) {
                d.push(phi);
            }
        }
    }
    let tail = 0.5 * (1.0 - settings.confidence);
    let estimate = |k: usize| -> Estimate {
        let phi = best[k];
        let mut d = draws[k].clone();
        d.sort_by(f64::total_cmp);
        let interval_deg = if d.is_empty() {
            [phi, phi]
        } else {
            [quantile(&d, tail), quantile(&d, 1.0 - tail)]
        };
        let fitted = (fit.alpha1.eval(phi), fit.alpha2.eval(phi));
        let tol = 1e-3 * (range[1] - range[0]);
        Estimate {
            friction_deg: phi,
            interval_deg,
            at_bound: phi - range[0] < tol || range[1] - phi < tol,
            fitted_alpha1_deg: fitted.0,
            fitted_alpha2_deg: fitted.1,
            discrepancy: discrepancy(Objective::ALL[k], fitted, means, scales),
        }
    };
    let estimates = Estimates {
        alpha1: estimate(0),
        alpha2: estimate(1),
        combined: estimate(2),
    };
    let k = Objective::ALL
        .iter()
        .position(|&o| o == settings.objective)
        .unwrap_or(2);
    let chosen = [estimates.alpha1, estimates.alpha2, estimates.combined][k];
    Ok(Calibration {
        objective: settings.objective,
        friction_deg: chosen.friction_deg,
        interval_deg: chosen.interval_deg,
        estimates,
        fit,
        points,
        lab: LabReport {
            alpha1_mean_deg: means.0,
            alpha1_scale_deg: scales.0,
            alpha2_mean_deg: means.1,
            alpha2_scale_deg: scales.1,
            observations: lab.alpha1_deg.len(),
        },
        bootstrap: BootstrapReport {
            resamples: settings.bootstrap_resamples,
            used: draws[k].len(),
            seed: settings.bootstrap_seed,
            confidence: settings.confidence,
        },
    })
}

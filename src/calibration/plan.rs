//! Which friction angles a calibration simulates: an evenly spaced first design, then steps
//! chosen where they shrink the interval most, until it is narrow enough, the budget is spent
//! or the lab's angle is shown out of reach. Deterministic: given the same stored results a
//! restarted job derives the same angles and finds its runs instead of recomputing them.

use serde::{Deserialize, Serialize};

use super::analysis::Calibration;
use super::identify::AngleCheck;
use super::objective::Objective;

/// Friction angles are rounded to a thousandth of a degree, so that a run's key
/// (friction, seed) is the same number however it was derived.
pub fn round_friction(phi_deg: f64) -> f64 {
    (phi_deg * 1000.0).round() / 1000.0
}

/// `n` (>= 2) angles evenly spaced over `range` [deg], both ends included.
pub fn design_points(range: [f64; 2], n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|i| round_friction(range[0] + (range[1] - range[0]) * i as f64 / (n - 1) as f64))
        .collect()
}

/// Spacing of the candidate angles of a step [deg]; a candidate closer than half of it to an
/// angle already simulated is skipped (its runs, with the same seeds, would nearly repeat).
pub const CANDIDATE_SPACING_DEG: f64 = 0.5;

/// Friction angles across the current interval over which a step's criterion is averaged.
const INTERVAL_SAMPLES: usize = 5;

/// The lab's angle is out of reach when it lies beyond the fitted response's extreme by more
/// than this many standard errors of the fitted extreme [-].
pub const UNREACHABLE_SE: f64 = 2.0;

/// How a calibration chooses its friction angles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignSettings {
    /// Evenly spaced angles of the first design.
    pub design_points: usize,
    /// Angles added by each later step.
    pub step_points: usize,
    /// Seeds 1..=replicates at every angle.
    pub replicates: usize,
    /// Stop once the chosen estimate's interval is narrower [deg].
    pub target_interval_deg: f64,
    /// Runs the calibration may use in all.
    pub max_runs: usize,
}

/// Why a calibration stopped adding runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The interval is narrower than the target.
    TargetWidth,
    /// Another step would exceed the run budget.
    Budget,
    /// The lab's angle lies beyond what the fitted response reaches, by more than its
    /// uncertainty: more runs in the range cannot reach it.
    Unreachable,
}

impl StopReason {
    pub fn describe(self, design: &DesignSettings, width_deg: f64, runs: usize) -> String {
        match self {
            Self::TargetWidth => format!(
                "the interval ({width_deg:.2} deg) is narrower than the target of {} deg,                  after {runs} runs",
                design.target_interval_deg
            ),
            Self::Budget => format!(
                "the run budget is spent: {runs} runs of {} used, and another step needs {};                  the interval is {width_deg:.2} deg against the target of {} deg",
                design.max_runs,
                design.step_points * design.replicates,
                design.target_interval_deg
            ),
            Self::Unreachable => format!(
                "the lab's angle lies beyond the simulated response by more than {UNREACHABLE_SE}                  standard errors, after {runs} runs: more runs in this range cannot reach it"
            ),
        }
    }
}

/// What a calibration does next.
#[derive(Debug, Clone, PartialEq)]
pub enum NextStep {
    Run(Vec<f64>),
    Stop(StopReason),
}

/// The angles of a check that the lab's mean is clearly beyond.
fn clearly_unreachable(c: &AngleCheck) -> bool {
    if c.target_reached {
        return false;
    }
    let gap = (c.lab_mean_deg - c.reachable_deg[1])
        .max(c.reachable_deg[0] - c.lab_mean_deg)
        .max(0.0);
    c.extreme_se_deg.is_some_and(|se| gap > UNREACHABLE_SE * se)
}

/// The next step of a calibration that has simulated `existing` angles [deg] with `runs_used`
/// runs: stop, or run the `step_points` angles that minimise the variance of the fitted
/// response averaged across the current interval (a c-optimal criterion: the variance of the
/// estimate is that of the fitted angle at it over the squared slope, and the slope does not
/// depend on where the new runs go).
pub fn next_step(
    calibration: &Calibration,
    existing: &[f64],
    runs_used: usize,
    design: &DesignSettings,
    range: [f64; 2],
) -> NextStep {
    let estimate = calibration.chosen();
    let id = &estimate.identification;
    let used: Vec<&AngleCheck> = match calibration.objective {
        Objective::Alpha1 => vec![&id.alpha1],
        Objective::Alpha2 => vec![&id.alpha2],
        Objective::Combined => vec![&id.alpha1, &id.alpha2],
    };
    // Before the width: an interval squeezed against a bound is narrow and means nothing.
    if used.iter().any(|c| clearly_unreachable(c)) {
        return NextStep::Stop(StopReason::Unreachable);
    }
    if estimate.interval_width_deg() < design.target_interval_deg {
        return NextStep::Stop(StopReason::TargetWidth);
    }
    let step_runs = design.step_points * design.replicates;
    if design.step_points == 0 || runs_used + step_runs > design.max_runs {
        return NextStep::Stop(StopReason::Budget);
    }
    let [lo, hi] = estimate.interval_deg;
    let across: Vec<f64> = (0..INTERVAL_SAMPLES)
        .map(|i| lo + (hi - lo) * i as f64 / (INTERVAL_SAMPLES - 1) as f64)
        .collect();
    let candidates = ((range[1] - range[0]) / CANDIDATE_SPACING_DEG).floor() as usize;
    let mut picked: Vec<f64> = Vec::new();
    for _ in 0..design.step_points {
        let free = |phi: f64| {
            existing
                .iter()
                .chain(&picked)
                .all(|e| (e - phi).abs() >= 0.5 * CANDIDATE_SPACING_DEG)
        };
        let criterion = |phi: f64| {
            let added: Vec<(f64, usize)> = picked
                .iter()
                .chain(std::iter::once(&phi))
                .map(|&p| (p, design.replicates))
                .collect();
            calibration.fits.alpha1.value_factor_with(&across, &added)
        };
        let best = (0..=candidates)
            .map(|i| round_friction(range[0] + CANDIDATE_SPACING_DEG * i as f64))
            .filter(|&phi| phi <= range[1] && free(phi))
            .min_by(|&a, &b| criterion(a).total_cmp(&criterion(b)));
        match best {
            Some(phi) => picked.push(phi),
            None => break,
        }
    }
    if picked.is_empty() {
        NextStep::Stop(StopReason::Budget)
    } else {
        NextStep::Run(picked)
    }
}

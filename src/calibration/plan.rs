//! Which friction angles a calibration simulates: an evenly spaced first design, then steps
//! chosen where they shrink the interval most, until it is narrow enough, the budget is spent,
//! the lab's angle is shown out of reach, or the lab's own tests limit the interval so that
//! more runs could narrow it by little. Deterministic: given the same stored results a
//! restarted job derives the same angles and finds its runs instead of recomputing them.
//!
//! Every step runs new seeds ([`step_seeds`]). Two tests with one seed share their grain
//! population and start, and stay alike at nearby friction angles (BENCHMARKS.md section 7:
//! with one seed, alpha1 at 30 and 30.1 deg correlate at 0.47 and alpha2 at 0.31), so a
//! step with the first design's seeds next to its angles would add less than it costs.

use serde::{Deserialize, Serialize};

use super::analysis::{Calibration, LOCAL_MIN_HALF_WIDTH};
use super::identify::{AngleCheck, REACH_SE};
use super::objective::Objective;

/// The design stops as limited by the lab once more runs, however many, could narrow an
/// identified estimate's interval by less than this fraction [-]
/// ([`crate::calibration::IntervalForecast::runs_could_narrow_by`]). BENCHMARKS.md 14.3
/// measures the runs it saves and the coverage of the intervals it stops at.
pub const LAB_LIMITED_GAIN: f64 = 0.3;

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

/// Spacing of the candidate angles of a step [deg]. A step may revisit an angle: its seeds
/// are new.
pub const CANDIDATE_SPACING_DEG: f64 = 0.5;

/// The seeds of step `step` (0 the first design): `replicates` new seeds per step, so that
/// step k runs seeds k R + 1 ..= (k + 1) R.
pub fn step_seeds(step: usize, replicates: usize) -> std::ops::RangeInclusive<u64> {
    let (k, r) = (step as u64, replicates as u64);
    k * r + 1..=(k + 1) * r
}

/// How a calibration chooses its friction angles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignSettings {
    /// Evenly spaced angles of the first design.
    pub design_points: usize,
    /// Angles added by each later step.
    pub step_points: usize,
    /// Seeds per angle: 1..=replicates in the first design, new ones each step
    /// ([`step_seeds`]).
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
    /// The estimate is identified and its interval narrower than the target.
    TargetWidth,
    /// Another step would exceed the run budget.
    Budget,
    /// The lab's angle lies beyond what the fitted response reaches, by more than its
    /// uncertainty: more runs in the range cannot reach it.
    Unreachable,
    /// The lab's tests, not the simulations, limit the identified estimate's interval: more
    /// runs could narrow it by less than [`LAB_LIMITED_GAIN`]; more lab tests could. Checked
    /// from the first adaptive step on.
    LabLimited,
}

impl StopReason {
    /// The stop of `calibration` after `runs` runs, in words.
    pub fn describe(
        self,
        design: &DesignSettings,
        calibration: &Calibration,
        runs: usize,
    ) -> String {
        let width = calibration
            .chosen()
            .interval_width_deg()
            .map_or("none".to_string(), |w| format!("{w:.2} deg"));
        match self {
            Self::TargetWidth => format!(
                "the interval ({width}) is narrower than the target of {} deg, after {runs} runs",
                design.target_interval_deg
            ),
            Self::Budget => format!(
                "the run budget is spent: {runs} runs of {} used, and another step needs {}; \
                 the interval is {width} against the target of {} deg",
                design.max_runs,
                design.step_points * design.replicates,
                design.target_interval_deg
            ),
            Self::Unreachable => format!(
                "the lab's angle lies beyond the simulated response by more than {REACH_SE} \
                 standard errors, after {runs} runs: more runs in this range cannot reach it"
            ),
            Self::LabLimited => {
                let tests = calibration.interval.lab_tests;
                match calibration.interval.forecast {
                    Some(f) => format!(
                        "limited by the lab's {tests} tests, after {runs} runs: more runs could \
                         narrow the interval ({width}) by {:.0}% at most; {} more lab tests \
                         would narrow it to about {:.1} deg",
                        100.0 * f.runs_could_narrow_by.max(0.0),
                        f.more_lab_tests,
                        f.width_with_more_lab_tests_deg
                    ),
                    None => format!("limited by the lab's {tests} tests, after {runs} runs"),
                }
            }
        }
    }
}

/// What a calibration does next.
#[derive(Debug, Clone, PartialEq)]
pub enum NextStep {
    Run(Vec<f64>),
    Stop(StopReason),
}

/// The next step of a calibration that has used `runs_used` runs: stop, or run the
/// `step_points` angles that minimise the variance of the fitted response at the estimate (a
/// c-optimal criterion: the variance of the estimate is that of the fitted angle at it over
/// the squared slope, and the slope does not depend on where the new runs go; averaged across
/// the current interval instead, it took 93 runs to a 2 deg interval where this takes 87,
/// BENCHMARKS.md section 7). Candidates lie inside the window every local fit spans (the estimate +/-
/// [`LOCAL_MIN_HALF_WIDTH`] of the range), where the fit that reads the estimate uses them.
pub fn next_step(
    calibration: &Calibration,
    runs_used: usize,
    design: &DesignSettings,
    range: [f64; 2],
) -> NextStep {
    next_step_with(calibration, runs_used, design, range, LAB_LIMITED_GAIN)
}

/// [`next_step`] with the lab-limited stop at `lab_limited_gain` (0: never), for the
/// synthetic study that measures what the stop saves.
pub fn next_step_with(
    calibration: &Calibration,
    runs_used: usize,
    design: &DesignSettings,
    range: [f64; 2],
    lab_limited_gain: f64,
) -> NextStep {
    let estimate = calibration.chosen();
    let id = &estimate.identification;
    let used: Vec<&AngleCheck> = match calibration.objective {
        Objective::Alpha1 => vec![&id.alpha1],
        Objective::Alpha2 => vec![&id.alpha2],
        Objective::Combined => vec![&id.alpha1, &id.alpha2],
    };
    // The flag's reach rule: an angle the identification calls unreached stops the design.
    // Without residual degrees of freedom the reach is unknown, and the design goes on.
    if used
        .iter()
        .any(|c| !c.target_reached && c.reach_gap_se_deg.is_some())
    {
        return NextStep::Stop(StopReason::Unreachable);
    }
    // Only an identified estimate stops on its width: at a bound, or flat, a narrow interval
    // means nothing.
    if id.identified
        && estimate
            .interval_width_deg()
            .is_some_and(|w| w < design.target_interval_deg)
    {
        return NextStep::Stop(StopReason::TargetWidth);
    }
    // Not on the first design alone: its evenly spaced angles leave a local quadratic biased
    // where the response bends, and one step near the estimate confirms the estimate (the
    // first design's stopped intervals covered 67% where a step's covered 93%, BENCHMARKS.md
    // 14.3).
    if id.identified
        && runs_used > design.design_points.saturating_mul(design.replicates)
        && calibration
            .interval
            .forecast
            .is_some_and(|f| f.runs_could_narrow_by < lab_limited_gain)
    {
        return NextStep::Stop(StopReason::LabLimited);
    }
    let step_runs = design.step_points.saturating_mul(design.replicates);
    if design.step_points == 0 || runs_used.saturating_add(step_runs) > design.max_runs {
        return NextStep::Stop(StopReason::Budget);
    }
    let half = LOCAL_MIN_HALF_WIDTH * (range[1] - range[0]);
    let window = [
        (estimate.friction_deg - half).max(range[0]),
        (estimate.friction_deg + half).min(range[1]),
    ];
    let first = (window[0] / CANDIDATE_SPACING_DEG).ceil() as i64;
    let last = (window[1] / CANDIDATE_SPACING_DEG).floor() as i64;
    let mut picked: Vec<f64> = Vec::new();
    for _ in 0..design.step_points {
        // Within a step the seeds are the same: one angle once.
        let free = |phi: f64| picked.iter().all(|&e| e != phi);
        let criterion = |phi: f64| {
            let added: Vec<(f64, usize)> = picked
                .iter()
                .chain(std::iter::once(&phi))
                .map(|&p| (p, design.replicates))
                .collect();
            calibration
                .fits
                .alpha1
                .value_factor_with(&[estimate.friction_deg], &added)
        };
        // The estimate itself too: a candidate even where the window is narrower than the
        // spacing.
        let best = (first..=last)
            .map(|i| round_friction(CANDIDATE_SPACING_DEG * i as f64))
            .chain(std::iter::once(round_friction(estimate.friction_deg)))
            .filter(|&phi| free(phi))
            .min_by(|&a, &b| criterion(a).total_cmp(&criterion(b)));
        picked.extend(best);
    }
    NextStep::Run(picked)
}

//! Which friction angles a calibration simulates: an evenly spaced first design, then steps
//! chosen where they shrink the interval most, until it is narrow enough, the budget is spent,
//! the lab's angle is shown out of reach, or the lab's own tests limit the interval so that
//! more runs could narrow it by little. Deterministic: given the same stored results a
//! restarted job derives the same angles and finds its runs instead of recomputing them.
//!
//! Every run has a seed of its own ([`step_runs`]). Two tests with one seed share their grain
//! population and start, and stay alike across the range (BENCHMARKS.md 9.6: alpha1 by 0.2
//! of its variance, alpha2 by 0.4, from 10 to 40 deg), so runs that share seeds across angles
//! share an error in their fitted level that their residuals do not show, and the interval
//! covered 87-94% where it covers 92-97% with a seed per run (BENCHMARKS.md 9.2).

use serde::{Deserialize, Serialize};

use super::analysis::{
    Calibration, CalibrationError, CalibrationSettings, LOCAL_MIN_HALF_WIDTH, calibrate,
};
use super::fit::ResponseFit;
use super::identify::{AngleCheck, REACH_SE};
use super::objective::{LabTarget, Objective};
use super::summary::RunAngles;

/// The design stops as limited by the lab once more runs, however many, could narrow an
/// identified estimate's interval by less than this fraction [-]
/// ([`crate::calibration::IntervalForecast::runs_could_narrow_by`]). BENCHMARKS.md 9.3
/// measures the runs it saves and the coverage of the intervals it stops at.
pub const LAB_LIMITED_GAIN: f64 = 0.3;

/// Friction angles are rounded to a thousandth of a degree, so that a run's key
/// (friction, seed) is the same number however it was derived.
pub fn round_friction(phi_deg: f64) -> f64 {
    (phi_deg * 1000.0).round() / 1000.0
}

/// `n` (>= 2) angles evenly spaced over `range` \[deg\], both ends included.
pub fn design_points(range: [f64; 2], n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|i| round_friction(range[0] + (range[1] - range[0]) * i as f64 / (n - 1) as f64))
        .collect()
}

/// Spacing of the candidate angles of a step \[deg\]. A step may revisit an angle: its seeds
/// are new.
pub const CANDIDATE_SPACING_DEG: f64 = 0.5;

/// The runs of a design step: angle i of `angles` with the `replicates` seeds from
/// `first_seed + i replicates` on, so that every run of a calibration has a seed of its own;
/// the first design starts at seed 1 and each step after the last seed before it.
pub fn step_runs(angles: &[f64], first_seed: u64, replicates: usize) -> Vec<(f64, u64)> {
    let r = replicates as u64;
    angles
        .iter()
        .zip(0u64..)
        .flat_map(|(&phi, i)| {
            (0..r).map(move |k| {
                (
                    phi,
                    first_seed
                        .saturating_add(i.saturating_mul(r))
                        .saturating_add(k),
                )
            })
        })
        .collect()
}

/// How a calibration chooses its friction angles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignSettings {
    /// Evenly spaced angles of the first design.
    pub design_points: usize,
    /// Angles added by each later step.
    pub step_points: usize,
    /// Runs per angle of a step, each with a seed of its own ([`step_runs`]).
    pub replicates: usize,
    /// Stop once the chosen estimate's interval is narrower \[deg\].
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
    /// Simulate these friction angles \[deg\] next.
    Run(Vec<f64>),
    /// Stop, for this reason.
    Stop(StopReason),
}

/// The next step of a calibration that has used `runs_used` runs: stop, or run the
/// `step_points` angles that minimise the summed variance of the fitted response at the
/// estimate and at its interval's ends (a c-optimal criterion, Atkinson, Donev & Tobias ch. 10:
/// the interval is where the fitted response is read against the lab). At the estimate alone
/// the adaptive design reached a 2 deg interval from a noiseless lab in 87 runs against 93
/// (BENCHMARKS.md A.5), but against a lab of 2-5 noisy tests, where the interval stays
/// 10-30 deg wide, its intervals covered 0.92-0.95 against 0.94-0.96 with the interval's ends
/// (BENCHMARKS.md 9.2). Candidates lie inside the window every local fit spans (the estimate
/// +/- `LOCAL_MIN_HALF_WIDTH` of the range), where the fit that reads the estimate uses
/// them.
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
    // Not on the first design alone: its evenly spaced angles leave the local fit biased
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
    let targets: Vec<f64> = match estimate.interval_deg {
        Some([lo, hi]) => vec![lo.max(window[0]), estimate.friction_deg, hi.min(window[1])],
        None => vec![estimate.friction_deg],
    };
    // Each angle the objective uses, by its own fit: a levelling curve bends differently in
    // alpha1 and alpha2, so one angle's leverage does not stand for the other's.
    let fits = &calibration.fits;
    let fits_used: Vec<&ResponseFit> = match calibration.objective {
        Objective::Alpha1 => vec![&fits.alpha1],
        Objective::Alpha2 => vec![&fits.alpha2],
        Objective::Combined => vec![&fits.alpha1, &fits.alpha2],
    };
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
            fits_used
                .iter()
                .map(|f| f.value_factor_with(&targets, &added))
                .sum::<f64>()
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

/// Where a design driven by [`run_design`] ended.
#[derive(Debug, Clone)]
pub struct DesignOutcome {
    /// The calibration of every run, at the stop.
    pub calibration: Calibration,
    /// Why it stopped.
    pub stop: StopReason,
    /// Every run the design simulated, in order.
    pub runs: Vec<RunAngles>,
}

/// Drives a calibration's design as the service does: the first design's angles
/// ([`step_runs`] from seed 1), a calibration of everything so far, then [`next_step_with`]'s
/// angles with the next seeds, until it stops. `simulate` runs the given (friction \[deg\],
/// seed) pairs and returns their results; a study passes a synthetic response or the engine
/// itself.
pub fn run_design(
    lab: &LabTarget,
    (design, lab_limited_gain): (&DesignSettings, f64),
    settings: &CalibrationSettings,
    mut simulate: impl FnMut(&[(f64, u64)]) -> Vec<RunAngles>,
) -> Result<DesignOutcome, CalibrationError> {
    let range = settings.friction_range_deg;
    let first = design_points(range, design.design_points);
    let mut planned = step_runs(&first, 1, design.replicates);
    let mut runs = simulate(&planned);
    loop {
        let calibration = calibrate(&runs, lab, settings)?;
        match next_step_with(&calibration, runs.len(), design, range, lab_limited_gain) {
            NextStep::Run(more) => {
                let next_seed = planned.last().map_or(1, |&(_, s)| s + 1);
                let step = step_runs(&more, next_seed, design.replicates);
                runs.extend(simulate(&step));
                planned.extend(step);
            }
            NextStep::Stop(stop) => {
                return Ok(DesignOutcome {
                    calibration,
                    stop,
                    runs,
                });
            }
        }
    }
}

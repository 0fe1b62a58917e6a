//! Identification made consistent (issue 35, item 4; analytic tier: rules by construction on
//! responses known in closed form): one reach rule, with the fitted extreme's standard error,
//! for the `identified` flag and for the design's `unreachable` stop; no stop on the
//! interval's width for an estimate that is not identified; and a NOT-identified answer
//! reports the angles consistent with the lab (or none), never a narrow interval.

use repose::calibration::{
    CalibrationSettings, DesignSettings, NextStep, Objective, REACH_SE, StopReason, calibrate,
    next_step,
};
use repose::service::results::{Answer, answer_text};

use super::calibration_math::{flat_runs, lab, linear_runs};

const RANGE: [f64; 2] = [10.0, 45.0];

fn design(target_interval_deg: f64) -> DesignSettings {
    DesignSettings {
        design_points: 4,
        step_points: 2,
        replicates: 3,
        target_interval_deg,
        max_runs: 100,
    }
}

/// alpha1 = 10 + 0.5 phi reaches about 32.5 deg at 45 deg. A lab mean one standard error of
/// the gap beyond it is reached by the flag and keeps the design going; three standard errors
/// beyond it is unreached by the flag, and the design stops as `unreachable`. The gap's
/// standard error counts the lab mean's: with one lab test, a test's scatter is the runs'
/// residual one, so it exceeds the residual sd.
#[test]
fn calibration_identification_reach_rule_is_the_flag_s_and_the_stop_s() {
    let runs = linear_runs(&[10.0, 20.0, 30.0, 40.0], 3);
    let settings = CalibrationSettings::new(Objective::Alpha1, RANGE);
    let probe = calibrate(&runs, &lab(30.0, 20.0), &settings).unwrap();
    let check = probe.estimates.alpha1.identification.alpha1;
    let (top, se) = (check.reachable_deg[1], check.reach_gap_se_deg.unwrap());
    assert!((top - 32.5).abs() < 0.5 && se > 0.0, "{check:?}");
    let residual_sd = probe.fit.alpha1.residual_sd_deg.unwrap();
    assert!(se > residual_sd, "{se} against {residual_sd}");
    let at = |gap_se: f64| {
        let c = calibrate(&runs, &lab(top + gap_se * se, 20.0), &settings).unwrap();
        let step = next_step(&c, runs.len(), &design(0.01), RANGE);
        (c, step)
    };
    let (near, step) = at(0.5 * REACH_SE);
    let a1 = near.estimates.alpha1.identification.alpha1;
    assert!(a1.reach_gap_deg > 0.0 && a1.target_reached, "{a1:?}");
    assert_ne!(step, NextStep::Stop(StopReason::Unreachable));
    let (far, step) = at(1.5 * REACH_SE);
    let a1 = far.estimates.alpha1.identification.alpha1;
    assert!(!a1.target_reached && !far.identified, "{a1:?}");
    assert_eq!(step, NextStep::Stop(StopReason::Unreachable));
    let text = far.reasons.join(" ");
    assert!(text.contains("standard errors of it"), "{text}");
}

/// A flat response is not identified, so however wide the target its interval does not stop
/// the design (the old rule stopped it: 35 deg is narrower than 50).
#[test]
fn calibration_identification_no_width_stop_unless_identified() {
    let runs = flat_runs();
    let c = calibrate(
        &runs,
        &lab(25.0, 20.0),
        &CalibrationSettings::new(Objective::Combined, RANGE),
    )
    .unwrap();
    assert!(!c.identified && c.estimates.combined.identification.flat_response);
    assert!(c.estimates.combined.interval_width_deg().unwrap() < 50.0);
    assert!(matches!(
        next_step(&c, runs.len(), &design(50.0), RANGE),
        NextStep::Run(_)
    ));
    // Identified and narrower than the target: the width stops it.
    let runs = linear_runs(&[10.0, 20.0, 30.0, 40.0], 3);
    let settings = CalibrationSettings::new(Objective::Combined, RANGE);
    let c = calibrate(&runs, &lab(23.5, 18.8), &settings).unwrap();
    assert!(c.identified);
    assert_eq!(
        next_step(&c, runs.len(), &design(50.0), RANGE),
        NextStep::Stop(StopReason::TargetWidth)
    );
}

/// NOT identified: a flat response at the lab's level is consistent with the lab at every
/// angle, so the answer spans the whole range; a lab no angle reaches has none, and the
/// answer's words say "none" and give no interval.
#[test]
fn calibration_identification_unidentified_answers_report_the_consistent_angles() {
    let settings = CalibrationSettings::new(Objective::Combined, RANGE);
    let flat = calibrate(&flat_runs(), &lab(25.0, 20.0), &settings).unwrap();
    let [lo, hi] = flat.interval_deg.expect("consistent angles");
    assert!(lo <= RANGE[0] + 0.1 && hi >= RANGE[1] - 0.1, "[{lo}, {hi}]");
    let runs = linear_runs(&[10.0, 20.0, 30.0, 40.0], 3);
    let far = calibrate(&runs, &lab(70.0, 65.0), &settings).unwrap();
    assert!(!far.identified);
    assert_eq!(far.interval_deg, None);
    assert_eq!(far.estimates.alpha1.interval_deg, None);
    let text = answer_text(&Answer {
        friction_deg: far.friction_deg,
        interval_deg: far.interval_deg,
        identified: far.identified,
        reasons: far.reasons.clone(),
        interval: None,
    });
    assert!(text.contains("consistent with the lab: none"), "{text}");
    assert!(!text.contains("95% interval"), "{text}");
}

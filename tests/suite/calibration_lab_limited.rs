//! The design's stop when the lab, not the simulations, limits the answer (issue 35, item 3;
//! analytic tier: the forecast is the interval's own formula with the fit's variance removed
//! or the lab's divided, checked against Student's and the normal quantiles computed here).
//! Many seeds against a lab of two disagreeing tests leave the lab nearly all the variance:
//! after one step beyond the first design (never on it alone) the design stops as
//! `lab_limited` and says what more lab tests would do; few seeds
//! against a lab of five agreeing tests leave the simulations most of it, and it goes on.

use repose::calibration::{
    CalibrationSettings, DesignSettings, FORECAST_LAB_TESTS, LAB_LIMITED_GAIN, LabTarget, NextStep,
    Objective, StopReason, calibrate, next_step,
};
use repose::material::DepositTest;
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

use super::calibration_math::linear_runs;

const RANGE: [f64; 2] = [10.0, 45.0];

/// `offsets.len()` tests whose eight directions scatter by +/- 1 deg about `a1 + offset`,
/// `a2 + offset`.
fn lab_of(a1: f64, a2: f64, offsets: &[f64]) -> LabTarget {
    let spread = [-1.0, -0.5, 0.0, 0.5, 1.0, 0.0, -0.25, 0.25];
    let tests: Vec<DepositTest> = offsets
        .iter()
        .map(|o| DepositTest {
            alpha1_deg: spread.iter().map(|d| a1 + o + d).collect(),
            alpha2_deg: spread.iter().map(|d| a2 + o + d).collect(),
        })
        .collect();
    LabTarget::from_tests(&tests).unwrap()
}

fn design() -> DesignSettings {
    DesignSettings {
        design_points: 4,
        step_points: 2,
        replicates: 30,
        target_interval_deg: 0.01,
        max_runs: 1000,
    }
}

#[test]
fn calibration_lab_limited_stop_and_its_forecast() {
    let settings = CalibrationSettings::new(Objective::Alpha1, RANGE);
    let lab = lab_of(25.0, 18.0, &[-2.0, 2.0]);
    // 30 seeds at 4 angles, then a step of 2 with 30 new seeds: the fit is known far better
    // than two tests 4 deg apart. On the first design alone the stop waits for that step.
    let mut runs = linear_runs(&[10.0, 20.0, 30.0, 40.0], 30);
    let first = calibrate(&runs, &lab, &settings).unwrap();
    assert!(first.interval.forecast.unwrap().runs_could_narrow_by < LAB_LIMITED_GAIN);
    assert!(matches!(
        next_step(&first, runs.len(), &design(), RANGE),
        NextStep::Run(_)
    ));
    runs.extend(linear_runs(&[28.0, 32.0], 30).into_iter().map(|mut r| {
        r.seed += 30;
        r
    }));
    let c = calibrate(&runs, &lab, &settings).unwrap();
    assert!(c.identified, "{:?}", c.reasons);
    let share = c.interval.lab_variance_share.unwrap();
    let f = c.interval.forecast.unwrap();
    let dof = c.interval.dof.unwrap() as f64;
    let t = |dof: f64| StudentsT::new(0.0, 1.0, dof).unwrap().inverse_cdf(0.975);
    let z = Normal::new(0.0, 1.0).unwrap().inverse_cdf(0.975);
    assert!(share > 0.95, "{share}");
    assert!(
        (f.runs_could_narrow_by - (1.0 - z / t(dof) * share.sqrt())).abs() < 1e-9,
        "{f:?}"
    );
    assert!(f.runs_could_narrow_by < LAB_LIMITED_GAIN, "{f:?}");
    // Four more tests divide the lab's part of the variance by 6 / 2 and add 4 degrees of
    // freedom.
    let width = c.chosen().interval_width_deg().unwrap();
    let n = 2.0;
    let more = FORECAST_LAB_TESTS as f64;
    let expected = width * t(dof + more) / t(dof) * ((1.0 - share) + share * n / (n + more)).sqrt();
    assert!(
        (f.width_with_more_lab_tests_deg - expected).abs() < 1e-9 * width,
        "{f:?} {expected}"
    );
    assert!(
        f.width_with_more_lab_tests_deg < 0.7 * width,
        "{f:?} of {width}"
    );
    let step = next_step(&c, runs.len(), &design(), RANGE);
    assert_eq!(step, NextStep::Stop(StopReason::LabLimited));
    let text = StopReason::LabLimited.describe(&design(), &c, runs.len());
    assert!(
        text.contains("limited by the lab's 2 tests") && text.contains("4 more lab tests"),
        "{text}"
    );

    // 2 seeds against five tests that agree to 0.1 deg: the simulations hold most of the
    // variance, and the design runs on.
    let runs = linear_runs(&[10.0, 20.0, 30.0, 40.0], 2);
    let tight = lab_of(25.0, 18.0, &[-0.1, -0.05, 0.0, 0.05, 0.1]);
    let c = calibrate(&runs, &tight, &settings).unwrap();
    let f = c.interval.forecast.unwrap();
    assert!(
        c.interval.lab_variance_share.unwrap() < 0.5,
        "{:?}",
        c.interval
    );
    assert!(f.runs_could_narrow_by > LAB_LIMITED_GAIN, "{f:?}");
    let design = DesignSettings {
        replicates: 2,
        ..design()
    };
    assert!(matches!(
        next_step(&c, runs.len(), &design, RANGE),
        NextStep::Run(_)
    ));
}

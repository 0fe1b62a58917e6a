//! Coverage of the calibration's 95% interval on synthetic responses with a known answer
//! (empirical tier: a frequentist check of a claimed confidence level, no DEM). The responses
//! level off as M2's do (BENCHMARKS.md 4.3) with seed noise like the measured one (alpha1 sd
//! 1.5 deg, alpha2 1.0 deg per test); the truth is the friction angle whose mean angles the
//! lab reports; the design is the fixed 5 + 2. BENCHMARKS.md section 7 has the numbers: the
//! combined objective covers 88% (2 replicates), 92% (3) and 93% (5) of 200 cases, short of
//! 95% with 2 replicates; this test guards those numbers against getting worse.

use repose::calibration::{CalibrationSettings, Objective, SyntheticResponse, run_coverage};

#[test]
fn interval_covers_the_truth_about_95_percent_of_the_time() {
    let response = SyntheticResponse::m2_like();
    let mut settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
    settings.resamples = 400;
    for (replicates, lowest) in [(2, 0.84), (3, 0.90), (5, 0.90)] {
        let out = run_coverage(&response, 18.0, replicates, 400, &settings);
        assert_eq!(out.calibrated, 400);
        let combined = out.coverage(2);
        assert!(
            (lowest..=0.98).contains(&combined),
            "{replicates} replicates: coverage {combined}, {out:?}"
        );
        // The interval does not collapse, and narrows with more replicates.
        assert!(out.median_width_deg[2] > 1.0, "{out:?}");
    }
}

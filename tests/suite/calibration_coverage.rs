//! Coverage of the calibration's 95% interval on synthetic responses with a known answer
//! (empirical tier: a frequentist check of a claimed confidence level, no DEM). The responses
//! level off as M2's do (BENCHMARKS.md 4.3) with seed noise like the measured one (alpha1 sd
//! 1.5 deg, alpha2 1.0 deg per test); the truth is 18 deg; the design is the fixed 5 + 2. The
//! lab is a real lab's: two tests drawn with the DEM's own between-test scatter and M2's twin
//! direction scatter (`SyntheticLab::m2_twin_like`), so its mean misses the truth's response
//! by as much as a lab's does. With 2 and 3 replicates the interval is the inversion of a t
//! test on the local fit with the scatter of a test pooled from the runs and the lab
//! (BENCHMARKS.md 14.1: the combined objective covers 0.935 and 0.960 of these 400 cases,
//! 0.917 and 0.941 of 1000, under issue 35's 0.93 at 2 replicates); the test fails below 0.91
//! or above 0.99.

use repose::calibration::{
    CalibrationSettings, Objective, SyntheticLab, SyntheticResponse, run_coverage,
};

#[test]
fn interval_covers_the_truth_about_95_percent_of_the_time_with_a_noisy_lab() {
    let response = SyntheticResponse::m2_like();
    let settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
    let lab = SyntheticLab::m2_twin_like(2);
    for replicates in [2, 3] {
        let out = run_coverage(&response, (lab, 18.0), replicates, 400, &settings);
        assert_eq!(out.calibrated, 400);
        let combined = out.coverage(2);
        assert!(
            (0.91..=0.99).contains(&combined),
            "{replicates} replicates: coverage {combined}, {out:?}"
        );
        // The interval does not collapse.
        assert!(out.median_width_deg[2] > 1.0, "{out:?}");
    }
}

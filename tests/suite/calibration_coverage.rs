//! Coverage of the calibration's 95% interval on synthetic responses with a known answer
//! (empirical tier: a frequentist check of a claimed confidence level, no DEM). Two response
//! shapes: M2 at 15% of the fill (levelling off, BENCHMARKS.md 4.3; truth 18 deg) and M2 at
//! full size fitted to the main job's tests (alpha1 rising 0.33 deg per deg, alpha2 level
//! from 20 deg; truth 30 deg, the paper's answer). The lab is a real lab's: two tests drawn
//! with the DEM's own between-test scatter and M2's twin direction scatter
//! (`SyntheticLab::m2_twin_like`), so its mean misses the truth's response by as much as a
//! lab's does. The interval is the inversion of a t test on the local fit with the scatter
//! of a test pooled from the runs and the lab, at every number of seeds (BENCHMARKS.md 14.2:
//! these 400 cases a cell cover 0.932 / 0.958 at 15% fill, 2 / 3 replicates, and 0.940 /
//! 0.943 at full size, 2 / 10 replicates; issue 35 asks 0.93-0.97); the test fails below
//! 0.91 or above 0.99.

use repose::calibration::{
    CalibrationSettings, Objective, SyntheticLab, SyntheticResponse, run_coverage,
};

#[test]
fn interval_covers_the_truth_about_95_percent_of_the_time_with_a_noisy_lab() {
    let settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
    let lab = SyntheticLab::m2_twin_like(2);
    let cells = [
        (SyntheticResponse::m2_like(), 18.0, [2, 3]),
        (SyntheticResponse::m2_full_size(), 30.0, [2, 10]),
    ];
    for (response, truth, replicates) in cells {
        for replicates in replicates {
            let out = run_coverage(&response, (lab, truth), replicates, 400, &settings);
            assert_eq!(out.calibrated, 400);
            let combined = out.coverage(2);
            assert!(
                (0.91..=0.99).contains(&combined),
                "truth {truth}, {replicates} replicates: coverage {combined}, {out:?}"
            );
            // The interval does not collapse.
            assert!(out.median_width_deg[2] > 1.0, "{out:?}");
        }
    }
}

//! Coverage of the calibration's 95% interval on synthetic responses with a known answer
//! (empirical tier: a frequentist check of a claimed confidence level, no DEM). Three response
//! shapes, each a rise that levels off: M2 at 15% of the fill (BENCHMARKS.md 8.3; truth 18 deg),
//! M2 at full size (alpha2 rising over a 4 deg scale from 10 deg, then level; truths 12 deg,
//! near the lower bound, 15 deg, its knee, and 30 deg, the paper's answer) and M3 at full size (alpha1 level from 25 deg; truth 30
//! deg, on its plateau), fitted to the measured curves (BENCHMARKS.md 10.2, 9.2). All carry a
//! seed's effect shared across angles as measured (0.2 of alpha1's variance, 0.4 of alpha2's,
//! BENCHMARKS.md 9.6). The lab is a real lab's: the paper's two tests drawn with the DEM's own
//! between-test scatter and M2's twin direction scatter (`SyntheticLab::m2_twin_like`), so its
//! mean misses the truth's response by as much as a lab's does. The interval is the inversion
//! of a t test on the local fit (a curve that levels off) with the scatter of a test pooled
//! from the runs and the lab; every run has a seed of its own, as the service's calibrations
//! run. 1000 cases a cell, the cases of BENCHMARKS.md 9.2's table (0.937-0.972 in these
//! cells). The test fails below 0.93 or above 0.99 for any objective, and unless a seed per run
//! covers better than seeds shared across angles.

use repose::calibration::{
    CalibrationSettings, Objective, SeedLayout, SyntheticLab, SyntheticResponse, run_coverage,
};

#[test]
fn interval_covers_the_truth_about_95_percent_of_the_time_with_a_noisy_lab() {
    let settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
    let lab = SyntheticLab::m2_twin_like(2);
    let cells = [
        (SyntheticResponse::m2_like(), 18.0, [2, 3]),
        (SyntheticResponse::m2_full_size(), 12.0, [2, 5]),
        (SyntheticResponse::m2_full_size(), 15.0, [2, 3]),
        (SyntheticResponse::m2_full_size(), 30.0, [3, 10]),
        (SyntheticResponse::m3_full_size(), 30.0, [2, 3]),
    ];
    for (response, truth, replicates) in cells {
        for replicates in replicates {
            let design = (replicates, SeedLayout::PerRun);
            let out = run_coverage(&response, (lab, truth), design, 1000, &settings);
            assert_eq!(out.calibrated, 1000);
            for (k, objective) in Objective::ALL.iter().enumerate() {
                let p = out.coverage(k);
                assert!(
                    (0.93..=0.99).contains(&p),
                    "truth {truth}, {replicates} replicates, {objective:?}: coverage {p}, {out:?}"
                );
            }
            // The interval does not collapse.
            assert!(out.median_width_deg[2] > 1.0, "{out:?}");
        }
    }
}

/// Seeds shared by every angle put a seed's shared effect into the fitted level, where the
/// residuals do not see it: the interval covers less than with a seed per run (BENCHMARKS.md
/// 14.5, 1000 cases of the 15% fill response at 18 deg, a 3-test lab and 2 replicates: 0.911
/// against 0.952; 2000 cases here).
#[test]
fn a_seed_per_run_covers_better_than_seeds_shared_across_angles() {
    let settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
    let response = SyntheticResponse::m2_like();
    let lab = (SyntheticLab::m2_twin_like(3), 18.0);
    let [per_run, shared] = [SeedLayout::PerRun, SeedLayout::SharedAcrossAngles]
        .map(|layout| run_coverage(&response, lab, (2, layout), 2000, &settings).coverage(2));
    assert!(per_run > shared + 0.02, "{per_run} against {shared}");
}

//! The synthetic study of BENCHMARKS.md section 7: coverage of the calibration's 95% interval
//! with the fixed 5 + 2 design, and the runs the adaptive design needs to reach a 2 deg
//! interval, on responses shaped like M2's with a known answer (no DEM run).
//!
//! `cargo run --release --example calibration_study [REPETITIONS]` (default 400; the adaptive
//! part runs a tenth of them).

use repose::calibration::{
    CalibrationSettings, DesignSettings, Objective, SyntheticResponse, run_adaptive, run_coverage,
};

fn main() {
    let repetitions: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(400);
    let response = SyntheticResponse::m2_like();
    let truth = 18.0;
    let mut settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
    settings.resamples = 400;
    println!(
        "| replicates | runs | coverage alpha1 / alpha2 / combined | median width combined [deg] |"
    );
    println!("|---|---|---|---|");
    for replicates in [2, 3, 5, 10, 20, 30] {
        let reps = if replicates > 5 {
            repetitions / 5
        } else {
            repetitions
        };
        let out = run_coverage(&response, truth, replicates, reps, &settings);
        println!(
            "| {replicates} | {} | {:.3} / {:.3} / {:.3} ({} cases) | {:.2} |",
            out.runs_per_repetition,
            out.coverage(0),
            out.coverage(1),
            out.coverage(2),
            out.calibrated,
            out.median_width_deg[2]
        );
    }
    let design = DesignSettings {
        design_points: 5,
        step_points: 2,
        replicates: 3,
        target_interval_deg: 2.0,
        max_runs: 300,
    };
    let out = run_adaptive(
        &response,
        truth,
        &design,
        (repetitions / 10).max(1),
        &settings,
    );
    println!(
        "\nadaptive, 3 replicates, target 2 deg, budget 300 runs: median runs {}, stopped by \
         target {} / budget {} / unreachable {} of {}, final interval covers the truth in {}, \
         median width {:.2} deg",
        out.median_runs(),
        out.stopped_by_target,
        out.stopped_by_budget,
        out.stopped_unreachable,
        out.repetitions,
        out.covered,
        out.median_width_deg
    );
}

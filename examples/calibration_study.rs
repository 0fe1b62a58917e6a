//! The synthetic study of BENCHMARKS.md A.5: coverage of the calibration's 95% interval
//! with the fixed 5 + 2 design, and the runs the adaptive design needs to reach a 2 deg
//! interval, on responses shaped like M2's with a known answer (no DEM run).
//!
//! `cargo run --release --example calibration_study [REPETITIONS] [ADAPTIVE]` (default 400
//! cases per row of 2-5 replicates, a fifth of them at 10-30; the adaptive design on ADAPTIVE
//! cases, default a tenth of REPETITIONS). The fixed design's runs for a median width of 2 deg
//! are read from its rows at 10 replicates and more, as width = c / sqrt(runs).

use repose::calibration::{
    CalibrationSettings, DesignSettings, LAB_LIMITED_GAIN, Objective, SeedLayout, SyntheticLab,
    SyntheticResponse, run_adaptive, run_coverage,
};

fn main() {
    let repetitions: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(400);
    let adaptive_cases: usize = std::env::args()
        .nth(2)
        .and_then(|a| a.parse().ok())
        .unwrap_or((repetitions / 10).max(1));
    let response = SyntheticResponse::m2_like();
    let truth = 18.0;
    let settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
    println!(
        "| replicates | runs | coverage alpha1 / alpha2 / combined | median width combined [deg] |"
    );
    println!("|---|---|---|---|");
    let mut width_times_root_runs = Vec::new();
    for replicates in [2, 3, 5, 10, 20, 30] {
        let reps = if replicates > 5 {
            repetitions / 5
        } else {
            repetitions
        };
        let out = run_coverage(
            &response,
            (SyntheticLab::Exact, truth),
            (replicates, SeedLayout::PerRun),
            reps,
            &settings,
        );
        println!(
            "| {replicates} | {} | {:.3} / {:.3} / {:.3} ({} cases) | {:.2} |",
            out.runs_per_repetition,
            out.coverage(0),
            out.coverage(1),
            out.coverage(2),
            out.calibrated,
            out.median_width_deg[2]
        );
        if replicates >= 10 {
            width_times_root_runs
                .push(out.median_width_deg[2] * (out.runs_per_repetition as f64).sqrt());
        }
    }
    width_times_root_runs.sort_by(f64::total_cmp);
    let c = width_times_root_runs[width_times_root_runs.len() / 2];
    let design = DesignSettings {
        design_points: 5,
        step_points: 2,
        replicates: 3,
        target_interval_deg: 2.0,
        max_runs: 300,
    };
    let fixed_runs = (c / design.target_interval_deg).powi(2);
    let out = run_adaptive(
        &response,
        (SyntheticLab::Exact, truth),
        (&design, LAB_LIMITED_GAIN),
        adaptive_cases,
        &settings,
    );
    println!(
        "\nfixed design: median width {c:.1} / sqrt(runs) deg, so {fixed_runs:.0} runs for 2 deg\n\
         adaptive, 3 replicates, target 2 deg, budget 300 runs: median runs {} ({:.0}% of the \
         fixed design's), stopped by target {} / budget {} / unreachable {} / lab-limited {} \
         of {}, final \
         interval covers the truth in {}, median width {:.2} deg",
        out.median_runs(),
        100.0 * out.median_runs() / fixed_runs,
        out.stopped_by_target,
        out.stopped_by_budget,
        out.stopped_unreachable,
        out.stopped_lab_limited,
        out.repetitions,
        out.covered,
        out.median_width_deg
    );
}

//! What the lab-limited stop saves, and whether the intervals it stops at still cover (issue
//! 35, item 3; BENCHMARKS.md 9.3): the adaptive design with and without the stop, and the
//! fixed 5 + 2 design, against noisy labs of 2 and 5 tests (`SyntheticLab::m2_twin_like`), no
//! DEM run.
//!
//! `cargo run --release --example lab_limited_stop [CASES] [TRUTH_DEG] [RESPONSE]` (default
//! 1000 cases a row, truth 30 deg, the full-size M2 response `m2-full`, or `m2-like` the 15%
//! fill one of BENCHMARKS.md A.5; the adaptive design's target 2 deg, budget 15 runs a
//! replicate). One
//! row per lab, replicates and design (the stop's gain at 0, 0.1, 0.2 and the default):
//! median and mean runs, the chosen (combined) interval's
//! coverage with its binomial SE, its median width, and how the adaptive runs stopped.

use repose::calibration::{
    CalibrationSettings, DesignSettings, LAB_LIMITED_GAIN, Objective, SeedLayout, SyntheticLab,
    SyntheticResponse, run_adaptive, run_coverage,
};

fn main() {
    let arg = |k: usize| std::env::args().nth(k).and_then(|a| a.parse::<f64>().ok());
    let cases = arg(1).map_or(1000, |c| c as usize);
    let truth = arg(2).unwrap_or(30.0);
    let name = std::env::args().nth(3).unwrap_or("m2-full".to_string());
    let response = SyntheticResponse::named(&name)
        .unwrap_or_else(|| panic!("RESPONSE is m2-like, m1-full, m2-full or m3-full, not {name}"));
    let settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
    let se = |p: f64, n: usize| (p * (1.0 - p) / n.max(1) as f64).sqrt();
    println!(
        "| lab | replicates | design | runs median / mean | coverage (SE) | median width [deg] | stops target / budget / unreachable / lab-limited |"
    );
    println!("|---|---|---|---|---|---|---|");
    for tests in [2, 5] {
        let lab = SyntheticLab::m2_twin_like(tests);
        for replicates in [2, 3, 5] {
            let fixed = run_coverage(
                &response,
                (lab, truth),
                (replicates, SeedLayout::PerRun),
                cases,
                &settings,
            );
            let p = fixed.coverage(2);
            println!(
                "| {tests} tests | {replicates} | fixed 5 + 2 | {0} / {0} | {p:.3} ({1:.3}) | {2:.1} | |",
                fixed.runs_per_repetition,
                se(p, fixed.calibrated),
                fixed.median_width_deg[2]
            );
            let design = DesignSettings {
                design_points: 5,
                step_points: 2,
                replicates,
                target_interval_deg: 2.0,
                max_runs: 15 * replicates,
            };
            for gain in [0.0, 0.1, 0.2, LAB_LIMITED_GAIN] {
                let name = if gain == 0.0 {
                    "adaptive".to_string()
                } else {
                    format!("adaptive, lab stop {gain}")
                };
                let out = run_adaptive(&response, (lab, truth), (&design, gain), cases, &settings);
                let p = out.covered as f64 / out.runs.len().max(1) as f64;
                let mean_runs =
                    out.runs.iter().sum::<usize>() as f64 / out.runs.len().max(1) as f64;
                println!(
                    "| {tests} tests | {replicates} | {name} | {} / {mean_runs:.1} | {p:.3} ({:.3}) | {:.1} | {} / {} / {} / {} |",
                    out.median_runs(),
                    se(p, out.runs.len()),
                    out.median_width_deg,
                    out.stopped_by_target,
                    out.stopped_by_budget,
                    out.stopped_unreachable,
                    out.stopped_lab_limited
                );
            }
        }
    }
}

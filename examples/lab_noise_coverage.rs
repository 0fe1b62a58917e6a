//! Coverage of the calibration's 95% interval with a lab like a real one (issue 35, item 1):
//! lab tests drawn with the DEM's own between-test scatter and M2's twin direction scatter
//! (`SyntheticLab::m2_twin_like`), against the noiseless lab of BENCHMARKS.md A.5, the
//! fixed 5 + 2 design (no DEM run).
//!
//! `cargo run --release --example lab_noise_coverage [CASES] [TRUTH_DEG] [RESPONSE] [LAYOUT]`
//! (default 1000 cases per cell, truth 18 deg, RESPONSE `m2-like`, the 15% fill one of section
//! 7, or `m2-full`, the full-size M2 fitted to the main job's tests; both with a seed's effect
//! shared across angles as measured, `SMOKE_SEED_SHARE`; LAYOUT `per-run`, a seed per run as
//! the service's calibrations run, or `shared`, seeds 1..=replicates at every angle): one row
//! per lab (exact; 2, 3, 5 noisy tests) and replicates (2, 3, 5, 10), the coverage of each
//! objective with the combined one's binomial standard error, and the combined interval's
//! median width.

use repose::calibration::{
    CalibrationSettings, Objective, SeedLayout, SyntheticLab, SyntheticResponse, run_coverage,
};

fn main() {
    let arg = |k: usize| std::env::args().nth(k).and_then(|a| a.parse::<f64>().ok());
    let cases = arg(1).map_or(1000, |c| c as usize);
    let truth = arg(2).unwrap_or(18.0);
    let name = std::env::args().nth(3).unwrap_or("m2-like".to_string());
    let response = SyntheticResponse::named(&name)
        .unwrap_or_else(|| panic!("RESPONSE is m2-like, m1-full, m2-full or m3-full, not {name}"));
    let layout = match std::env::args().nth(4).as_deref() {
        None | Some("per-run") => SeedLayout::PerRun,
        Some("shared") => SeedLayout::SharedAcrossAngles,
        Some(other) => panic!("LAYOUT is per-run or shared, not {other}"),
    };
    let settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
    println!(
        "| lab | replicates | cases | coverage alpha1 / alpha2 / combined (SE) | median width combined [deg] |"
    );
    println!("|---|---|---|---|---|");
    let labs = [
        ("exact", SyntheticLab::Exact),
        ("2 tests", SyntheticLab::m2_twin_like(2)),
        ("3 tests", SyntheticLab::m2_twin_like(3)),
        ("5 tests", SyntheticLab::m2_twin_like(5)),
    ];
    for (name, lab) in labs {
        for replicates in [2, 3, 5, 10] {
            let out = run_coverage(
                &response,
                (lab, truth),
                (replicates, layout),
                cases,
                &settings,
            );
            let p = out.coverage(2);
            let se = (p * (1.0 - p) / out.calibrated.max(1) as f64).sqrt();
            println!(
                "| {name} | {replicates} | {} | {:.3} / {:.3} / {:.3} ({se:.3}) | {:.2} |",
                out.calibrated,
                out.coverage(0),
                out.coverage(1),
                p,
                out.median_width_deg[2],
            );
        }
    }
}

//! The calibration of this build on the runs of an earlier job: `runs.csv` (as `repose
//! calibrate` writes it) against the bundled M2's lab records, without simulating again. Used
//! for BENCHMARKS.md 9.5, to show what an interval rule changes on the same runs.
//!
//! `cargo run --release --example reanalyse_runs RUNS_CSV`

use repose::calibration::{CalibrationSettings, LabTarget, Objective, RunAngles, calibrate};
use repose::material::{BundledMaterial, bundled_material};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: reanalyse_runs RUNS_CSV")?;
    let mut reader = csv::Reader::from_path(path)?;
    let header = reader.headers()?.clone();
    let column = |name: &str| header.iter().position(|h| h == name);
    let mut runs = Vec::new();
    for record in reader.records() {
        let record = record?;
        let cell = |name: &str| -> Option<f64> { record.get(column(name)?)?.parse().ok() };
        let angles = |angle: &str| -> Vec<Option<f64>> {
            (1..=8).map(|k| cell(&format!("{angle}_{k}_deg"))).collect()
        };
        runs.push(RunAngles {
            friction_deg: cell("friction_deg").ok_or("no friction_deg")?,
            seed: cell("seed").ok_or("no seed")? as u64,
            alpha1_deg: angles("alpha1"),
            alpha2_deg: angles("alpha2"),
            alpha1_mean_deg: cell("alpha1_mean_deg"),
            alpha2_mean_deg: cell("alpha2_mean_deg"),
        });
    }
    let material = bundled_material(BundledMaterial::M2);
    let lab = LabTarget::from_tests(&material.deposit).ok_or("M2 has lab records")?;
    let settings = CalibrationSettings::new(Objective::Combined, material.test.friction_range_deg);
    let c = calibrate(&runs, &lab, &settings)?;
    println!("{}", serde_json::to_string_pretty(&c)?);
    Ok(())
}

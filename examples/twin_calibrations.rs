//! Twin calibrations on the engine itself (issue 35, item 5; BENCHMARKS.md 9.2): CASES
//! calibrations of the bundled material at the smoke fidelity, each against its own twin lab
//! (2 tests x 8 directions simulated at the known TRUTH_DEG, seeds 2,000,000 + 2 case and + 1),
//! by the service's adaptive design (5 angles, steps of 2, 2 replicates, a budget of 30 runs,
//! a 2 deg target, the lab-limited stop) with the case's own seeds (case x 1000 + 1, ...), so
//! that no two cases share a grain population.
//!
//! `cargo run --release --example twin_calibrations [CASES] [TRUTH_DEG] [OUT] [THREADS]`
//! (default 50 cases, 20 deg, `benches/results/intervals/twin-calibrations-smoke.csv`, 2
//! threads). One CSV row per case, appended as it ends; cases already in OUT are skipped, so
//! an interrupted campaign resumes. The coverage of each objective's interval with its
//! binomial standard error, and the runs used, are printed at the end.

use std::io::Write;

use rayon::prelude::*;
use repose::calibration::{
    CalibrationSettings, DesignSettings, LAB_LIMITED_GAIN, LabTarget, Objective, RunAngles,
    run_design,
};
use repose::deposit::{Fidelity, TestInputs, run_test, twin_records};
use repose::material::{BundledMaterial, DepositTest, Material, bundled_material};

const HEADER: &str = "case,truth_deg,lab_alpha1_deg,lab_alpha2_deg,stop,runs,deposit_runs,\
objective,friction_deg,lo_deg,hi_deg,identified,covers";

fn main() {
    let arg = |k: usize| std::env::args().nth(k);
    let cases: u64 = arg(1).and_then(|a| a.parse().ok()).unwrap_or(50);
    let truth: f64 = arg(2).and_then(|a| a.parse().ok()).unwrap_or(20.0);
    let out = arg(3).unwrap_or("benches/results/intervals/twin-calibrations-smoke.csv".into());
    let threads: usize = arg(4).and_then(|a| a.parse().ok()).unwrap_or(2);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .expect("one global pool");
    let material = Material::new(bundled_material(BundledMaterial::M2)).expect("M2 loads");
    let fidelity = Fidelity {
        fill_mass_fraction: 0.06,
        stiffness_scale: 3e-4,
        lift_speed_m_s: 0.2,
        rest_speed_m_s: 0.1,
        ..Fidelity::default()
    };
    let design = DesignSettings {
        design_points: 5,
        step_points: 2,
        replicates: 2,
        target_interval_deg: 2.0,
        max_runs: 30,
    };
    let settings = CalibrationSettings::new(Objective::Combined, [10.0, 45.0]);
    let done: Vec<u64> = std::fs::read_to_string(&out)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| l.split(',').next()?.parse().ok())
        .collect();
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&out)
        .expect("the output file opens");
    if done.is_empty() {
        writeln!(file, "{HEADER}").expect("the output file takes a row");
    }
    for case in (0..cases).filter(|c| !done.contains(c)) {
        let started = std::time::Instant::now();
        let twin = twin_records(
            &material,
            (truth, 2, 2_000_000 + 2 * case),
            fidelity,
            &|_| {},
        );
        let rows = match twin {
            Err(e) => vec![format!(
                "{case},{truth},,,twin_failed: {},0,0,,,,,,",
                e.to_string().replace(',', ";")
            )],
            Ok(twin) => {
                let tests: Vec<DepositTest> = twin
                    .tests
                    .iter()
                    .map(|t| DepositTest {
                        alpha1_deg: t.alpha1_deg.clone(),
                        alpha2_deg: t.alpha2_deg.clone(),
                    })
                    .collect();
                let lab = LabTarget::from_tests(&tests).expect("a twin has tests");
                let simulate = |planned: &[(f64, u64)]| {
                    planned
                        .par_iter()
                        .filter_map(|&(phi, seed)| {
                            let seed = case * 1000 + seed;
                            let inputs = TestInputs::for_material(&material, phi, seed, fidelity);
                            let r = run_test(&material, &inputs, &mut |_| {}, None).ok()?;
                            Some(RunAngles {
                                friction_deg: phi,
                                seed,
                                alpha1_deg: r.alpha1_deg,
                                alpha2_deg: r.alpha2_deg,
                                alpha1_mean_deg: r.alpha1_mean_deg,
                                alpha2_mean_deg: r.alpha2_mean_deg,
                            })
                        })
                        .collect()
                };
                let (m1, m2) = lab.means();
                match run_design(&lab, (&design, LAB_LIMITED_GAIN), &settings, simulate) {
                    Err(e) => vec![format!(
                        "{case},{truth},{m1},{m2},failed: {},,,,,,,,",
                        e.to_string().replace(',', ";")
                    )],
                    Ok(d) => {
                        let deposits = d.runs.iter().filter(|r| r.means().is_some()).count();
                        Objective::ALL
                            .iter()
                            .map(|&o| {
                                let e = d.calibration.estimates.of(o);
                                let [lo, hi] = e.interval_deg.map_or([f64::NAN; 2], |i| i);
                                format!(
                                    "{case},{truth},{m1:.4},{m2:.4},{:?},{},{deposits},{o:?},\
                                     {:.3},{lo:.3},{hi:.3},{},{}",
                                    d.stop,
                                    d.runs.len(),
                                    e.friction_deg,
                                    e.identification.identified,
                                    e.covers(truth),
                                )
                            })
                            .collect()
                    }
                }
            }
        };
        for row in rows {
            writeln!(file, "{row}").expect("the output file takes a row");
        }
        file.flush().expect("the output file flushes");
        eprintln!("case {case}: {:.0} s", started.elapsed().as_secs_f64());
    }
    summarise(&out);
}

/// Coverage per objective, with its binomial SE, and the runs used, from every row of `out`.
fn summarise(out: &str) {
    let text = std::fs::read_to_string(out).unwrap_or_default();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    for objective in ["Alpha1", "Alpha2", "Combined"] {
        let of: Vec<&Vec<&str>> = rows.iter().filter(|r| r[7] == objective).collect();
        let n = of.len().max(1) as f64;
        let covered = of.iter().filter(|r| r[12] == "true").count() as f64;
        let identified = of.iter().filter(|r| r[11] == "true").count();
        let p = covered / n;
        println!(
            "{objective}: {covered} of {} cover ({p:.3}, SE {:.3}), {identified} identified",
            of.len(),
            (p * (1.0 - p) / n).sqrt()
        );
    }
    let mut runs: Vec<usize> = rows
        .iter()
        .filter(|r| r[7] == "Combined")
        .filter_map(|r| r[5].parse().ok())
        .collect();
    runs.sort_unstable();
    if let Some(m) = runs.get(runs.len() / 2) {
        println!(
            "runs: median {m}, from {} to {}",
            runs[0],
            runs[runs.len() - 1]
        );
    }
    let failed = rows.iter().filter(|r| r[7].is_empty()).count();
    println!("cases without a calibration: {failed}");
}

//! The plans as they stood while the default time step was 0.2 (BENCHMARKS.md 5.6, 5.8-5.5),
//! re-read from stored tests with today's verdict rule: every setting at today's default time
//! step (0.4) is moved to 0.2, a setting that then repeats an earlier one is dropped, and the
//! full and candidates plans get today's defaults as their time-step row. Today's plans compare
//! none of these pairs, but the tests are stored; they are found by key, and nothing runs but
//! the engine fingerprint's two tiny tests (a few seconds), printed first so a reader can check
//! that the stored tests are this engine's:
//! `cargo run --release --example fidelity_at_time_step_0_2 -- MATERIAL RUNS_CSV SEEDS`
//! (BENCHMARKS.md 5.2).

use std::path::Path;
use std::process::ExitCode;

use repose::bench::{
    FidelityJob, FidelityMode, Setting, engine_fingerprint, fidelity_markdown, fidelity_plan,
    read_runs, run_fidelity,
};
use repose::deposit::Fidelity;
use repose::material;

/// The default time step fraction before BENCHMARKS.md 5.5.
const TIME_STEP_FRACTION_THEN: f64 = 0.2;

/// `mode`'s settings with the default time step of then.
fn plan_of_then(mode: FidelityMode) -> Vec<Setting> {
    let today = Fidelity::default().time_step_fraction;
    let mut settings: Vec<Setting> = Vec::new();
    for mut s in fidelity_plan(mode, None) {
        if s.fidelity.time_step_fraction == today {
            s.fidelity.time_step_fraction = TIME_STEP_FRACTION_THEN;
        }
        if settings.iter().all(|t| t.fidelity != s.fidelity) {
            settings.push(s);
        }
    }
    if mode != FidelityMode::Stiffness {
        settings.push(Setting {
            label: format!("time_step_fraction {today} (today's defaults)"),
            fidelity: Fidelity {
                time_step_fraction: today,
                ..fidelity_plan(FidelityMode::Candidates, None)[0].fidelity
            },
        });
    }
    settings
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let [_, material_file, runs_file, seeds] = args.as_slice() else {
        eprintln!("usage: fidelity_at_time_step_0_2 MATERIAL RUNS_CSV SEEDS");
        return ExitCode::from(2);
    };
    let Ok(n) = seeds.parse::<u64>() else {
        eprintln!("SEEDS: a whole number, not {seeds}");
        return ExitCode::from(2);
    };
    let text = match std::fs::read_to_string(material_file) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("cannot read {material_file}: {e}");
            return ExitCode::from(1);
        }
    };
    let Some(material) = material::check(&text).1 else {
        eprintln!("{material_file}: not a valid material (repose material check tells why)");
        return ExitCode::from(2);
    };
    let previous = match read_runs(&[Path::new(runs_file)]) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("cannot read {runs_file}: {e}");
            return ExitCode::from(1);
        }
    };
    let fingerprint = engine_fingerprint(&material);
    eprintln!(
        "engine fingerprint {fingerprint}; {} recorded tests read",
        previous.len()
    );
    let seeds: Vec<u64> = (1..=n).collect();
    let command = args.join(" ");
    for mode in [
        FidelityMode::Stiffness,
        FidelityMode::Candidates,
        FidelityMode::Full,
    ] {
        let settings = plan_of_then(mode);
        let job = FidelityJob {
            material: &material,
            settings: &settings,
            friction_deg: 30.0,
            seeds: &seeds,
            fingerprint: &fingerprint,
            run_missing: false,
            planned_looks: 1,
        };
        match run_fidelity(&job, &previous, None, &|_, _, _| {}) {
            Ok(report) => println!(
                "## {mode:?} plan at time step {TIME_STEP_FRACTION_THEN}\n\n{}",
                fidelity_markdown(&report, &command)
            ),
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::from(1);
            }
        }
    }
    ExitCode::SUCCESS
}

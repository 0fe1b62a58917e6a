//! `repose bench fidelity`: the fidelity report's command.

use std::path::PathBuf;

use super::{CliError, load_material};
use crate::bench;

#[derive(Debug, clap::Args)]
pub struct FidelityBenchArgs {
    /// Material file (JSON).
    #[arg(long)]
    pub material: PathBuf,
    /// Contact friction angle phi_mu [deg].
    #[arg(long, default_value_t = 30.0)]
    pub friction_deg: f64,
    /// Seeds 1..=N per setting; default 2 with the quick plan, 5 otherwise.
    #[arg(long)]
    pub seeds: Option<u64>,
    /// quick: a reduced scene with cheap knobs as reference (minutes); full: the real
    /// stiffness as reference, against the defaults and the defaults with one knob changed
    /// (hours); stiffness: the defaults against a 10x stiffer reference; real-stiffness: the
    /// defaults against the full plan's reference alone; candidates: the defaults against the
    /// shortcuts that could replace them (these three for many seeds, with --resume).
    #[arg(long, value_enum, default_value_t = bench::FidelityMode::Full)]
    pub plan: bench::FidelityMode,
    /// Shorthand for `--plan quick`.
    #[arg(long, conflicts_with = "plan")]
    pub quick: bool,
    /// Reuse the tests already recorded in the output folder (runs.csv, runs.partial.csv)
    /// whose key matches (same material, knobs, seed and engine fingerprint); run the rest.
    #[arg(long)]
    pub resume: bool,
    /// Run nothing: the report of the tests already recorded in the output folder (implies
    /// --resume), for a look at a long run midway.
    #[arg(long)]
    pub report_only: bool,
    /// Fill mass fraction [-] of the settings that do not vary it; default 0.08 with the quick
    /// plan, 0.15 otherwise.
    #[arg(long)]
    pub fill_mass_fraction: Option<f64>,
    /// Looks the campaign plans at its data, this report one of them, fixed before the first:
    /// each one-sided test of the verdicts runs at 5% / LOOKS (1: one look at a sample fixed
    /// in advance; a campaign that resumes and reports twice plans 2).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub looks: u32,
    /// Output folder (fidelity.csv, runs.csv, fidelity.md, fidelity.svg).
    #[arg(long, default_value = "out/fidelity")]
    pub out: PathBuf,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run_fidelity_bench(args: &FidelityBenchArgs) -> Result<(), CliError> {
    let (_, material) = load_material("--material", &args.material)?;
    let mode = if args.quick {
        bench::FidelityMode::Quick
    } else {
        args.plan
    };
    let settings = bench::fidelity_plan(mode, args.fill_mass_fraction);
    for s in &settings {
        if let Some((knob, rule)) = s.fidelity.problems().first() {
            // Only --fill-mass-fraction reaches the plan's knobs from the command line.
            let mut e = CliError::input(format!("{knob}: {rule}"));
            if *knob == "fill_mass_fraction" {
                e = CliError::field_flag(knob, *rule);
            }
            return Err(e);
        }
    }
    let n = args.seeds.unwrap_or(if mode == bench::FidelityMode::Quick {
        2
    } else {
        5
    });
    if n == 0 {
        return Err(CliError::flag("--seeds", "must be at least 1"));
    }
    let seeds: Vec<u64> = (1..=n).collect();
    std::fs::create_dir_all(&args.out).map_err(|e| CliError::write(&args.out, e))?;
    let partial = args.out.join("runs.partial.csv");
    let finished = args.out.join("runs.csv");
    let previous = if args.resume || args.report_only {
        bench::read_runs(&[&finished, &partial]).map_err(|e| {
            CliError::flag(
                "--resume",
                format!(
                    "cannot read the recorded runs in {}: {e}",
                    args.out.display()
                ),
            )
        })?
    } else {
        let _ = std::fs::remove_file(&partial);
        Vec::new()
    };
    if args.resume && !args.report_only && partial.exists() {
        // Fold the crash file into runs.csv, so this run's crash file starts afresh with
        // this build's columns.
        bench::write_runs(&finished, &previous).map_err(|e| CliError::write(&finished, e))?;
        let _ = std::fs::remove_file(&partial);
    }
    let fingerprint = bench::engine_fingerprint(&material);
    let quiet = args.quiet;
    if !quiet {
        eprintln!(
            "fidelity: engine fingerprint {fingerprint}; {} recorded tests read",
            previous.len()
        );
    }
    let progress = |r: &bench::RunRecord, done: usize, total: usize| {
        if !quiet {
            let angle = |a: Option<f64>| a.map_or("-".to_string(), |a| format!("{a:.2}"));
            eprintln!(
                "fidelity: {done}/{total} {} seed {}: {} alpha1 {} alpha2 {} ({:.0} s){}",
                r.setting,
                r.seed,
                r.status,
                angle(r.alpha1_mean_deg),
                angle(r.alpha2_mean_deg),
                r.wall_s,
                if r.error.is_empty() {
                    String::new()
                } else {
                    format!(": {}", r.error)
                }
            );
        }
    };
    let job = bench::FidelityJob {
        material: &material,
        settings: &settings,
        friction_deg: args.friction_deg,
        seeds: &seeds,
        fingerprint: &fingerprint,
        run_missing: !args.report_only,
        planned_looks: args.looks as usize,
    };
    let crash_file = (!args.report_only).then_some(partial.as_path());
    let report = bench::run_fidelity(&job, &previous, crash_file, &progress)
        .map_err(|e| CliError::write(&partial, e))?;
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    bench::write_fidelity_report(&report, &previous, &args.out, &command)
        .map_err(|e| CliError::write(&args.out, e))?;
    if !args.report_only {
        // runs.csv now holds every test; an interim report leaves the crash file to the run
        // that may still be appending to it.
        let _ = std::fs::remove_file(&partial);
    }
    print!("{}", bench::fidelity_markdown(&report, &command));
    Ok(())
}

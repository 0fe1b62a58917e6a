//! The engine's commands: the analytic verification suite, one binary impact, the
//! performance benchmark.

use clap::ValueEnum;

use super::CliError;

use crate::bench::{self, BenchScene};
use crate::verify::{self, ImpactSetup, ImpactTarget};

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum TargetArg {
    Sphere,
    Wall,
}

#[derive(Debug, clap::Args)]
pub struct ImpactArgs {
    /// Sphere radius [m].
    #[arg(long, default_value_t = 0.01)]
    pub radius_m: f64,
    /// Solid density [kg/m^3].
    #[arg(long, default_value_t = 2650.0)]
    pub density: f64,
    /// Young's modulus [Pa].
    #[arg(long, default_value_t = 5e7)]
    pub youngs_pa: f64,
    /// Poisson's ratio [-].
    #[arg(long, default_value_t = 0.25)]
    pub poisson: f64,
    /// Coefficient of restitution [-], in (0, 1].
    #[arg(long, default_value_t = 0.9)]
    pub restitution: f64,
    /// Approach speed [m/s].
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// What the sphere hits.
    #[arg(long, value_enum, default_value_t = TargetArg::Sphere)]
    pub target: TargetArg,
    /// Time steps per undamped Hertz contact duration [-].
    #[arg(long, default_value_t = 400.0)]
    pub steps_per_contact: f64,
}

#[derive(Debug, clap::Args)]
pub struct EngineBenchArgs {
    /// Untimed steps from the initial lattice before timing (as the LAMMPS deck: 1000).
    #[arg(long, default_value_t = 1000)]
    warmup: u64,
    /// Timed steps per scene (as the LAMMPS deck: 20000).
    #[arg(long, default_value_t = 20000)]
    steps: u64,
    /// Scenes to run (comma-separated); default all.
    #[arg(long, value_enum, value_delimiter = ',')]
    scene: Vec<BenchScene>,
    /// Thread counts to run (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = [1, 2])]
    threads: Vec<usize>,
    /// Print JSON instead of Markdown.
    #[arg(long)]
    json: bool,
}

pub fn run_engine_bench(args: EngineBenchArgs) -> Result<(), CliError> {
    let scenes = if args.scene.is_empty() {
        BenchScene::value_variants().to_vec()
    } else {
        args.scene
    };
    let report = bench::engine(&scenes, &args.threads, args.warmup, args.steps)
        .map_err(|e| CliError::engine(&e))?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).unwrap_or_default()
        );
    } else {
        print!("{}", bench::engine_markdown(&report));
    }
    Ok(())
}

/// The suite's table (or JSON); a check that fails is a failed run (exit 1).
pub fn run_verify(json: bool) -> Result<(), CliError> {
    let checks = verify::run_all()
        .map_err(|e| CliError::failed(format!("verify: a benchmark could not run: {e}")))?;
    let all_pass = checks.iter().all(|c| c.pass);
    if json {
        let out = serde_json::json!({ "pass": all_pass, "checks": checks });
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        println!(
            "{:<58} {:<48} {:>13} {:>13} {:>10} {:>9}  result",
            "benchmark", "quantity", "measured", "theory", "rel.err", "tol"
        );
        for c in &checks {
            println!(
                "{:<58} {:<48} {:>13.6e} {:>13.6e} {:>10.2e} {:>9.1e}  {}",
                c.benchmark,
                c.quantity,
                c.measured,
                c.theory,
                c.relative_error,
                c.tolerance,
                if c.pass { "pass" } else { "FAIL" }
            );
        }
        let failed = checks.iter().filter(|c| !c.pass).count();
        println!("{} passed, {} failed", checks.len() - failed, failed);
    }
    match checks.iter().filter(|c| !c.pass).count() {
        0 => Ok(()),
        failed => Err(CliError::failed(format!(
            "verify: {failed} of {} checks failed",
            checks.len()
        ))),
    }
}

pub fn run_impact(args: &ImpactArgs) -> Result<(), CliError> {
    let setup = ImpactSetup {
        target: match args.target {
            TargetArg::Sphere => ImpactTarget::Sphere,
            TargetArg::Wall => ImpactTarget::Wall,
        },
        radius_m: args.radius_m,
        density: args.density,
        youngs_pa: args.youngs_pa,
        poisson: args.poisson,
        restitution: args.restitution,
        speed_m_s: args.speed,
        steps_per_contact: args.steps_per_contact,
    };
    let report = verify::normal_impact(&setup).map_err(|e| CliError::engine(&e))?;
    println!(
        "{}",
        serde_json::to_string_pretty(&report).unwrap_or_default()
    );
    Ok(())
}

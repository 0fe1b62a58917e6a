//! Command-line interface: argument parsing and the subcommands' output.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use crate::bench::{self, BenchScene};
use crate::calibration::Objective;
use crate::deposit::{
    self, DEFAULT_WINDOW_GRAINS, Fidelity, MeasureConfig, ParticleModel, ProfileMode,
    ProgressUpdate, TestInputs,
};
use crate::material::{self, BundledMaterial};
use crate::service::{self, Config, Database, Limits, request::JobRequest};
use crate::tables;
use crate::verify::{self, ImpactSetup, ImpactTarget};

/// repose: calibration of DEM contact parameters for natural gravels.
#[derive(Debug, Parser)]
#[command(name = "repose", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the engine's analytic benchmark suite and print each check.
    Verify {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Simulate one binary normal impact and print JSON.
    Impact(ImpactArgs),
    /// Run one virtual cylinder-lift test and print its result as JSON.
    Simulate(SimulateArgs),
    /// Measure alpha1 and alpha2 of a saved deposit (`spheres.csv` of `simulate --out`).
    Measure(MeasureArgs),
    /// Material definitions: validation, derived quantities, populations.
    Material {
        #[command(subcommand)]
        which: MaterialCommand,
    },
    /// Performance benchmarks.
    Bench {
        #[command(subcommand)]
        which: BenchCommand,
    },
    /// Run the calibration service: REST API, SQLite job queue and worker in one process.
    Serve(ServeArgs),
    /// Run a calibration (or a sweep) locally, without a server, through the worker's code
    /// path; writes runs.csv, summary.csv and job.json.
    Calibrate(CalibrateArgs),
    /// Ask a running service for GET /health (exit 0 when healthy): the Docker healthcheck.
    Health {
        /// Address of the service; an unspecified IP (0.0.0.0) means this host.
        #[arg(long, env = "REPOSE_BIND", default_value = "127.0.0.1:8080")]
        addr: SocketAddr,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LogFormat {
    Text,
    Json,
}

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// SQLite database file, created when missing.
    #[arg(long, env = "REPOSE_DB", default_value = "repose.db")]
    pub db: PathBuf,
    /// Address to listen on.
    #[arg(long, env = "REPOSE_BIND", default_value = "127.0.0.1:8080")]
    pub bind: SocketAddr,
    /// Simulations run at once (default: the machine's cores).
    #[arg(long, env = "REPOSE_WORKERS")]
    pub workers: Option<usize>,
    #[arg(long, env = "REPOSE_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
    /// Largest request body [bytes].
    #[arg(long, env = "REPOSE_MAX_BODY_BYTES", default_value_t = Limits::default().max_body_bytes)]
    pub max_body_bytes: usize,
    /// Most simulations one job may ask for.
    #[arg(long, env = "REPOSE_MAX_RUNS_PER_JOB", default_value_t = Limits::default().max_runs_per_job)]
    pub max_runs_per_job: usize,
    /// Most spheres one simulation may hold (estimated from the fill).
    #[arg(long, env = "REPOSE_MAX_SPHERES_PER_RUN", default_value_t = Limits::default().max_spheres_per_run)]
    pub max_spheres_per_run: usize,
    /// Most jobs waiting in the queue.
    #[arg(long, env = "REPOSE_MAX_QUEUED_JOBS", default_value_t = Limits::default().max_queued_jobs)]
    pub max_queued_jobs: usize,
}

/// The scene's fidelity knobs (defaults: `Fidelity::default()`).
#[derive(Debug, Clone, clap::Args)]
pub struct FidelityArgs {
    /// Factor on the grains' Young's modulus [-].
    #[arg(long, default_value_t = Fidelity::default().stiffness_scale)]
    pub stiffness_scale: f64,
    /// Time step as a fraction of the critical step [-].
    #[arg(long, default_value_t = Fidelity::default().time_step_fraction)]
    pub time_step_fraction: f64,
    /// Share of the test's fill mass simulated [-].
    #[arg(long, default_value_t = Fidelity::default().fill_mass_fraction)]
    pub fill_mass_fraction: f64,
    /// Lift speed of the cylinder [m/s].
    #[arg(long, default_value_t = Fidelity::default().lift_speed_m_s)]
    pub lift_speed_m_s: f64,
    /// Speed below which a grain is at rest [m/s].
    #[arg(long, default_value_t = Fidelity::default().rest_speed_m_s)]
    pub rest_speed_m_s: f64,
    /// At most this many spheres per clump (templates reduced, keeping their volume); default
    /// the templates as they are.
    #[arg(long)]
    pub spheres_per_clump: Option<u32>,
    /// Freeze grains calm below this speed until a force imbalance wakes them [m/s] (at most
    /// the rest speed); default no freezing.
    #[arg(long)]
    pub sleep_speed_m_s: Option<f64>,
}

impl FidelityArgs {
    pub fn fidelity(&self) -> Fidelity {
        Fidelity {
            stiffness_scale: self.stiffness_scale,
            time_step_fraction: self.time_step_fraction,
            fill_mass_fraction: self.fill_mass_fraction,
            lift_speed_m_s: self.lift_speed_m_s,
            rest_speed_m_s: self.rest_speed_m_s,
            spheres_per_clump: self.spheres_per_clump,
            sleep_speed_m_s: self.sleep_speed_m_s,
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// Material file (JSON); default the bundled M2 (embedded in the binary).
    #[arg(long)]
    pub material: Option<PathBuf>,
    /// Sweep these friction angles [deg] instead of calibrating.
    #[arg(long, value_delimiter = ',')]
    pub friction_deg: Vec<f64>,
    /// Seeds 1..=N at every friction angle (default 3).
    #[arg(long)]
    pub replicates: Option<u32>,
    /// Calibration objective (default combined).
    #[arg(long, value_enum)]
    pub objective: Option<Objective>,
    /// Range searched, LO,HI [deg] (default the material's test.friction_range_deg).
    #[arg(long, value_delimiter = ',')]
    pub friction_range_deg: Vec<f64>,
    /// Evenly spaced angles of the first stage (default 5).
    #[arg(long)]
    pub design_points: Option<u32>,
    /// Angles added by each adaptive step (default 2).
    #[arg(long)]
    pub step_points: Option<u32>,
    /// Stop once the interval is narrower than this [deg] (default 2).
    #[arg(long)]
    pub target_interval_deg: Option<f64>,
    /// Runs the calibration may use in all (default 15 x replicates).
    #[arg(long)]
    pub max_runs: Option<u32>,
    #[command(flatten)]
    pub fidelity: FidelityArgs,
    /// Simulations run at once (default: the machine's cores).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Folder for runs.csv, summary.csv and job.json.
    #[arg(long, default_value = "out/calibration")]
    pub out: PathBuf,
    #[arg(long, value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
}

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Sphere-steps per second of the engine on 1 and 2 threads, with a per-phase breakdown.
    Engine {
        /// Untimed steps from the initial lattice before timing (as the LAMMPS deck: 1000).
        #[arg(long, default_value_t = 1000)]
        warmup: u64,
        /// Timed steps per scene (as the LAMMPS deck: 20000).
        #[arg(long, default_value_t = 20000)]
        steps: u64,
        /// Scenes to run (default: all).
        #[arg(long, value_enum, value_delimiter = ',')]
        scene: Vec<BenchScene>,
        /// Thread counts to run.
        #[arg(long, value_delimiter = ',', default_values_t = [1, 2])]
        threads: Vec<usize>,
        /// Print JSON instead of Markdown.
        #[arg(long)]
        json: bool,
    },
    /// Speed against error: the cylinder-lift test at a reference fidelity and at cheaper
    /// settings, on the same seeds; writes fidelity.csv, runs.csv, fidelity.md and
    /// fidelity.svg.
    Fidelity(FidelityBenchArgs),
}

#[derive(Debug, clap::Args)]
pub struct FidelityBenchArgs {
    /// Material file (JSON).
    #[arg(long)]
    pub material: PathBuf,
    /// Contact friction angle phi_mu [deg].
    #[arg(long, default_value_t = 30.0)]
    pub friction_deg: f64,
    /// Seeds 1..=N per setting (default 2 with the quick plan, 5 otherwise).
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
    /// Fill mass fraction of the settings that do not vary it (default 0.08 quick, 0.15
    /// otherwise).
    #[arg(long)]
    pub fill_mass_fraction: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "out/fidelity")]
    pub out: PathBuf,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Material file (JSON).
    #[arg(long)]
    pub material: PathBuf,
    /// Contact friction angle phi_mu [deg].
    #[arg(long)]
    pub friction_deg: f64,
    /// Restitution coefficient; default the material's mean.
    #[arg(long)]
    pub restitution: Option<f64>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Folder for the final state (clumps.csv, spheres.csv, spheres.vtk, profiles.csv).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Clumps, or their volume-equivalent spheres.
    #[arg(long, value_enum, default_value_t = ParticleModel::Clumps)]
    pub particles: ParticleModel,
    #[command(flatten)]
    pub fidelity: FidelityArgs,
    /// alpha1 fitting window, in grain diameters (d50).
    #[arg(long, default_value_t = DEFAULT_WINDOW_GRAINS)]
    pub window_grains: f64,
    #[arg(long, value_enum, default_value_t = ProfileMode::Silhouette)]
    pub profile: ProfileMode,
    /// No progress line on stderr.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct MeasureArgs {
    /// CSV with header x,y,z,r (metres), the plate centred at the origin, its face at z = 0.
    #[arg(long)]
    pub spheres: PathBuf,
    /// Grain diameter the window is expressed in (the material's d50) [m].
    #[arg(long)]
    pub grain_diameter_m: f64,
    /// alpha1 fitting windows to report, in grain diameters.
    #[arg(long, value_delimiter = ',', default_values_t = [DEFAULT_WINDOW_GRAINS])]
    pub window_grains: Vec<f64>,
    #[arg(long, value_enum, default_value_t = ProfileMode::Silhouette)]
    pub profile: ProfileMode,
    /// Azimuths of the first of the 8 directions to report [deg] (0: the directions of
    /// `simulate`; others show how much the choice of directions alone moves the means).
    #[arg(long, value_delimiter = ',', default_values_t = [0.0])]
    pub direction_offset_deg: Vec<f64>,
}

#[derive(Debug, Subcommand)]
pub enum MaterialCommand {
    /// Validate a material file and print every derived quantity (JSON; exit 2 when invalid).
    Check {
        file: PathBuf,
        /// A human-readable table instead of JSON.
        #[arg(long)]
        table: bool,
    },
    /// Generate the particle population and compare its grading with the target.
    Population {
        file: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Fill mass [kg]; default the material's test fill mass.
        #[arg(long)]
        fill_mass_kg: Option<f64>,
        /// A human-readable table instead of JSON.
        #[arg(long)]
        table: bool,
    },
    /// Write the bundled example materials (M1, M2, M3) as JSON into a folder.
    Bundle {
        #[arg(long, default_value = "examples/materials")]
        out: PathBuf,
    },
}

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
    /// Coefficient of restitution, in (0, 1].
    #[arg(long, default_value_t = 0.9)]
    pub restitution: f64,
    /// Approach speed [m/s].
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// What the sphere hits.
    #[arg(long, value_enum, default_value_t = TargetArg::Sphere)]
    pub target: TargetArg,
    /// Time steps per undamped Hertz contact duration.
    #[arg(long, default_value_t = 400.0)]
    pub steps_per_contact: f64,
}

/// Runs the parsed command line; returns the process exit code.
pub fn run(cli: Cli) -> ExitCode {
    match cli.command {
        Command::Verify { json } => run_verify(json),
        Command::Impact(args) => run_impact(&args),
        Command::Material { which } => run_material(which),
        Command::Simulate(args) => run_simulate(&args),
        Command::Measure(args) => run_measure(&args),
        Command::Serve(args) => run_serve(args),
        Command::Calibrate(args) => run_calibrate(&args),
        Command::Health { addr } => run_health(addr),
        Command::Bench {
            which:
                BenchCommand::Engine {
                    warmup,
                    steps,
                    scene,
                    threads,
                    json,
                },
        } => {
            let scenes = if scene.is_empty() {
                vec![BenchScene::Lammps, BenchScene::Spheres, BenchScene::Clumps]
            } else {
                scene
            };
            let report = match bench::engine(&scenes, &threads, warmup, steps) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("bench: {e}");
                    return ExitCode::from(1);
                }
            };
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report).unwrap_or_default()
                );
            } else {
                print!("{}", bench::engine_markdown(&report));
            }
            ExitCode::SUCCESS
        }
        Command::Bench {
            which: BenchCommand::Fidelity(args),
        } => run_fidelity_bench(&args),
    }
}

fn run_fidelity_bench(args: &FidelityBenchArgs) -> ExitCode {
    let (_, material) = match load_material(&args.material) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let mode = if args.quick {
        bench::FidelityMode::Quick
    } else {
        args.plan
    };
    let settings = bench::fidelity_plan(mode, args.fill_mass_fraction);
    for s in &settings {
        if let Some((knob, rule)) = s.fidelity.problems().first() {
            eprintln!("{knob}: {rule}");
            return ExitCode::from(2);
        }
    }
    let n = args.seeds.unwrap_or(if mode == bench::FidelityMode::Quick {
        2
    } else {
        5
    });
    if n == 0 {
        eprintln!("seeds: must be at least 1");
        return ExitCode::from(2);
    }
    let seeds: Vec<u64> = (1..=n).collect();
    if let Err(e) = std::fs::create_dir_all(&args.out) {
        eprintln!("cannot create {}: {e}", args.out.display());
        return ExitCode::from(1);
    }
    let partial = args.out.join("runs.partial.csv");
    let finished = args.out.join("runs.csv");
    let previous = if args.resume || args.report_only {
        match bench::read_runs(&[&finished, &partial]) {
            Ok(runs) => runs,
            Err(e) => {
                eprintln!(
                    "--resume: cannot read the recorded runs in {}: {e}",
                    args.out.display()
                );
                return ExitCode::from(1);
            }
        }
    } else {
        let _ = std::fs::remove_file(&partial);
        Vec::new()
    };
    if args.resume && !args.report_only && partial.exists() {
        // Fold the crash file into runs.csv, so this run's crash file starts afresh with
        // this build's columns.
        if let Err(e) = bench::write_runs(&finished, &previous) {
            eprintln!("--resume: cannot write {}: {e}", finished.display());
            return ExitCode::from(1);
        }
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
    };
    let crash_file = (!args.report_only).then_some(partial.as_path());
    let report = match bench::run_fidelity(&job, &previous, crash_file, &progress) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("cannot write {}: {e}", partial.display());
            return ExitCode::from(1);
        }
    };
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    if let Err(e) = bench::write_fidelity_report(&report, &previous, &args.out, &command) {
        eprintln!("cannot write the report to {}: {e}", args.out.display());
        return ExitCode::from(1);
    }
    if !args.report_only {
        // runs.csv now holds every test; an interim report leaves the crash file to the run
        // that may still be appending to it.
        let _ = std::fs::remove_file(&partial);
    }
    print!("{}", bench::fidelity_markdown(&report, &command));
    ExitCode::SUCCESS
}

fn run_verify(json: bool) -> ExitCode {
    let checks = match verify::run_all() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("verify: a benchmark could not run: {e}");
            return ExitCode::from(1);
        }
    };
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
    if all_pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

fn run_impact(args: &ImpactArgs) -> ExitCode {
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
    match verify::normal_impact(&setup) {
        Ok(report) => {
            println!(
                "{}",
                serde_json::to_string_pretty(&report).unwrap_or_default()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            let out = serde_json::json!({ "error": e.to_string() });
            println!("{out}");
            ExitCode::from(2)
        }
    }
}

fn read(file: &Path) -> Result<String, ExitCode> {
    std::fs::read_to_string(file).map_err(|e| {
        eprintln!("cannot read {}: {e}", file.display());
        ExitCode::from(2)
    })
}

/// Reads and checks a material file; an invalid one prints its report and gives exit code 2.
fn load_material(file: &Path) -> Result<(material::CheckReport, material::Material), ExitCode> {
    let text = read(file)?;
    let (report, material) = material::check(&text);
    match material {
        Some(m) => Ok((report, m)),
        None => {
            println!(
                "{}",
                serde_json::to_string_pretty(&report).unwrap_or_default()
            );
            Err(ExitCode::from(2))
        }
    }
}

fn run_material(which: MaterialCommand) -> ExitCode {
    match which {
        MaterialCommand::Check { file, table } => {
            let text = match read(&file) {
                Ok(t) => t,
                Err(code) => return code,
            };
            let (report, _) = material::check(&text);
            if table {
                print!("{}", tables::check(&report));
            } else {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report).unwrap_or_default()
                );
            }
            if report.valid {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(2)
            }
        }
        MaterialCommand::Population {
            file,
            seed,
            fill_mass_kg,
            table,
        } => {
            let (_, material) = match load_material(&file) {
                Ok(m) => m,
                Err(code) => return code,
            };
            let fill = fill_mass_kg.unwrap_or(material.definition.test.fill_mass_kg);
            if !(fill.is_finite() && fill > 0.0) {
                eprintln!("--fill-mass-kg: must be a positive mass in kg, got {fill}");
                return ExitCode::from(2);
            }
            let population = material.population(fill, seed);
            if table {
                print!("{}", tables::population(&population));
            } else {
                let out = serde_json::json!({
                    "seed": population.seed,
                    "grains": population.grains.len(),
                    "total_mass_kg": population.total_mass_kg,
                    "curve": population.curve,
                    "max_deviation_pct": population.max_deviation_pct,
                    "numerical": population.numerical,
                    "relative_errors": population.relative_errors,
                });
                println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
            }
            ExitCode::SUCCESS
        }
        MaterialCommand::Bundle { out } => {
            if let Err(e) = std::fs::create_dir_all(&out) {
                eprintln!("cannot create {}: {e}", out.display());
                return ExitCode::from(1);
            }
            for (m, name) in [
                (BundledMaterial::M1, "m1.json"),
                (BundledMaterial::M2, "m2.json"),
                (BundledMaterial::M3, "m3.json"),
            ] {
                let path = out.join(name);
                let json = material::bundled_json(m);
                if let Err(e) = std::fs::write(&path, json) {
                    eprintln!("cannot write {}: {e}", path.display());
                    return ExitCode::from(1);
                }
                println!("wrote {}", path.display());
            }
            ExitCode::SUCCESS
        }
    }
}

fn run_simulate(args: &SimulateArgs) -> ExitCode {
    let (_, material) = match load_material(&args.material) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let fidelity = args.fidelity.fidelity();
    let mut inputs = TestInputs::for_material(&material, args.friction_deg, args.seed, fidelity);
    if let Some(e) = args.restitution {
        inputs.restitution = e;
    }
    inputs.particles = args.particles;
    inputs.measure.window_grains = args.window_grains;
    inputs.measure.mode = args.profile;
    if let Some(problem) = check_inputs(&inputs) {
        println!("{}", serde_json::json!({ "error": problem }));
        return ExitCode::from(2);
    }
    let quiet = args.quiet;
    let started = std::time::Instant::now();
    let mut last = 0.0;
    let mut progress = |u: &ProgressUpdate| {
        let wall = started.elapsed().as_secs_f64();
        if !quiet && wall - last > 2.0 {
            last = wall;
            let eta = match (u.eta_wall_s, u.eta_bound_wall_s) {
                (Some(s), _) => format!("ETA {s:.0} s"),
                (None, Some(b)) => format!("ETA: when at rest, at most {b:.0} s"),
                (None, None) => "ETA: when at rest".to_string(),
            };
            eprintln!(
                "{}: simulated {:.3} s in this phase, wall {wall:.0} s, {eta}",
                u.phase, u.simulated_s
            );
        }
    };
    match deposit::run_test(&material, &inputs, &mut progress, None) {
        Ok(result) => {
            if let Some(dir) = &args.out
                && let Err(e) = deposit::write_state(&result, dir)
            {
                eprintln!("cannot write {}: {e}", dir.display());
                return ExitCode::from(1);
            }
            println!(
                "{}",
                serde_json::to_string_pretty(&result).unwrap_or_default()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            println!("{}", serde_json::json!({ "error": e.to_string() }));
            ExitCode::from(1)
        }
    }
}

/// The first out-of-range input, named as on the command line.
fn check_inputs(i: &TestInputs) -> Option<String> {
    let checks = [
        (
            i.friction_deg > 0.0 && i.friction_deg < 90.0,
            "--friction-deg: must lie in (0, 90)",
        ),
        (
            i.restitution > 0.0 && i.restitution <= 1.0,
            "--restitution: must lie in (0, 1]",
        ),
        (
            i.measure.window_grains > 0.0,
            "--window-grains: must be positive",
        ),
    ];
    checks
        .iter()
        .find(|(ok, _)| !ok)
        .map(|(_, m)| m.to_string())
        .or_else(|| {
            i.fidelity
                .problems()
                .first()
                .map(|(knob, rule)| format!("--{}: {rule}", knob.replace('_', "-")))
        })
}

fn run_measure(args: &MeasureArgs) -> ExitCode {
    let mut spheres = Vec::new();
    let reader = csv::Reader::from_path(&args.spheres).and_then(|mut r| {
        for row in r.deserialize::<(f64, f64, f64, f64)>() {
            let (x, y, z, radius) = row?;
            spheres.push((nalgebra::Vector3::new(x, y, z), radius));
        }
        Ok(())
    });
    if let Err(e) = reader {
        println!(
            "{}",
            serde_json::json!({ "error": format!("--spheres: {e}") })
        );
        return ExitCode::from(2);
    }
    if !(args.grain_diameter_m.is_finite() && args.grain_diameter_m > 0.0) {
        println!(
            "{}",
            serde_json::json!({ "error": "--grain-diameter-m: must be positive" })
        );
        return ExitCode::from(2);
    }
    let configs = args.window_grains.iter().flat_map(|&w| {
        args.direction_offset_deg
            .iter()
            .map(move |&offset| (w, offset))
    });
    let results: Vec<serde_json::Value> = configs
        .map(|(w, offset)| {
            let config = MeasureConfig {
                window_grains: w,
                mode: args.profile,
                direction_offset_deg: offset,
                ..MeasureConfig::new(args.grain_diameter_m)
            };
            let angles: Vec<_> = deposit::measure(&spheres, (0.0, 0.0), 0.0, &config)
                .into_iter()
                .map(|(_, a)| a)
                .collect();
            let mean = |f: fn(&deposit::DirectionAngles) -> f64| {
                deposit::mean_angle(&angles.iter().map(|a| a.as_ref().map(f)).collect::<Vec<_>>())
            };
            serde_json::json!({
                "window_grains": w,
                "direction_offset_deg": offset,
                "alpha1_mean_deg": mean(|a| a.alpha1_deg),
                "alpha2_mean_deg": mean(|a| a.alpha2_deg),
                "directions": angles,
            })
        })
        .collect();
    println!(
        "{}",
        serde_json::to_string_pretty(&results).unwrap_or_default()
    );
    ExitCode::SUCCESS
}

fn init_logging(format: LogFormat) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_writer(std::io::stderr);
    let _ = match format {
        LogFormat::Text => builder.try_init(),
        LogFormat::Json => builder.json().try_init(),
    };
}

fn runtime() -> Result<tokio::runtime::Runtime, ExitCode> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| {
            eprintln!("cannot start the async runtime: {e}");
            ExitCode::from(1)
        })
}

fn default_workers() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn run_serve(args: ServeArgs) -> ExitCode {
    init_logging(args.log_format);
    let config = Config {
        database: Database::File(args.db),
        bind: args.bind,
        workers: args.workers.unwrap_or_else(default_workers),
        limits: Limits {
            max_body_bytes: args.max_body_bytes,
            max_runs_per_job: args.max_runs_per_job,
            max_spheres_per_run: args.max_spheres_per_run,
            max_queued_jobs: args.max_queued_jobs,
        },
    };
    let rt = match runtime() {
        Ok(rt) => rt,
        Err(code) => return code,
    };
    match rt.block_on(service::run(config)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("serve: {e}");
            ExitCode::from(1)
        }
    }
}

fn run_health(addr: SocketAddr) -> ExitCode {
    let mut addr = addr;
    if addr.ip().is_unspecified() {
        addr.set_ip(std::net::Ipv4Addr::LOCALHOST.into());
    }
    let rt = match runtime() {
        Ok(rt) => rt,
        Err(code) => return code,
    };
    match rt.block_on(service::client::request(addr, "GET", "/health", None)) {
        Ok(r) if r.status == 200 => {
            println!("{}", r.text());
            ExitCode::SUCCESS
        }
        Ok(r) => {
            println!("{}", r.text());
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("health: cannot reach {addr}: {e}");
            ExitCode::from(1)
        }
    }
}

/// The request `repose calibrate` submits, from its flags.
fn calibrate_request(args: &CalibrateArgs, material_id: String) -> Result<JobRequest, String> {
    let range = match args.friction_range_deg.as_slice() {
        [] => None,
        [lo, hi] => Some([*lo, *hi]),
        _ => return Err("--friction-range-deg: give two angles, LO,HI".to_string()),
    };
    let sweep = !args.friction_deg.is_empty();
    let fidelity = match serde_json::to_value(args.fidelity.fidelity()) {
        Ok(serde_json::Value::Object(m)) => m,
        _ => return Err("the fidelity knobs cannot be written as JSON".to_string()),
    };
    Ok(JobRequest {
        material_id,
        kind: Some(if sweep {
            service::request::JobKind::Sweep
        } else {
            service::request::JobKind::Calibration
        }),
        friction_deg: sweep.then(|| args.friction_deg.clone()),
        replicates: args.replicates,
        objective: args.objective,
        friction_range_deg: range,
        design_points: args.design_points,
        step_points: args.step_points,
        target_interval_deg: args.target_interval_deg,
        max_runs: args.max_runs,
        fidelity: Some(fidelity),
    })
}

/// A request error as the command line names it: `fidelity.fill_mass_fraction` is
/// `--fill-mass-fraction`.
fn print_api_error(e: &service::error::ApiError) {
    let mut body = e.body();
    if let Some(field) = body.get("field").and_then(|f| f.as_str()) {
        let flag = format!(
            "--{}",
            field.trim_start_matches("fidelity.").replace('_', "-")
        );
        body["flag"] = serde_json::Value::String(flag);
    }
    println!(
        "{}",
        serde_json::to_string_pretty(&body).unwrap_or_default()
    );
}

fn run_calibrate(args: &CalibrateArgs) -> ExitCode {
    init_logging(args.log_format);
    let text = match &args.material {
        Some(file) => match read(file) {
            Ok(t) => t,
            Err(code) => return code,
        },
        None => material::bundled_json(BundledMaterial::M2),
    };
    let rt = match runtime() {
        Ok(rt) => rt,
        Err(code) => return code,
    };
    rt.block_on(async {
        match calibrate_locally(args, &text).await {
            Ok(succeeded) => {
                if succeeded {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::from(1)
                }
            }
            Err(code) => code,
        }
    })
}

/// Submits the job to an in-memory store and executes it with the service's worker; writes
/// the files; returns whether the job succeeded.
async fn calibrate_locally(args: &CalibrateArgs, text: &str) -> Result<bool, ExitCode> {
    let fail = |message: String| {
        eprintln!("calibrate: {message}");
        ExitCode::from(1)
    };
    let store = service::Store::open(&Database::Memory)
        .await
        .map_err(|e| fail(e.to_string()))?;
    let worker = service::Worker::new(store.clone(), args.workers.unwrap_or_else(default_workers))
        .map_err(|e| fail(e.to_string()))?;
    // Local runs protect no shared host: only the queue of one job is bounded.
    let state = service::AppState {
        store: store.clone(),
        limits: Limits {
            max_body_bytes: usize::MAX,
            max_runs_per_job: usize::MAX,
            max_spheres_per_run: usize::MAX,
            max_queued_jobs: 1,
        },
        worker: worker.clone(),
    };
    let (material, _) = service::app::submit_material(&store, text)
        .await
        .map_err(|e| {
            print_api_error(&e);
            ExitCode::from(2)
        })?;
    let request = calibrate_request(args, material.id).map_err(|m| {
        println!("{}", serde_json::json!({ "error": m }));
        ExitCode::from(2)
    })?;
    let job = service::app::submit_job(&state, &request)
        .await
        .map_err(|e| {
            print_api_error(&e);
            ExitCode::from(2)
        })?;
    worker
        .execute_next()
        .await
        .map_err(|e| fail(e.to_string()))?;
    let job = store
        .job(&job.id)
        .await
        .map_err(|e| fail(e.to_string()))?
        .ok_or_else(|| fail("the job vanished".to_string()))?;
    let runs = store.runs(&job.id).await.map_err(|e| fail(e.to_string()))?;
    let kind = if request.friction_deg.is_some() {
        service::request::JobKind::Sweep
    } else {
        service::request::JobKind::Calibration
    };
    let summary = service::results::JobSummary::new(kind, &runs, None);
    let answer = job.summary.as_deref().and_then(service::results::answer_of);
    if let Some(a) = &answer {
        eprintln!("{}", service::results::answer_text(a));
    }
    let succeeded = job.status == "succeeded";
    let view = service::app::job_view(&state, job)
        .await
        .map_err(|e| fail(e.to_string()))?;
    let json = serde_json::to_string_pretty(&view).unwrap_or_default();
    let files = [
        ("runs.csv", service::results::runs_csv(&runs)),
        (
            "summary.csv",
            service::results::summary_csv(&summary.frictions, answer.as_ref()),
        ),
        ("job.json", Ok(json.clone())),
    ];
    std::fs::create_dir_all(&args.out)
        .map_err(|e| fail(format!("cannot create {}: {e}", args.out.display())))?;
    for (name, content) in files {
        let content = content.map_err(|e| fail(format!("cannot write {name}: {e}")))?;
        let path = args.out.join(name);
        std::fs::write(&path, content)
            .map_err(|e| fail(format!("cannot write {}: {e}", path.display())))?;
    }
    println!("{json}");
    Ok(succeeded)
}

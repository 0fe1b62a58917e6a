//! Command-line interface: argument parsing and the subcommands' output. A thin shell over
//! the library: each submodule holds one concern's commands with their arguments.
//!
//! The arguments' doc comments are their `--help` text, which clap prints verbatim: units stay
//! in plain brackets (`[deg]`, not rustdoc's escaped `\[deg\]`), so rustdoc's link check, which
//! would take `[deg]` for a link, is off for this module.
#![allow(rustdoc::broken_intra_doc_links)]

mod calibrate;
mod clump;
mod engine;
mod error;
mod export;
mod fidelity;
mod material;
mod pendulum;
mod plot;
mod service;
mod simulate;
mod stone;

use clap::{Parser, Subcommand, ValueEnum};
use std::net::SocketAddr;
use std::path::Path;

use crate::deposit::Fidelity;
use crate::material::{CheckReport, Material};

pub use error::{CliError, EXIT_FAILED, EXIT_INPUT, ErrorKind};

/// The exit codes and where errors go, after the top-level help.
const AFTER_HELP: &str = "\
Units: every length, angle, speed and time flag says its unit in its name (_m, _mm, _deg,
_m_s, _s, _kg) or in brackets in its help; [-] marks a dimensionless value.

Exit codes:
  0  success
  1  a run failed (a simulation, a calibration job, a failed benchmark check, an output that
     cannot be written, a service that cannot be reached or is unhealthy)
  2  usage or input error (an unknown flag, a bad or out-of-range value, an input file that
     cannot be read, an invalid material or mesh)

Errors: one line `error: <flag or field>: <why>` on standard error. Commands whose result is
JSON on standard output also print the error there as JSON ({\"error\": ..., \"flag\": ...}).
`repose <command> --help` gives each command's flags, units and defaults.";

/// repose: calibration of DEM contact parameters for natural gravels.
#[derive(Debug, Parser)]
#[command(name = "repose", version, about, after_help = AFTER_HELP)]
pub struct Cli {
    #[command(subcommand)]
    /// The subcommand to run.
    pub command: Command,
}

#[derive(Debug, Subcommand)]
/// The subcommands.
pub enum Command {
    /// Run the engine's analytic benchmark suite and print each check.
    Verify {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Simulate one binary normal impact and print JSON.
    Impact(engine::ImpactArgs),
    /// Simulate the lab's double pendulum with the material's clumps and print JSON.
    Pendulum(pendulum::PendulumArgs),
    /// Run one virtual cylinder-lift test and print its result as JSON.
    Simulate(simulate::SimulateArgs),
    /// Measure alpha1 and alpha2 of a saved deposit (`spheres.csv` of `simulate --out`, or of
    /// the deck of `export lammps`).
    Measure(simulate::MeasureArgs),
    /// Export a test's filled column for another code (LAMMPS) to run its lift and rest.
    Export {
        #[command(subcommand)]
        /// Which export.
        which: export::ExportCommand,
    },
    /// Material definitions: validation, derived quantities, populations.
    Material {
        #[command(subcommand)]
        /// Which material command.
        which: material::MaterialCommand,
    },
    /// Performance benchmarks.
    Bench {
        #[command(subcommand)]
        /// Which benchmark.
        which: BenchCommand,
    },
    /// Run the calibration service: REST API, job queue (SQLite or PostgreSQL) and a worker
    /// in one process (`--workers 0`: the API alone).
    Serve(service::ServeArgs),
    /// Run a worker alone: claim runs from a shared queue (PostgreSQL, or the SQLite file of a
    /// server on this host) and simulate them; no HTTP.
    Worker(service::WorkerArgs),
    /// Run a calibration (or a sweep) locally, without a server, through the worker's code
    /// path; writes runs.csv, summary.csv and job.json, and the figures (angles, grading,
    /// restitution) as SVG.
    Calibrate(calibrate::CalibrateArgs),
    /// A clump of spheres from a scanned grain's closed surface mesh (STL, OBJ, PLY), with
    /// the mesh's exact properties and the clump's accuracy, as JSON.
    Clump(clump::ClumpArgs),
    /// A generated natural stone (a closed triangulated surface, OBJ in mm) of given Zingg
    /// ratios, roundness and irregularity: a stand-in for a scanned grain.
    Stone(stone::StoneArgs),
    /// Print a shell completion script for `repose` to standard output (for example `repose
    /// completions bash > ~/.local/share/bash-completion/completions/repose`).
    Completions {
        /// The shell to complete for.
        shell: clap_complete::Shell,
    },
    /// The paper's figures as SVG (grading, angles, restitution, a deposit, shapes, a clump).
    Plot {
        #[command(subcommand)]
        /// Which figure.
        which: plot::PlotCommand,
    },
    /// Ask a running service for GET /health (exit 0 when healthy): the Docker healthcheck.
    Health {
        /// Address of the service; an unspecified IP (0.0.0.0) means this host.
        #[arg(long, env = "REPOSE_BIND", default_value = "127.0.0.1:8080")]
        addr: SocketAddr,
    },
}

#[derive(Debug, Subcommand)]
/// The performance benchmarks.
pub enum BenchCommand {
    /// Sphere-steps per second of the engine on 1 and 2 threads, with a per-phase breakdown.
    Engine(engine::EngineBenchArgs),
    /// Speed against error: the cylinder-lift test at a reference fidelity and at cheaper
    /// settings, on the same seeds; writes fidelity.csv, runs.csv, fidelity.md and
    /// fidelity.svg.
    Fidelity(fidelity::FidelityBenchArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
/// How the service writes its logs.
pub enum LogFormat {
    /// Human-readable lines.
    Text,
    /// One JSON object a line.
    Json,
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
    /// Candidate places tried per grain by the fill, the lowest kept [-].
    #[arg(long, default_value_t = Fidelity::default().fill_candidates)]
    pub fill_candidates: u32,
}

impl FidelityArgs {
    /// The engine's fidelity these flags give.
    pub fn fidelity(&self) -> Fidelity {
        Fidelity {
            stiffness_scale: self.stiffness_scale,
            time_step_fraction: self.time_step_fraction,
            fill_mass_fraction: self.fill_mass_fraction,
            lift_speed_m_s: self.lift_speed_m_s,
            rest_speed_m_s: self.rest_speed_m_s,
            spheres_per_clump: self.spheres_per_clump,
            sleep_speed_m_s: self.sleep_speed_m_s,
            fill_candidates: self.fill_candidates,
        }
    }
}

/// Runs the parsed command line. An error is for the caller to report
/// ([`CliError::report`]) and exit with ([`CliError::exit_code`]); its JSON is kept only for
/// the commands whose result is JSON on standard output.
pub fn run(cli: Cli) -> Result<(), CliError> {
    let json_output = !matches!(
        cli.command,
        Command::Verify { .. }
            | Command::Bench { .. }
            | Command::Serve(_)
            | Command::Worker(_)
            | Command::Completions { .. }
            | Command::Plot { .. }
            | Command::Health { .. }
    );
    let result = match cli.command {
        Command::Verify { json } => engine::run_verify(json),
        Command::Impact(args) => engine::run_impact(&args),
        Command::Pendulum(args) => pendulum::pendulum_command(&args),
        Command::Material { which } => material::run_material(which),
        Command::Simulate(args) => simulate::run_simulate(&args),
        Command::Measure(args) => simulate::run_measure(&args),
        Command::Export { which } => export::run_export(&which),
        Command::Serve(args) => service::run_serve(args),
        Command::Worker(args) => service::run_worker(args),
        Command::Calibrate(args) => calibrate::run_calibrate(&args),
        Command::Health { addr } => service::run_health(addr),
        Command::Plot { which } => plot::run_plot(&which),
        Command::Clump(args) => clump::run_clump(&args),
        Command::Stone(args) => stone::run_stone(&args),
        Command::Completions { shell } => completions(shell),
        Command::Bench {
            which: BenchCommand::Engine(args),
        } => engine::run_engine_bench(args),
        Command::Bench {
            which: BenchCommand::Fidelity(args),
        } => fidelity::run_fidelity_bench(&args),
    };
    result.map_err(|e| if json_output { e } else { e.with_json(None) })
}

/// Writes `shell`'s completion script; a reader that closes early (`| head`) ends it quietly
/// (exit 1, no message).
fn completions(shell: clap_complete::Shell) -> Result<(), CliError> {
    use clap::CommandFactory;
    use std::io::Write;
    let mut script = Vec::new();
    clap_complete::generate(shell, &mut Cli::command(), "repose", &mut script);
    std::io::stdout()
        .write_all(&script)
        .map_err(|_| CliError::failed(""))
}

/// The text of the input file given as `flag`; unreadable, an input error naming both.
fn read(flag: &str, file: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(file)
        .map_err(|e| CliError::flag(flag, format!("cannot read {}: {e}", file.display())))
}

/// Reads and checks the material file given as `flag`. An invalid one is an input error
/// naming the file and its first bad field (`m2.json: grading[2].passing_pct`); its JSON is
/// the whole check report.
fn load_material(flag: &str, file: &Path) -> Result<(CheckReport, Material), CliError> {
    let text = read(flag, file)?;
    let (report, material) = crate::material::check(&text);
    match material {
        Some(m) => Ok((report, m)),
        None => Err(invalid_material(&file.display().to_string(), &report)),
    }
}

/// The error of a material `name` whose check `report` found problems: the first one's field
/// path and message, and how many more; the report as its JSON.
fn invalid_material(name: &str, report: &CheckReport) -> CliError {
    let (field, message) = match report.errors.first() {
        Some(first) => {
            let more = match report.errors.len() - 1 {
                0 => String::new(),
                1 => " (and 1 more problem)".to_string(),
                n => format!(" (and {n} more problems)"),
            };
            (
                format!("{name}: {}", first.path),
                format!("{}{more}", first.message),
            )
        }
        None => (name.to_string(), "invalid material".to_string()),
    };
    let mut e = CliError::input(message);
    e.field = Some(field);
    e.with_json(serde_json::to_value(report).ok())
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

fn runtime() -> Result<tokio::runtime::Runtime, CliError> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| CliError::failed(format!("cannot start the async runtime: {e}")))
}

fn default_workers() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

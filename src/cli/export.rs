//! The export commands: a filled column for another code (LAMMPS).

use std::path::PathBuf;
use std::process::ExitCode;

use super::{FidelityArgs, load_material};
use crate::deposit::{self, LammpsDeck, ParticleModel, ProgressUpdate, TestInputs};

#[derive(Debug, clap::Subcommand)]
pub enum ExportCommand {
    /// Fill the column as `repose simulate` does and write a LAMMPS deck (data file, rigid
    /// bodies' infile, input, README.txt) that runs its lift and rest.
    Lammps(LammpsArgs),
}

#[derive(Debug, clap::Args)]
pub struct LammpsArgs {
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
    /// Clumps, or their volume-equivalent spheres.
    #[arg(long, value_enum, default_value_t = ParticleModel::Clumps)]
    pub particles: ParticleModel,
    #[command(flatten)]
    pub fidelity: FidelityArgs,
    /// Folder the deck is written to.
    #[arg(long, default_value = "out/lammps")]
    pub out: PathBuf,
    /// No progress line on stderr.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run_export(which: &ExportCommand) -> ExitCode {
    match which {
        ExportCommand::Lammps(args) => run_export_lammps(args),
    }
}

fn run_export_lammps(args: &LammpsArgs) -> ExitCode {
    let (_, material) = match load_material(&args.material) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let mut inputs = TestInputs::for_material(
        &material,
        args.friction_deg,
        args.seed,
        args.fidelity.fidelity(),
    );
    if let Some(e) = args.restitution {
        inputs.restitution = e;
    }
    inputs.particles = args.particles;
    if let Some((field, rule)) = inputs.problems().first() {
        let problem = format!("--{}: {rule}", field.replace('_', "-"));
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
            eprintln!(
                "{}: simulated {:.3} s, wall {wall:.0} s",
                u.phase, u.simulated_s
            );
        }
    };
    let exported = deposit::fill_test(&material, &inputs, &mut progress, None)
        .and_then(|column| Ok((LammpsDeck::new(&column, &inputs, &material)?, column)));
    match exported {
        Ok((deck, column)) => {
            if let Err(e) = deck.write(&args.out) {
                eprintln!("cannot write {}: {e}", args.out.display());
                return ExitCode::from(1);
            }
            let bodies = column.world.bodies();
            println!(
                "{}",
                serde_json::to_string_pretty(&serde_json::json!({
                    "out": args.out,
                    "inputs": inputs,
                    "clumps": bodies.len(),
                    "spheres": column.world.spheres().len(),
                    "mass_kg": bodies.mass.iter().sum::<f64>(),
                    "time_step_s": column.time_step.dt_s,
                    "fill": column.fill,
                    "column_settled": column.column_settled,
                }))
                .unwrap_or_default()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            println!("{}", serde_json::json!({ "error": e.to_string() }));
            ExitCode::from(1)
        }
    }
}

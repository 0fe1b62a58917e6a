//! The export commands: a filled column for another code (LAMMPS).

use std::path::PathBuf;

use super::CliError;
use super::simulate::{TestArgs, check_inputs, progress_line};
use crate::deposit::{self, LammpsDeck};

#[derive(Debug, clap::Subcommand)]
pub enum ExportCommand {
    /// Fill the column as `repose simulate` does and write a LAMMPS deck (data file, rigid
    /// bodies' infile, input, README.txt) that runs its lift and rest.
    Lammps(LammpsArgs),
}

#[derive(Debug, clap::Args)]
pub struct LammpsArgs {
    #[command(flatten)]
    pub test: TestArgs,
    /// Folder the deck is written to.
    #[arg(long, default_value = "out/lammps")]
    pub out: PathBuf,
    /// No progress line on stderr.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run_export(which: &ExportCommand) -> Result<(), CliError> {
    match which {
        ExportCommand::Lammps(args) => run_export_lammps(args),
    }
}

fn run_export_lammps(args: &LammpsArgs) -> Result<(), CliError> {
    let (material, inputs) = args.test.load()?;
    check_inputs(&inputs)?;
    let mut progress = progress_line(args.quiet);
    let (deck, column) = deposit::fill_test(&material, &inputs, &mut progress, None)
        .and_then(|column| Ok((LammpsDeck::new(&column, &inputs, &material)?, column)))
        .map_err(|e| CliError::engine(&e))?;
    deck.write(&args.out)
        .map_err(|e| CliError::write(&args.out, e))?;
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
    Ok(())
}

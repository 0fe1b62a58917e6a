//! The material commands: check a definition, generate a population, write the bundled
//! materials.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Subcommand;

use super::{load_material, read};
use crate::material::{self, BundledMaterial};
use crate::tables;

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

pub fn run_material(which: MaterialCommand) -> ExitCode {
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

//! `repose plot`: the paper's figures of a material as SVG files (the same drawings the service
//! serves).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Subcommand;

use super::load_material;
use crate::figures::{self, FigureError};
use crate::material::Material;

#[derive(Debug, Subcommand)]
pub enum PlotCommand {
    /// Figure 2: the lab's grading and a numerical population's.
    Grading {
        /// Material file (JSON).
        #[arg(long)]
        material: PathBuf,
        /// The population's seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Fill mass [kg]; default the material's test fill mass.
        #[arg(long)]
        fill_mass_kg: Option<f64>,
        #[arg(long, default_value = "grading.svg")]
        out: PathBuf,
    },
    /// Figure 5: the accepted restitution coefficients, the rejected records listed.
    Restitution {
        /// Material file (JSON).
        #[arg(long)]
        material: PathBuf,
        #[arg(long, default_value = "restitution.svg")]
        out: PathBuf,
    },
}

pub fn run_plot(which: &PlotCommand) -> ExitCode {
    let (file, out) = match which {
        PlotCommand::Grading { material, out, .. } | PlotCommand::Restitution { material, out } => {
            (material, out)
        }
    };
    let material = match load_material(file) {
        Ok((_, m)) => m,
        Err(code) => return code,
    };
    let svg = match which {
        PlotCommand::Grading {
            seed, fill_mass_kg, ..
        } => grading(
            &material,
            fill_mass_kg.unwrap_or(material.definition.test.fill_mass_kg),
            *seed,
        ),
        PlotCommand::Restitution { .. } => restitution(&material),
    };
    write(out, svg)
}

fn grading(material: &Material, fill_mass_kg: f64, seed: u64) -> Result<String, FigureError> {
    let population = material.population(fill_mass_kg, seed);
    figures::grading_svg(
        &material.definition.name,
        &material.grading,
        Some(&population),
    )
}

fn restitution(material: &Material) -> Result<String, FigureError> {
    let report = material
        .report()
        .restitution
        .ok_or_else(|| FigureError::NoData("the material has no restitution data".into()))?;
    figures::restitution_svg(&material.definition.name, &report)
}

/// Writes `svg` to `path` and names it on stderr; exit 1 when it cannot be drawn or written.
pub(super) fn write(path: &Path, svg: Result<String, FigureError>) -> ExitCode {
    let written = svg
        .map_err(|e| e.to_string())
        .and_then(|s| std::fs::write(path, s).map_err(|e| format!("cannot write: {e}")));
    match written {
        Ok(()) => {
            eprintln!("wrote {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{}: {e}", path.display());
            ExitCode::from(1)
        }
    }
}

/// The material's figures (grading of seed 1, restitution) into `dir`, beside a calibration's
/// CSV files; a figure that cannot be drawn is named on stderr and skipped.
pub(super) fn material_figures(material: &Material, dir: &Path) {
    write(
        &dir.join("grading.svg"),
        grading(material, material.definition.test.fill_mass_kg, 1),
    );
    write(&dir.join("restitution.svg"), restitution(material));
}

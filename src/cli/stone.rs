//! `repose stone`: a generated natural stone as a closed triangulated surface (OBJ), the
//! stand-in for a scanned grain that `repose clump` and `repose plot clump` take.

use std::path::PathBuf;

use super::CliError;
use crate::mesh::{StoneShape, generate_stone, mesh_properties};

#[derive(Debug, clap::Args)]
pub struct StoneArgs {
    /// I / L, Zingg's elongation ratio [-], in (0, 1].
    #[arg(long, default_value_t = 0.7)]
    pub elongation: f64,
    /// S / I, Zingg's flatness ratio [-], in (0, 1].
    #[arg(long, default_value_t = 0.6)]
    pub flatness: f64,
    /// Edge roundness [-], in [0, 1]: 0 sharp-edged (crushed rock), 1 rounded (river gravel).
    #[arg(long, default_value_t = 1.0)]
    pub roundness: f64,
    /// Amplitude of the surface's low-order bumps, relative to its radius [-], in [0, 0.3].
    #[arg(long, default_value_t = 0.1)]
    pub irregularity: f64,
    /// The long axis L [mm] (the mesh is written in mm).
    #[arg(long, default_value_t = 20.0)]
    pub length_mm: f64,
    /// Seed of the stone's random shape.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The OBJ file written.
    #[arg(long, default_value = "stone.obj")]
    pub out: PathBuf,
}

pub fn run_stone(args: &StoneArgs) -> Result<(), CliError> {
    let shape = StoneShape {
        elongation: args.elongation,
        flatness: args.flatness,
        roundness: args.roundness,
        irregularity: args.irregularity,
    };
    if let Some((field, rule)) = shape.problems().into_iter().next() {
        return Err(CliError::field_flag(field, rule));
    }
    if !(args.length_mm.is_finite() && args.length_mm > 0.0) {
        return Err(CliError::flag("--length-mm", "must be a positive length"));
    }
    let stone = generate_stone(&shape, args.seed).scaled(args.length_mm);
    std::fs::write(&args.out, stone.to_obj()).map_err(|e| CliError::write(&args.out, e))?;
    let p = mesh_properties(&stone);
    println!(
        "{}",
        serde_json::json!({
            "out": args.out.display().to_string(),
            "triangles": p.triangles,
            "dimensions_mm": p.dimensions,
            "elongation": p.elongation,
            "flatness": p.flatness,
            "volume_mm3": p.volume,
        })
    );
    Ok(())
}

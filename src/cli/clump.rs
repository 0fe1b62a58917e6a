//! `repose clump`: a clump of spheres from a scanned grain's surface mesh, with its accuracy.

use std::path::PathBuf;

use super::CliError;

use crate::mesh::{
    ClumpSettings, DEFAULT_RESOLUTION, LengthUnit, MeshFormat, RESOLUTIONS, Selection,
    SettingError, clump_mesh, clump_resolution, clump_target,
};

/// How a clump is made from a mesh (shared by `clump` and `material from-meshes`).
#[derive(Debug, clap::Args)]
pub struct ClumpOptions {
    /// The unit of the mesh's coordinates (the answer's lengths are in it too).
    #[arg(long, value_enum, default_value_t = LengthUnit::Mm)]
    pub units: LengthUnit,
    /// This many spheres; this or --volume-error is required.
    #[arg(long, conflicts_with = "volume_error")]
    pub spheres: Option<usize>,
    /// The fewest spheres whose volume misses the mesh's by at most this fraction [-] (on the
    /// grid), e.g. 0.05; this or --spheres is required.
    #[arg(long)]
    pub volume_error: Option<f64>,
    /// How the next sphere is chosen.
    #[arg(long, value_enum, default_value_t = Selection::PowerCrust)]
    pub selection: Selection,
    /// Grid cubes along the mesh's longest edge [-].
    #[arg(long, default_value_t = DEFAULT_RESOLUTION)]
    pub resolution: usize,
    /// Most triangles a mesh may have.
    #[arg(long, default_value_t = 2_000_000)]
    pub max_triangles: usize,
}

impl ClumpOptions {
    /// The settings for a mesh of `format`, or the flag at fault and why.
    pub fn settings(&self, format: MeshFormat) -> Result<ClumpSettings, CliError> {
        let flag = |e: SettingError| CliError::field_flag(e.field, e.message);
        Ok(ClumpSettings {
            format,
            units: self.units,
            target: clump_target(self.spheres, self.volume_error).map_err(flag)?,
            selection: self.selection,
            resolution: clump_resolution(self.resolution, RESOLUTIONS).map_err(flag)?,
            max_triangles: self.max_triangles,
        })
    }
}

#[derive(Debug, clap::Args)]
pub struct ClumpArgs {
    /// Closed surface mesh: STL (ASCII or binary), OBJ or PLY.
    #[arg(long)]
    pub mesh: PathBuf,
    /// The file's format; default from its extension.
    #[arg(long, value_enum)]
    pub format: Option<MeshFormat>,
    #[command(flatten)]
    pub options: ClumpOptions,
    /// Write the JSON here; default standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The format of the mesh file `name`: `format` when given, else from its extension.
pub(super) fn mesh_format(format: Option<MeshFormat>, name: &str) -> Result<MeshFormat, CliError> {
    format
        .or_else(|| MeshFormat::from_name(name))
        .ok_or_else(|| {
            CliError::flag(
                "--format",
                format!("`{name}` has no .stl, .obj or .ply extension; name the format"),
            )
        })
}

pub fn run_clump(args: &ClumpArgs) -> Result<(), CliError> {
    let name = args.mesh.display().to_string();
    let format = mesh_format(args.format, &name)?;
    let settings = args.options.settings(format)?;
    let bytes = std::fs::read(&args.mesh)
        .map_err(|e| CliError::flag("--mesh", format!("cannot read {name}: {e}")))?;
    let answer =
        clump_mesh(&bytes, settings).map_err(|e| CliError::flag("--mesh", e.to_string()))?;
    let json = serde_json::to_string_pretty(&answer).unwrap_or_default();
    match &args.out {
        Some(path) => {
            std::fs::write(path, json + "\n").map_err(|e| CliError::write(path, e))?;
            eprintln!("wrote {}", path.display());
        }
        None => println!("{json}"),
    }
    Ok(())
}

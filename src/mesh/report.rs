//! From a mesh file's bytes to a clump with its report, as `repose clump` prints it.

use std::ops::RangeInclusive;

use serde::Serialize;

use super::{
    ClumpAccuracy, ClumpTarget, LengthUnit, MAX_SPHERES, MeshError, MeshFormat, MeshProperties,
    Selection, check_solid, clump_accuracy, generate_clump, mesh_properties, parse_mesh,
    sphere_rows,
};

/// A clump setting that cannot be used: the setting, as the service's query spells it (the
/// command's flag is the same in kebab case), and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct SettingError {
    /// The setting's name, as the service's query spells it.
    pub field: &'static str,
    /// Why it cannot be used.
    pub message: String,
}

/// Grid resolutions (cubes along the longest edge) generation accepts: below 8 a grain is a
/// few cubes; above 400 the grid holds 64 million cubes.
pub const RESOLUTIONS: RangeInclusive<usize> = 8..=400;

/// The target from a sphere count or a volume-error fraction: exactly one of them, the count
/// in 1..=[`MAX_SPHERES`], the fraction in (0, 1).
pub fn clump_target(
    spheres: Option<usize>,
    volume_error: Option<f64>,
) -> Result<ClumpTarget, SettingError> {
    let refuse = |field, message: String| Err(SettingError { field, message });
    match (spheres, volume_error) {
        (Some(n), None) if (1..=MAX_SPHERES).contains(&n) => Ok(ClumpTarget::Spheres(n)),
        (Some(n), None) => refuse("spheres", format!("must be 1..={MAX_SPHERES}, got {n}")),
        (None, Some(e)) if e > 0.0 && e < 1.0 => Ok(ClumpTarget::VolumeError(e)),
        (None, Some(e)) => refuse("volume_error", format!("must lie in (0, 1), got {e}")),
        (Some(_), Some(_)) => refuse(
            "volume_error",
            "give a sphere count (spheres) or a volume error (volume_error), not both".into(),
        ),
        (None, None) => refuse(
            "spheres",
            "give a sphere count (spheres) or a volume error (volume_error)".into(),
        ),
    }
}

/// `resolution` if it lies in `allowed` (at most [`RESOLUTIONS`]).
pub fn clump_resolution(
    resolution: usize,
    allowed: RangeInclusive<usize>,
) -> Result<usize, SettingError> {
    if allowed.contains(&resolution) {
        Ok(resolution)
    } else {
        Err(SettingError {
            field: "resolution",
            message: format!(
                "must be {}..={}, got {resolution}",
                allowed.start(),
                allowed.end()
            ),
        })
    }
}

/// How a clump is made from a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClumpSettings {
    /// The mesh file's format.
    pub format: MeshFormat,
    /// The unit of the mesh's coordinates (and so of every length in the answer).
    pub units: LengthUnit,
    /// A sphere count or a volume error to reach.
    pub target: ClumpTarget,
    /// How the spheres are chosen.
    pub selection: Selection,
    /// Grid cubes along the mesh's longest edge (generation and Dice).
    pub resolution: usize,
    /// Most triangles a mesh may have.
    pub max_triangles: usize,
}

/// A clump and what it was made from, lengths in the mesh's unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClumpAnswer {
    /// `[x, y, z, r]` per sphere, in the mesh's frame and unit.
    pub spheres: Vec<[f64; 4]>,
    /// The settings, the mesh's properties and the clump's accuracy.
    pub report: ClumpReport,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
/// What a clump was made with, of what, and how well it matches.
pub struct ClumpReport {
    /// The settings it was made with.
    pub settings: ClumpSettings,
    /// What reading mended (an inside-out mesh turned), in words.
    pub notes: Vec<String>,
    /// The mesh as a solid: exact volume, centroid, inertia, principal axes, shape measures.
    pub mesh: MeshProperties,
    /// The clump against the mesh: volume, inertia, surface distance.
    pub accuracy: ClumpAccuracy,
}

/// Reads, checks and clumps the mesh in `bytes`.
pub fn clump_mesh(bytes: &[u8], settings: ClumpSettings) -> Result<ClumpAnswer, MeshError> {
    let mut mesh = parse_mesh(bytes, settings.format, settings.max_triangles)?;
    let notes = check_solid(&mut mesh)?;
    let exact = mesh_properties(&mesh);
    let spheres = generate_clump(
        &mesh,
        settings.target,
        settings.selection,
        settings.resolution,
    );
    let accuracy = clump_accuracy(&mesh, &exact, &spheres, settings.resolution);
    Ok(ClumpAnswer {
        spheres: sphere_rows(&spheres),
        report: ClumpReport {
            settings,
            notes,
            mesh: exact,
            accuracy,
        },
    })
}

//! From a mesh file's bytes to a clump with its report, as `repose clump` prints it.

use serde::Serialize;

use super::{
    ClumpAccuracy, ClumpTarget, LengthUnit, MeshError, MeshFormat, MeshProperties, Selection,
    check_solid, clump_accuracy, generate_clump, mesh_properties, parse_mesh, sphere_rows,
};

/// How a clump is made from a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClumpSettings {
    pub format: MeshFormat,
    /// The unit of the mesh's coordinates (and so of every length in the answer).
    pub units: LengthUnit,
    pub target: ClumpTarget,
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
    pub report: ClumpReport,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClumpReport {
    pub settings: ClumpSettings,
    /// What reading mended (an inside-out mesh turned), in words.
    pub notes: Vec<String>,
    /// The mesh as a solid: exact volume, centroid, inertia, principal axes, shape measures.
    pub mesh: MeshProperties,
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

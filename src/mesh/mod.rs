//! Surface meshes of scanned grains: reading STL (ASCII and binary), OBJ and PLY, checking that
//! a mesh bounds one solid (closed, manifold, consistently and outwardly oriented, with volume),
//! its exact mass properties and shape measures, clumps of spheres made from it, and how
//! accurate they are; and generated natural stones (`stone`), the stand-ins for scans. Pure:
//! bytes in, numbers out.

mod accuracy;
mod clump;
mod icosphere;
mod polar;
mod properties;
mod read;
mod report;
mod stone;
mod topology;
mod voxel;
mod weld;

use nalgebra::Vector3;

pub use accuracy::{ClumpAccuracy, clump_accuracy};
pub use clump::{
    ClumpTarget, DEFAULT_RESOLUTION, MAX_SPHERES, Selection, clump_from_candidates, generate_clump,
    generate_clump_above, sphere_rows,
};
pub use icosphere::icosphere;
pub use polar::{DEFAULT_SAMPLES, Pole, inner_poles, polar_balls};
pub use properties::{MeshProperties, mesh_properties, principal_frame};
pub use read::{LengthUnit, MeshFormat, parse_mesh};
pub use report::{
    ClumpAnswer, ClumpReport, ClumpSettings, RESOLUTIONS, SettingError, clump_mesh,
    clump_resolution, clump_target,
};
pub use stone::{STONE_LEVELS, StoneShape, generate_stone, sharpest_edge_deg};
pub use topology::{Notes, check_solid};
pub use voxel::Voxels;
pub use weld::{WELD_TOLERANCE, Welded, weld};

/// A triangle mesh: vertices and triangles as indices into them, counter-clockwise seen from
/// outside once checked.
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    /// Vertex positions, in the file's unit (metres once scaled).
    pub vertices: Vec<Vector3<f64>>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[usize; 3]>,
}

impl TriMesh {
    /// The mesh as a Wavefront OBJ file's text (`v x y z` lines, then `f a b c` with 1-based
    /// indices), every coordinate written to round-trip exactly.
    pub fn to_obj(&self) -> String {
        let mut s: String = self
            .vertices
            .iter()
            .map(|v| format!("v {} {} {}\n", v.x, v.y, v.z))
            .collect();
        for t in &self.triangles {
            s.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
        }
        s
    }

    /// The axis-aligned bounding box's corners (zeros for a mesh without vertices).
    pub fn bounds(&self) -> (Vector3<f64>, Vector3<f64>) {
        if self.vertices.is_empty() {
            return (Vector3::zeros(), Vector3::zeros());
        }
        self.vertices.iter().fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), v| (lo.inf(v), hi.sup(v)),
        )
    }

    /// The same mesh with every coordinate multiplied by `factor`.
    pub fn scaled(mut self, factor: f64) -> Self {
        for v in &mut self.vertices {
            *v *= factor;
        }
        self
    }
}

/// Why a mesh cannot be a grain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    #[error("cannot read the file as {format}: {message}")]
    /// The file does not parse as its format.
    Unreadable {
        /// STL, OBJ or PLY.
        format: String,
        /// The parser's message.
        message: String,
    },
    #[error("the mesh has no triangles")]
    /// The mesh has no triangles.
    Empty,
    #[error(
        "the mesh has {triangles} triangles, more than the budget of {max} (decimate it first)"
    )]
    /// More triangles than the budget allows.
    TooManyTriangles {
        /// Triangles of the mesh.
        triangles: usize,
        /// The budget.
        max: usize,
    },
    #[error("{triangles} triangles have a repeated vertex (zero area)")]
    /// Triangles with a repeated vertex.
    Degenerate {
        /// How many.
        triangles: usize,
    },
    #[error(
        "the mesh is not closed: {edges} boundary edges (edges of only one triangle): fill its \
         holes first"
    )]
    /// The surface has holes.
    NotClosed {
        /// Boundary edges (of only one triangle).
        edges: usize,
    },
    #[error("the mesh is not manifold: {edges} edges are shared by more than two triangles")]
    /// Edges shared by more than two triangles.
    NonManifold {
        /// How many.
        edges: usize,
    },
    #[error(
        "the triangles are not consistently oriented: {edges} edges are traversed the same way \
         by both of their triangles"
    )]
    /// Neighbouring triangles disagree on the orientation.
    Inconsistent {
        /// Edges traversed the same way by both their triangles.
        edges: usize,
    },
    #[error("the mesh has {shells} separate closed surfaces; give one grain per file")]
    /// More than one closed surface.
    SeveralShells {
        /// How many.
        shells: usize,
    },
    #[error(
        "the mesh encloses no volume ({volume:e} in its unit cubed): it is flat or folded onto \
         itself"
    )]
    /// The surface encloses no volume.
    ZeroVolume {
        /// Its enclosed volume, in the mesh's unit cubed.
        volume: f64,
    },
}

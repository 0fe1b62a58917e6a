//! How well a clump represents the solid it was made from: volume and principal moments
//! against the mesh's exact ones, the distance from the mesh's surface to the clump's, and the
//! overlap of the two solids on a grid (Dice), the measures CLUMP reports for its methods.

use nalgebra::Vector3;
use serde::Serialize;

use super::voxel::Voxels;
use super::{MeshProperties, TriMesh};
use crate::dem::{DEFAULT_MASS_RESOLUTION, MassProperties, Sphere};

/// The accuracy of a clump against its mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClumpAccuracy {
    /// Spheres of the clump.
    pub spheres: usize,
    /// (V_clump - V_mesh) / V_mesh, the union's volume by grid integration [-].
    pub volume_error: f64,
    /// Relative errors of the three principal moments, ascending as the mesh's [-].
    pub principal_moment_errors: [f64; 3],
    /// Mean and largest distance from the mesh's surface (its vertices and triangle centroids)
    /// to the clump's surface, over the mesh's equivalent diameter [-].
    pub surface_deviation_mean: f64,
    /// Largest distance, over the equivalent diameter [-].
    pub surface_deviation_max: f64,
    /// 2 |A n B| / (|A| + |B|) of the two solids on a grid of `grid_cells` cubes along the
    /// longest edge [-].
    pub dice: f64,
    /// Grid cubes along the longest edge of the Dice comparison.
    pub grid_cells: usize,
}

/// The accuracy of `spheres` as a clump of `mesh`, whose exact properties are `exact`.
pub fn clump_accuracy(
    mesh: &TriMesh,
    exact: &MeshProperties,
    spheres: &[Sphere],
    grid_cells: usize,
) -> ClumpAccuracy {
    let union = MassProperties::of_union(spheres, DEFAULT_MASS_RESOLUTION).ok();
    let volume_error = union
        .as_ref()
        .map_or(-1.0, |u| (u.volume - exact.volume) / exact.volume);
    let principal_moment_errors = [0, 1, 2].map(|k| {
        union.as_ref().map_or(-1.0, |u| {
            (u.principal_moments[k] - exact.principal_moments[k]) / exact.principal_moments[k]
        })
    });
    let samples = mesh.vertices.iter().copied().chain(
        mesh.triangles
            .iter()
            .map(|t| t.iter().map(|&i| mesh.vertices[i]).sum::<Vector3<f64>>() / 3.0),
    );
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
    for p in samples {
        let d = distance_to_union(&p, spheres);
        sum += d;
        max = max.max(d);
        n += 1;
    }
    let size = exact.equivalent_diameter;
    let grid = Voxels::of(mesh, grid_cells);
    let (mut both, mut in_clump) = (0usize, 0usize);
    for (idx, &inside) in grid.inside.iter().enumerate() {
        let c = grid.centre(idx);
        let in_union = spheres
            .iter()
            .any(|s| (c - s.centre).norm_squared() <= s.radius * s.radius);
        in_clump += usize::from(in_union);
        both += usize::from(in_union && inside);
    }
    ClumpAccuracy {
        spheres: spheres.len(),
        volume_error,
        principal_moment_errors,
        surface_deviation_mean: sum / n.max(1) as f64 / size,
        surface_deviation_max: max / size,
        dice: 2.0 * both as f64 / (grid.count() + in_clump).max(1) as f64,
        grid_cells,
    }
}

/// Distance from `p` to the surface of the union of `spheres`: exact outside the union;
/// inside, the depth below the surface of the sphere it is deepest in.
fn distance_to_union(p: &Vector3<f64>, spheres: &[Sphere]) -> f64 {
    spheres
        .iter()
        .map(|s| (p - s.centre).norm() - s.radius)
        .fold(f64::INFINITY, f64::min)
        .abs()
}

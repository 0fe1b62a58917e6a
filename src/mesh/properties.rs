//! Exact mass properties of a closed, outward-oriented triangle mesh at unit density, by the
//! divergence theorem: the solid is the signed sum of the tetrahedra joining a reference point
//! to each triangle (Mirtich 1996; Eberly, "Polyhedral Mass Properties", 2002), and the shape
//! measures a sieve and a calliper give.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use serde::Serialize;

use super::TriMesh;
use crate::material::sieve_size_of_points;

/// What a closed mesh is as a solid, in the mesh's length unit L.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshProperties {
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Vertices of the mesh.
    pub vertices: usize,
    /// [L^3].
    pub volume: f64,
    /// Centre of mass at uniform density \[L\].
    pub centroid: [f64; 3],
    /// Inertia tensor about the centroid per unit density [L^5] (kg m^2 for a density of
    /// 1 kg/m^3 in metres).
    pub inertia: [[f64; 3]; 3],
    /// Principal moments per unit density, ascending [L^5], and their axes (unit vectors, the
    /// columns in the same order).
    pub principal_moments: [f64; 3],
    /// The principal axes, unit column vectors in the order of `principal_moments`.
    pub principal_axes: [[f64; 3]; 3],
    /// Diameter of the sphere of the same volume \[L\].
    pub equivalent_diameter: f64,
    /// The side of the smallest square aperture it passes, its longest principal dimension
    /// normal to the sieve (the clumps' definition, `material::sieve_size`) \[L\].
    pub sieve_size: f64,
    /// Extents along the principal axes, longest first: L >= I >= S \[L\].
    pub dimensions: [f64; 3],
    /// I / L and S / I (Zingg's ratios) [-].
    pub elongation: f64,
    /// S / I, Zingg's flatness [-].
    pub flatness: f64,
}

/// The mass properties of `mesh` (closed and outward-oriented: `check_solid`).
pub fn mesh_properties(mesh: &TriMesh) -> MeshProperties {
    // About a point inside the bounding box, for round-off: the tetrahedra are then small.
    let (lo, hi) = mesh.bounds();
    let o = 0.5 * (lo + hi);
    let mut volume = 0.0;
    let mut first = Vector3::zeros();
    let mut second = Matrix3::zeros();
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i] - o);
        let det = a.dot(&b.cross(&c));
        volume += det / 6.0;
        let sum = a + b + c;
        first += det / 24.0 * sum;
        // The integral of x x^T over the tetrahedron (0, a, b, c).
        second += det / 120.0
            * (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
    }
    let centre = first / volume;
    let about_centre = second - volume * centre * centre.transpose();
    let inertia = Matrix3::identity() * about_centre.trace() - about_centre;
    let eigen = SymmetricEigen::new(inertia);
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
    let axes: Vec<Vector3<f64>> = order
        .iter()
        .map(|&k| eigen.eigenvectors.column(k).into_owned())
        .collect();
    let centroid = centre + o;
    // The vertices in the principal frame.
    let local: Vec<Vector3<f64>> = mesh
        .vertices
        .iter()
        .map(|v| {
            let d = v - centroid;
            Vector3::new(axes[0].dot(&d), axes[1].dot(&d), axes[2].dot(&d))
        })
        .collect();
    let mut dimensions = [0, 1, 2].map(|k| {
        let (lo, hi) = local
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[k]), hi.max(p[k]))
            });
        hi - lo
    });
    dimensions.sort_by(|a, b| b.total_cmp(a));
    let points: Vec<(Vector3<f64>, f64)> = local.iter().map(|p| (*p, 0.0)).collect();
    MeshProperties {
        triangles: mesh.triangles.len(),
        vertices: mesh.vertices.len(),
        volume,
        centroid: centroid.into(),
        inertia: inertia.into(),
        principal_moments: order.map(|k| eigen.eigenvalues[k]),
        principal_axes: [0, 1, 2].map(|r| [0, 1, 2].map(|c| axes[c][r])),
        equivalent_diameter: (6.0 * volume / std::f64::consts::PI).cbrt(),
        sieve_size: sieve_size_of_points(&points),
        dimensions,
        elongation: dimensions[1] / dimensions[0],
        flatness: dimensions[2] / dimensions[1],
    }
}

/// The frame of a mesh's principal dimensions: its centroid, and the proper rotation whose
/// rows are its principal axes ordered by the mesh's extent along them, longest first, so that
/// `frame * (v - centroid)` has L, I, S along x, y, z.
pub fn principal_frame(mesh: &TriMesh, props: &MeshProperties) -> (Vector3<f64>, Matrix3<f64>) {
    let centroid = Vector3::from(props.centroid);
    // nalgebra reads nested arrays as columns: the rows of this are the principal axes.
    let axes = Matrix3::from(props.principal_axes);
    let extent = |k: usize| {
        let (lo, hi) = mesh
            .vertices
            .iter()
            .map(|v| axes.row(k).transpose().dot(&(v - centroid)))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            });
        hi - lo
    };
    let extents = [extent(0), extent(1), extent(2)];
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| extents[b].total_cmp(&extents[a]));
    let mut frame = Matrix3::from_rows(&order.map(|k| axes.row(k).into_owned()));
    if frame.determinant() < 0.0 {
        frame.row_mut(2).neg_mut();
    }
    (centroid, frame)
}

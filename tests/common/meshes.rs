//! Closed meshes with known exact properties, made by the tests: a box, a tetrahedron, an
//! L-shaped prism (non-convex), the library's icosphere and its stretch into an ellipsoid, and random
//! star-shaped "gravel" (an icosphere with each vertex's radius drawn); and a voxel count
//! of any closed mesh's volume, centroid and inertia (an independent route to them).
#![allow(dead_code)] // each test file uses its own share of the shapes

use nalgebra::{Matrix3, Vector3};
use repose::mesh::TriMesh;
pub use repose::mesh::icosphere;

fn mesh(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> TriMesh {
    TriMesh {
        vertices: vertices.iter().map(|v| Vector3::from(*v)).collect(),
        triangles: triangles.to_vec(),
    }
}

/// The box [0, a] x [0, b] x [0, c], outward.
pub fn cuboid(a: f64, b: f64, c: f64) -> TriMesh {
    let v = [
        [0.0, 0.0, 0.0],
        [a, 0.0, 0.0],
        [a, b, 0.0],
        [0.0, b, 0.0],
        [0.0, 0.0, c],
        [a, 0.0, c],
        [a, b, c],
        [0.0, b, c],
    ];
    let quads = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
    ];
    let t: Vec<[usize; 3]> = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    mesh(&v, &t)
}

/// The tetrahedron with corners `p`, outward.
pub fn tetrahedron(p: [[f64; 3]; 4]) -> TriMesh {
    let mut m = mesh(&p, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]);
    let [a, b, c, d] = p.map(Vector3::from);
    if (b - a).cross(&(c - a)).dot(&(d - a)) < 0.0 {
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
    }
    m
}

/// The prism of height `h` over the L polygon (0,0) (2,0) (2,1) (1,1) (1,2) (0,2), scaled by
/// `s`: three unit squares of area, non-convex.
pub fn l_prism(s: f64, h: f64) -> TriMesh {
    let outline = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0, 1.0],
        [1.0, 2.0],
        [0.0, 2.0],
    ];
    let n = outline.len();
    let mut v: Vec<[f64; 3]> = outline.iter().map(|p| [s * p[0], s * p[1], 0.0]).collect();
    v.extend(outline.iter().map(|p| [s * p[0], s * p[1], h]));
    // The L as four triangles around the inner corner (vertex 3), which sees every edge.
    let fan = [[3, 0, 1], [3, 1, 2], [3, 4, 5], [3, 5, 0]];
    let mut t: Vec<[usize; 3]> = fan.iter().map(|f| [f[0], f[2], f[1]]).collect();
    t.extend(fan.iter().map(|f| [f[0] + n, f[1] + n, f[2] + n]));
    for k in 0..n {
        let (a, b) = (k, (k + 1) % n);
        t.push([a, b, b + n]);
        t.push([a, b + n, a + n]);
    }
    mesh(&v, &t)
}

/// The icosphere of radius 1 stretched to semi-axes (a, b, c).
pub fn ellipsoid(a: f64, b: f64, c: f64, levels: u32) -> TriMesh {
    let mut m = icosphere(1.0, levels);
    for p in &mut m.vertices {
        *p = Vector3::new(a * p.x, b * p.y, c * p.z);
    }
    m
}

/// A random star-shaped stone: the icosphere's vertices at radii drawn in [0.7, 1.0] r and
/// smoothed once over their neighbours, deterministic for `seed`.
pub fn gravel(r: f64, seed: u64) -> TriMesh {
    let mut m = icosphere(1.0, 2);
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut draw = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        0.7 + 0.3 * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let radii: Vec<f64> = m.vertices.iter().map(|_| draw()).collect();
    let mut sum = vec![0.0; radii.len()];
    let mut count = vec![0.0; radii.len()];
    for t in &m.triangles {
        for k in 0..3 {
            sum[t[k]] += radii[t[(k + 1) % 3]];
            count[t[k]] += 1.0;
        }
    }
    for (i, p) in m.vertices.iter_mut().enumerate() {
        *p *= r * 0.5 * (radii[i] + sum[i] / count[i]);
    }
    m
}

/// The mesh as a Wavefront OBJ file's text (the library's writer).
pub fn obj(m: &TriMesh) -> String {
    m.to_obj()
}

/// Volume, centroid and inertia tensor about it (unit density) of a closed mesh, by counting
/// the cube centres of a grid of `n` cubes along its longest edge that lie inside
/// (`repose::mesh::Voxels`: rays and crossings, no divergence theorem).
pub fn voxel_properties(m: &TriMesh, n: usize) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let grid = repose::mesh::Voxels::of(m, n);
    let cell = grid.h.powi(3);
    let (mut volume, mut first, mut second) = (0.0, Vector3::zeros(), Matrix3::zeros());
    for (idx, _) in grid
        .inside
        .iter()
        .enumerate()
        .filter(|(_, inside)| **inside)
    {
        let p = grid.centre(idx);
        volume += cell;
        first += cell * p;
        second += cell * p * p.transpose();
    }
    let centre = first / volume;
    let about = second - volume * centre * centre.transpose();
    (volume, centre, Matrix3::identity() * about.trace() - about)
}

/// The five shapes of the clump benchmarks (BENCHMARKS.md 7.5-7.6), by name: an ellipsoid 30 x 20 x
/// 10 mm, a box of the same, the L-prism, two stones [m].
pub fn clump_bench_shapes() -> [(&'static str, TriMesh); 5] {
    [
        ("ellipsoid 3:2:1", ellipsoid(0.015, 0.010, 0.005, 4)),
        ("box 3:2:1", cuboid(0.03, 0.02, 0.01)),
        ("L-prism", l_prism(0.01, 0.006)),
        ("gravel seed 1", gravel(0.01, 1)),
        ("gravel seed 2", gravel(0.01, 2)),
    ]
}

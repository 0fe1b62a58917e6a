//! Natural stones as closed triangulated surfaces: the stand-ins for a lab's photogrammetric
//! scans (the paper's Figure 1), which the power crust then clumps.
//!
//! A stone is a star-shaped surface sampled on an icosphere's directions, so every mesh is
//! closed, manifold and outward-oriented by construction. Its radius in a direction `u` is that
//! of a rounded polyhedron: with planes `n_k . x = d_k` (the six faces of a cube and a few
//! random cuts through its corners, as a crushed or split rock), the radius is
//! `(sum_k max(n_k . u, 0)^p / d_k^p)^(-1/p)`, which is the polyhedron itself as `p` grows
//! (sharp edges) and rounds every edge and corner as `p` falls (an abraded river stone);
//! low-order bumps make the surface irregular. The stone is then stretched along its
//! principal axes until its principal dimensions L >= I >= S have the requested Zingg ratios
//! I/L and S/I. Deterministic for a seed.

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{TriMesh, icosphere, mesh_properties, principal_frame};

/// Subdivisions of the icosphere a stone is sampled on: 5,120 triangles, edges of about
/// 0.06 rad, fine enough for the power crust's grid (a few hundred cells along a grain).
pub const STONE_LEVELS: u32 = 4;

/// Stretches applied to meet the requested ratios (each brings the principal dimensions
/// closer; three leave them within 1e-3 of the target on the stones tested).
const STRETCHES: usize = 4;

/// The shape of a stone.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StoneShape {
    /// I / L, Zingg's elongation ratio [-], in (0, 1].
    pub elongation: f64,
    /// S / I, Zingg's flatness ratio [-], in (0, 1].
    pub flatness: f64,
    /// How rounded its edges and corners are [-], in [0, 1]: 0 a sharp-edged polyhedron (the
    /// exponent `p` 64), 1 an abraded pebble (`p` 4).
    pub roundness: f64,
    /// Amplitude of the surface's low-order bumps, relative to its radius [-], in [0, 0.3].
    pub irregularity: f64,
}

impl StoneShape {
    /// Every field outside its range, as (field, rule).
    pub fn problems(&self) -> Vec<(&'static str, &'static str)> {
        let ratio = |v: f64| v > 0.0 && v <= 1.0;
        [
            (ratio(self.elongation), "elongation", "must lie in (0, 1]"),
            (ratio(self.flatness), "flatness", "must lie in (0, 1]"),
            (
                (0.0..=1.0).contains(&self.roundness),
                "roundness",
                "must lie in [0, 1]",
            ),
            (
                (0.0..=0.3).contains(&self.irregularity),
                "irregularity",
                "must lie in [0, 0.3]",
            ),
        ]
        .into_iter()
        .filter(|(ok, _, _)| !ok)
        .map(|(_, field, rule)| (field, rule))
        .collect()
    }

    /// The rounded polyhedron's exponent.
    fn exponent(&self) -> f64 {
        4.0 + 60.0 * (1.0 - self.roundness).powi(2)
    }
}

/// A stone of `shape` for `seed`, its long axis 1 (in the mesh's unit), centred on its
/// centroid with L, I, S along x, y, z. `shape` must pass [`StoneShape::problems`].
pub fn generate_stone(shape: &StoneShape, seed: u64) -> TriMesh {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let unit = |rng: &mut ChaCha8Rng| loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = v.norm();
        if n > 1e-3 && n <= 1.0 {
            return v / n;
        }
    };
    // The cube's faces (so every direction meets a plane in front of it) and cuts through
    // its corners and edges.
    let mut planes: Vec<(Vector3<f64>, f64)> = (0..3)
        .flat_map(|k| [1.0, -1.0].map(|s| (s * Vector3::ith(k, 1.0), 1.0)))
        .collect();
    let cuts = rng.random_range(8..=14);
    planes.extend((0..cuts).map(|_| (unit(&mut rng), rng.random_range(0.72..0.95))));
    let bumps: Vec<(Vector3<f64>, f64)> = (0..8)
        .map(|_| (unit(&mut rng), rng.random_range(-1.0..1.0)))
        .collect();
    let p = shape.exponent();
    let radius = |u: &Vector3<f64>| {
        let s: f64 = planes
            .iter()
            .map(|(n, d)| (n.dot(u).max(0.0) / d).powf(p))
            .sum();
        let bump: f64 = bumps
            .iter()
            .map(|(c, a)| a * (-(1.0 - c.dot(u)) / 0.35).exp())
            .sum();
        s.powf(-1.0 / p) * (1.0 + shape.irregularity * bump.clamp(-1.5, 1.5) / 1.5)
    };
    let mut mesh = icosphere(1.0, STONE_LEVELS);
    for v in &mut mesh.vertices {
        *v *= radius(v);
    }
    // An affine stretch keeps the surface star-shaped, closed and outward (positive factors,
    // a proper rotation); repeated, it meets the ratios in the principal frame it moves.
    let target = [1.0, shape.elongation, shape.elongation * shape.flatness];
    for _ in 0..STRETCHES {
        let (centroid, frame) = principal_frame(&mesh, &mesh_properties(&mesh));
        let local: Vec<Vector3<f64>> = mesh
            .vertices
            .iter()
            .map(|v| frame * (v - centroid))
            .collect();
        let extent = |k: usize| {
            let (lo, hi) = local
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p[k]), hi.max(p[k]))
                });
            hi - lo
        };
        let scale = Vector3::from_fn(|k, _| target[k] / extent(k));
        for (v, l) in mesh.vertices.iter_mut().zip(&local) {
            *v = l.component_mul(&scale);
        }
    }
    mesh
}

/// The largest angle between the normals of two triangles sharing an edge \[deg\]: near 0 on a
/// smooth surface, tens of degrees along a sharp edge sampled by the mesh.
pub fn sharpest_edge_deg(mesh: &TriMesh) -> f64 {
    let normal = |t: &[usize; 3]| {
        let [a, b, c] = t.map(|i| mesh.vertices[i]);
        (b - a).cross(&(c - a)).normalize()
    };
    let mut by_edge: std::collections::HashMap<(usize, usize), Vec<usize>> = Default::default();
    for (i, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(i);
        }
    }
    by_edge
        .values()
        .filter(|f| f.len() == 2)
        .map(|f| {
            let (n1, n2) = (normal(&mesh.triangles[f[0]]), normal(&mesh.triangles[f[1]]));
            n1.dot(&n2).clamp(-1.0, 1.0).acos().to_degrees()
        })
        .fold(0.0, f64::max)
}

//! The power crust's inner polar balls (Amenta, Choi and Kolluri, "The power crust", ACM Solid
//! Modeling 2001): the candidates of [`Selection::PowerCrust`](super::Selection), the default.
//!
//! 1. A surface sample: the mesh's vertices (when there are at most `extra` of them; a finer
//!    mesh is sampled by area alone, which keeps an 82,000-triangle ellipsoid's 40-sphere clump
//!    at 5 s instead of 28 s), then `extra` points drawn uniformly by area on its triangles
//!    with a fixed seed (the same sample every run). [`DEFAULT_SAMPLES`] = 4000 as measured
//!    (BENCHMARKS.md 7.5): sparser samples score better in volume by balls that poke out
//!    nearly to the tolerance, denser ones worse and slower; at 4000 the chosen balls poke out
//!    by 0.05-0.24 h on average, near the grid's maximal balls.
//! 2. Its Voronoi diagram, cell by cell, by the meshless Voronoi algorithm (Ray, Sokolov,
//!    Lefebvre and Lévy, ACM TOG 2018) of the `meshless_voronoi` crate: pure Rust (MIT or
//!    Apache-2.0), exact predicates where the input is degenerate (a cube's co-spherical
//!    corners), the cells clipped by a box around the mesh. It replaced Qhull (the `qhull`
//!    crate), whose bindings need libclang at build time, and the pure-Rust `delaunay` crate
//!    (0.7.8), which took 2.4 s for 500 points and dropped a cube's corner; the cells'
//!    vertices are the circumcentres of the Delaunay tetrahedra Qhull gave (BENCHMARKS.md
//!    10.1). Deterministic: each cell is built from its own neighbours, whatever the thread
//!    count.
//! 3. Each sample's inner pole: of its Voronoi cell's vertices that lie inside the mesh, the
//!    farthest from it (ties to the first in the cell's order); its polar ball is centred there
//!    with radius the distance to the sample. One ball per distinct pole.
//! 4. Tolerance: a polar ball holds no sample, so it pokes out of the surface only between
//!    samples; [`polar_balls`] discards one whose radius exceeds its centre's exact distance to
//!    the surface by more than `tolerance` (one grid cube h in [`generate_clump`](super::generate_clump),
//!    as measured: BENCHMARKS.md 7.5) and keeps the others whole, so every kept ball lies
//!    inside the surface grown by h, as the maximal balls do.
//!
//! All lengths are in the mesh's unit.

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::TriMesh;
use super::voxel::crossing;
use crate::dem::Sphere;

/// Points drawn on the triangles besides the vertices.
pub const DEFAULT_SAMPLES: usize = 4000;

/// The sample's seed: the same sample, and so the same clump, every run.
const SEED: u64 = 21;

/// An inner pole: its polar ball, and that ball shrunk to stay inside the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pole {
    /// The polar ball: centre (a Voronoi vertex inside the surface) and radius \[L\].
    pub ball: Sphere,
    /// The radius less any part beyond the surface: min(radius, centre's distance to the
    /// surface).
    pub inscribed: f64,
}

/// The inner poles of the mesh's sample (vertices and `extra` points by area), ordered by
/// their coordinates; none for fewer than 4 samples.
pub fn inner_poles(mesh: &TriMesh, extra: usize) -> Vec<Pole> {
    let samples = surface_sample(mesh, extra);
    let inside = Inside::of(mesh);
    let cells = voronoi_vertices(mesh, &samples);
    let mut poles: Vec<Sphere> = samples
        .par_iter()
        .zip(&cells)
        .filter_map(|(p, vertices)| {
            let mut best: Option<Sphere> = None;
            for v in vertices.iter().filter(|v| inside.contains(mesh, v)) {
                let radius = (v - p).norm();
                if best.is_none_or(|b| radius > b.radius) {
                    best = Some(Sphere { centre: *v, radius });
                }
            }
            best
        })
        .collect();
    // A Voronoi vertex is the pole of up to four samples, computed once in each cell.
    let key = |s: &Sphere| [s.centre.x, s.centre.y, s.centre.z, s.radius].map(f64::to_bits);
    poles.sort_by_key(key);
    poles.dedup_by(|a, b| (a.centre - b.centre).norm() <= 1e-12 * (1.0 + a.radius));
    let near = Near::of(mesh);
    poles
        .par_iter()
        .map(|&ball| Pole {
            ball,
            inscribed: near.distance_within(mesh, &ball.centre, ball.radius),
        })
        .collect()
}

/// The polar balls of [`inner_poles`] that poke out of the surface by at most `tolerance`,
/// whole.
pub fn polar_balls(mesh: &TriMesh, extra: usize, tolerance: f64) -> Vec<Sphere> {
    inner_poles(mesh, extra)
        .into_iter()
        .filter(|p| p.ball.radius - p.inscribed <= tolerance)
        .map(|p| p.ball)
        .collect()
}

/// The mesh's vertices (if there are at most `extra`: a finer mesh is sampled by area alone,
/// so that the cost stays that of about `extra` points), then `extra` points uniform by area
/// on its triangles (seeded).
fn surface_sample(mesh: &TriMesh, extra: usize) -> Vec<Vector3<f64>> {
    let corners = |t: &[usize; 3]| t.map(|i| mesh.vertices[i]);
    let mut cumulative = Vec::with_capacity(mesh.triangles.len());
    let mut area = 0.0;
    for t in &mesh.triangles {
        let [a, b, c] = corners(t);
        area += 0.5 * (b - a).cross(&(c - a)).norm();
        cumulative.push(area);
    }
    let mut out = if mesh.vertices.len() <= extra {
        mesh.vertices.clone()
    } else {
        Vec::new()
    };
    if cumulative.is_empty() {
        return out;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    for _ in 0..extra {
        let pick = rng.random::<f64>() * area;
        let t = cumulative
            .partition_point(|&s| s < pick)
            .min(cumulative.len() - 1);
        let [a, b, c] = corners(&mesh.triangles[t]);
        let (mut u, mut v) = (rng.random::<f64>(), rng.random::<f64>());
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        out.push(a + u * (b - a) + v * (c - a));
    }
    out
}

/// The vertices of each sample's Voronoi cell, the cells clipped by the mesh's bounding box
/// grown by 1% of its diagonal on every side: inner poles lie inside the mesh, so inside that
/// box, and the vertices the clipping adds lie outside the mesh, so are never poles. (A box
/// grown by the whole diagonal gave the same poles at 2.7 times the time: the cells of surface
/// samples reach out to it.) No vertices for fewer than 4 samples or a mesh without extent.
fn voronoi_vertices(mesh: &TriMesh, samples: &[Vector3<f64>]) -> Vec<Vec<Vector3<f64>>> {
    let mut cells = vec![Vec::new(); samples.len()];
    let (lo, hi) = mesh.bounds();
    let margin = 0.01 * (hi - lo).norm();
    let Ok(three) = 3usize.try_into() else {
        return cells;
    };
    if samples.len() < 4 || margin.is_nan() || margin <= 0.0 {
        return cells;
    }
    let glam = |v: Vector3<f64>| glam::DVec3::new(v.x, v.y, v.z);
    let generators: Vec<glam::DVec3> = samples.iter().map(|&p| glam(p)).collect();
    let anchor = glam(lo - Vector3::repeat(margin));
    let width = glam(hi - lo + Vector3::repeat(2.0 * margin));
    let voronoi =
        meshless_voronoi::VoronoiIntegrator::build(&generators, None, anchor, width, three, false);
    for cell in voronoi.cells_iter() {
        cells[cell.idx] = cell
            .vertices
            .iter()
            .map(|v| Vector3::new(v.loc.x, v.loc.y, v.loc.z))
            .collect();
    }
    cells
}

/// The ray-parity inside test of [`Voxels`](super::Voxels), the triangles bucketed by their
/// extent in y and z so that a point meets only those of its bucket.
struct Inside {
    lo: [f64; 2],
    cell: f64,
    m: [usize; 2],
    buckets: Vec<Vec<usize>>,
}

impl Inside {
    fn of(mesh: &TriMesh) -> Self {
        let (lo, hi) = mesh.bounds();
        let side = (mesh.triangles.len() as f64)
            .sqrt()
            .ceil()
            .clamp(1.0, 256.0);
        let cell = ((hi.y - lo.y).max(hi.z - lo.z) / side).max(f64::MIN_POSITIVE);
        let m = [1, 2].map(|a| ((hi[a] - lo[a]) / cell).floor() as usize + 1);
        let lo = [lo.y, lo.z];
        let mut buckets = vec![Vec::new(); m[0] * m[1]];
        let at = |v: f64, a: usize| (((v - lo[a]) / cell).floor().max(0.0) as usize).min(m[a] - 1);
        for (k, t) in mesh.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|i| mesh.vertices[i]);
            let (y0, y1) = (a.y.min(b.y).min(c.y), a.y.max(b.y).max(c.y));
            let (z0, z1) = (a.z.min(b.z).min(c.z), a.z.max(b.z).max(c.z));
            for j in at(z0, 1)..=at(z1, 1) {
                for i in at(y0, 0)..=at(y1, 0) {
                    buckets[i + m[0] * j].push(k);
                }
            }
        }
        Self {
            lo,
            cell,
            m,
            buckets,
        }
    }

    fn contains(&self, mesh: &TriMesh, p: &Vector3<f64>) -> bool {
        let q = [
            (p.y - self.lo[0]) / self.cell,
            (p.z - self.lo[1]) / self.cell,
        ];
        if q.iter().zip(self.m).any(|(&v, m)| v < 0.0 || v >= m as f64) {
            return false;
        }
        let [i, j] = q.map(|v| v as usize);
        self.buckets[i + self.m[0] * j]
            .iter()
            .filter_map(|&k| crossing(mesh, &mesh.triangles[k], p.y, p.z))
            .filter(|&x| x > p.x)
            .count()
            % 2
            == 1
    }
}

/// Triangles bucketed on a grid of cubes by their bounding boxes, for the distance from a
/// point to the surface when only distances below a bound matter.
struct Near {
    lo: Vector3<f64>,
    cell: f64,
    m: [usize; 3],
    buckets: Vec<Vec<usize>>,
}

impl Near {
    fn of(mesh: &TriMesh) -> Self {
        let (lo, hi) = mesh.bounds();
        let side = (mesh.triangles.len() as f64).cbrt().ceil().clamp(1.0, 64.0);
        let cell = ((hi - lo).max() / side).max(f64::MIN_POSITIVE);
        let m = [0, 1, 2].map(|a| ((hi[a] - lo[a]) / cell).floor() as usize + 1);
        let mut near = Self {
            lo,
            cell,
            m,
            buckets: vec![Vec::new(); m[0] * m[1] * m[2]],
        };
        for (k, t) in mesh.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|i| mesh.vertices[i]);
            let (from, to) = (near.cube(&a.inf(&b).inf(&c)), near.cube(&a.sup(&b).sup(&c)));
            for z in from[2]..=to[2] {
                for y in from[1]..=to[1] {
                    for x in from[0]..=to[0] {
                        near.buckets[x + m[0] * (y + m[1] * z)].push(k);
                    }
                }
            }
        }
        near
    }

    /// The cube holding `p`, clamped to the grid.
    fn cube(&self, p: &Vector3<f64>) -> [usize; 3] {
        [0, 1, 2].map(|a| {
            (((p[a] - self.lo[a]) / self.cell).floor().max(0.0) as usize).min(self.m[a] - 1)
        })
    }

    /// The distance from `p` to the surface if below `bound`, else `bound`: only the triangles
    /// in cubes that reach within `bound` of `p` are measured.
    fn distance_within(&self, mesh: &TriMesh, p: &Vector3<f64>, bound: f64) -> f64 {
        let reach = Vector3::repeat(bound);
        let (from, to) = (self.cube(&(p - reach)), self.cube(&(p + reach)));
        let mut best = bound;
        let mut seen = std::collections::HashSet::new();
        for z in from[2]..=to[2] {
            for y in from[1]..=to[1] {
                for x in from[0]..=to[0] {
                    let corner = self.lo + Vector3::new(x as f64, y as f64, z as f64) * self.cell;
                    let gap = (corner - p).sup(&(p - corner - Vector3::repeat(self.cell)));
                    if gap.sup(&Vector3::zeros()).norm() >= best {
                        continue;
                    }
                    for &k in &self.buckets[x + self.m[0] * (y + self.m[1] * z)] {
                        if seen.insert(k) {
                            let t = mesh.triangles[k].map(|i| mesh.vertices[i]);
                            best = best.min(distance_to_triangle(p, t));
                        }
                    }
                }
            }
        }
        best
    }
}

/// Distance from `p` to the triangle `abc` (Ericson, Real-Time Collision Detection, 5.1.5).
fn distance_to_triangle(p: &Vector3<f64>, [a, b, c]: [Vector3<f64>; 3]) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.norm();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.norm();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (p - (a + d1 / (d1 - d3) * ab)).norm();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.norm();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (p - (a + d2 / (d2 - d6) * ac)).norm();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + w * (c - b))).norm();
    }
    let denom = 1.0 / (va + vb + vc);
    (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm()
}

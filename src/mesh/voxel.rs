//! A closed mesh on a grid of cubes: which cube centres lie inside (a ray along +x through each
//! row of centres, crossings counted by parity), and each inside centre's Euclidean distance to
//! the nearest outside one (the exact squared distance transform of Felzenszwalb and
//! Huttenlocher 2012, one axis at a time).

use nalgebra::Vector3;

use super::TriMesh;

/// Cube centres of a grid around a mesh, one layer of outside cubes all round.
#[derive(Debug, Clone)]
pub struct Voxels {
    /// Centre of cube (0, 0, 0) \[L\].
    pub origin: Vector3<f64>,
    /// Edge of a cube \[L\].
    pub h: f64,
    /// Cubes along x, y and z.
    pub n: [usize; 3],
    /// Inside the mesh, x fastest.
    pub inside: Vec<bool>,
}

impl Voxels {
    /// The grid with `cells` cubes along the mesh's longest bounding-box edge.
    pub fn of(mesh: &TriMesh, cells: usize) -> Self {
        let (lo, hi) = mesh.bounds();
        let h = (hi - lo).max() / cells.max(1) as f64;
        let n = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / h).ceil() as usize + 2);
        // Centred on the box, off by an irrational sliver so that no row of centres runs
        // exactly along an edge (where both of its triangles would count the crossing).
        let sliver = Vector3::new(0.0, 1e-6 * std::f64::consts::PI, 1e-6 * std::f64::consts::E);
        let span = Vector3::new(n[0] as f64, n[1] as f64, n[2] as f64) * h;
        let origin = 0.5 * (lo + hi) - 0.5 * span + Vector3::repeat(0.5 * h) + sliver * h;
        let mut inside = vec![false; n[0] * n[1] * n[2]];
        for k in 0..n[2] {
            for j in 0..n[1] {
                let (y, z) = (origin.y + j as f64 * h, origin.z + k as f64 * h);
                let mut xs = row_crossings(mesh, y, z);
                xs.sort_by(f64::total_cmp);
                for pair in xs.chunks_exact(2) {
                    // Centres between an entry and the next exit are inside.
                    let first = ((pair[0] - origin.x) / h).ceil().max(0.0) as usize;
                    let last = ((pair[1] - origin.x) / h).floor();
                    if last < 0.0 {
                        continue;
                    }
                    for i in first..=(last as usize).min(n[0] - 1) {
                        inside[i + n[0] * (j + n[1] * k)] = true;
                    }
                }
            }
        }
        Self {
            origin,
            h,
            n,
            inside,
        }
    }

    /// The flat index of cube (i, j, k), x fastest.
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.n[0] * (j + self.n[1] * k)
    }

    /// The centre of cube `index` \[L\].
    pub fn centre(&self, index: usize) -> Vector3<f64> {
        let i = index % self.n[0];
        let j = (index / self.n[0]) % self.n[1];
        let k = index / (self.n[0] * self.n[1]);
        self.origin + Vector3::new(i as f64, j as f64, k as f64) * self.h
    }

    /// Cubes inside.
    pub fn count(&self) -> usize {
        self.inside.iter().filter(|&&b| b).count()
    }

    /// For each cube, the distance from its centre to the nearest outside centre \[L\] (0
    /// outside).
    pub fn distance_to_outside(&self) -> Vec<f64> {
        let big = ((self.n[0] + self.n[1] + self.n[2]) as f64).powi(2);
        let mut d: Vec<f64> = self
            .inside
            .iter()
            .map(|&b| if b { big } else { 0.0 })
            .collect();
        let [nx, ny, _] = self.n;
        let strides = [1, nx, nx * ny];
        for (axis, (&len, &stride)) in self.n.iter().zip(&strides).enumerate() {
            let mut line = vec![0.0; len];
            let others = d.len() / len;
            for o in 0..others {
                // The first cube of line `o` along `axis`.
                let start = match axis {
                    0 => o * nx,
                    1 => (o % nx) + (o / nx) * nx * ny,
                    _ => o,
                };
                for (t, v) in line.iter_mut().enumerate() {
                    *v = d[start + t * stride];
                }
                let out = squared_distance_1d(&line);
                for (t, v) in out.into_iter().enumerate() {
                    d[start + t * stride] = v;
                }
            }
        }
        d.into_iter().map(|v| v.sqrt() * self.h).collect()
    }
}

/// Where the line {(x, y, z): x real} crosses the mesh's triangles.
fn row_crossings(mesh: &TriMesh, y: f64, z: f64) -> Vec<f64> {
    mesh.triangles
        .iter()
        .filter_map(|t| crossing(mesh, t, y, z))
        .collect()
}

/// Where the line {(x, y, z): x real} crosses triangle `t` of `mesh`, if it does.
pub(super) fn crossing(mesh: &TriMesh, t: &[usize; 3], y: f64, z: f64) -> Option<f64> {
    let [a, b, c] = t.map(|i| mesh.vertices[i]);
    let d = (b.y - a.y) * (c.z - a.z) - (c.y - a.y) * (b.z - a.z);
    if d == 0.0 {
        return None;
    }
    // Barycentric coordinates of (y, z) in the triangle's yz projection.
    let u = ((y - a.y) * (c.z - a.z) - (c.y - a.y) * (z - a.z)) / d;
    let w = ((b.y - a.y) * (z - a.z) - (y - a.y) * (b.z - a.z)) / d;
    (u >= 0.0 && w >= 0.0 && u + w <= 1.0).then(|| a.x + u * (b.x - a.x) + w * (c.x - a.x))
}

/// The lower envelope of parabolas: out[q] = min over p of (q - p)^2 + f[p].
fn squared_distance_1d(f: &[f64]) -> Vec<f64> {
    let n = f.len();
    let mut v = vec![0usize; n];
    let mut z = vec![0.0f64; n + 1];
    let mut k = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let parabola = |p: usize| f[p] + (p * p) as f64;
        let mut s = (parabola(q) - parabola(v[k])) / (2.0 * (q - v[k]) as f64);
        // z[0] = -inf ends the walk back.
        while s <= z[k] {
            k -= 1;
            s = (parabola(q) - parabola(v[k])) / (2.0 * (q - v[k]) as f64);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    let mut out = vec![0.0; n];
    let mut k = 0;
    for (q, o) in out.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        *o = (q as f64 - p as f64).powi(2) + f[p];
    }
    out
}

//! Clumps from a closed mesh: spheres inscribed in the solid, chosen one at a time until a
//! sphere count or a volume error is reached, each touching or overlapping one already chosen
//! (a clump is one rigid body, and the materials check refuses one in pieces). Deterministic:
//! the same mesh and settings give the same spheres.
//!
//! The solid is put on a grid of cubes ([`Voxels`], `resolution` along its longest edge) and
//! each inside centre gets the radius of the largest ball about it that stays inside: its
//! distance to the nearest outside centre less half a cube (the surface lies between the two,
//! so the ball reaches it on average and pokes out of it by under a cube's edge h). Two rules
//! choose among these balls:
//! - [`Selection::MostVolume`]: the grid's maximal balls (no neighbour's ball contains them:
//!   centred on the medial axis, the balls the power crust's polar balls also approximate)
//!   are the candidates, and each step takes the one that covers the most volume not yet
//!   covered (the reduction of a medial-axis union of balls to the N that cover the most).
//! - [`Selection::LargestFirst`]: each step takes the largest ball centred on a cube not yet
//!   covered (CLUMP's Euclidean-map method, Angelidakis et al. 2021).

use nalgebra::Vector3;
use serde::Serialize;

use super::TriMesh;
use super::voxel::Voxels;
use crate::dem::Sphere;

/// How the next sphere is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Selection {
    MostVolume,
    LargestFirst,
}

/// When generation stops.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ClumpTarget {
    /// This many spheres (fewer if the solid is covered before).
    Spheres(usize),
    /// The first clump whose volume misses the solid's by at most this fraction, on the grid
    /// (at most [`MAX_SPHERES`] spheres).
    VolumeError(f64),
}

/// Most spheres a clump is given.
pub const MAX_SPHERES: usize = 200;

/// Default cubes along the longest edge.
pub const DEFAULT_RESOLUTION: usize = 80;

/// The clump of `mesh` (closed and outward: `check_solid`), spheres in the mesh's units.
pub fn generate_clump(
    mesh: &TriMesh,
    target: ClumpTarget,
    selection: Selection,
    resolution: usize,
) -> Vec<Sphere> {
    let grid = Voxels::of(mesh, resolution);
    let h = grid.h;
    let radius: Vec<f64> = grid
        .distance_to_outside()
        .into_iter()
        .map(|d| (d - 0.5 * h).max(0.0))
        .collect();
    let total = grid.count().max(1);
    let mut covered = vec![false; grid.inside.len()];
    let mut uncovered = grid.count();
    let (max, error) = match target {
        ClumpTarget::Spheres(n) => (n.min(MAX_SPHERES), 0.0),
        ClumpTarget::VolumeError(e) => (MAX_SPHERES, e),
    };
    let candidates: Vec<usize> = match selection {
        Selection::MostVolume => medial(&grid, &radius),
        Selection::LargestFirst => (0..radius.len()).filter(|&i| radius[i] > 0.0).collect(),
    };
    // Lazy greedy for MostVolume: a ball's gain only shrinks as others are placed, so its last
    // count is an upper bound, and so is the count of uncovered cubes in its bounding box (a
    // summed-volume table gives it at once); balls are counted afresh in the order of their
    // bounds until no bound beats the best count.
    let mut gain: Vec<usize> = vec![usize::MAX; candidates.len()];
    let mut spheres: Vec<Sphere> = Vec::new();
    // A clump is one body: after the first, a ball must touch or overlap one already placed.
    let joins = |spheres: &[Sphere], c: usize| {
        let (p, r) = (grid.centre(c), radius[c]);
        spheres.is_empty()
            || spheres
                .iter()
                .any(|s| (s.centre - p).norm_squared() <= (s.radius + r).powi(2))
    };
    while spheres.len() < max && uncovered > 0 && (uncovered as f64 / total as f64) > error {
        let pick = match selection {
            Selection::LargestFirst => candidates
                .iter()
                .copied()
                .filter(|&c| !covered[c] && joins(&spheres, c))
                .max_by(|&a, &b| radius[a].total_cmp(&radius[b]).then(b.cmp(&a))),
            Selection::MostVolume => {
                let table = BoxCounts::of(&grid, &covered);
                let bound: Vec<usize> = candidates
                    .iter()
                    .zip(&gain)
                    .map(|(&c, &g)| g.min(table.around(&grid, c, radius[c])))
                    .collect();
                let mut order: Vec<usize> = (0..candidates.len()).collect();
                order.sort_by(|&a, &b| bound[b].cmp(&bound[a]).then(a.cmp(&b)));
                let mut best: Option<(usize, usize)> = None;
                for k in order {
                    if best.is_some_and(|(g, _)| bound[k] <= g) {
                        break;
                    }
                    let c = candidates[k];
                    if !joins(&spheres, c) {
                        continue;
                    }
                    gain[k] = cover(&grid, c, radius[c], &covered);
                    if best.is_none_or(|(g, _)| gain[k] > g) {
                        best = Some((gain[k], k));
                    }
                }
                best.filter(|(g, _)| *g > 0).map(|(_, k)| candidates[k])
            }
        };
        let Some(c) = pick else { break };
        let newly = cover(&grid, c, radius[c], &covered);
        mark(&grid, c, radius[c], &mut covered);
        uncovered -= newly;
        spheres.push(Sphere {
            centre: grid.centre(c),
            radius: radius[c],
        });
    }
    spheres
}

/// Inside cubes whose ball no neighbour's ball contains (26-neighbourhood: ball c lies in
/// ball n when |c - n| + r_c <= r_n), at least half a cube across: the grid's maximal balls,
/// whose centres lie on its medial axis.
fn medial(grid: &Voxels, radius: &[f64]) -> Vec<usize> {
    let [nx, ny, nz] = grid.n;
    let mut out = Vec::new();
    for k in 1..nz - 1 {
        for j in 1..ny - 1 {
            for i in 1..nx - 1 {
                let c = grid.index(i, j, k);
                let r = radius[c];
                if r < 0.5 * grid.h {
                    continue;
                }
                let maximal = (0..27usize).filter(|&m| m != 13).all(|m| {
                    let (di, dj, dk) = (m % 3, (m / 3) % 3, m / 9);
                    let step = ((di.abs_diff(1) + dj.abs_diff(1) + dk.abs_diff(1)) as f64).sqrt();
                    let n = grid.index(i + di - 1, j + dj - 1, k + dk - 1);
                    r + step * grid.h > radius[n] + 1e-12 * grid.h
                });
                if maximal {
                    out.push(c);
                }
            }
        }
    }
    out
}

/// Uncovered inside cubes in any box of the grid, from a summed-volume table.
struct BoxCounts {
    n: [usize; 3],
    sums: Vec<u32>,
}

impl BoxCounts {
    fn of(grid: &Voxels, covered: &[bool]) -> Self {
        let n = grid.n.map(|m| m + 1);
        let mut sums = vec![0u32; n[0] * n[1] * n[2]];
        let at = |i: usize, j: usize, k: usize| i + n[0] * (j + n[1] * k);
        for k in 1..n[2] {
            for j in 1..n[1] {
                for i in 1..n[0] {
                    let idx = grid.index(i - 1, j - 1, k - 1);
                    let own = u32::from(grid.inside[idx] && !covered[idx]);
                    sums[at(i, j, k)] =
                        own + sums[at(i - 1, j, k)] + sums[at(i, j - 1, k)] + sums[at(i, j, k - 1)]
                            - sums[at(i - 1, j - 1, k)]
                            - sums[at(i - 1, j, k - 1)]
                            - sums[at(i, j - 1, k - 1)]
                            + sums[at(i - 1, j - 1, k - 1)];
                }
            }
        }
        Self { n, sums }
    }

    /// The count in the bounding box of the ball of radius `r` about cube `c`.
    fn around(&self, grid: &Voxels, c: usize, r: f64) -> usize {
        let reach = (r / grid.h).floor() as usize;
        let centre = [
            c % grid.n[0],
            (c / grid.n[0]) % grid.n[1],
            c / (grid.n[0] * grid.n[1]),
        ];
        let lo = centre.map(|x| x.saturating_sub(reach));
        let hi = [0, 1, 2].map(|a| (centre[a] + reach + 1).min(grid.n[a]));
        let s =
            |i: usize, j: usize, k: usize| self.sums[i + self.n[0] * (j + self.n[1] * k)] as i64;
        let total = s(hi[0], hi[1], hi[2])
            - s(lo[0], hi[1], hi[2])
            - s(hi[0], lo[1], hi[2])
            - s(hi[0], hi[1], lo[2])
            + s(lo[0], lo[1], hi[2])
            + s(lo[0], hi[1], lo[2])
            + s(hi[0], lo[1], lo[2])
            - s(lo[0], lo[1], lo[2]);
        total as usize
    }
}

/// How many inside cubes within `r` of cube `c`'s centre are not yet covered.
fn cover(grid: &Voxels, c: usize, r: f64, covered: &[bool]) -> usize {
    let mut n = 0;
    each_within(grid, c, r, |idx| {
        if grid.inside[idx] && !covered[idx] {
            n += 1;
        }
    });
    n
}

/// Marks the cubes within `r` of cube `c`'s centre covered.
fn mark(grid: &Voxels, c: usize, r: f64, covered: &mut [bool]) {
    each_within(grid, c, r, |idx| covered[idx] = true);
}

fn each_within(grid: &Voxels, c: usize, r: f64, mut f: impl FnMut(usize)) {
    // In cube units: centres lie on the integer lattice around c's.
    let reach2 = (r / grid.h).powi(2);
    let reach = (r / grid.h).floor() as isize;
    let [nx, ny, nz] = grid.n.map(|m| m as isize);
    let (ci, cj, ck) = (
        c as isize % nx,
        (c as isize / nx) % ny,
        c as isize / (nx * ny),
    );
    for k in (ck - reach).max(0)..=(ck + reach).min(nz - 1) {
        let dk2 = ((k - ck) * (k - ck)) as f64;
        for j in (cj - reach).max(0)..=(cj + reach).min(ny - 1) {
            let djk2 = dk2 + ((j - cj) * (j - cj)) as f64;
            if djk2 > reach2 {
                continue;
            }
            // The row's span within the ball.
            let half = (reach2 - djk2).sqrt().floor() as isize;
            let row = nx * (j + ny * k);
            for i in (ci - half).max(0)..=(ci + half).min(nx - 1) {
                f((row + i) as usize);
            }
        }
    }
}

/// The spheres as `[x, y, z, r]` rows.
pub fn sphere_rows(spheres: &[Sphere]) -> Vec<[f64; 4]> {
    spheres
        .iter()
        .map(|s| {
            let c: Vector3<f64> = s.centre;
            [c.x, c.y, c.z, s.radius]
        })
        .collect()
}

//! Clumps from a closed mesh: spheres inscribed in the solid, chosen one at a time until a
//! sphere count or a volume error is reached, each touching or overlapping one already chosen
//! (a clump is one rigid body, and the materials check refuses one in pieces). Deterministic:
//! the same mesh and settings give the same spheres.
//!
//! The solid is put on a grid of cubes ([`Voxels`], `resolution` along its longest edge) and
//! each inside centre gets the radius of the largest ball about it that stays inside: its
//! distance to the nearest outside centre less half a cube (the surface lies between the two,
//! so the ball reaches it on average and pokes out of it by under a cube's edge h). Three rules
//! choose the spheres:
//! - [`Selection::PowerCrust`] (the default): the candidates are the power crust's inner polar
//!   balls (Amenta, Choi and Kolluri 2001; [`polar_balls`], less those poking out of the
//!   surface by more than h), and each step takes the one that covers the most volume not yet
//!   covered: the paper's reduction of the polar balls to the N that cover the most. More
//!   accurate per sphere than the maximal balls on the stones, the ellipsoid and the L-prism,
//!   not on the box (BENCHMARKS.md 7.5). If the sample has no tetrahedralisation or no ball
//!   survives, the maximal balls stand in.
//! - [`Selection::MostVolume`]: the same greedy on the grid's maximal balls (no neighbour's
//!   ball contains them: centred on the medial axis, which the polar balls also approximate).
//! - [`Selection::LargestFirst`]: each step takes the largest ball centred on a cube not yet
//!   covered (CLUMP's Euclidean-map method, Angelidakis et al. 2021).
//!
//! [`clump_from_candidates`] runs the most-volume rule on candidate balls given from outside
//! (centres anywhere), to compare candidate sets under the same reduction.

use nalgebra::Vector3;
use serde::Serialize;

use super::TriMesh;
use super::polar::{DEFAULT_SAMPLES, polar_balls};
use super::voxel::Voxels;
use crate::dem::Sphere;

/// How the next sphere is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Selection {
    /// The power crust's inner polar balls, each covering the most volume not yet covered
    /// (Amenta, Choi and Kolluri 2001; the default).
    PowerCrust,
    /// The grid's maximal balls, each covering the most volume not yet covered.
    MostVolume,
    /// The largest ball centred on a cube not yet covered (CLUMP, Angelidakis et al. 2021).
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
    generate_clump_above(mesh, target, selection, resolution, 0.0)
}

/// [`generate_clump`] with no sphere smaller than `min_radius` (mesh units) among the
/// candidates. The smallest sphere of a clump sets the engine's time step (the Hertz contact
/// time scales with the radius), and a power crust left alone fills tips and edges with small
/// balls: a floor trades those thin parts of the volume for a longer step.
pub fn generate_clump_above(
    mesh: &TriMesh,
    target: ClumpTarget,
    selection: Selection,
    resolution: usize,
    min_radius: f64,
) -> Vec<Sphere> {
    let grid = Voxels::of(mesh, resolution);
    let h = grid.h;
    if selection == Selection::PowerCrust {
        let mut balls = polar_balls(mesh, DEFAULT_SAMPLES, h);
        balls.retain(|b| b.radius >= min_radius);
        if !balls.is_empty() {
            return select(&grid, &balls, target, selection);
        }
    }
    let radius: Vec<f64> = grid
        .distance_to_outside()
        .into_iter()
        .map(|d| (d - 0.5 * h).max(0.0))
        .collect();
    let cubes: Vec<usize> = match selection {
        Selection::PowerCrust | Selection::MostVolume => medial(&grid, &radius),
        Selection::LargestFirst => (0..radius.len()).filter(|&i| radius[i] > 0.0).collect(),
    };
    let candidates: Vec<Sphere> = cubes
        .into_iter()
        .filter(|&c| radius[c] >= min_radius)
        .map(|c| Sphere {
            centre: grid.centre(c),
            radius: radius[c],
        })
        .collect();
    select(&grid, &candidates, target, selection)
}

/// The clump of `mesh` chosen from given candidate balls (centres anywhere inside, radii in the
/// mesh's units) by [`Selection::MostVolume`]'s rule, volume counted on the grid of
/// `resolution` cubes along the longest edge as [`generate_clump`] counts it: for comparing
/// candidate sets, such as the inner polar balls of the power crust (Amenta, Choi and Kolluri
/// 2001), with the grid's maximal balls under the same reduction.
pub fn clump_from_candidates(
    mesh: &TriMesh,
    candidates: &[Sphere],
    target: ClumpTarget,
    resolution: usize,
) -> Vec<Sphere> {
    let grid = Voxels::of(mesh, resolution);
    select(&grid, candidates, target, Selection::MostVolume)
}

/// The spheres `selection` picks from `candidates` (in order: ties go to the earlier) until
/// `target`, each after the first touching or overlapping one already picked. A ball covers
/// the inside cubes whose centres lie within its radius; for LargestFirst a candidate is open
/// while the cube nearest its centre is not covered.
fn select(
    grid: &Voxels,
    candidates: &[Sphere],
    target: ClumpTarget,
    selection: Selection,
) -> Vec<Sphere> {
    let total = grid.count().max(1);
    let mut covered = vec![false; grid.inside.len()];
    let mut uncovered = grid.count();
    let (max, error) = match target {
        ClumpTarget::Spheres(n) => (n.min(MAX_SPHERES), 0.0),
        ClumpTarget::VolumeError(e) => (MAX_SPHERES, e),
    };
    // Lazy greedy for MostVolume: a ball's gain only shrinks as others are placed, so its last
    // count is an upper bound, and so is the count of uncovered cubes in its bounding box (a
    // summed-volume table gives it at once); balls are counted afresh in the order of their
    // bounds until no bound beats the best count.
    let mut gain: Vec<usize> = vec![usize::MAX; candidates.len()];
    let mut spheres: Vec<Sphere> = Vec::new();
    // A clump is one body: after the first, a ball must touch or overlap one already placed.
    let joins = |spheres: &[Sphere], b: &Sphere| {
        spheres.is_empty()
            || spheres
                .iter()
                .any(|s| (s.centre - b.centre).norm_squared() <= (s.radius + b.radius).powi(2))
    };
    while spheres.len() < max && uncovered > 0 && (uncovered as f64 / total as f64) > error {
        let pick = match selection {
            Selection::LargestFirst => (0..candidates.len())
                .filter(|&k| {
                    !covered[nearest_cube(grid, &candidates[k].centre)]
                        && joins(&spheres, &candidates[k])
                })
                .max_by(|&a, &b| {
                    candidates[a]
                        .radius
                        .total_cmp(&candidates[b].radius)
                        .then(b.cmp(&a))
                }),
            Selection::PowerCrust | Selection::MostVolume => {
                let table = BoxCounts::of(grid, &covered);
                let bound: Vec<usize> = candidates
                    .iter()
                    .zip(&gain)
                    .map(|(b, &g)| g.min(table.around(grid, b)))
                    .collect();
                let mut order: Vec<usize> = (0..candidates.len()).collect();
                order.sort_by(|&a, &b| bound[b].cmp(&bound[a]).then(a.cmp(&b)));
                let mut best: Option<(usize, usize)> = None;
                for k in order {
                    if best.is_some_and(|(g, _)| bound[k] <= g) {
                        break;
                    }
                    if !joins(&spheres, &candidates[k]) {
                        continue;
                    }
                    gain[k] = cover(grid, &candidates[k], &covered);
                    if best.is_none_or(|(g, _)| gain[k] > g) {
                        best = Some((gain[k], k));
                    }
                }
                best.filter(|(g, _)| *g > 0).map(|(_, k)| k)
            }
        };
        let Some(k) = pick else { break };
        let ball = &candidates[k];
        let newly = cover(grid, ball, &covered);
        mark(grid, ball, &mut covered);
        uncovered -= newly;
        spheres.push(*ball);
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

    /// The count in the bounding box of the cubes whose centres `ball` holds.
    fn around(&self, grid: &Voxels, ball: &Sphere) -> usize {
        let (q, reach) = in_cubes(grid, ball);
        let lo = [0, 1, 2].map(|a| ((q[a] - reach).ceil().max(0.0) as usize).min(grid.n[a]));
        let hi =
            [0, 1, 2].map(|a| (((q[a] + reach).floor() + 1.0).max(0.0) as usize).min(grid.n[a]));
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
        total.max(0) as usize
    }
}

/// A ball in cube units: its centre's grid coordinates (cube (i, j, k)'s centre at (i, j, k))
/// and its radius over the cube's edge.
fn in_cubes(grid: &Voxels, ball: &Sphere) -> ([f64; 3], f64) {
    let q = (ball.centre - grid.origin) / grid.h;
    ([q.x, q.y, q.z], ball.radius / grid.h)
}

/// The cube whose centre is nearest `p` (the grid's edge cube if `p` lies beyond it).
fn nearest_cube(grid: &Voxels, p: &Vector3<f64>) -> usize {
    let q = (p - grid.origin) / grid.h;
    let [i, j, k] = [0, 1, 2].map(|a| (q[a].round().max(0.0) as usize).min(grid.n[a] - 1));
    grid.index(i, j, k)
}

/// How many inside cubes `ball` holds that are not yet covered.
fn cover(grid: &Voxels, ball: &Sphere, covered: &[bool]) -> usize {
    let mut n = 0;
    each_within(grid, ball, |idx| {
        if grid.inside[idx] && !covered[idx] {
            n += 1;
        }
    });
    n
}

/// Marks the cubes `ball` holds covered.
fn mark(grid: &Voxels, ball: &Sphere, covered: &mut [bool]) {
    each_within(grid, ball, |idx| covered[idx] = true);
}

/// Calls `f` with each cube whose centre lies within `ball` (on its surface included).
fn each_within(grid: &Voxels, ball: &Sphere, mut f: impl FnMut(usize)) {
    let (q, reach) = in_cubes(grid, ball);
    let reach2 = reach * reach;
    let span = |a: usize, half: f64| {
        let lo = (q[a] - half).ceil().max(0.0) as usize;
        let hi = (q[a] + half).floor().min(grid.n[a] as f64 - 1.0);
        (lo, hi)
    };
    let [nx, ny, _] = grid.n;
    let (k_lo, k_hi) = span(2, reach);
    if k_hi < 0.0 {
        return;
    }
    for k in k_lo..=k_hi as usize {
        let dk2 = (k as f64 - q[2]).powi(2);
        let (j_lo, j_hi) = span(1, reach);
        if j_hi < 0.0 {
            continue;
        }
        for j in j_lo..=j_hi as usize {
            let djk2 = dk2 + (j as f64 - q[1]).powi(2);
            if djk2 > reach2 {
                continue;
            }
            // The row's span within the ball.
            let (i_lo, i_hi) = span(0, (reach2 - djk2).sqrt());
            if i_hi < 0.0 {
                continue;
            }
            let row = nx * (j + ny * k);
            for i in i_lo..=i_hi as usize {
                f(row + i);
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

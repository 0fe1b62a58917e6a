//! Broad phase: Verlet neighbour lists with per-sphere skins, built from a uniform cell grid of
//! the bodies' bounding spheres.
//!
//! Each sphere gets an allowance at the build: how far it may move before the lists are stale.
//! It is half the skin for most spheres, and more for the fast ones, in proportion to their
//! speed ([`allowance`]), so that one grain falling past the rim at 1 m/s does not make every
//! few steps a global rebuild. A pair is listed when its gap is under the two allowances
//! (two slow spheres: the skin); a sphere-wall pair when its gap is under the sphere's
//! allowance plus half the skin, the wall's. The lists are rebuilt when some sphere has moved
//! beyond its allowance, or a wall beyond half the skin: before that, no pair outside them can
//! touch. Each contact's state (its tangential history, whether it touched at the last force
//! evaluation) moves with its pair, so when and how often the lists are rebuilt does not change
//! any result. Lists are sorted by key, so their order, and with it the order of force
//! accumulation, does not depend on the number of threads.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::body::Spheres;
use super::wall::Wall;

/// A sphere-sphere pair of the neighbour list (`a < b`) and their bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpherePair {
    pub a: u32,
    pub b: u32,
    pub body_a: u32,
    pub body_b: u32,
}

/// A sphere-wall pair of the neighbour list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WallPair {
    pub sphere: u32,
    pub wall: u32,
}

/// Neighbour lists and the positions they were built at.
#[derive(Debug, Clone, Default)]
pub struct NeighborList {
    pub pairs: Vec<SpherePair>,
    /// Tangential history xi \[m\] of each sphere pair (kept apart from the keys, which every
    /// step scans, while the history is touched only by pairs in contact).
    pub pair_history: Vec<Vector3<f64>>,
    /// Whether each sphere pair touched at the last force evaluation: a contact that has just
    /// ended must clear its history, even when the lists were rebuilt in between.
    pub pair_touching: Vec<bool>,
    pub wall_pairs: Vec<WallPair>,
    /// Tangential history of each wall pair \[m\].
    pub wall_history: Vec<Vector3<f64>>,
    /// Whether each wall pair touched at the last force evaluation.
    pub wall_touching: Vec<bool>,
    /// Skin distance \[m\]: pairs of two slow spheres closer than r_a + r_b + skin are listed.
    pub skin: f64,
    /// Number of builds so far.
    pub builds: u64,
    /// Offsets of each body's pairs as first sphere: the list is sorted by first sphere and a
    /// body's spheres are contiguous, so they form one range, `first_starts[b]..[b + 1]`.
    pub first_starts: Vec<u32>,
    /// For each body, the pairs in which it owns the second sphere.
    pub second: Incidence,
    /// Offsets of each body's wall pairs (sorted by sphere, so contiguous per body).
    pub wall_starts: Vec<u32>,
    reference: Vec<Vector3<f64>>,
    /// 1 / allowance^2 of each sphere at the last build [1/m^2].
    inverse_allowance2: Vec<f64>,
    wall_reference: Vec<Vector3<f64>>,
}

/// A sphere's allowance lasts this many steps at its speed at the build [-]: the rebuild
/// interval a fast sphere allows, unless a collision speeds it up.
pub const ALLOWANCE_STEPS: f64 = 50.0;

/// How far a sphere moving at `speed` [m/s] may move before the lists are stale \[m\]: half the
/// skin, or the distance it covers in [`ALLOWANCE_STEPS`] steps of `dt` \[s\] when that is more,
/// at most `cap` (the largest radius: a wider allowance lists too many far pairs).
pub fn allowance(speed: f64, dt: f64, skin: f64, cap: f64) -> f64 {
    (speed * dt * ALLOWANCE_STEPS).min(cap).max(0.5 * skin)
}

/// Offsets of the runs of entries owned by each body, from the owner of each entry (when owners
/// are nondecreasing, body b owns entries `starts[b]..starts[b + 1]`).
fn range_starts(bodies: usize, owners: impl Iterator<Item = usize>) -> Vec<u32> {
    let mut starts = vec![0u32; bodies + 1];
    for b in owners {
        starts[b + 1] += 1;
    }
    for b in 0..bodies {
        starts[b + 1] += starts[b];
    }
    starts
}

/// A compressed map from each body to a list of entry indices, in increasing order.
#[derive(Debug, Clone, Default)]
pub struct Incidence {
    start: Vec<u32>,
    entries: Vec<u32>,
}

impl Incidence {
    /// From the owner body of each entry, in entry order.
    fn build(bodies: usize, owners: impl Iterator<Item = usize> + Clone) -> Self {
        let start = range_starts(bodies, owners.clone());
        let mut fill: Vec<u32> = start[..bodies].to_vec();
        let mut entries = vec![0u32; start[bodies] as usize];
        for (e, b) in owners.enumerate() {
            entries[fill[b] as usize] = e as u32;
            fill[b] += 1;
        }
        Self { start, entries }
    }

    /// Entries of body `b`, increasing.
    #[inline]
    pub fn of(&self, b: usize) -> &[u32] {
        &self.entries[self.start[b] as usize..self.start[b + 1] as usize]
    }
}

impl NeighborList {
    /// An empty list with skin `skin` \[m\].
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            ..Self::default()
        }
    }

    /// Sphere positions at the last build (empty before the first).
    pub fn reference(&self) -> &[Vector3<f64>] {
        &self.reference
    }

    /// 1 / allowance^2 of each sphere at the last build (empty before the first) [1/m^2].
    pub fn inverse_allowance2(&self) -> &[f64] {
        &self.inverse_allowance2
    }

    /// True when a sphere moved beyond its allowance, or a wall beyond half the skin, since the
    /// last build (or nothing was built yet, or the scene changed size). `max_used2` is the
    /// largest (displacement / allowance)^2 of any sphere since the build [-].
    pub fn needs_rebuild(&self, max_used2: f64, spheres: usize, walls: &[Wall]) -> bool {
        if self.reference.len() != spheres || self.wall_reference.len() != walls.len() {
            return true;
        }
        let max_wall = walls
            .iter()
            .zip(&self.wall_reference)
            .map(|(w, r)| (w.offset - r).norm())
            .fold(0.0, f64::max);
        max_used2 > 1.0 || 2.0 * max_wall > self.skin
    }

    /// Drops the entries of removed spheres and renumbers the rest (the maps are monotone, so
    /// the lists stay sorted). The lists stay valid for the remaining spheres, whose reference
    /// positions and allowances are kept: removing bodies needs no rebuild. `sphere_body` is the
    /// body of each remaining sphere, renumbered, and `bodies` their count.
    pub fn remap(
        &mut self,
        sphere_map: &[Option<u32>],
        body_map: &[Option<u32>],
        sphere_body: &[u32],
        bodies: usize,
    ) {
        (self.pairs, self.pair_history, self.pair_touching) =
            keep_renumbered(&self.pairs, &self.pair_history, &self.pair_touching, |p| {
                Some(SpherePair {
                    a: sphere_map[p.a as usize]?,
                    b: sphere_map[p.b as usize]?,
                    body_a: body_map[p.body_a as usize].unwrap_or(0),
                    body_b: body_map[p.body_b as usize].unwrap_or(0),
                })
            });
        (self.wall_pairs, self.wall_history, self.wall_touching) = keep_renumbered(
            &self.wall_pairs,
            &self.wall_history,
            &self.wall_touching,
            |p| {
                Some(WallPair {
                    sphere: sphere_map[p.sphere as usize]?,
                    wall: p.wall,
                })
            },
        );
        let kept = |s: &usize| sphere_map.get(*s).is_some_and(Option::is_some);
        if self.reference.len() == sphere_map.len() {
            self.reference = (0..sphere_map.len())
                .filter(kept)
                .map(|s| self.reference[s])
                .collect();
            self.inverse_allowance2 = (0..sphere_map.len())
                .filter(kept)
                .map(|s| self.inverse_allowance2[s])
                .collect();
        } else {
            self.reference.clear();
        }
        self.index_bodies(sphere_body, bodies);
    }

    /// The per-body offsets into the lists.
    fn index_bodies(&mut self, sphere_body: &[u32], bodies: usize) {
        self.first_starts = range_starts(bodies, self.pairs.iter().map(|p| p.body_a as usize));
        self.second = Incidence::build(bodies, self.pairs.iter().map(|p| p.body_b as usize));
        self.wall_starts = range_starts(
            bodies,
            self.wall_pairs
                .iter()
                .map(|p| sphere_body[p.sphere as usize] as usize),
        );
    }

    /// Rebuilds both lists with each sphere's `allowance` \[m\] (at least half the skin),
    /// carrying the contact state of pairs that stay listed.
    pub fn rebuild(&mut self, spheres: &Spheres, walls: &[Wall], bodies: usize, allowance: &[f64]) {
        let pairs = candidate_pairs(spheres, bodies, self.skin, allowance);
        (self.pair_history, self.pair_touching) = carry_state(
            &self.pairs,
            &self.pair_history,
            &self.pair_touching,
            &pairs,
            |p| (p.a, p.b),
        );
        self.pairs = pairs;

        let wall_allowance = 0.5 * self.skin;
        let wall_pairs: Vec<WallPair> = (0..spheres.len())
            .into_par_iter()
            .with_min_len(1024)
            .flat_map_iter(|s| {
                let p = spheres.position[s];
                let reach = spheres.radius[s] + allowance[s] + wall_allowance;
                walls.iter().enumerate().filter_map(move |(w, wall)| {
                    (wall.probe(&p).distance < reach).then_some(WallPair {
                        sphere: s as u32,
                        wall: w as u32,
                    })
                })
            })
            .collect();
        (self.wall_history, self.wall_touching) = carry_state(
            &self.wall_pairs,
            &self.wall_history,
            &self.wall_touching,
            &wall_pairs,
            |p| (p.sphere, p.wall),
        );
        self.wall_pairs = wall_pairs;

        self.index_bodies(&spheres.body, bodies);
        self.reference.clone_from(&spheres.position);
        self.inverse_allowance2 = allowance.iter().map(|a| 1.0 / (a * a)).collect();
        self.wall_reference = walls.iter().map(|w| w.offset).collect();
        self.builds += 1;
    }
}

/// The entries that `renumber` keeps, renumbered, with their contact state (history, touching
/// flag), in their order.
fn keep_renumbered<T>(
    entries: &[T],
    history: &[Vector3<f64>],
    touching: &[bool],
    renumber: impl Fn(&T) -> Option<T>,
) -> (Vec<T>, Vec<Vector3<f64>>, Vec<bool>) {
    let n = entries.len();
    let mut kept = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for ((entry, xi), &t) in entries.iter().zip(history).zip(touching) {
        if let Some(entry) = renumber(entry) {
            kept.0.push(entry);
            kept.1.push(*xi);
            kept.2.push(t);
        }
    }
    kept
}

/// The contact state (history, touching flag) for the entries of `new`: that of the entry of
/// `old` with the same key, or none (zero, false) for a pair new to the list (both lists sorted
/// by key).
fn carry_state<T>(
    old: &[T],
    old_history: &[Vector3<f64>],
    old_touching: &[bool],
    new: &[T],
    key: impl Fn(&T) -> (u32, u32),
) -> (Vec<Vector3<f64>>, Vec<bool>) {
    let mut i = 0;
    new.iter()
        .map(|entry| {
            let k = key(entry);
            while i < old.len() && key(&old[i]) < k {
                i += 1;
            }
            if i < old.len() && key(&old[i]) == k {
                (old_history[i], old_touching[i])
            } else {
                (Vector3::zeros(), false)
            }
        })
        .unzip()
}

/// All pairs of spheres of different bodies closer than r_a + r_b + allowance_a + allowance_b,
/// sorted by (a, b). The search runs over bodies, not spheres: each body's spheres are bounded
/// by a sphere about their box's centre, bodies whose bounds come within their allowances are
/// found on a cell grid, and only their spheres are compared. On a column of 3,408 M2 clumps of 9
/// spheres (radii 2.1-8.4 mm), a sphere grid sized by the largest sphere visited about 680
/// spheres around each sphere, some 2e7 visits per build, against about 5e5 body visits and 3e5
/// sphere comparisons here (BENCHMARKS.md 3.5). Bodies whose allowance is half the skin (the
/// slow ones) find their slow partners in the 27 cells around them; each fast body searches as
/// far as its allowance reaches, apart. A body's spheres are contiguous and bodies are numbered
/// in sphere order, so listing each body's pairs with higher bodies, sphere by sphere, gives the
/// (a, b) order without a global sort.
fn candidate_pairs(
    spheres: &Spheres,
    bodies: usize,
    skin: f64,
    allowance: &[f64],
) -> Vec<SpherePair> {
    if spheres.len() < 2 || bodies < 2 {
        return Vec::new();
    }
    let starts = range_starts(bodies, spheres.body.iter().map(|&b| b as usize));
    let own = |b: usize| starts[b] as usize..starts[b + 1] as usize;
    // Each body's bounding sphere (centre, reach) and largest allowance (a clump template has
    // at least one sphere).
    let bound: Vec<(Vector3<f64>, f64, f64)> = (0..bodies)
        .into_par_iter()
        .with_min_len(256)
        .map(|b| {
            let range = own(b);
            let (mut lo, mut hi) = (spheres.position[range.start], spheres.position[range.start]);
            for p in &spheres.position[range.clone()] {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
            let centre = 0.5 * (lo + hi);
            let reach = range
                .clone()
                .map(|s| (spheres.position[s] - centre).norm() + spheres.radius[s])
                .fold(0.0, f64::max);
            let a = range.map(|s| allowance[s]).fold(0.5 * skin, f64::max);
            (centre, reach, a)
        })
        .collect();
    let reach_max = bound.iter().map(|b| b.1).fold(0.0, f64::max);
    let a_max = bound.iter().map(|b| b.2).fold(0.5 * skin, f64::max);
    let fast: &[bool] = &bound.iter().map(|b| b.2 > 0.5 * skin).collect::<Vec<_>>();
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for b in &bound {
        lo = lo.inf(&b.0);
        hi = hi.sup(&b.0);
    }
    // Cells at least as wide as the longest reach of two slow bodies; grown if the box is
    // sparse and huge.
    let mut cell = 2.0 * reach_max + skin;
    let max_cells = (64 * bodies).max(1 << 16) as f64;
    loop {
        let cells: f64 = (0..3)
            .map(|k| ((hi[k] - lo[k]) / cell).floor() + 1.0)
            .product();
        if cells <= max_cells {
            break;
        }
        cell *= 1.5;
    }
    let dims: [usize; 3] = std::array::from_fn(|k| ((hi[k] - lo[k]) / cell).floor() as usize + 1);
    let cell_of = |p: &Vector3<f64>| -> [usize; 3] {
        std::array::from_fn(|k| (((p[k] - lo[k]) / cell) as usize).min(dims[k] - 1))
    };
    let flat = |c: [usize; 3]| c[0] + dims[0] * (c[1] + dims[1] * c[2]);
    let n_cells = dims[0] * dims[1] * dims[2];

    // Counting sort of the bodies by cell.
    let cell_index: Vec<usize> = bound.iter().map(|b| flat(cell_of(&b.0))).collect();
    let mut start = vec![0usize; n_cells + 1];
    for &c in &cell_index {
        start[c + 1] += 1;
    }
    for c in 0..n_cells {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; bodies];
    for (b, &c) in cell_index.iter().enumerate() {
        sorted[fill[c]] = b as u32;
        fill[c] += 1;
    }
    let cell_coords = |c: usize| {
        [
            c % dims[0],
            (c / dims[0]) % dims[1],
            c / (dims[0] * dims[1]),
        ]
    };
    // The bodies of the cells within `range` cells of body i's (clipped to the grid).
    let (sorted, start) = (&sorted, &start);
    let around = |i: usize, range: usize| {
        let home = cell_coords(cell_index[i]);
        let span =
            move |k: usize| home[k].saturating_sub(range)..=(home[k] + range).min(dims[k] - 1);
        span(2).flat_map(move |z| {
            span(1).flat_map(move |y| {
                span(0).flat_map(move |x| {
                    let c = flat([x, y, z]);
                    sorted[start[c]..start[c + 1]].iter().map(|&j| j as usize)
                })
            })
        })
    };
    let near = |i: usize, j: usize| {
        let (ci, ri, ai) = bound[i];
        let (cj, rj, aj) = bound[j];
        let reach = ri + rj + ai + aj;
        (cj - ci).norm_squared() < reach * reach
    };

    // The body pairs with a fast body, each once, sorted by (first, second).
    let fast_range = ((2.0 * reach_max + 2.0 * a_max) / cell).ceil() as usize;
    let mut fast_pairs: Vec<(u32, u32)> = (0..bodies)
        .into_par_iter()
        .filter(|&f| fast[f])
        .flat_map_iter(|f| {
            around(f, fast_range).filter_map(move |j| {
                let listed_from_j = fast[j] && j < f;
                (j != f && !listed_from_j && near(f, j)).then(|| (f.min(j) as u32, f.max(j) as u32))
            })
        })
        .collect();
    fast_pairs.sort_unstable();

    // Each body's partners of higher index (its slow ones from the 27 cells around it, and
    // those with a fast body), then its spheres against theirs.
    (0..bodies)
        .into_par_iter()
        .with_min_len(64)
        .fold_with(Vec::new(), |mut found: Vec<SpherePair>, a_body| {
            let mut partners: Vec<usize> = if fast[a_body] {
                Vec::new()
            } else {
                around(a_body, 1)
                    .filter(|&j| j > a_body && !fast[j] && near(a_body, j))
                    .collect()
            };
            let from = fast_pairs.partition_point(|p| (p.0 as usize) < a_body);
            let to = fast_pairs.partition_point(|p| (p.0 as usize) <= a_body);
            partners.extend(fast_pairs[from..to].iter().map(|p| p.1 as usize));
            partners.sort_unstable();
            for a in own(a_body) {
                let (pa, ra, aa) = (spheres.position[a], spheres.radius[a], allowance[a]);
                for &b_body in &partners {
                    let (cb, rb, ab) = bound[b_body];
                    let reach = ra + rb + aa + ab;
                    if (cb - pa).norm_squared() >= reach * reach {
                        continue;
                    }
                    for b in own(b_body) {
                        let reach = ra + spheres.radius[b] + aa + allowance[b];
                        if (spheres.position[b] - pa).norm_squared() < reach * reach {
                            found.push(SpherePair {
                                a: a as u32,
                                b: b as u32,
                                body_a: a_body as u32,
                                body_b: b_body as u32,
                            });
                        }
                    }
                }
            }
            found
        })
        .collect::<Vec<Vec<SpherePair>>>()
        .concat()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Cross-check tier: the cell search with per-sphere allowances lists exactly the pairs a
    /// brute-force scan of all pairs finds, in (a, b) order, with a tenth of the spheres fast
    /// (allowances up to the largest radius, reaching beyond the 27 cells around them), for
    /// bodies of 1, 2 and 7 spheres.
    #[test]
    fn allowance_search_equals_brute_force() {
        for per_body in [1, 2, 7] {
            search_equals_brute_force(per_body);
        }
    }

    fn search_equals_brute_force(per_body: usize) {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 602;
        let mut spheres = Spheres::default();
        for s in 0..n {
            spheres.position.push(Vector3::new(
                rng.random_range(0.0..0.1),
                rng.random_range(0.0..0.1),
                rng.random_range(0.0..0.05),
            ));
            spheres.local.push(Vector3::zeros());
            spheres.radius.push(rng.random_range(0.001..0.004));
            // Spheres of one body must not be listed together.
            spheres.body.push((s / per_body) as u32);
        }
        let bodies = n.div_ceil(per_body);
        let skin = 0.0005;
        let allowance: Vec<f64> = (0..n)
            .map(|_| {
                if rng.random::<f64>() < 0.1 {
                    rng.random_range(0.5 * skin..0.004)
                } else {
                    0.5 * skin
                }
            })
            .collect();
        let mut brute = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                let reach = spheres.radius[a] + spheres.radius[b] + allowance[a] + allowance[b];
                if spheres.body[a] != spheres.body[b]
                    && (spheres.position[b] - spheres.position[a]).norm() < reach
                {
                    brute.push((a as u32, b as u32));
                }
            }
        }
        let found: Vec<(u32, u32)> = candidate_pairs(&spheres, bodies, skin, &allowance)
            .iter()
            .map(|p| (p.a, p.b))
            .collect();
        assert!(
            brute.len() > 100,
            "{per_body} per body: {} pairs",
            brute.len()
        );
        assert_eq!(found, brute, "{per_body} per body");
    }
}

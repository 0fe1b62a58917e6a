//! Broad phase: Verlet neighbour lists with a skin, built from a uniform cell grid.
//!
//! The lists hold every sphere pair (of different bodies) and every sphere-wall pair closer than
//! the skin, with each contact's state: its tangential history and whether it touched at the
//! last force evaluation. They are rebuilt only when some sphere (or wall) has moved far enough
//! that a pair outside the lists could touch; the state moves with its pair, so when and how
//! often the lists are rebuilt (the skin) does not change any result. Lists are sorted by key,
//! so their order, and with it the order of force accumulation, does not depend on the number
//! of threads.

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
    /// Tangential history xi [m] of each sphere pair (kept apart from the keys, which every
    /// step scans, while the history is touched only by pairs in contact).
    pub pair_history: Vec<Vector3<f64>>,
    /// Whether each sphere pair touched at the last force evaluation: a contact that has just
    /// ended must clear its history, even when the lists were rebuilt in between.
    pub pair_touching: Vec<bool>,
    pub wall_pairs: Vec<WallPair>,
    /// Tangential history of each wall pair [m].
    pub wall_history: Vec<Vector3<f64>>,
    /// Whether each wall pair touched at the last force evaluation.
    pub wall_touching: Vec<bool>,
    /// Skin distance [m]: pairs closer than r_a + r_b + skin are listed.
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
    wall_reference: Vec<Vector3<f64>>,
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
    /// An empty list with skin `skin` [m].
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

    /// True when a sphere moved more than skin/2, or a sphere and a wall together more than the
    /// skin, since the last build (or nothing was built yet, or the scene changed size).
    /// `max_displacement` is the largest sphere displacement since the build [m].
    pub fn needs_rebuild(&self, max_displacement: f64, spheres: usize, walls: &[Wall]) -> bool {
        if self.reference.len() != spheres || self.wall_reference.len() != walls.len() {
            return true;
        }
        let max_wall = walls
            .iter()
            .zip(&self.wall_reference)
            .map(|(w, r)| (w.offset - r).norm())
            .fold(0.0, f64::max);
        2.0 * max_displacement > self.skin || max_displacement + max_wall > self.skin
    }

    /// Drops the entries of removed spheres and renumbers the rest (the maps are monotone, so
    /// the lists stay sorted); a rebuild must follow.
    pub fn remap(&mut self, sphere_map: &[Option<u32>], body_map: &[Option<u32>]) {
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
        self.reference.clear();
    }

    /// Rebuilds both lists, carrying the contact state of pairs that stay listed.
    pub fn rebuild(&mut self, spheres: &Spheres, walls: &[Wall], bodies: usize) {
        let pairs = candidate_pairs(spheres, self.skin);
        (self.pair_history, self.pair_touching) = carry_state(
            &self.pairs,
            &self.pair_history,
            &self.pair_touching,
            &pairs,
            |p| (p.a, p.b),
        );
        self.pairs = pairs;

        let skin = self.skin;
        let wall_pairs: Vec<WallPair> = (0..spheres.len())
            .into_par_iter()
            .with_min_len(1024)
            .flat_map_iter(|s| {
                let p = spheres.position[s];
                let reach = spheres.radius[s] + skin;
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

        self.first_starts = range_starts(bodies, self.pairs.iter().map(|p| p.body_a as usize));
        self.second = Incidence::build(bodies, self.pairs.iter().map(|p| p.body_b as usize));
        self.wall_starts = range_starts(
            bodies,
            self.wall_pairs
                .iter()
                .map(|p| spheres.body[p.sphere as usize] as usize),
        );
        self.reference.clone_from(&spheres.position);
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

/// All pairs of spheres of different bodies closer than r_a + r_b + skin, sorted by (a, b).
fn candidate_pairs(spheres: &Spheres, skin: f64) -> Vec<SpherePair> {
    let n = spheres.len();
    if n < 2 {
        return Vec::new();
    }
    let r_max = spheres.radius.iter().copied().fold(0.0, f64::max);
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in &spheres.position {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    // Cells at least as wide as the longest reach; grown if the box is sparse and huge.
    let mut cell = 2.0 * r_max + skin;
    let max_cells = (64 * n).max(1 << 16) as f64;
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

    // Counting sort of spheres by cell.
    let cell_index: Vec<usize> = spheres.position.iter().map(|p| flat(cell_of(p))).collect();
    let mut start = vec![0usize; n_cells + 1];
    for &c in &cell_index {
        start[c + 1] += 1;
    }
    for c in 0..n_cells {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; n];
    for (s, &c) in cell_index.iter().enumerate() {
        sorted[fill[c]] = s as u32;
        fill[c] += 1;
    }

    // Sphere-major: each sphere lists its partners of higher index from the 27 cells around it,
    // sorted, so the concatenation (in sphere order) is sorted by (a, b) without a global sort.
    let cell_coords = |c: usize| {
        [
            c % dims[0],
            (c / dims[0]) % dims[1],
            c / (dims[0] * dims[1]),
        ]
    };
    (0..n)
        .into_par_iter()
        .with_min_len(512)
        .fold_with(Vec::new(), |mut found: Vec<SpherePair>, i| {
            let home = cell_coords(cell_index[i]);
            let first = found.len();
            let (pi, ri, bi) = (spheres.position[i], spheres.radius[i], spheres.body[i]);
            for dz in 0..3 {
                let z = home[2] + dz;
                if z == 0 || z > dims[2] {
                    continue;
                }
                for dy in 0..3 {
                    let y = home[1] + dy;
                    if y == 0 || y > dims[1] {
                        continue;
                    }
                    for dx in 0..3 {
                        let x = home[0] + dx;
                        if x == 0 || x > dims[0] {
                            continue;
                        }
                        let c = flat([x - 1, y - 1, z - 1]);
                        for &j in &sorted[start[c]..start[c + 1]] {
                            let j = j as usize;
                            if j <= i || spheres.body[j] == bi {
                                continue;
                            }
                            let reach = ri + spheres.radius[j] + skin;
                            if (spheres.position[j] - pi).norm_squared() < reach * reach {
                                found.push(SpherePair {
                                    a: i as u32,
                                    b: j as u32,
                                    body_a: bi,
                                    body_b: spheres.body[j],
                                });
                            }
                        }
                    }
                }
            }
            found[first..].sort_unstable_by_key(|p| p.b);
            found
        })
        .collect::<Vec<Vec<SpherePair>>>()
        .concat()
}

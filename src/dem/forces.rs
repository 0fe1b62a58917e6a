//! Contact force evaluation and summation, deterministic for any number of threads.
//!
//! Pass 1 walks the bodies in parallel; each body evaluates the sphere pairs whose first sphere
//! it owns (a contiguous run of the sorted list), adding their forces to its own sum at once and
//! storing each pair's force for the second body. The wall pass evaluates every sphere-wall
//! pair. Pass 2 adds to each body its wall forces (a contiguous run of the wall list) and the
//! stored forces of the pairs where it owns the second sphere, in list order. Every sum thus
//! runs in an order fixed by the lists, not by the thread schedule.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Vector3;
use rayon::prelude::*;

use super::contact::{ContactState, hertz_mindlin};
use super::grid::{NeighborList, SpherePair, WallPair};
use super::material::ContactPair;
use super::wall::Wall;

/// Force of one sphere pair on its second sphere, kept for pass 2.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct ContactForce {
    /// Force on the second solid [N].
    pub force: Vector3<f64>,
    /// Contact point [m].
    pub point: Vector3<f64>,
}

/// What the contact kernels read of a sphere, packed in one cache-friendly record.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct SphereHot {
    pub centre: Vector3<f64>,
    pub radius: f64,
}

/// What the contact kernels read of a body, packed in one record.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct BodyHot {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub angular_velocity: Vector3<f64>,
    pub mass: f64,
}

/// Read-only inputs of the force passes.
pub(super) struct ForceInputs<'a> {
    pub spheres: &'a [SphereHot],
    pub sphere_body: &'a [u32],
    pub bodies: &'a [BodyHot],
    pub particle_pair: &'a ContactPair,
    pub walls: &'a [Wall],
    pub wall_pairs: &'a [ContactPair],
    pub gravity: Vector3<f64>,
    pub dt: f64,
    pub overlap_limit: f64,
    /// Sleeping bodies, when the buffers hold the last step's outputs for the current lists:
    /// contacts between two sleeping bodies, and of a sleeping body with a wall at rest, keep
    /// their last output instead of being evaluated.
    pub asleep: Option<&'a [bool]>,
}

impl ForceInputs<'_> {
    #[inline]
    fn sleeping(&self, body: u32) -> bool {
        self.asleep.is_some_and(|s| s[body as usize])
    }
}

/// Per-contact outputs of the last evaluation, parallel to the neighbour lists (valid for the
/// touching ones).
#[derive(Debug, Clone, Default)]
pub(super) struct ContactBuffers {
    pub sphere_out: Vec<ContactForce>,
    pub wall_out: Vec<ContactForce>,
}

/// The mutable data of a run of consecutive bodies, split recursively across threads.
struct Chunk<'a> {
    first_body: usize,
    force: &'a mut [Vector3<f64>],
    torque: &'a mut [Vector3<f64>],
    first_pair: usize,
    pairs: &'a [SpherePair],
    history: &'a mut [Vector3<f64>],
    out: &'a mut [ContactForce],
    touching: &'a mut [bool],
}

impl<'a> Chunk<'a> {
    /// Splits before body `mid` (absolute index).
    fn split(self, mid: usize, first_starts: &[u32]) -> (Self, Self) {
        let b = mid - self.first_body;
        let p = first_starts[mid] as usize - self.first_pair;
        let (f1, f2) = self.force.split_at_mut(b);
        let (t1, t2) = self.torque.split_at_mut(b);
        let (p1, p2) = self.pairs.split_at(p);
        let (h1, h2) = self.history.split_at_mut(p);
        let (o1, o2) = self.out.split_at_mut(p);
        let (c1, c2) = self.touching.split_at_mut(p);
        (
            Chunk {
                first_body: self.first_body,
                force: f1,
                torque: t1,
                first_pair: self.first_pair,
                pairs: p1,
                history: h1,
                out: o1,
                touching: c1,
            },
            Chunk {
                first_body: mid,
                force: f2,
                torque: t2,
                first_pair: self.first_pair + p,
                pairs: p2,
                history: h2,
                out: o2,
                touching: c2,
            },
        )
    }
}

/// Bodies per task below which a chunk is not split further.
const GRAIN: usize = 256;

/// Pass 1: gravity plus the pairs each body owns as first sphere, into `force` and `torque`.
/// Returns true when some overlap exceeded the limit.
pub(super) fn first_sphere_pass(
    inputs: &ForceInputs,
    lists: &mut NeighborList,
    buffers: &mut ContactBuffers,
    force: &mut [Vector3<f64>],
    torque: &mut [Vector3<f64>],
) -> bool {
    let n_pairs = lists.pairs.len();
    buffers.sphere_out.resize(n_pairs, ContactForce::default());
    let too_deep = AtomicBool::new(false);
    let bodies = force.len();
    let chunk = Chunk {
        first_body: 0,
        force,
        torque,
        first_pair: 0,
        pairs: &lists.pairs,
        history: &mut lists.pair_history,
        out: &mut buffers.sphere_out,
        touching: &mut lists.pair_touching,
    };
    first_pass(inputs, chunk, bodies, &lists.first_starts, &too_deep);
    too_deep.load(Ordering::Relaxed)
}

/// The wall pass: every sphere-wall pair. Returns true when some overlap exceeded the limit.
pub(super) fn wall_pass(
    inputs: &ForceInputs,
    lists: &mut NeighborList,
    buffers: &mut ContactBuffers,
) -> bool {
    let n_walls = lists.wall_pairs.len();
    buffers.wall_out.resize(n_walls, ContactForce::default());
    lists
        .wall_pairs
        .par_iter()
        .zip(lists.wall_history.par_iter_mut())
        .zip(buffers.wall_out.par_iter_mut())
        .zip(lists.wall_touching.par_iter_mut())
        .with_min_len(1024)
        .map(|(((p, xi), out), touching)| {
            let mut deep = false;
            if inputs.sleeping(inputs.sphere_body[p.sphere as usize])
                && inputs.walls[p.wall as usize].velocity == Vector3::zeros()
            {
                return false;
            }
            if let Some(c) = wall_pair(inputs, p, xi, touching, &mut deep) {
                *out = c;
            }
            deep
        })
        .reduce(|| false, |a, b| a || b)
}

/// Pass 2: adds to each body its wall forces and the forces of the pairs where it owns the
/// second sphere, in list order.
pub(super) fn second_pass(
    inputs: &ForceInputs,
    lists: &NeighborList,
    buffers: &ContactBuffers,
    force: &mut [Vector3<f64>],
    torque: &mut [Vector3<f64>],
) {
    let (out, touching) = (&buffers.sphere_out, &lists.pair_touching);
    let (wall_out, wall_touching) = (&buffers.wall_out, &lists.wall_touching);
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut())
        .enumerate()
        .with_min_len(GRAIN)
        .for_each(|(b, (f, t))| {
            let x = inputs.bodies[b].position;
            for k in lists.wall_starts[b] as usize..lists.wall_starts[b + 1] as usize {
                if wall_touching[k] {
                    let c = &wall_out[k];
                    *f += c.force;
                    *t += (c.point - x).cross(&c.force);
                }
            }
            for &k in lists.second.of(b) {
                let k = k as usize;
                if touching[k] {
                    let c = &out[k];
                    *f += c.force;
                    *t += (c.point - x).cross(&c.force);
                }
            }
        });
}

fn first_pass(
    inputs: &ForceInputs,
    chunk: Chunk,
    end_body: usize,
    first_starts: &[u32],
    too_deep: &AtomicBool,
) {
    let count = end_body - chunk.first_body;
    if count > GRAIN {
        let mid = chunk.first_body + count / 2;
        let (left, right) = chunk.split(mid, first_starts);
        rayon::join(
            || first_pass(inputs, left, mid, first_starts, too_deep),
            || first_pass(inputs, right, end_body, first_starts, too_deep),
        );
        return;
    }
    let mut deep = false;
    for b in chunk.first_body..end_body {
        let body = &inputs.bodies[b];
        let mut f = inputs.gravity * body.mass;
        let mut t = Vector3::zeros();
        let lo = first_starts[b] as usize - chunk.first_pair;
        let hi = first_starts[b + 1] as usize - chunk.first_pair;
        for k in lo..hi {
            let (p, xi, touching) = (
                &chunk.pairs[k],
                &mut chunk.history[k],
                &mut chunk.touching[k],
            );
            if inputs.sleeping(p.body_a) && inputs.sleeping(p.body_b) {
                if *touching {
                    let c = &chunk.out[k];
                    f -= c.force;
                    t -= (c.point - body.position).cross(&c.force);
                }
                continue;
            }
            if let Some(c) = sphere_pair(inputs, p, xi, touching, &mut deep) {
                f -= c.force;
                t -= (c.point - body.position).cross(&c.force);
                chunk.out[k] = c;
            }
        }
        chunk.force[b - chunk.first_body] = f;
        chunk.torque[b - chunk.first_body] = t;
    }
    if deep {
        too_deep.store(true, Ordering::Relaxed);
    }
}

/// The force of a sphere pair on its second sphere, or None when the spheres do not touch (the
/// tangential history is then cleared).
#[inline]
fn sphere_pair(
    inputs: &ForceInputs,
    p: &SpherePair,
    xi: &mut Vector3<f64>,
    touching: &mut bool,
    deep: &mut bool,
) -> Option<ContactForce> {
    let (sa, sb) = (&inputs.spheres[p.a as usize], &inputs.spheres[p.b as usize]);
    let d = sb.centre - sa.centre;
    let dist2 = d.norm_squared();
    let reach = sa.radius + sb.radius;
    if dist2 >= reach * reach {
        if *touching {
            *xi = Vector3::zeros();
            *touching = false;
        }
        return None;
    }
    *touching = true;
    let dist = dist2.sqrt();
    let overlap = reach - dist;
    *deep |= overlap > inputs.overlap_limit * sa.radius.min(sb.radius);
    let normal = if dist > 0.0 {
        d * (1.0 / dist)
    } else {
        Vector3::z()
    };
    let point = sa.centre + normal * (sa.radius - 0.5 * overlap);
    let (ba, bb) = (
        &inputs.bodies[p.body_a as usize],
        &inputs.bodies[p.body_b as usize],
    );
    let va = ba.velocity + ba.angular_velocity.cross(&(point - ba.position));
    let vb = bb.velocity + bb.angular_velocity.cross(&(point - bb.position));
    let state = ContactState {
        overlap,
        normal,
        relative_velocity: vb - va,
        r_star: sa.radius * sb.radius / reach,
        m_star: ba.mass * bb.mass / (ba.mass + bb.mass),
    };
    let force = hertz_mindlin(inputs.particle_pair, &state, xi, inputs.dt);
    Some(ContactForce { force, point })
}

/// The force of a wall on a sphere, or None when they do not touch.
#[inline]
fn wall_pair(
    inputs: &ForceInputs,
    p: &WallPair,
    xi: &mut Vector3<f64>,
    touching: &mut bool,
    deep: &mut bool,
) -> Option<ContactForce> {
    let sphere = &inputs.spheres[p.sphere as usize];
    let wall = &inputs.walls[p.wall as usize];
    let r = sphere.radius;
    let probe = wall.probe(&sphere.centre);
    if probe.distance >= r {
        if *touching {
            *xi = Vector3::zeros();
            *touching = false;
        }
        return None;
    }
    *touching = true;
    let overlap = r - probe.distance;
    *deep |= overlap > inputs.overlap_limit * r;
    let point = sphere.centre - probe.normal * (r - 0.5 * overlap);
    let body = &inputs.bodies[inputs.sphere_body[p.sphere as usize] as usize];
    let v = body.velocity + body.angular_velocity.cross(&(point - body.position));
    let state = ContactState {
        overlap,
        normal: probe.normal,
        relative_velocity: v - wall.velocity,
        r_star: r,
        m_star: body.mass,
    };
    let force = hertz_mindlin(&inputs.wall_pairs[p.wall as usize], &state, xi, inputs.dt);
    Some(ContactForce { force, point })
}

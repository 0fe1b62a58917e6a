//! Contact force evaluation and summation, deterministic for any number of threads.
//!
//! Pass 1 walks the bodies in parallel; each body evaluates the sphere pairs whose first sphere
//! it owns (a contiguous run of the sorted list), adding their forces to its own sum at once and
//! storing each pair's force for the second body, and evaluates its sphere-wall pairs (also a
//! contiguous run). Pass 2 adds to each body its wall forces (a contiguous run of the wall list) and the
//! stored forces of the pairs where it owns the second sphere, in list order. Every sum thus
//! runs in an order fixed by the lists, not by the thread schedule.

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use super::body::Bodies;
use super::contact::{ContactState, hertz_mindlin};
use super::grid::{NeighborList, SpherePair, WallPair};
use super::material::ContactPair;
use super::tether::Tether;
use super::wall::Wall;

/// Force of one sphere pair on its second sphere, kept for pass 2.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct ContactForce {
    /// Force on the second solid \[N\].
    pub force: Vector3<f64>,
    /// Contact point \[m\].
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
    /// Each body's string, if it hangs on one (empty when none does).
    pub tethers: &'a [Option<Tether>],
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
    first_wall_pair: usize,
    wall_pairs: &'a [WallPair],
    wall_history: &'a mut [Vector3<f64>],
    wall_out: &'a mut [ContactForce],
    wall_touching: &'a mut [bool],
}

impl<'a> Chunk<'a> {
    /// Splits before body `mid` (absolute index).
    fn split(self, mid: usize, lists: &ListStarts) -> (Self, Self) {
        let b = mid - self.first_body;
        let p = lists.first[mid] as usize - self.first_pair;
        let w = lists.wall[mid] as usize - self.first_wall_pair;
        let (f1, f2) = self.force.split_at_mut(b);
        let (t1, t2) = self.torque.split_at_mut(b);
        let (p1, p2) = self.pairs.split_at(p);
        let (h1, h2) = self.history.split_at_mut(p);
        let (o1, o2) = self.out.split_at_mut(p);
        let (c1, c2) = self.touching.split_at_mut(p);
        let (wp1, wp2) = self.wall_pairs.split_at(w);
        let (wh1, wh2) = self.wall_history.split_at_mut(w);
        let (wo1, wo2) = self.wall_out.split_at_mut(w);
        let (wc1, wc2) = self.wall_touching.split_at_mut(w);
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
                first_wall_pair: self.first_wall_pair,
                wall_pairs: wp1,
                wall_history: wh1,
                wall_out: wo1,
                wall_touching: wc1,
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
                first_wall_pair: self.first_wall_pair + w,
                wall_pairs: wp2,
                wall_history: wh2,
                wall_out: wo2,
                wall_touching: wc2,
            },
        )
    }
}

/// Where each body's pairs start: as first sphere, and with walls.
struct ListStarts<'a> {
    first: &'a [u32],
    wall: &'a [u32],
}

/// Bodies per task below which a chunk is not split further.
const GRAIN: usize = 256;

/// What pass 1 found.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct FirstPassReport {
    /// Some overlap exceeded the limit.
    pub too_deep: bool,
    /// Sphere pairs and sphere-wall pairs in contact.
    pub touching_pairs: usize,
    pub touching_wall_pairs: usize,
}

impl FirstPassReport {
    fn merge(self, other: Self) -> Self {
        Self {
            too_deep: self.too_deep || other.too_deep,
            touching_pairs: self.touching_pairs + other.touching_pairs,
            touching_wall_pairs: self.touching_wall_pairs + other.touching_wall_pairs,
        }
    }
}

/// Pass 1: gravity plus the pairs each body owns as first sphere, into `force` and `torque`;
/// and every sphere-wall pair, whose forces pass 2 adds. One parallel region for both: the
/// wall pairs are contiguous per body too.
pub(super) fn first_pass(
    inputs: &ForceInputs,
    lists: &mut NeighborList,
    buffers: &mut ContactBuffers,
    force: &mut [Vector3<f64>],
    torque: &mut [Vector3<f64>],
) -> FirstPassReport {
    buffers
        .sphere_out
        .resize(lists.pairs.len(), ContactForce::default());
    buffers
        .wall_out
        .resize(lists.wall_pairs.len(), ContactForce::default());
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
        first_wall_pair: 0,
        wall_pairs: &lists.wall_pairs,
        wall_history: &mut lists.wall_history,
        wall_out: &mut buffers.wall_out,
        wall_touching: &mut lists.wall_touching,
    };
    let starts = ListStarts {
        first: &lists.first_starts,
        wall: &lists.wall_starts,
    };
    first_pass_over(inputs, chunk, bodies, &starts)
}

/// The second half kick of velocity Verlet, done by pass 2 for each body once its force and
/// torque are complete (the step's last use of them): v += F dt/2m, L += T dt/2, omega from L.
pub(super) struct Kick<'a> {
    /// dt / 2 \[s\].
    pub half: f64,
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [Vector3<f64>],
    pub rotation: &'a [Matrix3<f64>],
    pub sphere_count: &'a [u32],
    /// Sleeping bodies are not kicked.
    pub asleep: &'a [bool],
    pub velocity: &'a mut [Vector3<f64>],
    pub angular_momentum: &'a mut [Vector3<f64>],
    pub angular_velocity: &'a mut [Vector3<f64>],
}

/// Pass 2: adds to each body its wall forces and the forces of the pairs where it owns the
/// second sphere, in list order; then, given a `kick`, gives the body its second half kick.
pub(super) fn second_pass(
    inputs: &ForceInputs,
    lists: &NeighborList,
    buffers: &ContactBuffers,
    force: &mut [Vector3<f64>],
    torque: &mut [Vector3<f64>],
    kick: Option<Kick>,
) {
    let (out, touching) = (&buffers.sphere_out, &lists.pair_touching);
    let (wall_out, wall_touching) = (&buffers.wall_out, &lists.wall_touching);
    let sum = |b: usize, f: &mut Vector3<f64>, t: &mut Vector3<f64>| {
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
    };
    let Some(kick) = kick else {
        force
            .par_iter_mut()
            .zip(torque.par_iter_mut())
            .enumerate()
            .with_min_len(GRAIN)
            .for_each(|(b, (f, t))| sum(b, f, t));
        return;
    };
    let half = kick.half;
    force
        .par_iter_mut()
        .zip(torque.par_iter_mut())
        .zip(kick.velocity.par_iter_mut())
        .zip(kick.angular_momentum.par_iter_mut())
        .zip(kick.angular_velocity.par_iter_mut())
        .enumerate()
        .with_min_len(GRAIN)
        .for_each(|(b, ((((f, t), v), l), w))| {
            sum(b, f, t);
            if kick.asleep[b] {
                return;
            }
            let inv_i = &kick.inv_inertia[b];
            *v += *f * (half * kick.inv_mass[b]);
            *l += *t * half;
            *w = if kick.sphere_count[b] == 1 {
                *l * inv_i.x
            } else {
                Bodies::omega_from(&kick.rotation[b], inv_i, l)
            };
        });
}

fn first_pass_over(
    inputs: &ForceInputs,
    chunk: Chunk,
    end_body: usize,
    starts: &ListStarts,
) -> FirstPassReport {
    let count = end_body - chunk.first_body;
    if count > GRAIN {
        let mid = chunk.first_body + count / 2;
        let (left, right) = chunk.split(mid, starts);
        let (a, b) = rayon::join(
            || first_pass_over(inputs, left, mid, starts),
            || first_pass_over(inputs, right, end_body, starts),
        );
        return a.merge(b);
    }
    let mut report = FirstPassReport::default();
    let mut deep = false;
    for b in chunk.first_body..end_body {
        let body = &inputs.bodies[b];
        let mut f = inputs.gravity * body.mass;
        if let Some(Some(tether)) = inputs.tethers.get(b) {
            f += tether.force(body.position, body.velocity);
        }
        let mut t = Vector3::zeros();
        let lo = starts.first[b] as usize - chunk.first_pair;
        let hi = starts.first[b + 1] as usize - chunk.first_pair;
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
                    report.touching_pairs += 1;
                }
                continue;
            }
            if let Some(c) = sphere_pair(inputs, p, xi, touching, &mut deep) {
                f -= c.force;
                t -= (c.point - body.position).cross(&c.force);
                chunk.out[k] = c;
                report.touching_pairs += 1;
            }
        }
        chunk.force[b - chunk.first_body] = f;
        chunk.torque[b - chunk.first_body] = t;
        let lo = starts.wall[b] as usize - chunk.first_wall_pair;
        let hi = starts.wall[b + 1] as usize - chunk.first_wall_pair;
        let frozen = inputs.sleeping(b as u32);
        for k in lo..hi {
            let (p, touching) = (&chunk.wall_pairs[k], &mut chunk.wall_touching[k]);
            // A frozen body's contact with a wall at rest keeps its last output.
            let kept = frozen && inputs.walls[p.wall as usize].velocity == Vector3::zeros();
            if !kept
                && let Some(c) =
                    wall_pair(inputs, p, &mut chunk.wall_history[k], touching, &mut deep)
            {
                chunk.wall_out[k] = c;
            }
            report.touching_wall_pairs += usize::from(*touching);
        }
    }
    report.too_deep = deep;
    report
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

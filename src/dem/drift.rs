//! The first half of a velocity-Verlet step, fused per body: half kick, drift, free rotation
//! (NO_SQUISH), then placement of the body's own spheres. One pass over the bodies and their
//! (contiguous) spheres, split recursively across threads.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use super::forces::{BodyHot, SphereHot};
use super::integrator::rotate_free_batch;

/// Read-only inputs of the drift.
pub(super) struct DriftInputs<'a> {
    pub dt: f64,
    pub mass: &'a [f64],
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [Vector3<f64>],
    pub force: &'a [Vector3<f64>],
    pub torque: &'a [Vector3<f64>],
    pub first_sphere: &'a [u32],
    pub sphere_count: &'a [u32],
    pub local: &'a [Vector3<f64>],
    pub radius: &'a [f64],
    /// Sphere positions at the last neighbour-list build (empty before the first).
    pub reference: &'a [Vector3<f64>],
    /// 1 / allowance^2 of each sphere at that build [1/m^2].
    pub inverse_allowance2: &'a [f64],
    /// Sleeping bodies, skipped (their state and records stay as they are); None: move all.
    pub asleep: Option<&'a [bool]>,
}

/// The mutable state of a run of consecutive bodies and of their spheres.
pub(super) struct DriftChunk<'a> {
    pub first_body: usize,
    pub position: &'a mut [Vector3<f64>],
    pub velocity: &'a mut [Vector3<f64>],
    pub orientation: &'a mut [UnitQuaternion<f64>],
    pub rotation: &'a mut [Matrix3<f64>],
    pub angular_momentum: &'a mut [Vector3<f64>],
    pub angular_velocity: &'a mut [Vector3<f64>],
    pub body_hot: &'a mut [BodyHot],
    pub first_sphere: usize,
    pub sphere_position: &'a mut [Vector3<f64>],
    pub sphere_hot: &'a mut [SphereHot],
}

/// What the drift found: the largest (displacement since the last list build / allowance)^2 of
/// any sphere [-] (over 1: the lists are stale), the first body whose state is not finite, and
/// the first sphere that moved more than its radius in this step (body, distance \[m\], radius
/// \[m\]).
#[derive(Debug, Clone, Copy)]
pub(super) struct DriftReport {
    pub max_used2: f64,
    pub not_finite: Option<usize>,
    pub too_fast: Option<(usize, f64, f64)>,
}

impl DriftReport {
    fn merge(self, other: Self) -> Self {
        Self {
            max_used2: self.max_used2.max(other.max_used2),
            not_finite: self.not_finite.or(other.not_finite),
            too_fast: self.too_fast.or(other.too_fast),
        }
    }
}

/// Bodies per task below which a chunk is not split further.
const GRAIN: usize = 256;

/// Clumps rotated side by side.
const LANES: usize = 4;

impl<'a> DriftChunk<'a> {
    fn len(&self) -> usize {
        self.position.len()
    }

    /// Splits before body `mid` (absolute index); its spheres start at `sphere_mid`.
    fn split(self, mid: usize, sphere_mid: usize) -> (Self, Self) {
        let b = mid - self.first_body;
        let s = sphere_mid - self.first_sphere;
        let (x1, x2) = self.position.split_at_mut(b);
        let (v1, v2) = self.velocity.split_at_mut(b);
        let (q1, q2) = self.orientation.split_at_mut(b);
        let (r1, r2) = self.rotation.split_at_mut(b);
        let (l1, l2) = self.angular_momentum.split_at_mut(b);
        let (w1, w2) = self.angular_velocity.split_at_mut(b);
        let (h1, h2) = self.body_hot.split_at_mut(b);
        let (p1, p2) = self.sphere_position.split_at_mut(s);
        let (sh1, sh2) = self.sphere_hot.split_at_mut(s);
        (
            Self {
                first_body: self.first_body,
                position: x1,
                velocity: v1,
                orientation: q1,
                rotation: r1,
                angular_momentum: l1,
                angular_velocity: w1,
                body_hot: h1,
                first_sphere: self.first_sphere,
                sphere_position: p1,
                sphere_hot: sh1,
            },
            Self {
                first_body: mid,
                position: x2,
                velocity: v2,
                orientation: q2,
                rotation: r2,
                angular_momentum: l2,
                angular_velocity: w2,
                body_hot: h2,
                first_sphere: sphere_mid,
                sphere_position: p2,
                sphere_hot: sh2,
            },
        )
    }
}

/// Runs the fused half kick, drift, rotation and sphere placement over `chunk`.
pub(super) fn drift(inputs: &DriftInputs, mut chunk: DriftChunk) -> DriftReport {
    let n = chunk.len();
    if n > GRAIN {
        let mid = chunk.first_body + n / 2;
        let sphere_mid = inputs.first_sphere[mid] as usize;
        let (left, right) = chunk.split(mid, sphere_mid);
        let (a, b) = rayon::join(|| drift(inputs, left), || drift(inputs, right));
        return a.merge(b);
    }
    let dt = inputs.dt;
    let half = 0.5 * dt;
    let mut report = DriftReport {
        max_used2: 0.0,
        not_finite: None,
        too_fast: None,
    };
    // Bodies go in groups of LANES: kicks and drifts first, then the rotations of the group's
    // clumps side by side (`rotate_free_batch`), then each body's spheres.
    let mut group = 0;
    while group < n {
        let end = (group + LANES).min(n);
        let mut rotating = [0usize; LANES];
        let mut lanes = 0;
        for local in group..end {
            let b = chunk.first_body + local;
            if inputs.asleep.is_some_and(|a| a[b]) {
                continue;
            }
            let v = &mut chunk.velocity[local];
            *v += inputs.force[b] * (half * inputs.inv_mass[b]);
            chunk.position[local] += *v * dt;
            let l = &mut chunk.angular_momentum[local];
            *l += inputs.torque[b] * half;
            if inputs.sphere_count[b] == 1 {
                // A sphere's orientation is not observable: skip the rotation.
                chunk.angular_velocity[local] = *l * inputs.inv_inertia[b].x;
            } else {
                rotating[lanes] = local;
                lanes += 1;
            }
        }
        if lanes > 0 {
            // Unused lanes turn a body at rest, which costs nothing and touches no state.
            let mut q = [UnitQuaternion::identity(); LANES];
            let mut l = [Vector3::zeros(); LANES];
            let mut inv_i = [Vector3::zeros(); LANES];
            for (lane, &local) in rotating[..lanes].iter().enumerate() {
                q[lane] = chunk.orientation[local];
                l[lane] = chunk.angular_momentum[local];
                inv_i[lane] = inputs.inv_inertia[chunk.first_body + local];
            }
            let turned = rotate_free_batch(&mut q, &l, &inv_i, dt);
            for (lane, &local) in rotating[..lanes].iter().enumerate() {
                let (r, l_new, w) = turned[lane];
                chunk.orientation[local] = q[lane];
                chunk.rotation[local] = r;
                chunk.angular_momentum[local] = l_new;
                chunk.angular_velocity[local] = w;
            }
        }
        for local in group..end {
            let b = chunk.first_body + local;
            if inputs.asleep.is_some_and(|a| a[b]) {
                continue;
            }
            let (x, v, l) = (
                chunk.position[local],
                chunk.velocity[local],
                chunk.angular_momentum[local],
            );
            // A sum is finite only if every term is.
            if report.not_finite.is_none() && !(x.sum() + v.sum() + l.sum()).is_finite() {
                report.not_finite = Some(b);
            }
            chunk.body_hot[local] = BodyHot {
                position: x,
                velocity: v,
                angular_velocity: chunk.angular_velocity[local],
                mass: inputs.mass[b],
            };
            place_spheres(inputs, &mut chunk, local, &mut report);
        }
        group = end;
    }
    report
}

/// Places the spheres of body `local` of the chunk from its position and rotation, checks the
/// step of each and records how much of its allowance each has used.
#[inline(always)]
fn place_spheres(
    inputs: &DriftInputs,
    chunk: &mut DriftChunk,
    local: usize,
    report: &mut DriftReport,
) {
    let b = chunk.first_body + local;
    let x = chunk.position[local];
    let count = inputs.sphere_count[b] as usize;
    let first = inputs.first_sphere[b] as usize;
    let r = &chunk.rotation[local];
    for s in first..first + count {
        let p = if count == 1 {
            x
        } else {
            x + r * inputs.local[s]
        };
        let k = s - chunk.first_sphere;
        // Moving more than its radius in a step, a sphere could pass through another
        // between two force evaluations, unseen by the contact detection.
        let step2 = (p - chunk.sphere_position[k]).norm_squared();
        let radius = inputs.radius[s];
        if step2 > radius * radius && report.too_fast.is_none() {
            report.too_fast = Some((b, step2.sqrt(), radius));
        }
        chunk.sphere_position[k] = p;
        chunk.sphere_hot[k] = SphereHot { centre: p, radius };
        if let Some(r0) = inputs.reference.get(s) {
            let used2 = (p - r0).norm_squared() * inputs.inverse_allowance2[s];
            report.max_used2 = report.max_used2.max(used2);
        }
    }
}

//! Rigid bodies (clumps) and their component spheres, stored as structures of arrays.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// State of all rigid bodies. Index `b` addresses body `b` in every array.
#[derive(Debug, Clone, Default)]
pub struct Bodies {
    /// Centre of mass \[m\].
    pub position: Vec<Vector3<f64>>,
    /// Velocity of the centre of mass [m/s].
    pub velocity: Vec<Vector3<f64>>,
    /// Orientation: rotation from the body's principal frame to the world frame.
    pub orientation: Vec<UnitQuaternion<f64>>,
    /// The same rotation as a matrix (cheaper to apply to each sphere).
    pub rotation: Vec<Matrix3<f64>>,
    /// Angular momentum about the centre of mass, world frame [kg m^2/s].
    pub angular_momentum: Vec<Vector3<f64>>,
    /// Angular velocity, world frame [rad/s] (derived from the angular momentum).
    pub angular_velocity: Vec<Vector3<f64>>,
    /// Mass \[kg\].
    pub mass: Vec<f64>,
    /// Principal moments of inertia [kg m^2].
    pub inertia: Vec<Vector3<f64>>,
    /// Their inverses [1/(kg m^2)], and the inverse mass [1/kg] (multiplied, not divided, in
    /// the time loop).
    pub inv_inertia: Vec<Vector3<f64>>,
    /// Inverse mass [1/kg].
    pub inv_mass: Vec<f64>,
    /// Total force of the current step \[N\].
    pub force: Vec<Vector3<f64>>,
    /// Total torque about the centre of mass of the current step [N m].
    pub torque: Vec<Vector3<f64>>,
    /// Index of the first sphere of the body in [`Spheres`]; its spheres are contiguous.
    pub first_sphere: Vec<u32>,
    /// Number of spheres of the body.
    pub sphere_count: Vec<u32>,
    /// Template the body was made from, and the scale it was made at (for output).
    pub template: Vec<u32>,
    /// Scale from the template's lengths to metres.
    pub scale: Vec<f64>,
    /// Radius of the sphere about the centre of mass that encloses the body \[m\].
    pub reach: Vec<f64>,
    /// Frozen: neither integrated nor its contacts with other sleeping bodies re-evaluated
    /// (see `SleepConfig`).
    pub asleep: Vec<bool>,
    /// How long the body has been calm enough to fall asleep \[s\].
    pub calm_time: Vec<f64>,
}

impl Bodies {
    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there is no body.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Keeps the bodies whose `keep` flag is set, in order.
    pub(super) fn retain(&mut self, keep: &[bool]) {
        fn filter<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = keep.iter();
            v.retain(|_| *k.next().unwrap_or(&false));
        }
        filter(&mut self.position, keep);
        filter(&mut self.velocity, keep);
        filter(&mut self.orientation, keep);
        filter(&mut self.rotation, keep);
        filter(&mut self.angular_momentum, keep);
        filter(&mut self.angular_velocity, keep);
        filter(&mut self.mass, keep);
        filter(&mut self.inertia, keep);
        filter(&mut self.inv_inertia, keep);
        filter(&mut self.inv_mass, keep);
        filter(&mut self.force, keep);
        filter(&mut self.torque, keep);
        filter(&mut self.first_sphere, keep);
        filter(&mut self.sphere_count, keep);
        filter(&mut self.template, keep);
        filter(&mut self.scale, keep);
        filter(&mut self.reach, keep);
        filter(&mut self.asleep, keep);
        filter(&mut self.calm_time, keep);
        let mut first = 0;
        for (f, c) in self.first_sphere.iter_mut().zip(&self.sphere_count) {
            *f = first;
            first += c;
        }
    }

    /// Kinetic energy of body `b`, translational plus rotational \[J\].
    pub fn kinetic_energy(&self, b: usize) -> f64 {
        0.5 * self.mass[b] * self.velocity[b].norm_squared()
            + 0.5 * self.angular_momentum[b].dot(&self.angular_velocity[b])
    }

    /// Angular velocity [rad/s] from angular momentum, for inverse principal moments
    /// `inv_inertia` and rotation `r` (body to world): omega = R I^-1 R^T L.
    #[inline]
    pub fn omega_from(
        r: &Matrix3<f64>,
        inv_inertia: &Vector3<f64>,
        angular_momentum: &Vector3<f64>,
    ) -> Vector3<f64> {
        r * (r.tr_mul(angular_momentum)).component_mul(inv_inertia)
    }
}

/// Component spheres of all bodies. Index `s` addresses sphere `s`.
#[derive(Debug, Clone, Default)]
pub struct Spheres {
    /// World position of the centre \[m\].
    pub position: Vec<Vector3<f64>>,
    /// Centre in the owning body's principal frame \[m\].
    pub local: Vec<Vector3<f64>>,
    /// Radius \[m\].
    pub radius: Vec<f64>,
    /// Owning body.
    pub body: Vec<u32>,
}

impl Spheres {
    /// Keeps the spheres whose `keep` flag is set, renumbering their bodies by `body_map`.
    pub(super) fn retain(&mut self, keep: &[bool], body_map: &[Option<u32>]) {
        let mut k = keep.iter();
        self.position.retain(|_| *k.next().unwrap_or(&false));
        let mut k = keep.iter();
        self.local.retain(|_| *k.next().unwrap_or(&false));
        let mut k = keep.iter();
        self.radius.retain(|_| *k.next().unwrap_or(&false));
        self.body = self
            .body
            .iter()
            .filter_map(|&b| body_map[b as usize])
            .collect();
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there is no sphere.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
}

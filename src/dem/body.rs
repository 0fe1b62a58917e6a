//! Rigid bodies (clumps) and their component spheres, stored as structures of arrays.

use nalgebra::{UnitQuaternion, Vector3};

/// State of all rigid bodies. Index `b` addresses body `b` in every array.
#[derive(Debug, Clone, Default)]
pub struct Bodies {
    /// Centre of mass [m].
    pub position: Vec<Vector3<f64>>,
    /// Velocity of the centre of mass [m/s].
    pub velocity: Vec<Vector3<f64>>,
    /// Orientation: rotation from the body's principal frame to the world frame.
    pub orientation: Vec<UnitQuaternion<f64>>,
    /// Angular momentum about the centre of mass, world frame [kg m^2/s].
    pub angular_momentum: Vec<Vector3<f64>>,
    /// Angular velocity, world frame [rad/s] (derived from the angular momentum).
    pub angular_velocity: Vec<Vector3<f64>>,
    /// Mass [kg].
    pub mass: Vec<f64>,
    /// Principal moments of inertia [kg m^2].
    pub inertia: Vec<Vector3<f64>>,
    /// Total force of the current step [N].
    pub force: Vec<Vector3<f64>>,
    /// Total torque about the centre of mass of the current step [N m].
    pub torque: Vec<Vector3<f64>>,
    /// Index of the first sphere of the body in [`Spheres`]; its spheres are contiguous.
    pub first_sphere: Vec<u32>,
    /// Number of spheres of the body.
    pub sphere_count: Vec<u32>,
    /// Template the body was made from, and the scale it was made at (for output).
    pub template: Vec<u32>,
    pub scale: Vec<f64>,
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

    /// Kinetic energy of body `b`, translational plus rotational [J].
    pub fn kinetic_energy(&self, b: usize) -> f64 {
        0.5 * self.mass[b] * self.velocity[b].norm_squared()
            + 0.5 * self.angular_momentum[b].dot(&self.angular_velocity[b])
    }

    /// Angular velocity [rad/s] from angular momentum, for principal moments `inertia` and
    /// orientation `q`: omega = R I^-1 R^T L.
    pub fn omega_from(
        q: &UnitQuaternion<f64>,
        inertia: &Vector3<f64>,
        angular_momentum: &Vector3<f64>,
    ) -> Vector3<f64> {
        let body = q.inverse_transform_vector(angular_momentum);
        q.transform_vector(&body.component_div(inertia))
    }
}

/// Component spheres of all bodies. Index `s` addresses sphere `s`.
#[derive(Debug, Clone, Default)]
pub struct Spheres {
    /// World position of the centre [m].
    pub position: Vec<Vector3<f64>>,
    /// Centre in the owning body's principal frame [m].
    pub local: Vec<Vector3<f64>>,
    /// Radius [m].
    pub radius: Vec<f64>,
    /// Owning body.
    pub body: Vec<u32>,
}

impl Spheres {
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there is no sphere.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
}
